"""The volumetric term of the reference kernel (docs/physics.md, "Volumetric term (option)").

No LAMMPS: the forces against a central finite difference of the term's energy, the analytic
uniform dilation, rigid motions, pure distortions, a half star's first-order strain and the energy a
break releases. The plugin is compared with this
kernel step by step in tests/engine/test_plugin_vs_reference.py and checked on its own in
tests/plugin/test_volumetric.py.
"""

import numpy as np
import pytest

from lmpgel import reference as ref
from lmpgel.reference import volumetric
from lmpgel.samples import face_centred_cubic, hexagonal

K_V = 3.0e3


def coeffs(k_v=K_V, **kw):
    base = dict(K_n=1.0e3, K_s=7e2, n_bond=1e9, s_bond=1e9, eta_n=0.0, eta_s=0.0, phi_degrees=30.0,
                lam=0.8, K_v=k_v)
    base.update(kw)
    return ref.GelBondCoeffs(**base)


def cluster(dim, seed=0, jitter=0.03):
    """A small bonded cluster with unequal radii, its positions jittered after the bonds were made."""
    sample = hexagonal(5, 4) if dim == 2 else face_centred_cubic(2, 2, 2)
    rng = np.random.default_rng(seed)
    radii = sample.radii * rng.uniform(0.8, 1.2, sample.n_particles)
    bonds = np.column_stack([sample.bonds, np.ones(sample.n_bonds, dtype=int)])
    system = ref.from_arrays(sample.positions, radii, density=1.0, dt=1e-3, dim=dim, bonds=bonds,
                             bond_coeffs=coeffs(), ids=rng.permutation(sample.n_particles) + 1)
    volumetric.set_reference_vectors(system.bonds, system.table.K_v, system.x)
    move = jitter * rng.standard_normal(system.x.shape)
    if dim == 2:
        move[:, 2] = 0.0
    system.x += move
    return system


def term(system, x=None):
    """(energy, per-particle force) of the volumetric term alone at positions x."""
    x = system.x if x is None else x
    b = system.bonds
    res = volumetric.volumetric(b, system.table.K_v, x, system.radius, system.dim, b.btype.copy())
    f = np.zeros_like(x)
    np.add.at(f, b.i, res.force_i)
    np.add.at(f, b.j, -res.force_i)
    return res.energy, f


@pytest.mark.parametrize("dim", [2, 3])
def test_forces_are_the_exact_derivative_of_the_energy(dim):
    """f = -dE/dx, against a central difference (step 1e-6 of a unit spacing: error ~1e-12 E)."""
    system = cluster(dim)
    energy, force = term(system)
    assert energy > 0.0
    h = 1e-6
    numeric = np.zeros_like(force)
    for a in range(len(system.x)):
        for c in range(dim):
            xp, xm = system.x.copy(), system.x.copy()
            xp[a, c] += h
            xm[a, c] -= h
            numeric[a, c] = -(term(system, xp)[0] - term(system, xm)[0]) / (2 * h)
    np.testing.assert_allclose(force, numeric, rtol=0, atol=1e-7 * np.abs(force).max())


@pytest.mark.parametrize("dim", [2, 3])
def test_forces_balance_and_have_no_moment(dim):
    """Non-central forces of a rotation-invariant energy: total force and total moment zero to round-off."""
    system = cluster(dim)
    _, force = term(system)
    scale = np.abs(force).max()
    assert scale > 0.0
    assert np.abs(force.sum(axis=0)).max() < 1e-13 * scale * len(force)
    moment = np.cross(system.x, force).sum(axis=0)
    assert np.abs(moment).max() < 1e-13 * scale * len(force) * np.abs(system.x).max()


@pytest.mark.parametrize("dim", [2, 3])
def test_rigid_motion_changes_nothing(dim):
    """A rigid turn and shift of the jittered (gapped and stretched) cluster keeps the energy and turns the forces."""
    system = cluster(dim)
    energy, force = term(system)
    angle = 0.7
    c, s = np.cos(angle), np.sin(angle)
    turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    moved = system.x @ turn.T + np.array([3.0, -2.0, 0.0])
    energy_moved, force_moved = term(system, moved)
    assert energy_moved == pytest.approx(energy, rel=1e-12)
    np.testing.assert_allclose(force_moved, force @ turn.T, rtol=0, atol=1e-12 * np.abs(force).max())


