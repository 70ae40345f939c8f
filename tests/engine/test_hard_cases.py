"""Hard cases for the integrator and the bond (verification ladder, rung 5; docs/verification.md).

Small bonded packings in raw LAMMPS with ``bond_style gel`` and ``fix
nve/sphere``, in model units (mm, kg, s, mN: a material's numbers go in as
they are). The time step comes from :func:`lmpgel.timestep.stability` on the
same sample and material, as the scenes take it, at the scenes' safety 0.5;
where the run has ``pair_style zero`` the contacts get a negligible stiffness
there (``contact_kn_ratio`` 1e-9), and there are no walls, so the bound is
that of the run. The checks (each test's docstring derives its tolerance and
gives what was measured):

- no dashpot, no breaking: energy is conserved over 1e5 steps (2D, 3D);
- strongly overdamped bonds (the paper's gel, damping ratio 2400): stable at
  the automatic step, the energy falls at every output, as the dashpots say;
- the bound is the true limit of a bonded pair: 1.1 x grows, 0.9 x does not,
  undamped and overdamped;
- radius ratio 1:5: the step comes from the small particles;
- 137 of 161 bonds breaking in one step: no atom lost, counts, no energy gain;
- strain 0.8 with large rotations: a chain stretched while turning carries
  exactly what its bonds carry; a stretched block turned rigidly keeps its
  energy and turns its forces.

Velocity Verlet does not conserve the energy E = kinetic + bond energy
itself: for a linear undamped system it conserves exactly the shadow
energy E - dt^2/8 (sum |f|^2/m + |t|^2/I) (full-step velocities, forces and
torques), and E oscillates about it by up to x/(1-x) of E, x = (omega_max
dt / 2)^2 = safety^2. Both are checked where the bonds are undamped.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lmpgel.materials import material
from lmpgel.samples import Sample, face_centred_cubic, hexagonal, touching_pairs
from lmpgel.timestep import stability
from lammps_scripts import header, gel, integrate, read_state, run_lmp, thermo_table, write_state

SAFETY = 0.5        # the scenes' automatic time step: 0.5 x the stability limit
#: thermo keywords LAMMPS prints under another name
PRINTED = {"step": "Step", "ebond": "E_bond", "atoms": "Atoms"}


def gel_material(**values):
    """The paper's high cross-link gel, unbreakable unless told, without contacts (``pair_style zero``)."""
    return material("high", **{"n_bond": 1e12, "s_bond": 1e12, "contact_kn_ratio": 1e-9,
                               "contact_damping_time": 0.0, **values})


def vibration(sample, speed, seed=1):
    """Random velocities [mm/s] and spins [rad/s] of rms ``speed`` and ``speed / r`` (plane motion in 2D)."""
    rng = np.random.default_rng(seed)
    v = speed * rng.standard_normal((sample.n_particles, 3))
    w = speed / sample.radii.min() * rng.standard_normal((sample.n_particles, 3))
    if sample.dim == 2:
        v[:, 2] = 0.0
        w[:, :2] = 0.0
    return v, w


def energy_commands(dim):
    """Variables ``energy`` (kinetic with the integrator's inertia + bond) and ``shadow`` (see module doc)."""
    inertia = 0.5 if dim == 2 else 0.4
    return (
        "compute ke all ke\ncompute rot all erotate/sphere\n"     # erotate assumes I = 2/5 m r^2: rescaled
        f"variable energy equal c_ke+{inertia / 0.4!r}*c_rot+ebond\n"
        "compute torque all property/atom tqx tqy tqz\n"
        f"variable push atom (fx^2+fy^2+fz^2)/mass+(c_torque[1]^2+c_torque[2]^2+c_torque[3]^2)/({inertia!r}*mass*radius^2)\n"
        "compute push all reduce sum v_push\n"
        "variable shadow equal v_energy-dt^2/8*c_push\n"
    )


