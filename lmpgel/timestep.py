"""The stable time step of a bonded, damped packing, and density scaling.

Velocity Verlet as LAMMPS runs it (``fix nve/sphere``) evaluates the
dashpot forces with the half-step velocity, i.e. explicitly. For one mode of
stiffness k, damping c and mass m the scheme is stable when

    omega^2 dt^2 + 2 (c/m) dt < 4,         omega^2 = k/m,

(the undamped limit dt < 2/omega when c = 0; the dashpot limit
dt < 2 m / c when the mode is overdamped). The paper's Kelvin-Voigt
dashpots (eq 3) are stiffness proportional, c = eta k, so with eta = 0.01 s
and millimetre particles the fastest modes are overdamped a hundredfold and
the dashpot limit is far below the undamped one (docs/design.md, "Numerical remedies").

:func:`stability` bounds both terms over the whole packing: the largest
eigenvalue of M^-1/2 K M^-1/2 (``lambda_k``) and of M^-1/2 C M^-1/2
(``lambda_c``) of the linearised model, with translational and rotational
degrees of freedom, every bond (normal, shear, bending springs of eqs 1-2
and the dashpots of eq 3; at each bonded pair the stiffer and more damped of
the bond and the contact of ``pair_style granular`` it becomes when it
breaks: one spring per pair), a wall contact on every particle and, with ``volumetric``, the bulk
stiffness of the volumetric term (:func:`volumetric_stiffness`: at a Poisson ratio of 0.49 in 3D it raises
``lambda_k`` 7.4 times, tests/test_timestep.py). The limit is the dt solving
``lambda_k dt^2 + 2 lambda_c dt = 4``; runs use ``safety`` times it
(contacts that form later, nonlinearity). Cohesive bonds also bound the step
with no margin at their peak elongation (:func:`peak_elongations`): a process
zone holds many softening bonds at gaps of up to two radii, where the shear
dashpot acts through the lever arm ``r + gap / 2``.

Density scaling multiplies every mass and moment of inertia by f >= 1: the
limit grows like f (overdamped) to sqrt(f) (undamped). It leaves statics
untouched and slows the inertial response, so every run reports the
quasi-static check (kinetic over strain energy) beside the factor used.

What density scaling does to the slowest modes is the other half of the
remedy. Stiffness-proportional dashpots give a mode of frequency omega the
damping ratio eta omega / 2; scaling the masses by f divides every omega,
and so every damping ratio, by sqrt(f). The real gel's lowest mode is
overdamped (ratio about 5-12); with f = 4e5 it rings at a ratio near 0.01,
and after the peak the released energy throws the pieces apart.
:func:`lowest_mode` finds that mode (frequency and the dashpots' damping
ratio, unscaled) and :func:`drag_rate` the mass-proportional drag
``F = -m_scaled v / tau`` that gives it a chosen damping ratio at any mass
scale (docs/scenes.md, "The post-peak remedy"). Such a drag damps a mode of
frequency omega by ``1 / (2 tau omega)``: every slower mode (a broken-off
piece's rigid motion included) more, faster ones less, where the dashpots
take over. ``damping_factor`` (of :func:`stability` and :func:`lowest_mode`)
gives each bond the share of its dashpot coefficient that another treatment
of the dashpots would leave, so that the treatment can be judged on the same
matrices before it is built (``workflows/dashpot_limits.py``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Callable, Mapping

import numpy as np
from scipy import sparse
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import eigsh

from .materials import Material
from .parameters import ParameterError
from .reference import volumetric
from .samples import Sample

#: Most relaxation intervals (quarter e-folds of the lowest mode) of one held relaxation: e^-60 of the start.
HOLD_MAX_CHECKS = 240


@dataclass(frozen=True)
class Stability:
    """Bounds of the linearised packing (unscaled masses).

    Attributes
    ----------
    lambda_k
        Largest eigenvalue of M^-1/2 K M^-1/2 [1/s^2].
    lambda_c
        Largest eigenvalue of M^-1/2 C M^-1/2 [1/s].
    lambda_c_at_peak
        Cohesive bonds only: ``lambda_c`` with every bond stretched to its peak elongation ``n_bond / K_n``
        (:func:`peak_elongations`), where its shear dashpot acts through the longest lever arm it has while
        intact (``None`` for brittle bonds).
    """

    lambda_k: float
    lambda_c: float
    lambda_c_at_peak: float | None = None

    def limit(self, mass_scale: float = 1.0, drag: float = 0.0) -> float:
        """Stable time step [s] with masses multiplied by ``mass_scale`` (and a mass-proportional ``drag`` [1/s])."""
        k, c = self.lambda_k / mass_scale, self.lambda_c / mass_scale + drag   # the drag adds 1/tau to M^-1 C
        return 4.0 / (c + np.sqrt(c * c + 4.0 * k))      # root of k dt^2 + 2 c dt = 4, cancellation free

    def undamped_limit(self, mass_scale: float = 1.0) -> float:
        """The limit without dashpots, 2 / omega_max [s]."""
        return 2.0 / np.sqrt(self.lambda_k / mass_scale)

    def mass_scale_for(self, dt: float) -> float:
        """Smallest mass factor (>= 1) for which ``dt`` is at the stability limit."""
        return max(1.0, (self.lambda_k * dt * dt + 2.0 * self.lambda_c * dt) / 4.0)

    def damping_ratio(self, mass_scale: float = 1.0) -> float:
        """Damping ratio of the stiffest mode, lambda_c / (2 sqrt(lambda_k)) (scales as 1/sqrt(f))."""
        return self.lambda_c / (2.0 * np.sqrt(self.lambda_k * mass_scale))

    def at_peak(self) -> "Stability":
        """The bounds with the dashpots of bonds at their peak elongation (cohesive bonds; else these)."""
        return self if self.lambda_c_at_peak is None else Stability(self.lambda_k, self.lambda_c_at_peak)

    def as_dict(self):
        return {k: v for k, v in asdict(self).items() if v is not None}


def masses(sample: Sample, density: float, thickness: float = 1.0):
    """Mass [kg] and moment of inertia [kg mm^2] of every particle (discs in 2D, spheres in 3D)."""
    r = sample.radii
    if sample.dim == 2:
        m = density * thickness * np.pi * r**2
        return m, 0.5 * m * r**2
    m = density * 4.0 / 3.0 * np.pi * r**3
    return m, 0.4 * m * r**2


def _bond_matrices(sample: Sample, mat: Material, bonds=None, damping_factor=None, elongation=None):
    """Per-bond local stiffness and damping matrices.

    One spring per pair: a bonded pair has the bond only and becomes a contact
    when the bond breaks, so each pair gets the stiffer and the more damped of
    the two laws. The shear kinematics use the lever arms of the bond (to the
    middle of the gap, a_i + a_j = r). With ``bonds`` (a :class:`lmpgel.bondlaw.BondLaw`
    scaled by the radii) every bond has its own K_n, K_s = k A / L; ``mat`` is then
    the representative per-pair material of its contacts. ``damping_factor``: per-bond factors
    ``(normal, shear)`` on the bond dashpots (before the contact's damping is compared with them):
    what a dashpot treatment other than the explicit eq 3 leaves of each bond's coefficient.
    ``elongation``: per-bond elongations [mm] at which the lever arms ``a = r + gap / 2`` are taken (the
    stiffness and dashpot coefficients stay the intact ones).
    """
    dim = sample.dim
    i, j = sample.bonds[:, 0], sample.bonds[:, 1]
    d = sample.positions[j] - sample.positions[i]
    r = np.linalg.norm(d, axis=1)
    n = d / r[:, None]
    ri, rj = sample.radii[i], sample.radii[j]
    stretched = r if elongation is None else r + elongation
    ai, aj = 0.5 * (stretched + ri - rj), 0.5 * (stretched - ri + rj)
    contact = mat.contact
    if bonds is not None and bonds.scale == "radii":
        own = bonds.per_bond(sample)
        bond_kn, bond_ks = own["kn"], own["ks"]
    else:
        bond_kn, bond_ks = mat.kn, mat.ks
    kn = np.maximum(bond_kn, contact["k_n"])
    ks = np.maximum(bond_ks, contact["k_t"])
    factor_n, factor_s = (1.0, 1.0) if damping_factor is None else damping_factor
    cn = np.maximum(mat.eta_n * bond_kn * factor_n, contact["damping_n"])
    cs = np.maximum(mat.eta_s * bond_ks * factor_s, contact["x_gammat"] * contact["damping_n"])
    kb = bond_kn * (mat["lambda"] * np.minimum(ri, rj)) ** 2       # K_n l_k^2 / 4
    nb = len(i)
    if dim == 2:
        n2 = n[:, :2]
        t = np.stack([-n2[:, 1], n2[:, 0]], axis=1)
        zero, one = np.zeros(nb), np.ones(nb)
        b_n = np.concatenate([-n2, zero[:, None], n2, zero[:, None]], axis=1)[:, None, :]
        b_s = np.concatenate([-t, -ai[:, None], t, -aj[:, None]], axis=1)[:, None, :]
        b_b = np.stack([zero, zero, -one, zero, zero, one], axis=1)[:, None, :]
    else:
        proj = np.eye(3)[None] - n[:, :, None] * n[:, None, :]
        cross = np.zeros((nb, 3, 3))                        # [n]x w = n x w
        cross[:, 0, 1], cross[:, 0, 2] = -n[:, 2], n[:, 1]
        cross[:, 1, 0], cross[:, 1, 2] = n[:, 2], -n[:, 0]
        cross[:, 2, 0], cross[:, 2, 1] = -n[:, 1], n[:, 0]
        zero3 = np.zeros((nb, 3, 3))
        b_n = np.concatenate([-n, np.zeros((nb, 3)), n, np.zeros((nb, 3))], axis=1)[:, None, :]
        b_s = np.concatenate([-proj, ai[:, None, None] * cross, proj, aj[:, None, None] * cross], axis=2)
        b_b = np.concatenate([zero3, -proj, zero3, proj], axis=2)

    def outer(b, k):
        return np.einsum("bki,bkj->bij", b, b) * np.broadcast_to(k, (nb,))[:, None, None]

    stiffness = outer(b_n, kn) + outer(b_s, ks) + outer(b_b, kb)
    damping = outer(b_n, cn) + outer(b_s, cs)
    return stiffness, damping


def volumetric_stiffness(sample: Sample, k_v) -> sparse.csr_matrix:
    """Stiffness of the volumetric term (docs/physics.md, "Volumetric term (option)") at its reference state.

    ``E_v = sum_i c_i theta_i^2 / 2`` with ``c_i = K_i V_i``, ``theta_i = det B_i / det A_i - 1``; at
    ``theta = 0`` (``B = A``) its Hessian is ``sum_i c_i g_i g_i^T`` exactly (the term ``c_i theta_i d^2
    theta_i`` vanishes), ``g_i`` the gradient of ``J_i``: ``A_i^-1 R_b`` on ``u_j - u_i`` of each bond ``b``
    of particle ``i`` (``R_b`` from i to j; from j the bond is ``-R_b`` on ``u_i - u_j``: the same).
    Translational degrees of freedom only. Per particle it is bounded by ``c_i |g_i|^2 (z_i + 1)``,
    ``|g_i|^2 = 2 tr(A_i^-1)``: about ``D^2 (z + 1) / z K_v V / r0^2`` for an isotropic star of ``z`` bonds
    of length ``r0`` (Cauchy-Schwarz over the ``z + 1`` stars a particle is in), up to ``1 / DEGENERATE``
    times more for a skewed one; the eigenvalue of the assembled matrix is the bound used. ``k_v``: a scalar
    or one value per bond, in the units of ``bond_coeff`` (V_i = pi r^2 per unit thickness in 2D, as the
    plugin takes it). Degenerate stars (:func:`lmpgel.reference.volumetric.regular`) carry nothing.
    """
    dim, n = sample.dim, sample.n_particles
    per = 3 if dim == 2 else 6
    i, j = sample.bonds[:, 0], sample.bonds[:, 1]
    ref = sample.positions[j] - sample.positions[i]
    k_v = np.broadcast_to(np.asarray(k_v, dtype=float), (len(ref),))
    a, _, s0, q = volumetric.star_sums(i, j, ref, ref, k_v, n, dim)
    ok = volumetric.regular(a)
    volume = volumetric.particle_volume(sample.radii, dim)
    c = np.where(ok, q / np.where(ok, s0, 1.0) * volume, 0.0)
    inv = np.linalg.inv(np.where(ok[:, None, None], a, np.eye(dim)))
    # rows of G: J of the bond's particle (i, then j); columns: translations of i (-) and j (+)
    owner = np.concatenate((i, j))
    grad = np.einsum("bpq,bq->bp", inv[owner], np.tile(ref[:, :dim], (2, 1)))
    rows = np.repeat(owner, 2 * dim)
    cols = np.concatenate([np.tile(i, 2)[:, None] * per + np.arange(dim),
                           np.tile(j, 2)[:, None] * per + np.arange(dim)], axis=1).ravel()
    values = np.concatenate([-grad, grad], axis=1).ravel()
    g = sparse.coo_matrix((values, (rows, cols)), shape=(n, n * per)).tocsr()
    return (g.T @ sparse.diags(c) @ g).tocsr()


def peak_elongations(sample: Sample, bonds) -> np.ndarray | None:
    """Each bond's elongation at its tension strength, ``n_bond / K_n`` [mm], for cohesive bonds (``None`` else).

    A cohesive bond holds its peak and softens past it, so a process zone keeps many bonds at gaps of this
    order (up to two radii in the random 2D packing) for a long time, where a brittle bond breaks at once.
    """
    if bonds is None or not getattr(bonds.bonds, "g_bond", 0.0):
        return None
    own = bonds.per_bond(sample)
    return own["n_bond"] / own["kn"]


def stability(sample: Sample, mat: Material, thickness: float = 1.0, walls: bool = True, bonds=None,
              damping_factor=None, volumetric=None) -> Stability:
    """Bounds ``lambda_k``, ``lambda_c`` of the packing with unscaled masses (see module doc).

    ``bonds``: the scene's :class:`lmpgel.bondlaw.BondLaw`; scaled by the radii, each bond's own stiffness
    is used and ``mat`` (its representative per-pair material) gives the contacts and walls; cohesive
    bonds also get ``lambda_c_at_peak`` (:func:`peak_elongations`).
    ``damping_factor``: per-bond factors on the bond dashpots, as for :func:`_bond_matrices`.
    ``volumetric``: the bonds' ``K_v`` (``bond_coeff ... volumetric K_v``; scalar or per bond), whose bulk
    stiffness (:func:`volumetric_stiffness`) adds to ``lambda_k``; ``None`` or 0: no term.
    """
    dim = sample.dim
    per = 3 if dim == 2 else 6                 # DOFs per particle
    ntr = 2 if dim == 2 else 3
    n = sample.n_particles
    m, inertia = masses(sample, mat.density, thickness)
    inv_sqrt = 1.0 / np.sqrt(np.column_stack([np.repeat(m[:, None], ntr, axis=1),
                                              np.repeat(inertia[:, None], per - ntr, axis=1)]).ravel())
    diag_k = np.zeros(n * per)
    diag_c = np.zeros(n * per)
    if walls:
        wall = mat.wall
        kw = max(wall["k_n"], wall["k_t"])
        cw = max(wall["damping_n"], wall["x_gammat"] * wall["damping_n"])
        r2 = np.repeat((sample.radii**2)[:, None], per - ntr, axis=1)
        diag_k.reshape(n, per)[:, :ntr] += kw
        diag_k.reshape(n, per)[:, ntr:] += wall["k_t"] * r2
        diag_c.reshape(n, per)[:, :ntr] += cw
        diag_c.reshape(n, per)[:, ntr:] += wall["x_gammat"] * wall["damping_n"] * r2
    if not sample.n_bonds:
        return Stability(lambda_k=_largest_eigenvalue(_scaled(sparse.diags(diag_k), inv_sqrt)),
                         lambda_c=_largest_eigenvalue(_scaled(sparse.diags(diag_c), inv_sqrt)))
    dofs = np.concatenate([sample.bonds[:, :1] * per + np.arange(per), sample.bonds[:, 1:] * per + np.arange(per)],
                          axis=1)
    rows = np.repeat(dofs[:, :, None], 2 * per, axis=2).ravel()
    cols = np.repeat(dofs[:, None, :], 2 * per, axis=1).ravel()

    def largest(local, diag, extra=None) -> float:
        matrix = sparse.diags(diag) + sparse.coo_matrix((local.ravel(), (rows, cols)), shape=(n * per, n * per)).tocsr()
        return _largest_eigenvalue(_scaled(matrix if extra is None else matrix + extra, inv_sqrt))

    stiffness, damping = _bond_matrices(sample, mat, bonds, damping_factor)
    bulk = volumetric_stiffness(sample, volumetric) if volumetric is not None and np.any(
        np.asarray(volumetric) > 0.0) else None
    peak = peak_elongations(sample, bonds)
    at_peak = None if peak is None else largest(
        _bond_matrices(sample, mat, bonds, damping_factor, elongation=peak)[1], diag_c)
    return Stability(lambda_k=largest(stiffness, diag_k, bulk), lambda_c=largest(damping, diag_c),
                     lambda_c_at_peak=at_peak)


def _scaled(matrix, inv_sqrt):
    """M^-1/2 A M^-1/2 in CSR form."""
    return (sparse.diags(inv_sqrt) @ matrix @ sparse.diags(inv_sqrt)).tocsr()


def _largest_eigenvalue(matrix) -> float:
    """Largest eigenvalue of a symmetric positive semi-definite sparse matrix (upper-bounded by 0.1 %)."""
    size = matrix.shape[0]
    if size <= 400:
        return float(np.linalg.eigvalsh(matrix.toarray())[-1])
    # a fixed start vector: ARPACK's default is random, and two runs of one spec got time steps (and so
    # mass scales and forces) differing in the 10th digit; positive entries overlap the top mode
    start = np.random.default_rng(0).uniform(0.5, 1.5, size)
    try:
        value = eigsh(matrix, k=1, which="LA", tol=1e-4, return_eigenvectors=False, maxiter=20 * size, v0=start)[0]
        return float(value) * 1.001
    except Exception:   # no convergence: Gershgorin bound, always safe
        return float(np.abs(matrix).sum(axis=1).max())


@dataclass(frozen=True)
class LowestMode:
    """The slowest mode of the supported packing (unscaled masses).

    Attributes
    ----------
    omega
        Angular frequency [1/s].
    damping_ratio
        Its damping ratio from the bond dashpots (eq 3) and contact damping,
        ``phi^T C phi / (2 omega phi^T M phi)`` [-] (divided by sqrt(f) under density scaling).
    """

    omega: float
    damping_ratio: float

    def as_dict(self):
        return asdict(self)


def lowest_mode(sample: Sample, mat: Material, thickness: float = 1.0, supported=None, fixed=None,
                damping_factor=None) -> LowestMode:
    """The slowest mode of the linearised packing on its supports.

    Parameters
    ----------
    sample, mat, thickness
        As for :func:`stability`.
    supported
        Boolean mask of the particles that rest on a wall (puncture: the substrate): each gets the
        wall's normal and tangential springs.
    fixed
        Boolean mask of particles held rigidly (tensile clamps): their degrees of freedom are removed.
    damping_factor
        Per-bond factors ``(normal, shear)`` on the bond dashpots (:func:`_bond_matrices`): the damping
        ratio a different dashpot treatment gives the mode (its shape is the undamped one).

    Particles in no bonded cluster that touches a support are left out (a loose particle is not a
    mode of the sample). Shift-invert Lanczos on the same stiffness and damping matrices as
    :func:`stability`.
    """
    dim = sample.dim
    per, ntr = (3, 2) if dim == 2 else (6, 3)
    n = sample.n_particles
    supported = np.zeros(n, bool) if supported is None else np.asarray(supported, bool)
    fixed = np.zeros(n, bool) if fixed is None else np.asarray(fixed, bool)
    m, inertia = masses(sample, mat.density, thickness)
    inv_sqrt = 1.0 / np.sqrt(np.column_stack([np.repeat(m[:, None], ntr, axis=1),
                                              np.repeat(inertia[:, None], per - ntr, axis=1)]).ravel())
    stiffness, damping = _bond_matrices(sample, mat, damping_factor=damping_factor)
    if dim == 3:
        # the bond has no twisting stiffness (docs/design.md, "The normal bond and bending"), so a particle
        # with one bond, or with collinear ones, spins freely about it: zero modes of single particles, not of
        # the sample. For this estimate only, give the relative spin about n the bending stiffness K_n l_k^2 / 4
        i, j = sample.bonds[:, 0], sample.bonds[:, 1]
        d = sample.positions[j] - sample.positions[i]
        n_hat = d / np.linalg.norm(d, axis=1)[:, None]
        b_t = np.concatenate([np.zeros((len(i), 3)), -n_hat, np.zeros((len(i), 3)), n_hat], axis=1)
        k_t = mat.kn * (mat["lambda"] * np.minimum(sample.radii[i], sample.radii[j])) ** 2
        stiffness = stiffness + np.einsum("bi,bj->bij", b_t, b_t) * k_t[:, None, None]
    dofs = np.concatenate([sample.bonds[:, :1] * per + np.arange(per), sample.bonds[:, 1:] * per + np.arange(per)],
                          axis=1)
    rows = np.repeat(dofs[:, :, None], 2 * per, axis=2).ravel()
    cols = np.repeat(dofs[:, None, :], 2 * per, axis=1).ravel()
    # wall contacts under the supported particles (the substrate is the plane y = 0): a normal spring
    # on y, and tangential springs acting at the contact point, r below the centre, so that they
    # resist the particle's spin too (contact-point velocity v_x + r w_z, and in 3D v_z - r w_x)
    wall = mat.wall
    rad = sample.radii
    vectors = [(1, None, 1.0)]                     # (translation axis, rotation axis, arm sign)
    vectors += [(0, ntr + (0 if dim == 2 else 2), 1.0)] + ([(2, ntr, -1.0)] if dim == 3 else [])
    wall_rows, wall_cols, wall_k, wall_c = [], [], [], []
    for k, (axis, spin, sign) in enumerate(vectors):
        law_k, law_c = (wall["k_n"], wall["damping_n"]) if k == 0 else (wall["k_t"], wall["x_gammat"] * wall["damping_n"])
        for p in np.nonzero(supported)[0]:
            b = {p * per + axis: 1.0}
            if spin is not None:
                b[p * per + spin] = sign * rad[p]
            for a, x in b.items():
                for c, y in b.items():
                    wall_rows.append(a)
                    wall_cols.append(c)
                    wall_k.append(law_k * x * y)
                    wall_c.append(law_c * x * y)
    matrices = []
    for local, extra in ((stiffness, wall_k), (damping, wall_c)):
        full = sparse.coo_matrix((np.concatenate([local.ravel(), extra]),
                                  (np.concatenate([rows, wall_rows]).astype(int),
                                   np.concatenate([cols, wall_cols]).astype(int))), shape=(n * per, n * per)).tocsr()
        matrices.append(sparse.diags(inv_sqrt) @ full @ sparse.diags(inv_sqrt))
    graph = sparse.coo_matrix((np.ones(sample.n_bonds), (sample.bonds[:, 0], sample.bonds[:, 1])), shape=(n, n))
    _, label = connected_components(graph, directed=False)
    anchored = supported | fixed
    if not anchored.any():
        raise ValueError("lowest_mode: no particle is supported or fixed (a free packing has zero modes)")
    sizes = np.bincount(label)
    sample_cluster = max(np.unique(label[anchored]), key=lambda c: sizes[c])   # the sample, not loose debris
    keep = (label == sample_cluster) & ~fixed
    index = (np.nonzero(keep)[0][:, None] * per + np.arange(per)).ravel()
    k_matrix, c_matrix = (a.tocsr()[index][:, index].tocsc() for a in matrices)
    start = np.ones(k_matrix.shape[0])              # deterministic start vector
    # shift-invert just below zero (K - sigma I is positive definite even where a mechanism is left)
    # and take the lowest eigenvalue above round-off
    scale = float(np.abs(k_matrix.diagonal()).max())
    for count in (3, 24, 96):                     # more if mechanisms are left (coarse 3D packings)
        count = min(count, k_matrix.shape[0] - 1)
        values, vectors = eigsh(k_matrix, k=count, sigma=-1e-9 * scale, which="LM", v0=start)
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
        real = np.nonzero(values > 1e-9 * scale)[0]
        if real.size:
            break
    else:
        raise ValueError(f"lowest_mode: the {count} lowest modes of the packing are all zero modes")
    value, phi = values[real[0]], vectors[:, real[0]]
    omega = float(np.sqrt(value))
    ratio = float(phi @ (c_matrix @ phi) / (phi @ phi)) / (2.0 * omega)
    return LowestMode(omega=omega, damping_ratio=ratio)


def drag_rate(mode: LowestMode, mass_scale: float, target: float) -> float:
    """Mass-proportional drag rate 1/tau [1/s] that brings the lowest mode's damping ratio to ``target``.

    With masses scaled by f the mode's frequency is ``omega / sqrt(f)`` and the dashpots' share of its
    damping ratio ``damping_ratio / sqrt(f)``; a drag ``F = -m_scaled v / tau`` adds ``1 / (2 tau omega_f)``.
    The drag makes up the difference (none where the dashpots already reach ``target``: unscaled,
    the real gel's lowest mode needs none).
    """
    omega_f = mode.omega / np.sqrt(mass_scale)
    missing = target - mode.damping_ratio / np.sqrt(mass_scale)
    return float(2.0 * omega_f * missing) if missing > 0 else 0.0


def choose(params: Mapping, stroke: float, step_budget: int, hold_tolerance: float, st: Stability,
           mode: Callable[[], LowestMode]) -> dict:
    """Time step, mass scale and the record of how they were chosen (a scene's ``timestep``).

    ``params`` are the scene's parameters (``speed``, ``mass_scale``, ``safety``, ``timestep``,
    ``hold_at``, ``lowest_mode_damping``); ``mode`` computes the lowest mode, which only the drag and
    the hold need.
    """
    p = params
    target = stroke / (p["speed"] * step_budget)
    if p["mass_scale"] is not None:
        scale, remedy = p["mass_scale"], ("density scaling (given)" if p["mass_scale"] > 1 else "none")
    else:
        # cohesive bonds: also stable, with no safety margin, with every bond at its peak (the worst case)
        scale = max(st.mass_scale_for(target / p["safety"]), st.at_peak().mass_scale_for(target))
        remedy = "density scaling (auto: stroke within step_budget)" if scale > 1 else "none"
    if hold_tolerance > 0:
        held = "every output interval" if p["hold_at"] == "interval" else "breaks"
        remedy += f"; loader held after {held}, bonds break at rest (hold_tolerance {hold_tolerance:g})"
    # the post-peak half of the remedy: a mass-proportional drag that gives the lowest mode the
    # damping ratio lowest_mode_damping at this mass scale (docs/scenes.md, "The post-peak remedy")
    lowest, drag = None, 0.0
    if p["lowest_mode_damping"] > 0 or hold_tolerance > 0:
        lowest = mode()
    if p["lowest_mode_damping"] > 0:
        drag = drag_rate(lowest, scale, p["lowest_mode_damping"])
    limit, at_peak = st.limit(scale, drag), st.at_peak().limit(scale, drag)
    if not (math.isfinite(scale) and math.isfinite(limit) and limit > 0 and scale <= 1e30):
        raise ParameterError(f"mass_scale = {scale:g}: no usable time step for this scene (stability limit "
                             f"{limit:g} s); check kn, ks, density, speed and step_budget against their ranges "
                             f"('lmpgel parameters')")
    if p["timestep"] is not None:
        if p["timestep"] > limit:
            raise ParameterError(
                f"timestep = {p['timestep']:g} s is above the stability limit {limit:.6g} s of this scene "
                f"(mass scale {scale:g}; stiffest mode with its dashpots, docs/scenes.md); use at most {limit:.6g} s "
                f"or a larger mass_scale")
        if p["timestep"] > at_peak:
            raise ParameterError(
                f"timestep = {p['timestep']:g} s is above the stability limit {at_peak:.6g} s of this scene's cohesive "
                f"bonds at their peak elongation (their shear dashpots on the longer lever arm, docs/physics.md, "
                f"\"Cohesive bonds (option)\"); use at most {at_peak:.6g} s or a larger mass_scale")
        dt = p["timestep"]
    else:
        dt = min(p["safety"] * limit, at_peak)
    record = {
        "dt": dt, "limit": limit, "safety": dt / limit, "mass_scale": scale, "remedy": remedy,
        "limit_unscaled": st.limit(1.0), "undamped_limit_unscaled": st.undamped_limit(1.0),
        "damping_ratio_stiffest": st.damping_ratio(scale), "lambda_k": st.lambda_k, "lambda_c": st.lambda_c,
        "drag_rate": drag, "drag_time": (1.0 / drag) if drag > 0 else None,
    }
    if st.lambda_c_at_peak is not None:
        record.update({"limit_at_peak": at_peak, "lambda_c_at_peak": st.lambda_c_at_peak})
    if lowest is not None:    # the lowest mode is computed only for the drag and the hold
        record.update({
            "lowest_mode_omega": lowest.omega, "lowest_mode_omega_scaled": lowest.omega / math.sqrt(scale),
            "lowest_mode_damping_dashpots": lowest.damping_ratio / math.sqrt(scale),
            "lowest_mode_damping": lowest.damping_ratio / math.sqrt(scale) + (
                drag / (2 * lowest.omega / math.sqrt(scale)))})
    return record


def hold(tolerance: float, every_interval: bool, record: dict) -> dict:
    """How a held loader brings the sample to rest before bonds break (docs/scenes.md, "Holding the loader").

    The real gel's dashpots bring every mode to rest in about 0.01 s, while the loader moves a
    few hundredths of a millimetre: after a break the gel is at rest before the load moves on,
    and the next bond breaks from that rest. The held relaxation gives the scaled model that
    rest: breaking is suspended (the bonds keep their forces and dashpots); when a bond is
    loaded to its strength at the end of an output interval the loader stops, a
    mass-proportional drag on motion and spin damps the lowest mode critically (``drag_time``
    1 / (2 omega), omega its scaled frequency), and every ``check_every`` steps (a quarter
    e-fold of that mode) the kinetic over strain energy is compared with the tolerance. At
    rest every bond whose load ratio is 1 or more breaks, and the sample relaxes again. What
    is judged is a state of rest, which neither the drag nor the mass scale chooses. With
    ``every_interval`` (``hold_at = "interval"``) the loader is held after every output interval:
    the sample also loads from rest, so the loading's inertia leaves no trace in the state the
    breaks inherit. ``tolerance`` > 0 is the kinetic over strain energy at rest; ``record`` is the time
    step's (:func:`choose`).
    """
    omega = record["lowest_mode_omega_scaled"]
    return {"tolerance": tolerance, "every_interval": every_interval, "drag_time": 1.0 / (2.0 * omega),
            "check_every": max(1, math.ceil(0.25 / (omega * record["dt"]))), "max_checks": HOLD_MAX_CHECKS}