def lattice(dim, nx=4):
    sample = hexagonal(nx, nx) if dim == 2 else face_centred_cubic(2, 2, 2)
    bonds = np.column_stack([sample.bonds, np.ones(sample.n_bonds, dtype=int)])
    system = ref.from_arrays(sample.positions, sample.radii, density=1.0, dt=1e-3, dim=dim, bonds=bonds,
                             bond_coeffs=coeffs())
    volumetric.set_reference_vectors(system.bonds, system.table.K_v, system.x)
    return system


def stars(system):
    """Per particle A = sum R R^T ((n, D, D)) and whether it carries the term, from numpy alone."""
    b, dim, n = system.bonds, system.dim, len(system.x)
    a = np.zeros((n, dim, dim))
    for end in (b.i, b.j):
        np.add.at(a, end, np.einsum("bp,bq->bpq", b.R[:, :dim], b.R[:, :dim]))
    return a, np.linalg.det(a) > volumetric.DEGENERATE * (np.trace(a, axis1=1, axis2=2) / dim) ** dim


@pytest.mark.parametrize("dim", [2, 3])
def test_uniform_dilation(dim):
    """Every bond scaled by 1 + e: J = (1 + e)^D exactly at every particle with a regular star, E = sum K_v
    V theta^2 / 2 over them, and each bond's force (G_i + G_j) R on i with G = K_v V theta (1 + e)^(D-1)
    A^-1 (cof(B) = det B B^-T, B = (1 + e) A)."""
    system = lattice(dim)
    e = 0.01
    x = system.x * (1.0 + e)
    energy, force = term(system, x)
    theta = (1.0 + e) ** dim - 1.0
    volume = volumetric.particle_volume(system.radius, dim)
    a, ok = stars(system)
    assert ok.sum() >= len(ok) - 4
    assert energy == pytest.approx(np.sum((K_V * volume * theta**2 / 2)[ok]), rel=1e-12)
    g = np.where(ok, K_V * volume * theta * (1.0 + e) ** (dim - 1), 0.0)[:, None, None] * np.linalg.inv(a)
    b = system.bonds
    pull = np.einsum("bpq,bq->bp", g[b.i] + g[b.j], b.R[:, :dim])
    want = np.zeros_like(x)
    np.add.at(want[:, :dim], b.i, pull)
    np.add.at(want[:, :dim], b.j, -pull)
    np.testing.assert_allclose(force, want, rtol=0, atol=1e-12 * np.abs(want).max())


def isotropic_star(dim, spin=0.3):
    """A centre and its full star: 6 bonds at 60 degrees (2D) or the 12 of fcc (3D), turned by ``spin``."""
    sample = hexagonal(3, 3) if dim == 2 else face_centred_cubic(2, 2, 2)
    centre = np.argmin(np.linalg.norm(sample.positions - sample.positions.mean(axis=0), axis=1))
    near = np.flatnonzero(np.abs(np.linalg.norm(sample.positions - sample.positions[centre], axis=1) - 1.0) < 1e-9)
    x = np.vstack([sample.positions[[centre]], sample.positions[near]]) - sample.positions[centre]
    c, s = np.cos(spin), np.sin(spin)
    x = x @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T
    bonds = np.column_stack([np.zeros(len(near), dtype=int), np.arange(1, len(near) + 1), np.ones(len(near), dtype=int)])
    system = ref.from_arrays(x, np.full(len(x), 0.5), density=1.0, dt=1e-3, dim=dim, bonds=bonds, bond_coeffs=coeffs())
    volumetric.set_reference_vectors(system.bonds, system.table.K_v, system.x)
    return system


def centre_term(system, x):
    """theta and the force on the centre (particle 0) of the volumetric term at positions x."""
    b, on = system.bonds, system.bonds.btype > 0
    sums = volumetric.star_sums(b.i[on], b.j[on], b.R[on], (x[b.j] - x[b.i])[on], system.table.K_v[b.btype[on]],
                                len(x), system.dim)
    a, u = sums[0][0], sums[1][0]
    return np.linalg.det(a + u) / np.linalg.det(a) - 1.0, term(system, x)[1][0]


@pytest.mark.parametrize("dim", [2, 3])
def test_a_pure_distortion_of_an_isotropic_star_has_no_term(dim):
    """F = diag(1.05, 1/1.05[, 1]) (volume preserving) on a turned isotropic star: the centre's J is 1 to
    round-off and it has no force (the former sum r^D / sum r0^D - 1 was 4.8e-3 in 2D, 5.4e-3 in 3D here)."""
    system = isotropic_star(dim)
    f = np.diag([1.05, 1 / 1.05, 1.0])
    x = system.x @ f.T
    theta, force = centre_term(system, x)
    assert abs(theta) < 1e-14
    np.testing.assert_allclose(force, 0.0, atol=1e-12 * K_V)