def run_cluster(directory, sample, mat, dt, steps, every, v, w, pair="pair_style zero 1.0\npair_coeff * *\n",
                before="", after="", columns=""):
    """Run ``sample`` free for ``steps`` (after ``before``, then ``after``); the thermo table by column."""
    directory.mkdir(parents=True, exist_ok=True)
    data = sample.write_lammps_data(directory / "sample.data", density=mat.density, velocities=v, omegas=w)
    columns = f"step ebond v_energy v_shadow f_GEL_BONDS[1] f_GEL_BONDS[2] f_GEL_BONDS[5] {columns}".split()
    script = (header(data, sample.dim, cutoff=float(4 * sample.radii.max()), density=mat.density)
              + gel(mat.bond_coeff(1).split(None, 1)[1], mat.criterion) + pair
              + f"neighbor {float(0.2 * sample.radii.min())!r} nsq\n"      # a few dozen particles; a pair has no room for bins
              + integrate(sample.dim, dt)
              + energy_commands(sample.dim)
              + f"thermo {every}\nthermo_style custom {' '.join(columns)}\n"
              + "thermo_modify norm no format float %.17g\n" + before + f"run {steps}\n" + after)
    log = run_lmp(directory, script)
    return {name: thermo_table(log, PRINTED.get(name, name)) for name in columns}


# -- 2. no dashpot, no breaking: energy is conserved ------------------------------------------------

@pytest.mark.parametrize("sample", [hexagonal(6, 6), face_centred_cubic(2, 2, 2)], ids=["2d", "3d"])
def test_undamped_bonds_conserve_energy(tmp_path, sample):
    """eta = 0, unbreakable, 1e5 steps at 0.5 x the limit of a cluster vibrating in every mode.

    Bound on the energy E: x / (1 - x) = 1/3 of E0 at safety 0.5 (linear theory). Bound on the
    drift of the shadow energy: 2e-4 of E0. It is what the linear system conserves exactly; what
    the bond adds is its geometric nonlinearity (the increments v_n dt along the current normal
    differ from the change of length by |v_perp dt|^2 / 2r, docs/physics.md step 3), quadratic in
    the amplitude: measured 5e-5 (2D), 4e-5 (3D) at 1 mm/s rms (bond strains ~1e-5); 2e-3 and
    5e-3 at 10 mm/s; 0.21 and 0.41 at 100 mm/s (strains ~1e-3, every mode excited at once).
    """
    mat = gel_material(eta_n=0.0, eta_s=0.0)
    dt = SAFETY * stability(sample, mat, walls=False).limit()
    v, w = vibration(sample, speed=1.0)
    table = run_cluster(tmp_path, sample, mat, dt, 100_000, 500, v, w)
    energy, shadow = table["v_energy"], table["v_shadow"]
    assert np.isfinite(energy).all() and table["f_GEL_BONDS[5]"][-1] == sample.n_bonds
    assert table["f_GEL_BONDS[1]"][-1] == 0.0                  # no dashpot did any work
    x = SAFETY**2
    assert np.abs(energy - energy[0]).max() < x / (1 - x) * energy[0]
    assert np.abs(shadow - shadow[0]).max() < 2e-4 * energy[0]


# -- 3. strongly overdamped bonds at the automatic step -----------------------------------------------

def test_overdamped_bonds_decay_monotonically_at_the_automatic_step(tmp_path):
    """The paper's gel (eta = 0.01 s) on 1 mm discs: the stiffest mode's damping ratio is 2400, the
    limit is the dashpots' (about 2 / lambda_c), 2e-4 of the undamped one. At 0.5 x the limit a
    vibrating cluster loses energy at every output (every 10 steps), and what it loses the
    dashpots dissipated: E + dissipated = E0 up to the start. The tally sums c u^2 dt with the
    half-step velocity u; for a purely damped mode (g = c dt / m) started at v0 it sums to
    (1 - g/2) m v0^2 / 2, so the closure is at most lambda_c dt / 2 of the initial (kinetic)
    energy, an offset of the first steps. Measured 0.119 of E0 at lambda_c dt = 1 (0.060 and 0.030
    at half and a quarter of the step: first order), set in the first 10 steps (the energy falls
    to 0.16 of E0 there) and constant within 4e-3 after."""
    sample = hexagonal(6, 6)
    mat = gel_material()
    st = stability(sample, mat, walls=False)
    assert st.damping_ratio() > 100 and st.limit() < 0.05 * st.undamped_limit()
    v, w = vibration(sample, speed=1.0)
    dt = SAFETY * st.limit()
    table = run_cluster(tmp_path, sample, mat, dt, 20_000, 10, v, w)
    energy, dissipated = table["v_energy"], table["f_GEL_BONDS[1]"]
    assert np.isfinite(energy).all()
    assert (np.diff(energy) < 0).all(), "the energy grew between two outputs"
    assert energy[-1] < 1e-3 * energy[0]
    assert np.abs(energy + dissipated - energy[0]).max() < st.lambda_c * dt / 2 * energy[0]


