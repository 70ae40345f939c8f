"""The volumetric term of bond_style gel (docs/physics.md, "Volumetric term (option)") in LAMMPS.

Invariants of a free, undamped cluster (energy, momentum, angular momentum), rigid motions of a
gapped, polydisperse and stretched cluster, the analytic uniform dilation (forces and virial), affine
maps of it (volume preserving: no term; uniaxial: theta = the strain at every particle, free faces
included), the energy budget across breaks, restart and 2 ranks against serial, and the refusals. The kernel's
step-by-step agreement with the reference is tests/engine/test_plugin_vs_reference.py (f, g).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import lmpgel.lammps
from clusters import gapped_cluster, random_motion  # tests/clusters.py (tests/conftest.py)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "engine"))
from lammps_scripts import header, integrate, read_state, run_lmp, thermo, thermo_table, write_state  # noqa: E402

# LJ units, diameter 1, density 1: K_v V / d^2 = 3 K_n with K_n = 1 (V = pi/4 in 2D, pi/6 in 3D)
K_N = 1.0
K_V = {2: 3.0 / (np.pi / 4), 3: 3.0 / (np.pi / 6)}


def coeffs(dim, nbond=1e9, eta=0.0, k_v=None):
    k_v = K_V[dim] if k_v is None else k_v
    return f"{K_N!r} 0.7 {nbond!r} 1e9 {eta!r} {eta!r} 30 0.8 volumetric {k_v!r}"


def cluster(dim, size=None):
    return gapped_cluster(dim, size)


def script(data, dim, bond_coeffs, dt=0.02):
    """Free cluster, no contacts: the bonds and their volumetric term only."""
    return (header(data, dim) + f"bond_style gel\nbond_coeff 1 {bond_coeffs}\n"
            + "pair_style zero 1.0\npair_coeff * *\n" + integrate(dim, dt)
            + "compute erot all erotate/sphere\ncompute ke all ke\ncompute eb all pe bond\n"
            # 2D discs: I = m r^2 / 2, erotate/sphere assumes 2/5 (physics.md, "Energy of a run")
            + f"variable erot equal c_erot*{1.25 if dim == 2 else 1.0}\n"
            + "variable etotal equal c_ke+v_erot+c_eb+f_GEL_BONDS[2]\n")


def masses_and_inertia(sample, dim):
    r = sample.radii
    m = np.pi * r**2 if dim == 2 else 4.0 / 3.0 * np.pi * r**3
    return m, (0.5 if dim == 2 else 0.4) * m * r**2


def momenta(state, m, inertia):
    x = np.column_stack([state[c] for c in "xyz"])
    v = np.column_stack([state[f"v{c}"] for c in "xyz"])
    w = np.column_stack([state[f"omega{c}"] for c in "xyz"])
    p = (m[:, None] * v).sum(axis=0)
    angular = (m[:, None] * np.cross(x, v)).sum(axis=0) + (inertia[:, None] * w).sum(axis=0)
    return p, angular, np.abs(m[:, None] * v).sum()


@pytest.mark.parametrize("dim", [2, 3])
def test_volumetric_energy_is_conserved_to_second_order(tmp_path, dim):
    """The term alone (K_n = K_s = 1e-6: the bond's hypoelastic springs, which are not conservative under
    finite rotations, out of the way), no damping, a free vibrating cluster for t = 50 at dt = 0.02 and
    0.01: the total energy stays within 1e-3 of its start at 0.01 and its largest deviation falls by more
    than 3 when the step halves (velocity Verlet's dt^2: the forces are the energy's derivative; measured
    3.1e-4 / 8.1e-5 in 2D, 3.0e-3 / 7.7e-4 in 3D). The term alone resists no volume-preserving distortion,
    so the cluster drifts into ever more skewed shapes, whose stars are stiffer: the former definition's
    t = 200 at dt = 0.04 becomes unstable in 3D near t = 100."""
    sample = cluster(dim)
    v, w = random_motion(sample.n_particles, dim, 0.05)
    data = sample.write_lammps_data(tmp_path / "c.data", velocities=v, omegas=w)
    soft = f"1e-06 1e-06 1e9 1e9 0 0 30 0.8 volumetric {K_V[dim]!r}"
    deviation = {}
    for dt in (0.02, 0.01):
        log = run_lmp(tmp_path / f"dt{dt}", script(data, dim, soft, dt)
                      + thermo(int(round(1 / dt)), "step v_etotal f_GEL_BONDS[7]") + f"run {int(round(50 / dt))}\n")
        energy, volumetric = thermo_table(log, "v_etotal"), thermo_table(log, "f_GEL_BONDS[7]")
        assert volumetric.max() > 0.1 * energy[0], "the term must hold a real share of the energy"
        deviation[dt] = np.abs(energy - energy[0]).max() / energy[0]
    assert deviation[0.01] < 1e-3, deviation
    assert deviation[0.02] > 3.0 * deviation[0.01], deviation


@pytest.mark.parametrize("dim", [2, 3])
def test_free_cluster_conserves_momenta(tmp_path, dim):
    """Bonds and the term, no damping, 20,000 steps: momentum and angular momentum (orbital plus spin)
    exact to round-off (the term's forces are not central, but its energy is rotation invariant: no net
    force or moment; it puts no torque on the spins)."""
    sample = cluster(dim)
    v, w = random_motion(sample.n_particles, dim, 0.05)
    data = sample.write_lammps_data(tmp_path / "c.data", velocities=v, omegas=w)
    log = run_lmp(tmp_path, script(data, dim, coeffs(dim)) + write_state(tmp_path / "start.dump")
                  + thermo(1000, "step f_GEL_BONDS[7]") + "run 20000\n" + write_state(tmp_path / "end.dump"))
    assert thermo_table(log, "f_GEL_BONDS[7]").max() > 0.0
    m, inertia = masses_and_inertia(sample, dim)
    p0, l0, scale = momenta(read_state(tmp_path / "start.dump"), m, inertia)
    p1, l1, _ = momenta(read_state(tmp_path / "end.dump"), m, inertia)
    assert np.abs(p1 - p0).max() < 1e-13 * scale
    assert np.abs(l1 - l0).max() < 1e-12 * scale * 10.0


@pytest.mark.parametrize("dim", [2, 3])
def test_breaks_book_the_volumetric_energy_as_released(tmp_path, dim):
    """A free cluster with the term vibrating fast enough to break 20-30 bonds, no damping, t = 100 at
    dt = 0.005: kinetic + bond (the term's energy in it) + released stays within 5e-3 of its start
    (measured 3.6e-3 in 2D, 2.1e-3 in 3D: the explicit step's error at the breaks, where forces jump
    within a step). The volumetric share
    of the released energy is checked on its own in tests/reference/test_volumetric_reference.py."""
    sample = cluster(dim)
    v, w = random_motion(sample.n_particles, dim, 0.1)
    data = sample.write_lammps_data(tmp_path / "c.data", velocities=v, omegas=w)
    log = run_lmp(tmp_path, script(data, dim, coeffs(dim, nbond=0.08), 0.005)
                  + thermo(100, "step v_etotal f_GEL_BONDS[2] f_GEL_BONDS[3] f_GEL_BONDS[7]") + "run 20000\n")
    energy, broken, released = (thermo_table(log, c) for c in ("v_etotal", "f_GEL_BONDS[3]", "f_GEL_BONDS[2]"))
    assert broken[-1] >= 15, f"bonds must break: {broken[-1]}"
    assert thermo_table(log, "f_GEL_BONDS[7]").max() > 0.05 * energy[0]
    assert released[-1] != 0.0
    deviation = np.abs(energy - energy[0]).max() / energy[0]
    assert deviation < 5e-3, deviation


def in_process(tmp_path, sample, dim, bond_coeffs):
    """The cluster in an in-process LAMMPS after a set-up (``run 0``: the reference vectors are taken)."""
    lmp = lmpgel.lammps.start()
    data = sample.write_lammps_data(tmp_path / "c.data")
    lmp.commands_string(script(data, dim, bond_coeffs) + "compute p all pressure NULL virial\n"
                        + "compute pa all pe/atom bond\n"
                        + "thermo_style custom step ebond f_GEL_BONDS[7] c_p vol\nthermo_modify norm no\n")
    lmp.command("run 0")
    return lmp


def volumetric_energy(lmp):
    """f_GEL_BONDS[7], the term's energy at the last evaluation."""
    return lmp.numpy.extract_fix("GEL_BONDS", 0, 1, 6)


def by_id(lmp, name):
    ids = lmp.numpy.extract_atom("id")
    return np.array(lmp.numpy.extract_atom(name))[np.argsort(ids)]


def set_positions(lmp, positions):
    ids = lmp.numpy.extract_atom("id")
    x = lmp.numpy.extract_atom("x")
    x[:, :] = positions[ids - 1]


@pytest.mark.parametrize("dim", [2, 3])
def test_rigid_motion_of_a_stretched_cluster(tmp_path, dim):
    """The gapped, polydisperse cluster stretched by 2 % along x (reference vectors from its made
    state) then turned and shifted rigidly: the volumetric energy is unchanged and the forces turn
    with it; unstretched, turned and shifted, it has no force and no energy."""
    sample = cluster(dim)
    lmp = in_process(tmp_path, sample, dim, coeffs(dim))
    try:
        assert volumetric_energy(lmp) < 1e-25 and np.abs(by_id(lmp, "f")).max() < 1e-12
        angle = 0.6
        c, s = np.cos(angle), np.sin(angle)
        turn = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        if dim == 3:
            tilt = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(0.4), -np.sin(0.4)], [0.0, np.sin(0.4), np.cos(0.4)]])
            turn = tilt @ turn
        shift = np.array([0.3, -0.2, 0.1 if dim == 3 else 0.0])
        set_positions(lmp, sample.positions @ turn.T + shift)
        lmp.command("run 0")
        assert abs(volumetric_energy(lmp)) < 1e-25
        assert np.abs(by_id(lmp, "f")).max() < 1e-12
        stretched = sample.positions * np.array([1.02, 1.0, 1.0])
        set_positions(lmp, stretched)
        lmp.command("run 0")
        energy, force = volumetric_energy(lmp), by_id(lmp, "f")
        assert energy > 0.0 and np.abs(force).max() > 1e-3
        set_positions(lmp, stretched @ turn.T + shift)
        lmp.command("run 0")
        assert volumetric_energy(lmp) == pytest.approx(energy, rel=1e-10)
        np.testing.assert_allclose(by_id(lmp, "f"), force @ turn.T, rtol=0, atol=1e-10 * np.abs(force).max())
        assert np.abs(by_id(lmp, "torque")).max() < 1e-12      # the term puts no torque on the spins
    finally:
        lmp.close()


