"""The stability bound of velocity Verlet with explicit dashpots, and density scaling.

Analytic cases: for one mode of stiffness k, damping c, mass m the scheme
is stable for omega^2 dt^2 + 2 (c/m) dt < 4 (undamped: dt < 2/omega;
overdamped: dt < 2 m / c). Two equal discs joined by one bond (no
contacts, no walls) have the relative normal mode omega^2 = 2 K_n / m, so
the packing bound must be at least that.
"""

from __future__ import annotations

import numpy as np
import pytest

from lmpgel.bondlaw import psi_peak
from lmpgel.materials import material
from lmpgel.samples import Sample
from lmpgel.scenes import scene
from lmpgel.timestep import Stability, masses, stability
from clusters import gapped_cluster  # tests/clusters.py (tests/conftest.py)


def pair(dim=2):
    positions = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    return Sample(positions, np.array([1.0, 1.0]), np.array([[0, 1]]), dim=dim)


def test_limits_of_a_single_mode():
    undamped = Stability(lambda_k=4.0, lambda_c=0.0)
    assert undamped.limit() == pytest.approx(1.0)                       # 2 / omega, omega = 2
    overdamped = Stability(lambda_k=1.0, lambda_c=1e4)
    assert overdamped.limit() == pytest.approx(2.0 / 1e4, rel=1e-4)     # 2 m / c
    # density scaling: x f in mass -> limit x f (overdamped), x sqrt(f) (undamped)
    assert overdamped.limit(100.0) == pytest.approx(100 * overdamped.limit(), rel=1e-3)
    assert undamped.limit(100.0) == pytest.approx(10 * undamped.limit())
    f = overdamped.mass_scale_for(0.05)
    assert overdamped.limit(f) == pytest.approx(0.05) and overdamped.mass_scale_for(1e-9) == 1.0


@pytest.mark.parametrize("dim", [2, 3])
def test_bond_pair_bound_contains_the_normal_mode(dim):
    m = material("high", contact_kn_ratio=1e-9, contact_damping_time=0.0)
    st = stability(pair(dim), m, walls=False)
    mass = masses(pair(dim), m.density)[0][0]
    normal = 2 * m.kn / mass
    assert st.lambda_k >= normal * (1 - 1e-9)
    assert st.lambda_c == pytest.approx(m.eta_n * st.lambda_k, rel=0.05)  # stiffness-proportional dashpots
    assert st.lambda_k < 10 * normal


def test_the_papers_gel_is_overdamped_at_millimetre_scale():
    st = stability(pair(), material("high"))
    assert st.damping_ratio() > 100
    assert st.limit() < 1e-2 * st.undamped_limit()


def test_the_bound_is_deterministic():
    """Issue 11 item 10: ARPACK started from a random vector, so two runs of one spec differed (10th digit)."""
    from lmpgel.scenes import scene
    first, second = (scene("puncture", resolution=4.0).timestep for _ in range(2))   # > 400 DOFs: eigsh
    assert first["lambda_k"] > 0 and first == second          # bit for bit, every entry


def test_damping_factor_scales_the_bond_dashpots_only():
    """Per-bond factors on the bond dashpots (the damping another dashpot treatment leaves): ones change
    nothing; with contacts and walls undamped, lambda_c and the lowest mode's damping ratio are linear in
    a uniform factor (both are linear in C) and the stiffness is untouched."""
    from lmpgel.timestep import lowest_mode
    m = material("high", contact_damping_time=0.0, wall_damping_time=0.0)
    s = pair()
    ones, twos = (np.ones(1), np.ones(1)), (np.full(1, 2.0), np.full(1, 2.0))
    assert stability(s, m, walls=False, damping_factor=ones) == stability(s, m, walls=False)
    base, doubled = stability(s, m, walls=False), stability(s, m, walls=False, damping_factor=twos)
    assert doubled.lambda_k == base.lambda_k and doubled.lambda_c == pytest.approx(2 * base.lambda_c, rel=1e-12)
    on_wall = np.array([True, True])
    mode, twice = lowest_mode(s, m, supported=on_wall), lowest_mode(s, m, supported=on_wall, damping_factor=twos)
    assert twice.omega == mode.omega and twice.damping_ratio == pytest.approx(2 * mode.damping_ratio, rel=1e-9)


# ---- the volumetric term (docs/physics.md, "Volumetric term (option)")