# -- 7. the limit is honest: a pair, above and below it ------------------------------------------------

def bonded_pair(radius=0.5):
    return Sample(np.array([[0.0, 0.0, 0.0], [2 * radius, 0.0, 0.0]]), np.full(2, radius), np.array([[0, 1]]), dim=2)


@pytest.mark.parametrize("eta", [0.0, 0.01], ids=["undamped", "overdamped"])
def test_the_pairs_limit_is_its_true_limit(tmp_path, eta):
    """Two bonded discs have three relative modes, decoupled (orthogonal in the mass metric):
    normal 2 K_n / m, bending (K_n r^2) 2 / I = 4 K_n / m, and shear with spin
    K_s (2/m + 2 r^2/I) = 6 K_s / m with its dashpot 6 eta K_s / m. The shear mode is the
    stiffest and the most damped, and its damping is proportional to its stiffness, so the
    single-mode condition lambda_k dt^2 + 2 lambda_c dt < 4 is exact: the bound is the true
    limit. LAMMPS's nve/sphere (dashpots on half-step velocities) must agree. At 1.1 x the limit
    the energy grows, run for the steps in which the largest characteristic root z predicts a
    growth |z|^2N of 1e12, and it must grow by at least 1e3 (a random start puts little energy
    into the parasitic root of an overdamped mode: measured 2e-6 of E0, which still grows by 2e6;
    undamped 1.8e14). At 0.9 x it does not, over 20,000 steps: undamped at most 1 / (1 - 0.81) of
    E0, the linear bound (measured 1.28); overdamped never up by more than round-off, 1e-12 of E0
    (measured 6e-14; the free pair's rigid motion and undamped bending keep 0.58 of E0).
    Measured around the limit, undamped: 2.5e32 x E0 after 50 steps at 1.02 x, polynomial growth
    (x 600 after 300 steps) at 1.0 x, bounded at 0.98 x."""
    pair = bonded_pair()
    mat = gel_material(eta_n=eta, eta_s=eta)
    st = stability(pair, mat, walls=False)
    mass = mat.density * math.pi * 0.25
    assert st.lambda_k == pytest.approx(6 * mat.ks / mass, rel=1e-12)
    assert st.lambda_c == pytest.approx(6 * eta * mat.ks / mass, rel=1e-12, abs=1e-300)
    v, w = vibration(pair, speed=1.0)
    for factor in (1.1, 0.9):
        dt = factor * st.limit()
        a, g = st.lambda_k * dt * dt, st.lambda_c * dt
        growth = np.abs(np.roots([1.0, a + g - 2.0, 1.0 - g])).max() ** 2     # of the energy, per step
        steps = int(np.ceil(np.log(1e12) / np.log(growth))) if factor > 1 else 20_000
        every = 1 if factor > 1 else 10
        energy = run_cluster(tmp_path / f"x{factor}", pair, mat, dt, steps, every, v, w)["v_energy"]
        if factor > 1:
            assert energy[-1] > 1e3 * energy[0], f"{factor} x the limit: no growth"
            continue
        assert np.isfinite(energy).all()
        if eta == 0:
            assert energy.max() < energy[0] / (1 - 0.81)
        else:
            assert np.diff(energy).max() < 1e-12 * energy[0]


# -- 4. radius ratio 1:5 ----------------------------------------------------------------------------

def one_to_five_cluster():
    """A disc of radius 2.5 mm in two rings of 0.5 mm discs (18 touching it, 24 outside), bonded where the
    gap is below 5 % of the contact distance, as the random packings are: 43 discs, 78 bonds, radius
    ratio 5 (the random packing stops at 2)."""
    def ring(count, distance):
        angle = 2 * np.pi * np.arange(count) / count
        return np.column_stack([distance * np.cos(angle), distance * np.sin(angle), np.zeros(count)])
    positions = np.vstack([np.zeros((1, 3)), ring(18, 3.0), ring(24, 4.0)])
    radii = np.concatenate([[2.5], np.full(42, 0.5)])
    return Sample(positions, radii, touching_pairs(positions, radii, tolerance=0.05), dim=2)