def regular_stars(sample, dim):
    """Per particle A = sum R R^T of its bonds ((n, D, D)) and whether it carries the term (numpy alone)."""
    i, j = sample.bonds.T
    ref = (sample.positions[j] - sample.positions[i])[:, :dim]
    a = np.zeros((sample.n_particles, dim, dim))
    for end in (i, j):
        np.add.at(a, end, np.einsum("bp,bq->bpq", ref, ref))
    return a, np.linalg.det(a) > 0.1 * (np.trace(a, axis1=1, axis2=2) / dim) ** dim


@pytest.mark.parametrize("dim", [2, 3])
def test_uniform_dilation_gives_the_analytic_forces_and_pressure(tmp_path, dim):
    """Every bond scaled by 1 + e (positions about the origin): J = (1 + e)^D at every particle of a
    regular star, E_v = sum K_v V_i theta^2 / 2 over them, force (G_i + G_j) R on i per bond with G_i =
    K_v V_i theta (1 + e)^(D-1) A_i^-1, and the virial sum_b f_b . r_b = (1 + e) dE_v/de = D (1 + e)^D theta
    sum K_v V_i, so the virial pressure is -K_v phi theta (1 + e)^D, phi = sum V_i / volume over the
    regular stars (LAMMPS's c_p x vol)."""
    sample = cluster(dim)
    lmp = in_process(tmp_path, sample, dim, coeffs(dim))
    try:
        e = 0.01
        set_positions(lmp, sample.positions * (1.0 + e))
        lmp.command("run 0")
        theta = (1.0 + e) ** dim - 1.0
        m, _ = masses_and_inertia(sample, dim)         # density 1: m = V
        a, ok = regular_stars(sample, dim)
        assert ok.sum() >= 0.8 * len(ok)
        k_v = K_V[dim]
        assert volumetric_energy(lmp) == pytest.approx(np.sum((k_v * m * theta**2 / 2)[ok]), rel=1e-12)
        assert lmp.get_thermo("ebond") == pytest.approx(volumetric_energy(lmp), rel=1e-14)
        i, j = sample.bonds.T
        g = np.where(ok, k_v * m * theta * (1.0 + e) ** (dim - 1), 0.0)[:, None, None] * np.linalg.inv(a)
        pull = np.einsum("bpq,bq->bp", g[i] + g[j], (sample.positions[j] - sample.positions[i])[:, :dim])
        want = np.zeros_like(sample.positions)
        np.add.at(want[:, :dim], i, pull)
        np.add.at(want[:, :dim], j, -pull)
        np.testing.assert_allclose(by_id(lmp, "f"), want, rtol=0, atol=1e-11 * np.abs(want).max())
        virial = -lmp.numpy.extract_compute("p", 0, 0) * lmp.get_thermo("vol") * dim
        assert virial == pytest.approx(dim * (1.0 + e) ** dim * theta * k_v * m[ok].sum(), rel=1e-10)
    finally:
        lmp.close()