def volumetric_cluster(dim, seed=4):
    """A lattice cluster opened by 2 % and jittered, radii 0.9-1 x 1/2 (mm): gapped, polydisperse bonds."""
    return gapped_cluster(dim, opening=1.02, seed=seed)


@pytest.mark.parametrize("dim", [2, 3])
def test_volumetric_stiffness_is_the_hessian_of_the_term(dim):
    """The matrix of lmpgel.timestep against a central second difference of the reference kernel's
    energy (lmpgel.reference.volumetric) at the reference state: equal to 1e-6 of its largest entry."""
    from lmpgel import reference as ref
    from lmpgel.reference import volumetric
    from lmpgel.timestep import volumetric_stiffness
    sample = volumetric_cluster(dim, seed=1)
    k_v = 2.0
    hessian = volumetric_stiffness(sample, k_v).toarray()
    coeffs = ref.GelBondCoeffs(K_n=1.0, K_s=1.0, n_bond=1e9, s_bond=1e9, eta_n=0, eta_s=0, phi_degrees=30, lam=1.0,
                               K_v=k_v)
    system = ref.from_arrays(sample.positions, sample.radii, density=1.0, dt=1.0, dim=dim,
                             bonds=np.column_stack([sample.bonds, np.ones(sample.n_bonds, dtype=int)]),
                             bond_coeffs=coeffs)
    volumetric.set_reference_vectors(system.bonds, system.table.K_v, system.x)
    per = 3 if dim == 2 else 6

    def energy(x):
        b = system.bonds
        return volumetric.volumetric(b, system.table.K_v, x, system.radius, dim, b.btype).energy

    h = 1e-4
    picks = [(a, c) for a in range(0, sample.n_particles, 5) for c in range(dim)]
    for a, ca in picks:
        for b, cb in picks:
            x = system.x.copy()
            e = 0.0
            for sa, sb in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                y = x.copy()
                y[a, ca] += sa * h
                y[b, cb] += sb * h
                e += sa * sb * energy(y)
            numeric = e / (4 * h * h)
            assert numeric == pytest.approx(hessian[a * per + ca, b * per + cb], abs=1e-6 * np.abs(hessian).max())


def affine_volumetric_modulus(dim, kn, ks, nu, d=1.0):
    """K_v that gives a lattice (hexagonal 2D, fcc 3D) of bonds K_n, K_s the Poisson ratio nu, affinely.

    Per volume (bond density rho_b, spacing d, isotropic averages of the bond directions) the bonds give
    the bulk modulus K_0 = rho_b K_n d^2 / D^2 and the shear modulus mu = rho_b d^2 (K_n / (D (D + 2)) +
    K_s (1/D - 2 / (D (D + 2))) / 2); the term adds K_v phi (phi the solid fraction) to K only. Then nu =
    (K - mu) / (K + mu) in 2D and (3 K - 2 mu) / (2 (3 K + mu)) in 3D. An estimate for the stability tests:
    the measured mapping is issue 30 item 3.
    """
    rho_b, phi = ((2 * np.sqrt(3) / d**2, np.pi / (2 * np.sqrt(3))) if dim == 2
                  else (6 * np.sqrt(2) / d**3, np.pi / (3 * np.sqrt(2))))
    k0 = rho_b * kn * d * d / dim**2
    mu = rho_b * d * d * (kn / (dim * (dim + 2)) + ks * (1 / dim - 2 / (dim * (dim + 2))) / 2)
    k = mu * (1 + nu) / (1 - nu) if dim == 2 else mu * 2 * (1 + nu) / (3 * (1 - 2 * nu))
    return (k - k0) / phi


