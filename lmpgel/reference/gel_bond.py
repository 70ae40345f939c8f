"""The ``gel`` bond: eqs 1-5 of the paper, vectorised over bonds.

This module is the executable form of ``docs/physics.md`` ("One force
evaluation of a bond"); the numbered items below are the items of that
page and the equations are numbered as in the paper and come in its order
(after the objectivity rotation of item 2, which precedes them):

* eq 1  normal force as two sub-springs (``F_n`` and bending moment ``M``),
* eq 2  incremental shear force ``F_s``,
* eq 3  Kelvin-Voigt dashpots ``F^vs = eta K v``,
* eq 4  tension break ``F_n >= n_bond``,
* eq 5  Mohr-Coulomb shear break ``|F_s| >= s_bond - F_n tan(phi)``,

and, for a type with ``G_b > 0`` (``bond_coeff ... cohesive G_b``), the
cohesive softening of physics.md, "Cohesive bonds (option)", in place of the
brittle break of eqs 4-5.

All arrays are in the atom-ID orientation of the spec: ``i`` is the
particle with the smaller ID, ``d = x_j - x_i``, ``n = d / r``, tension
positive. Units are those of the caller (consistent set; the coefficient
units in brackets below assume SI).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Break modes (events carry their names).
INTACT, TENSION, SHEAR = 0, 1, 2
MODE_NAMES = {TENSION: "tension", SHEAR: "shear"}

CRITERIA = ("total", "spring")
SCALES = ("none", "radii")


@dataclass(frozen=True)
class GelBondCoeffs:
    """Coefficients of one bond type, in ``bond_coeff`` order.

    Parameters
    ----------
    K_n
        Normal stiffness [N/m] (both sub-springs together, eq 1).
    K_s
        Shear stiffness [N/m] (eq 2).
    n_bond
        Tension strength [N] (eq 4).
    s_bond
        Shear strength at zero normal force [N] (eq 5).
    eta_n, eta_s
        Normal and shear viscosity [s] (eq 3, ``F^vs = eta K v``).
    phi_degrees
        Friction angle [degrees] (eq 5), in [0, 90).
    lam
        Sub-spring spacing factor, ``l_k = lam * 2 min(r_i, r_j)``, in (0, 1].
    G_b
        Cohesive bonds: energy dissipated per unit of the bond's cross-section
        before it breaks [J/m^2]; 0 (the default) for the paper's brittle bond.
    K_v
        Volumetric term [Pa] (``bond_coeff ... volumetric K_v``, :mod:`.volumetric`); 0 (the
        default): none.
    """

    K_n: float
    K_s: float
    n_bond: float
    s_bond: float
    eta_n: float
    eta_s: float
    phi_degrees: float
    lam: float
    G_b: float = 0.0
    K_v: float = 0.0

    def __post_init__(self):
        for name in ("K_n", "K_s", "n_bond", "s_bond"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"gel bond {name} must be > 0, got {getattr(self, name)!r}")
        for name in ("eta_n", "eta_s"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"gel bond {name} must be >= 0, got {getattr(self, name)!r}")
        if not 0.0 <= self.phi_degrees < 90.0:
            raise ValueError(f"gel bond phi_degrees must be in [0, 90), got {float(self.phi_degrees)!r}")
        if not 0.0 < self.lam <= 1.0:
            raise ValueError(f"gel bond lambda must be in (0, 1], got {float(self.lam)!r}")
        if not self.G_b >= 0.0:
            raise ValueError(f"gel bond cohesive G_b must be > 0 (0: brittle), got {self.G_b!r}")
        if not 0.0 <= self.K_v < np.inf:
            raise ValueError(f"gel bond volumetric K_v must be > 0 (0: none), got {self.K_v!r}")

    @classmethod
    def from_material(cls, mat) -> "GelBondCoeffs":
        """The bond coefficients of an ``lmpgel.materials.Material`` (its units)."""
        return cls(mat["kn"], mat["ks"], mat["n_bond"], mat["s_bond"], mat["eta_n"], mat["eta_s"],
                   mat["friction_angle"], mat["lambda"])

    def as_bond_coeff(self, btype: int) -> str:
        """The LAMMPS ``bond_coeff`` line for this type."""
        values = (self.K_n, self.K_s, self.n_bond, self.s_bond, self.eta_n, self.eta_s,
                  self.phi_degrees, self.lam)
        line = f"bond_coeff {btype} " + " ".join(repr(float(c)) for c in values)
        line += f" cohesive {float(self.G_b)!r}" if self.G_b > 0.0 else ""
        return line + (f" volumetric {float(self.K_v)!r}" if self.K_v > 0.0 else "")


class CoeffTable:
    """Per-type coefficient arrays, indexed by bond type (type 0 unused)."""

    FIELDS = ("K_n", "K_s", "n_bond", "s_bond", "eta_n", "eta_s", "phi_degrees", "lam", "G_b", "K_v")

    def __init__(self, coeffs: dict[int, GelBondCoeffs]):
        if not coeffs:
            raise ValueError("at least one bond type needs coefficients")
        ntypes = max(coeffs)
        if min(coeffs) < 1:
            raise ValueError("bond types start at 1")
        self.coeffs = dict(coeffs)
        for name in self.FIELDS:
            arr = np.full(ntypes + 1, np.nan)
            for t, c in coeffs.items():
                arr[t] = getattr(c, name)
            setattr(self, name, arr)
        # tan(phi) with phi in degrees, as the plugin computes it
        self.tan_phi = np.tan(self.phi_degrees * (np.pi / 180.0))


class BondState:
    """Bonds and their history (physics.md, "Per-bond state").

    Attributes
    ----------
    i, j
        (B,) particle indices, oriented so that ``ids[i] < ids[j]``.
    btype
        (B,) bond type; 0 once broken.
    F_n
        (B,) elastic normal force ``F_1 + F_2`` [N], tension positive.
    M
        (B, 3) elastic bending moment [N m], perpendicular to ``n``.
    F_s
        (B, 3) elastic shear force [N], in the tangent plane.
    D
        (B,) damage of a cohesive bond (0 for a brittle one): the bond carries
        its undamaged forces above times 1 - D (the normal force in tension only).
    R
        (B, 3) reference vector ``x_j - x_i`` of the volumetric term (0 until the term first sees the bond).
    """

    def __init__(self, i, j, btype, ids):
        i = np.asarray(i, dtype=np.int64)
        j = np.asarray(j, dtype=np.int64)
        swap = ids[i] > ids[j]
        self.i = np.where(swap, j, i)
        self.j = np.where(swap, i, j)
        if np.any(self.i == self.j):
            raise ValueError("a bond joins a particle to itself")
        self.both = np.concatenate((self.i, self.j))   # for scattering forces
        self.btype = np.asarray(btype, dtype=np.int64).copy()
        nb = len(self.i)
        self.F_n = np.zeros(nb)
        self.M = np.zeros((nb, 3))
        self.F_s = np.zeros((nb, 3))
        self.D = np.zeros(nb)
        self.R = np.zeros((nb, 3))

    def __len__(self):
        return len(self.i)

    @property
    def intact(self) -> np.ndarray:
        return self.btype > 0


# Vectors are handled as (3, B) arrays, one column per bond: each component
# is contiguous, which keeps numpy fast, and a[0], a[1], a[2] read as x, y, z.

def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _norm(a):
    return np.sqrt(_dot(a, a))


def _cross(a, b):
    return np.stack((a[1] * b[2] - a[2] * b[1],
                     a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]))


def rotate_into_plane(X, n):
    """Objectivity (eq 2 note): project ``X`` (3, B) onto the plane normal to
    ``n`` and give it back its length (physics.md item 2):
    ``X <- (X - (X.n) n) sqrt(|X|^2 / |X - (X.n) n|^2)``."""
    m2 = _dot(X, X)
    X = X - _dot(X, n) * n
    p2 = _dot(X, X)
    scale = np.sqrt(np.divide(m2, p2, out=np.ones_like(m2), where=p2 > 0.0))
    return X * scale


def bond_geometry(r_i, r_j, dim: int):
    """Cross-section A and length L of bonds between radii ``r_i``, ``r_j`` (``scale radii``):
    a cylinder of radius min(r_i, r_j) (2D: a slab 2 min(r_i, r_j) wide, per unit thickness)
    and length r_i + r_j, as in PFC's parallel bond."""
    r_bar = np.minimum(r_i, r_j)
    area = 2.0 * r_bar if dim == 2 else np.pi * r_bar * r_bar
    return area, r_i + r_j