@pytest.mark.parametrize("dim", [2, 3])
def test_affine_maps_measure_the_exact_volume_change(tmp_path, dim):
    """The gapped, polydisperse cluster (irregular stars, free faces and corners) under affine maps:
    volume preserving ones (diag(1.05, 1/1.05, 1), a simple shear 0.05) give no term energy and no force;
    the uniaxial strain 1e-3 along x, then y, gives every particle theta = 1e-3 exactly, E_i = K_v V_i
    theta^2 / 2 or 0 (a degenerate star). The former sum r^D / sum r0^D - 1 fails all three: it measured
    a volume change in a distortion and a face's strain weighted by its bond directions."""
    sample = cluster(dim)
    lmp = in_process(tmp_path, sample, dim, coeffs(dim))
    try:
        m, _ = masses_and_inertia(sample, dim)
        _, ok = regular_stars(sample, dim)
        strain = 1e-3
        stretch = 0.5 * K_V[dim] * m * strain**2
        shear = np.eye(3)
        shear[0, 1] = 0.05
        for f in (np.diag([1.05, 1 / 1.05, 1.0]), shear):
            set_positions(lmp, sample.positions @ f.T)
            lmp.command("run 0")
            assert abs(volumetric_energy(lmp)) < 1e-20 * stretch.sum()
            assert np.abs(by_id(lmp, "f")).max() < 1e-10 * K_V[dim] * strain
        for axis in range(dim):
            f = np.eye(3)
            f[axis, axis] += strain
            set_positions(lmp, sample.positions @ f.T)
            lmp.command("run 0")
            per_atom = np.array(lmp.numpy.extract_compute("pa", 1, 1))[np.argsort(lmp.numpy.extract_atom("id"))]
            np.testing.assert_allclose(per_atom, np.where(ok, stretch, 0.0), rtol=1e-9, atol=1e-12 * stretch.max())
    finally:
        lmp.close()