def free_run(sample, mat, k_v, dt, steps, dim, speed=1e-3):
    """The reference kernel's free, undamped cluster from random velocities: total energy per record."""
    from lmpgel import reference as ref
    rng = np.random.default_rng(2)
    v, w = speed * rng.standard_normal((sample.n_particles, 3)), speed * rng.standard_normal((sample.n_particles, 3))
    if dim == 2:
        v[:, 2], w[:, :2] = 0.0, 0.0
    base = ref.GelBondCoeffs.from_material(mat)
    coeffs = ref.GelBondCoeffs(**{**base.__dict__, "n_bond": 1e30, "s_bond": 1e30, "K_v": k_v})
    system = ref.from_arrays(sample.positions, sample.radii, v=v, omega=w * 1e3, density=mat.density, dt=dt, dim=dim,
                             bonds=np.column_stack([sample.bonds, np.ones(sample.n_bonds, dtype=int)]),
                             bond_coeffs=coeffs)
    with np.errstate(all="ignore"):
        rec = system.run(steps, every=max(1, steps // 50))
    return rec["ke"] + rec["erotate"] + rec["ebond"]


@pytest.mark.parametrize("dim, nu, stiffer", [(2, 0.45, 1.0), (2, 0.49, 1.0), (3, 0.45, 1.4), (3, 0.49, 7.0)])
def test_volumetric_time_step_is_the_real_limit(dim, nu, stiffer):
    """K_v for a Poisson ratio of 0.45 and 0.49 (affine estimate; K_v / K_n = 1.56, 1.84 in 2D, 17.2, 93.6
    in 3D per mm), no dashpots: the term raises lambda_k (3D: 1.45 and 7.4 times, the undamped step
    2.7 times shorter at 0.49; 2D: below 1 %, the fastest mode is not volumetric), and the limit with it
    is the real one: a free cluster from random velocities stays bounded (energy within 3 times its start,
    Verlet's energy error near the limit) for 1000 steps at 0.98 times it and grows by more than 1e6 at
    1.02 times it."""
    mat = material("high", eta_n=0.0, eta_s=0.0, contact_kn_ratio=1e-9, contact_damping_time=0.0)
    sample = volumetric_cluster(dim)
    k_v = affine_volumetric_modulus(dim, mat.kn, mat.ks, nu)
    plain = stability(sample, mat, walls=False)
    stiff = stability(sample, mat, walls=False, volumetric=k_v)
    assert stiff.lambda_c == plain.lambda_c
    assert stiff.lambda_k >= plain.lambda_k and stiff.lambda_k > stiffer * plain.lambda_k * (1 - 1e-3)
    limit = stiff.undamped_limit()
    below = free_run(sample, mat, k_v, 0.98 * limit, 1000, dim)
    assert np.all(np.isfinite(below)) and below.max() < 3 * below[0]
    above = free_run(sample, mat, k_v, 1.02 * limit, 1000, dim)
    assert not np.all(np.isfinite(above)) or np.nanmax(above) > 1e6 * above[0]


def _random_cohesive(factor: float = 2.0):
    """The random 2D pure-shear strip at 2 mm with G_b = factor x psi_peak (docs/gels.md, "The random 2D packing")."""
    gel = {"youngs_modulus": 40.0, "tensile_strength": 20.0}
    bonds = scene("pure_shear", gel, packing="random", resolution=2.0).bonds.bonds
    psi = psi_peak(bonds.n_bond, bonds.kn, 2.0)
    return scene("pure_shear", {**gel, "g_bond": factor * psi}, packing="random", resolution=2.0)


def test_cohesive_bonds_keep_the_step_stable_at_their_peak_elongation():
    """A softening bond sits at its peak gap, where its shear dashpot acts through the lever arm r + gap / 2: in the
    random 2D packing (peak gaps about 2.2 radii) lambda_c grows 4.4 times there, so the step of the intact packing
    (safety 0.5) was 2.17 times the limit at the peak and the dashpot tally ran away (docs/gels.md). The mass scale
    now grows until dt is within that limit; the lattice (2.0 times, dt at 0.99 of it) keeps its step and mass
    scale; brittle bonds, which break at the peak, get no such bound (their records are as before)."""
    rand = _random_cohesive()
    st, t = rand.stability, rand.timestep
    assert st.lambda_c_at_peak == pytest.approx(4.38 * st.lambda_c, rel=0.02)
    assert t["dt"] <= t["limit_at_peak"] * (1 + 1e-12) and t["dt"] < 0.3 * t["limit"]
    assert t["mass_scale"] == pytest.approx(2.17 * st.mass_scale_for(t["dt"] / 0.5), rel=0.02)
    tough = scene("pure_shear", {"youngs_modulus": 40.0, "tensile_strength": 20.0, "fracture_energy": 20.0},
                  resolution=2.0)
    lattice = tough.timestep
    assert lattice["dt"] == pytest.approx(0.5 * lattice["limit"], rel=1e-12) and lattice["limit_at_peak"] > lattice["dt"]
    brittle = scene("pure_shear", {"youngs_modulus": 40.0, "tensile_strength": 20.0}, resolution=2.0)
    assert brittle.stability.lambda_c_at_peak is None and "limit_at_peak" not in brittle.timestep
    assert "lambda_c_at_peak" not in brittle.stability.as_dict()