@pytest.mark.parametrize("dim", [2, 3])
def test_a_half_star_measures_the_trace_of_the_strain(dim):
    """The star of a free face (its bonds with y >= 0: 4 of 6 in 2D, 8 of 12 in 3D) under the uniaxial
    strain eps = +-1e-3 along each axis: theta = eps (the affine fit of an affine map is exact), where the
    former definition gave theta / eps = 1.25 / 0.75 along x / y in 2D, 1.13 / 0.75 / 1.13 in 3D."""
    system = isotropic_star(dim, spin=0.0)
    keep = system.x[system.bonds.j, 1] > -1e-9
    system.bonds.btype[~keep] = 0
    for axis in range(dim):
        for eps in (1e-3, -1e-3):
            f = np.eye(3)
            f[axis, axis] += eps
            theta, _ = centre_term(system, system.x @ f.T)
            assert theta == pytest.approx(eps, rel=1e-9)


def test_off_by_default_and_no_reference_length_without_it():
    system = cluster(2)
    plain = ref.from_arrays(system.x, system.radius, density=1.0, dt=1e-3, dim=2,
                            bonds=np.column_stack([system.bonds.i, system.bonds.j, system.bonds.btype]),
                            bond_coeffs=coeffs(k_v=0.0))
    plain.setup()
    assert plain.volumetric == 0.0 and not plain.bonds.R.any()


def test_a_break_releases_what_the_bond_took_from_its_particles():
    """A dilated pair of triangles: breaking one bond changes E_v by exactly the released amount."""
    system = cluster(2)
    system.setup()
    before = system.volumetric
    b = system.bonds
    types_before = b.btype.copy()
    b.btype[3] = 0
    res = volumetric.volumetric(b, system.table.K_v, system.x, system.radius, 2, types_before)
    assert res.released != 0.0
    assert res.energy + res.released == pytest.approx(before, rel=1e-12)


def test_refuses_a_negative_modulus():
    with pytest.raises(ValueError, match="K_v"):
        coeffs(k_v=-1.0)


def test_bond_coeff_line_carries_the_keyword_after_cohesive():
    line = coeffs(G_b=2.0).as_bond_coeff(1)
    assert line.endswith(f" cohesive 2.0 volumetric {K_V!r}")
    assert "volumetric" not in coeffs(k_v=0.0).as_bond_coeff(1)


def test_the_budget_needs_the_volumetric_share_of_the_breaks(monkeypatch):
    """A free, undamped 2D cluster with the term breaks 16 bonds in t = 30 (6000 steps): kinetic +
    bond + released stays within 5e-3 of its start (2.2e-3 measured: the explicit step at the breaks),
    while the volumetric energy the breaks changed, booked as released, is -18 % of the total (its
    steps' absolute sum 33 %; a break can raise its particles' energy): a tally without it would miss
    the balance by 80 times the closure."""
    rng = np.random.default_rng(5)
    sample = hexagonal(6, 6)
    jitter = np.random.default_rng(3).uniform(-0.01, 0.01, sample.positions.shape)
    radii = sample.radii * np.random.default_rng(3).uniform(0.9, 1.0, sample.n_particles)
    jitter[:, 2] = 0.0
    v, w = 0.1 * rng.standard_normal((sample.n_particles, 3)), 0.1 * rng.standard_normal((sample.n_particles, 3))
    v[:, 2], w[:, :2] = 0.0, 0.0
    system = ref.from_arrays(sample.positions * 1.03 + jitter, radii, v=v, omega=w, density=1.0, dt=0.005, dim=2,
                             bonds=np.column_stack([sample.bonds, np.ones(sample.n_bonds, dtype=int)]),
                             bond_coeffs=coeffs(k_v=3.0 / (np.pi / 4), K_n=1.0, K_s=0.7, n_bond=0.08))
    share = []
    original = volumetric.volumetric

    def spy(*args):
        result = original(*args)
        share.append(result.released)
        return result

    monkeypatch.setattr(volumetric, "volumetric", spy)
    rec = system.run(6000, every=100)
    energy = rec["ke"] + rec["erotate"] + rec["ebond"] + rec["released"]
    closure = np.abs(energy / energy[0] - 1.0).max()
    assert rec["broken"][-1] >= 10
    assert closure < 5e-3
    assert abs(sum(share)) > 10 * closure * energy[0]