def restart_scripts(tmp_path, dim):
    sample = cluster(dim)
    v, w = random_motion(sample.n_particles, dim, 0.05)
    data = sample.write_lammps_data(tmp_path / "c.data", velocities=v, omegas=w)
    # no spatial sort: LAMMPS sorts at every set-up with bins of the current box, which can order the
    # restarted atoms differently (then only the order of force sums changes, tests/engine/test_restart_dynamics.py)
    unsorted = "atom_modify sort 0 0.0\n"
    base = script(data, dim, coeffs(dim, eta=0.02)) + unsorted
    straight = base + "run 150\nrun 150\n" + write_state(tmp_path / "straight.dump")
    first = base + "run 150\n" + f"write_restart {tmp_path / 'mid.restart'}\n"
    second = (f"atom_style bpm/sphere\nread_restart {tmp_path / 'mid.restart'}\ncomm_modify vel yes cutoff 3.0\n"
              + unsorted + "pair_style zero 1.0\npair_coeff * *\n" + integrate(dim, 0.02) + "run 150\n"
              + write_state(tmp_path / "continued.dump"))
    return straight, first, second


@pytest.mark.parametrize("dim", [2, 3])
def test_restart_mid_run_continues_bit_for_bit(tmp_path, dim):
    """The reference vectors are history: two runs of 150 steps, the second one from a restart file
    written after the first, end exactly where the same two runs in one process do (every column of
    every atom equal, bit for bit; dashpots on, so the set-up between the runs is part of both)."""
    straight, first, second = restart_scripts(tmp_path, dim)
    run_lmp(tmp_path / "a", straight)
    run_lmp(tmp_path / "b", first)
    run_lmp(tmp_path / "c", second)
    a, b = read_state(tmp_path / "straight.dump"), read_state(tmp_path / "continued.dump")
    assert np.abs(a["vx"]).max() > 1e-3
    for column, values in a.items():
        assert np.array_equal(values, b[column]), column