def turn_about_axis(X, n, theta):
    """3D twist (physics.md item 3): ``X`` (3, B), perpendicular to ``n``, turned by
    ``theta`` about ``n``: ``X cos(theta) + (n x X) sin(theta)`` (Rodrigues for X.n = 0)."""
    return X * np.cos(theta) + _cross(n, X) * np.sin(theta)


def damageable_energy(F_n, m2, s2, K_n, k_b, K_s):
    """Undamaged energy of the parts a cohesive bond's damage weakens: the normal
    force in tension, the bending moment and the shear force (``m2 = |M|^2``,
    ``s2 = |F_s|^2``)."""
    F_t = np.where(F_n > 0.0, F_n, 0.0)
    return F_t * F_t * (0.5 / K_n) + 0.5 * m2 / k_b + s2 * (0.5 / K_s)


def cohesive_damage(F_n, m2, s2, psi_old, D_old, n_bond, s_bond, tan_phi, lk2, gA, K_n, k_b, K_s,
                    criterion: str):
    """The damage after this step's increments (physics.md, "Cohesive bonds (option)").

    ``kappa`` is the failure index of eqs 4-5 on the undamaged forces (eq 5's
    friction with the normal force carried in the last step, ``lk2`` =
    ``lam^2 r_min^2``); linear softening in kappa to zero at ``G_b A kappa^2 /
    psi`` (``gA`` = G_b A), never below ``D_old``. Returns D, the energy its
    growth dissipated, ``(psi_old + psi) / 2 (D - D_old)``, the energy a break
    releases and whether the tension index drove it. An undamaged bond that
    reaches D = 1 in one step (G_b = 0, or a snap-back) is a brittle break: it
    dissipates nothing and releases its whole strain energy.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        fi_n = F_n / n_bond if criterion == "total" else (F_n + np.sqrt(m2 / lk2)) / n_bond
        carried = np.where(F_n > 0.0, (1.0 - D_old) * F_n, F_n)
        strength = s_bond - carried * tan_phi
        fi_s = np.where(strength > 0.0, np.sqrt(s2) / strength, np.inf)
        tension = fi_n >= fi_s
        kappa = np.where(tension, fi_n, fi_s)
        psi = damageable_energy(F_n, m2, s2, K_n, k_b, K_s)
        soft = gA * kappa * (kappa - 1.0) / (gA * kappa * kappa - psi)
        D = np.where(kappa > 1.0, np.where(~(kappa < np.inf) | (psi >= gA * kappa), 1.0, soft), 0.0)
    D = np.where(D > D_old, D, D_old)
    compression = np.where(F_n < 0.0, F_n * F_n * (0.5 / K_n), 0.0)
    snapped = (D >= 1.0) & (D_old == 0.0)
    dissipated = np.where(snapped, 0.0, 0.5 * (psi_old + psi) * (D - D_old))
    released = np.where(snapped, compression + psi, compression)
    return D, dissipated, released, tension


@dataclass
class BondResult:
    """What one evaluation of the bonds produced ((B, 3) arrays, bond order)."""

    force_i: np.ndarray     # force on i; the force on j is -force_i (zero if broken)
    torque_i: np.ndarray
    torque_j: np.ndarray
    energy: float           # strain energy of the bonds intact after this step
    dissipated: float       # dashpot work of this step
    released: float         # strain energy of the bonds broken this step
    broken: np.ndarray      # indices (into the bond arrays) broken this step
    modes: np.ndarray       # their modes (TENSION or SHEAR)
    cohesive: float = 0.0   # dissipated by the damage growth of cohesive bonds in this step


def compute_bonds(state: BondState, table: CoeffTable, x, v, omega, radius, dt: float,
                  setup: bool, criterion: str = "total", dim: int = 3,
                  scale: str = "none") -> BondResult:
    """One force evaluation of all intact bonds (physics.md, items 1-8).

    ``x``, ``v``, ``omega`` are (N, 3) per-particle arrays; ``v`` and
    ``omega`` are the velocities LAMMPS holds during the force computation
    (half-step velocities in a step, the current ones in set-up). With
    ``setup=True`` the increments (item 3), breaking (item 4) and the
    dissipation (item 8) are skipped, so the stored state does not advance.
    The state arrays of ``state`` are updated in place. With ``scale="radii"``
    (``bond_style gel scale radii``) the table's K_n, K_s are moduli and its
    n_bond, s_bond strengths: each bond takes them times A / L and A of its
    own cross-section A and length L (:func:`bond_geometry`).
    """
    if scale not in SCALES:
        raise ValueError(f"scale must be one of {SCALES}, got {scale!r}")
    if criterion not in CRITERIA:
        raise ValueError(f"criterion must be one of {CRITERIA}, got {criterion!r}")
    nb = len(state)
    result = BondResult(np.zeros((nb, 3)), np.zeros((nb, 3)), np.zeros((nb, 3)), 0.0, 0.0, 0.0,
                        np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
    intact = state.btype > 0
    if intact.all():
        live = slice(None)          # the usual case: no gather needed
    else:
        live = np.flatnonzero(intact)
        if live.size == 0:
            return result
    i, j, t = state.i[live], state.j[live], state.btype[live]
    K_n, K_s = table.K_n[t], table.K_s[t]
    X, V, W = (np.ascontiguousarray(a.T) for a in (x, v, omega))

    # 1. geometry and kinematics
    x_i, x_j = np.take(X, i, axis=1), np.take(X, j, axis=1)
    d = x_j - x_i
    n = d * (1.0 / _norm(d))
    r_i, r_j = radius[i], radius[j]
    # lever arms to the middle of the gap (a_i + a_j = r; the radii for a touching pair), so
    # that rigid motions of gapped and stretched pairs create no force
    r = _norm(d)
    a_i = 0.5 * (r + (r_i - r_j))
    a_j = 0.5 * (r - (r_i - r_j))
    w_i, w_j = np.take(W, i, axis=1), np.take(W, j, axis=1)
    v_rel = (np.take(V, j, axis=1) - np.take(V, i, axis=1)) - _cross(a_i * w_i + a_j * w_j, n)
    v_n = _dot(v_rel, n)
    v_s = v_rel - v_n * n
    w_rel = w_j - w_i
    if dim == 2:
        w_b = w_rel                              # about z only
    else:
        w_b = w_rel - _dot(w_rel, n) * n         # bending part; no twisting stiffness
    r_min = np.minimum(r_i, r_j)                 # l_k = lambda 2 r_min
    n_bond, s_bond = table.n_bond[t], table.s_bond[t]
    if scale == "radii":
        area, length = bond_geometry(r_i, r_j, dim)
        K_n, K_s = K_n * (area / length), K_s * (area / length)
        n_bond, s_bond = n_bond * area, s_bond * area
    lam2 = table.lam[t] * table.lam[t]
    k_b = K_n * lam2 * (r_min * r_min)           # bending stiffness K_n l_k^2 / 4 (eq 1)

    # history of the live bonds, as (3, B) copies
    F_n = state.F_n[live].copy()
    M = state.M[live].T.copy()
    F_s = state.F_s[live].T.copy()
    # cohesive: the damage of the last step and the undamaged energy of the parts that damage
    # before this step's increments (the stored history; the rotation of item 2 keeps lengths)
    cohesive = bool(np.any(table.G_b[t] > 0.0))
    if cohesive:
        D = state.D[live].copy()
        psi_old = damageable_energy(F_n, _dot(M, M), _dot(F_s, F_s), K_n, k_b, K_s)

    # 2. objectivity: stored vectors rotated into the current frame
    F_s = rotate_into_plane(F_s, n)
    if dim == 3:
        M = rotate_into_plane(M, n)

    if not setup:
        # 3 (3D). the stored vectors turn about n with the pair's mean spin about n
        if dim == 3:
            theta = 0.5 * _dot(w_i + w_j, n) * dt
            F_s = turn_about_axis(F_s, n, theta)
            M = turn_about_axis(M, n, theta)
        # 3. increments (item 3), skipped in set-up.
        # eq 1, per sub-spring dF_1,2 = 1/2 K_n v_n dt +- 1/4 K_n l_k theta_dot dt;
        #   summed: dF_n = K_n v_n dt; differenced (M = (F_1 - F_2) l_k / 2): dM = k_b w_b dt
        F_n = F_n + K_n * v_n * dt
        M = M + k_b * w_b * dt
        # eq 2
        F_s = F_s + K_s * v_s * dt

    broken_now = np.zeros(len(F_n), dtype=bool)
    modes = np.zeros(len(F_n), dtype=np.int64)
    if cohesive and not setup:
        # item 4, cohesive: the damage grows; the bond breaks when it reaches 1
        area = bond_geometry(r_i, r_j, dim)[0]
        D_old = D
        D, softened, let_go, tension = cohesive_damage(
            F_n, _dot(M, M), _dot(F_s, F_s), psi_old, D_old, n_bond, s_bond, table.tan_phi[t],
            lam2 * (r_min * r_min), table.G_b[t] * area, K_n, k_b, K_s, criterion)
        broken_now = D >= 1.0
        modes = np.where(broken_now, np.where(tension, TENSION, SHEAR), INTACT)
    elif not setup:
        # eq 4 (item 4): tension break, tested first
        if criterion == "total":
            tension = F_n >= n_bond
        else:
            # max(F_1, F_2) = F_n/2 + |M|/l_k >= n_bond/2, i.e. (l_k/2 = lambda r_min)
            # |M| >= lambda r_min (n_bond - F_n), compared squared
            rest = n_bond - F_n
            tension = (rest <= 0.0) | (_dot(M, M) >= lam2 * (r_min * r_min) * rest * rest)
        # eq 5: Mohr-Coulomb shear break with tension positive,
        # |F_s| >= s_bond - F_n tan(phi), compared squared
        strength = s_bond - F_n * table.tan_phi[t]
        shear = ~tension & ((strength <= 0.0) | (_dot(F_s, F_s) >= strength * strength))
        broken_now = tension | shear
        modes = np.where(tension, TENSION, np.where(shear, SHEAR, INTACT))

    # 7. strain energy (all live bonds, with this step's state); a cohesive bond carries its
    # undamaged forces times 1 - D (the normal force in tension only), and so do its dashpots
    c_n, c_s = table.eta_n[t] * K_n, table.eta_s[t] * K_s
    if cohesive:
        keep = 1.0 - D
        keep_n = np.where(F_n > 0.0, keep, 1.0)
        E = keep_n * F_n * F_n * (0.5 / K_n) + keep * (0.5 * _dot(M, M) / k_b + _dot(F_s, F_s) * (0.5 / K_s))
        N_el, M_el, S_el = keep_n * F_n, keep * M, keep * F_s
        c_n, c_s = keep_n * c_n, keep * c_s
    else:
        E = F_n * F_n * (0.5 / K_n) + 0.5 * _dot(M, M) / k_b + _dot(F_s, F_s) * (0.5 / K_s)
        N_el, M_el, S_el = F_n, M, F_s

    # eq 3 (item 5): Kelvin-Voigt dashpots, never accumulated, not part of the breaking checks
    Fvs_n = c_n * v_n
    Fvs_s = c_s * v_s

    # 6. forces and torques
    N = N_el + Fvs_n
    S = S_el + Fvs_s
    f_i = N * n + S
    nxS = _cross(n, S)
    t_i = a_i * nxS + M_el
    t_j = a_j * nxS - M_el

    any_broken = bool(broken_now.any())
    if any_broken:
        for arr in (f_i, t_i, t_j, M, F_s):      # a broken bond exerts nothing, stores nothing
            arr[:, broken_now] = 0.0
        F_n[broken_now] = 0.0
    result.force_i[live] = f_i.T
    result.torque_i[live] = t_i.T
    result.torque_j[live] = t_j.T
    result.energy = float(np.sum(E[~broken_now]))

    # 8. energy bookkeeping
    if not setup:
        power = Fvs_n * v_n + c_s * _dot(v_s, v_s)
        result.dissipated = float(np.sum(power[~broken_now])) * dt
        if cohesive:
            result.released = float(np.sum(let_go[broken_now]))
            result.cohesive = float(np.sum(softened))    # a breaking bond's last step included
        else:
            result.released = float(np.sum(E[broken_now]))

    # store the history (not in set-up: it must not change the state);
    # broken bonds are gone for good (type 0)
    if not setup:
        state.F_n[live] = F_n
        state.M[live] = M.T
        state.F_s[live] = F_s.T
        if cohesive:
            state.D[live] = np.where(broken_now, 0.0, D)
    if any_broken:
        gone = np.arange(nb)[live][broken_now]
        state.btype[gone] = 0
        result.broken = gone
        result.modes = modes[broken_now]
    return result