def test_radius_ratio_five_takes_its_step_from_the_smallest_particles(tmp_path):
    """The bound takes every particle's own mass, so the step is set by the small discs: the
    cluster's limit is below that of a pair of small discs (a subsystem: adding springs only raises
    the top eigenvalue; measured 0.59 of it) and 8.5 x below that of a pair of large ones. At 0.5 x
    the cluster's limit, undamped, 20,000 steps keep every bond and the energy bounds of
    test_undamped_bonds_conserve_energy (measured: E within 0.032, shadow within 8e-6 of E0); at the
    automatic step of the large discs alone (4.3 x the limit) it blows up (x 8e27 in 5 steps)."""
    cluster = one_to_five_cluster()
    assert (cluster.n_particles, cluster.n_bonds) == (43, 78)
    mat = gel_material(eta_n=0.0, eta_s=0.0)
    limit = stability(cluster, mat, walls=False).limit()
    small, large = (stability(bonded_pair(r), mat, walls=False).limit() for r in (0.5, 2.5))
    assert limit <= small and large > 5 * limit
    v, w = vibration(cluster, speed=1.0)
    table = run_cluster(tmp_path / "own", cluster, mat, SAFETY * limit, 20_000, 100, v, w)
    energy, shadow = table["v_energy"], table["v_shadow"]
    assert np.isfinite(energy).all() and table["f_GEL_BONDS[5]"][-1] == cluster.n_bonds
    x = SAFETY**2
    assert np.abs(energy - energy[0]).max() < x / (1 - x) * energy[0]
    assert np.abs(shadow - shadow[0]).max() < 2e-4 * energy[0]
    energy = run_cluster(tmp_path / "large", cluster, mat, SAFETY * large, 5, 1, v, w)["v_energy"]
    assert energy[-1] > 1e3 * energy[0]


# -- 5. most bonds break in one step -----------------------------------------------------------------

def test_most_bonds_breaking_in_one_step(tmp_path):
    """A vibrating 8 x 8 hexagonal block of the paper's gel with contacts (``pair_style granular``,
    one spring per pair: every broken bond becomes a contact), 200 steps at the automatic step, then
    both strengths lowered to 1 uN (the least a material takes): in the next step 137 of its 161
    bonds break (98 in tension, 39 in shear, by the Mohr-Coulomb rule; compressed bonds with little
    shear hold), one more over the following 2000 steps. Checked: no atom lost and nothing non-finite; more than half the bonds
    broken in that one step, every one counted as tension or shear; from the break on the energy
    (kinetic + bond + contact elastic) less what the contacts supplied (onset, arm work) never
    rises (a broken bond's energy leaves as released; measured: never above its value at the
    break), and the budget's closure stays within the start-up bound of the dashpot tally
    (lambda_c dt / 2 of E0, test_overdamped_bonds_decay_monotonically_at_the_automatic_step;
    measured 0.145, moved by 8e-6 of E0 across the break). The contacts are undamped: with
    damping, LAMMPS's Coulomb cap loads their tangential springs against the dashpot at the first
    touch of a fast-sliding pair (negative sliding dissipation, docs/contact.md), and the elastic
    energy then grows from nothing by 60 x E0, which is the contact law's and not the break's."""
    sample = hexagonal(8, 8)
    mat = material("high", n_bond=1e12, s_bond=1e12, contact_damping_time=0.0)
    weak = material("high", n_bond=1e-6, s_bond=1e-6, contact_damping_time=0.0)
    st = stability(sample, mat, walls=False)
    dt = SAFETY * st.limit()
    law = mat.contact["args"]
    pair = f"pair_style granular\npair_coeff * * {law}\nfix contact_energy all gel/contact/energy pair {law}\n"
    terms = {k: f"f_contact_energy[{k}]" for k in (1, 3, 8, 15)}   # elastic, dissipated, arm work, onset
    columns = f"atoms f_GEL_BONDS[3] f_GEL_BONDS[4] {' '.join(terms.values())}"
    v, w = vibration(sample, speed=1.0)
    table = run_cluster(tmp_path, sample, mat, dt, 2000, 1, v, w, pair=pair, columns=columns,
                        before=f"run 200\nbond_coeff {weak.bond_coeff(1)}\n")
    assert (table["atoms"] == sample.n_particles).all()
    assert all(np.isfinite(column).all() for column in table.values())
    step, intact = table["step"], table["f_GEL_BONDS[5]"]
    before, after = intact[step == 200][-1], intact[step == 201][0]
    assert before == sample.n_bonds and after < sample.n_bonds / 2, f"{sample.n_bonds - after:g} broke in the step"
    assert table["f_GEL_BONDS[3]"][-1] + table["f_GEL_BONDS[4]"][-1] + intact[-1] == sample.n_bonds
    energy = table["v_energy"] + table[terms[1]]
    supplied = table[terms[8]] + table[terms[15]]
    dissipated = table["f_GEL_BONDS[1]"] + table["f_GEL_BONDS[2]"] + table[terms[3]]
    broken = np.nonzero(step == 201)[0][0]
    net = energy - supplied
    assert net[broken:].max() <= net[broken] + 1e-12 * energy[0], "the energy grew after the break"
    closure = energy + dissipated - supplied - energy[0]
    assert np.abs(closure).max() < st.lambda_c * dt / 2 * energy[0]