@pytest.mark.parametrize("dim", [2, 3])
def test_two_ranks_match_serial(tmp_path, dim):
    """A cluster split over 2 ranks (the ghosts' G by forward communication): 500 steps equal to the
    serial run to 1e-9 (tests/engine/test_mpi.py's tolerance: only the order of force sums differs)."""
    sample = cluster(dim, size=(16, 16) if dim == 2 else (4, 4, 4))
    v, w = random_motion(sample.n_particles, dim, 0.05)
    data = sample.write_lammps_data(tmp_path / "c.data", velocities=v, omegas=w)
    body = (script(data, dim, coeffs(dim, eta=0.02)) + thermo(100, "step ebond f_GEL_BONDS[7]") + "run 500\n"
            + write_state(Path("final.dump")))
    states, logs = {}, {}
    for nprocs in (1, 2):
        logs[nprocs] = run_lmp(tmp_path / f"np{nprocs}", body, nprocs)
        states[nprocs] = read_state(tmp_path / f"np{nprocs}" / "final.dump")
    serial = thermo_table(logs[1], "f_GEL_BONDS[7]")
    assert serial[-1] > 0.0
    np.testing.assert_allclose(thermo_table(logs[2], "f_GEL_BONDS[7]"), serial, rtol=1e-9, atol=1e-12 * serial.max())
    for column in ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz"):
        np.testing.assert_allclose(states[2][column], states[1][column], rtol=0, atol=1e-9, err_msg=column)


def refused(lines):
    lmp = lmpgel.lammps.start()
    try:
        with pytest.raises(Exception) as error:
            for line in lines:
                lmp.command(line)
        return str(error.value)
    finally:
        lmp.close()


BOX = ["units lj", "dimension 3", "boundary f f f", "atom_style bpm/sphere", "newton on off", "comm_modify vel yes",
       "region box block -3 3 -3 3 -3 3", "create_box 1 box bond/types 1 extra/bond/per/atom 2",
       "create_atoms 1 single -0.5 0 0", "create_atoms 1 single 0.5 0 0", "set type 1 diameter 1.0",
       "special_bonds lj 0 1 1 coul 1 1 1"]


@pytest.mark.parametrize("tail, expected", [
    ("volumetric 0", "volumetric K_v must be > 0"), ("volumetric -2", "volumetric K_v must be > 0"),
    ("volumetric nan", "'nan'"), ("volumetric inf", "'inf'"),
    ("volumetric 1 volumetric 2", "given twice"), ("volumetric", "expected 9"),
])
def test_bad_volumetric_coefficients_are_refused(tail, expected):
    message = refused(BOX + ["bond_style gel", f"bond_coeff 1 1.0 1.0 1e9 1e9 0 0 30 1.0 {tail}"])
    assert expected in message


def test_both_keywords_in_either_order_are_accepted():
    lmp = lmpgel.lammps.start()
    try:
        for line in BOX + ["bond_style gel", "bond_coeff 1 1.0 1.0 1e9 1e9 0 0 30 1.0 volumetric 2.5 cohesive 0.1"]:
            lmp.command(line)
    finally:
        lmp.close()


def test_plain_kernel_refuses_the_term():
    lines = BOX + ["pair_style zero 1.0", "pair_coeff * *", "bond_style gel/plain",
                   "bond_coeff 1 1.0 1.0 1e9 1e9 0 0 30 1.0 volumetric 2.5", "create_bonds single/bond 1 1 2",
                   "run 0"]
    assert "gel/plain has no volumetric term" in refused(lines)


def test_a_restart_of_the_former_layout_is_refused(tmp_path):
    """A restart file whose GEL_BONDS record has the layout of the reference lengths (7303, before the
    reference vectors) is refused with a message naming both layouts, not misread."""
    _, first, second = restart_scripts(tmp_path, 2)
    run_lmp(tmp_path / "b", first.replace("run 150\n", "run 10\n"))
    path = tmp_path / "mid.restart"
    raw = path.read_bytes()
    tag = np.float64(7304.0).tobytes()
    assert raw.count(tag) == 1
    path.write_bytes(raw.replace(tag, np.float64(7303.0).tobytes()))
    with pytest.raises(RuntimeError) as error:
        run_lmp(tmp_path / "c", second)
    assert "restart record has layout 7303" in str(error.value) and "layout 7304 only" in str(error.value)