# -- 6. strain 0.8 with large rotations ---------------------------------------------------------------

def rotation(axis, angle):
    """Rotation matrix by ``angle`` about ``axis`` (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    cross = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * cross + (1 - math.cos(angle)) * cross @ cross


def stretch_and_turn(dim, rate, spin):
    """``fix move variable`` of every atom: x = R(spin t) diag(1 + rate t, 1, 1) X about the origin
    (a uniaxial stretch along x, turned about z), and its exact velocity; spins stay as set."""
    z = "v_zero" if dim == 3 else "NULL"          # 2D: LAMMPS keeps z itself
    e, t = f"(1+{rate!r}*time)", f"({spin!r}*time)"
    X, Y = "f_store[1]", "f_store[2]"
    return (f"fix store all store/state 0 x y\nvariable zero atom 0.0\n"
            f"variable dx atom cos{t}*{e}*{X}-sin{t}*{Y}-{X}\n"
            f"variable dy atom sin{t}*{e}*{X}+cos{t}*{Y}-{Y}\n"
            f"variable vx atom {rate!r}*cos{t}*{X}-{spin!r}*(sin{t}*{e}*{X}+cos{t}*{Y})\n"
            f"variable vy atom {rate!r}*sin{t}*{X}+{spin!r}*(cos{t}*{e}*{X}-sin{t}*{Y})\n"
            f"fix pull all move variable v_dx v_dy {z} v_vx v_vy {z}\n")


def prescribed(directory, sample, coeffs, dt, motion, steps):
    """Run ``sample`` under a prescribed ``motion`` (no integrator) and write its final state."""
    data = sample.write_lammps_data(directory / "sample.data", density=1e-6)
    return run_lmp(directory, header(data, sample.dim, density=1e-6) + gel(coeffs)
                   + "pair_style zero 1.0\npair_coeff * *\nneighbor 0.1 nsq\n" + f"timestep {dt!r}\n" + motion
                   + "thermo_style custom step ebond\nthermo_modify norm no format float %.17g\n"
                   + f"run {steps}\n" + write_state(directory / "final.dump"))


def test_a_chain_stretched_to_08_while_turning_carries_what_its_bonds_carry(tmp_path):
    """A chain of 10 touching 1 mm discs stretched uniformly to strain 0.8 while it turns rigidly
    by 90 degrees, in 10,000 steps, each disc spinning with the chain (the paper's gel, unbreakable).
    Every bond's relative velocity is then a pure elongation rate, so every bond must carry
    F_n = K_n 0.8 d, no shear force and no moment, and the end discs (the clamps) feel
    K_n d (0.8 + eta strain rate) along the turned chain, the interior discs nothing. 1e-9 of F_n
    (prescribed motion: round-off; measured 8e-14). A stored force that did not turn with the bond,
    or lever arms that did not follow the stretch, would give a shear force of order F_n."""
    n, steps, dt = 10, 10_000, 1e-4
    chain = Sample(np.column_stack([np.arange(n), np.zeros(n), np.zeros(n)]).astype(float), np.full(n, 0.5),
                   np.column_stack([np.arange(n - 1), np.arange(1, n)]), dim=2)
    mat = material("high", n_bond=1e12, s_bond=1e12)
    duration = steps * dt
    rate, spin = 0.8 / duration, (math.pi / 2) / duration
    motion = stretch_and_turn(2, rate, spin) + f"set group all omega 0 0 {spin!r}\n"
    log = prescribed(tmp_path, chain, mat.bond_coeff(1).split(None, 1)[1], dt, motion, steps)
    fn = mat.kn * 0.8
    assert thermo_table(log, "E_bond")[-1] == pytest.approx((n - 1) * fn**2 / (2 * mat.kn), rel=1e-9)
    state = read_state(tmp_path / "final.dump")
    force = np.column_stack([state["fx"], state["fy"]])
    assert np.column_stack([state["x"], state["y"]]) == pytest.approx(
        np.column_stack([np.zeros(n), 1.8 * np.arange(n)]), abs=1e-9)
    clamp = mat.kn * (0.8 + mat.eta_n * rate)
    assert force[0] == pytest.approx([0.0, clamp], abs=1e-9 * fn)      # pulled towards the chain: +y
    assert force[-1] == pytest.approx([0.0, -clamp], abs=1e-9 * fn)
    assert np.abs(force[1:-1]).max() < 1e-9 * fn
    torque = np.column_stack([state["tqx"], state["tqy"], state["tqz"]])
    assert np.abs(torque).max() < 1e-9 * fn * 0.5


@pytest.mark.parametrize("sample, axis", [(hexagonal(8, 4), (0, 0, 1)), (face_centred_cubic(3, 2, 2), (1, 2, 3))],
                         ids=["2d", "3d"])
def test_a_sample_stretched_to_08_turned_rigidly_keeps_its_energy_and_turns_its_forces(tmp_path, sample, axis):
    """A block stretched uniaxially (affinely) to strain 0.8 in 10,000 steps (K_s = K_n / 2, no
    dashpots, unbreakable): its bonds turn by up to 16 degrees and carry normal and shear forces.
    Then turned rigidly by 90 degrees in 1000 steps (``fix move rotate``: exact rigid positions,
    velocities and spins), about z (2D) or an oblique axis (3D). The bond energy must not change
    (magnitudes are kept by the projection of step 2: 1e-12; measured: the same to the last digit) and every force
    and torque must turn with the sample. In 2D the projection turns the stored vectors exactly
    (1e-12 of the largest; measured 1e-15); in 3D it follows the turning of each bond to first
    order, an error of order the angle times the turn per step, theta omega dt = 2.5e-3 (measured
    1.1e-4 on forces, 7e-4 on torques; a quarter of that at 4 x the steps)."""
    steps, turn, dt = 10_000, 1000, 1e-4
    centre = np.array([3.5, 1.3, 1.4 if sample.dim == 3 else 0.0])
    motion = stretch_and_turn(sample.dim, 0.8 / (steps * dt), 0.0)
    c, a = (" ".join(repr(float(x)) for x in v) for v in (centre, axis))
    motion += (f"thermo {steps}\nrun {steps}\n" + write_state(tmp_path / "stretched.dump")
               + f"unfix pull\nfix turn all move rotate {c} {a} {4 * turn * dt!r}\n")
    log = prescribed(tmp_path, sample, "9000 4500 1e12 1e12 0 0 30 1.0", dt, motion, turn)
    energy = thermo_table(log, "E_bond")
    assert energy[-1] == pytest.approx(energy[1], rel=1e-12) and energy[1] > 0
    before, after = read_state(tmp_path / "stretched.dump"), read_state(tmp_path / "final.dump")
    turned = rotation(axis, math.pi / 2)
    tolerance = 1e-12 if sample.dim == 2 else (math.pi / 2) ** 2 / turn
    for names in (("x", "y", "z"), ("fx", "fy", "fz"), ("tqx", "tqy", "tqz")):
        old, new = (np.column_stack([state[k] for k in names]) for state in (before, after))
        if names[0] == "x":
            assert new == pytest.approx(centre + (old - centre) @ turned.T, abs=1e-9)
        else:
            assert np.abs(new - old @ turned.T).max() < tolerance * np.abs(old).max(), names
