"""The kernel's contact and wall law against LAMMPS itself.

Small frictional granular assemblies (2D discs and 3D spheres, random
sizes, velocities and spins, confined by flat walls) are run for 1000
steps in LAMMPS (``pair_style granular`` + ``fix wall/gran granular`` +
``fix nve/sphere``, no bonds) and in the kernel from the same state, and
compared by atom ID every 100 steps.

Tolerance: 1e-10 relative to the largest magnitude of each quantity. The
two codes evaluate the same formulas in the same order, but LAMMPS sums
the per-atom forces in neighbour-list order and we do not, so the results
differ by a few units of 2^-53 per step; through the contacts these grow
to ~1e-13 after 1000 steps (measured). Any real difference in the law
(half-step normal, lever arm r - delta/2, damping inside the Coulomb cap,
history rotation) shows up at 1e-6 or more, so 1e-10 separates the two
with three orders of margin either way.
"""

import numpy as np
import pytest

from lmpgel import reference as ref
from lmpgel.lammps import start
import lammps_io  # tests/lammps_io.py (tests/conftest.py)

RTOL = 1e-10
R0 = 1.0e-3


def assembly(dim, n_side, v_scale, w_scale, spacing=1.9, seed=1):
    """Jittered grid of polydisperse particles, overlapping a little, with
    random velocities and spins and shuffled atom IDs."""
    rng = np.random.default_rng(seed)
    grid = np.stack(np.meshgrid(*[np.arange(n_side)] * dim, indexing="ij"), -1).reshape(-1, dim)
    x = np.zeros((len(grid), 3))
    x[:, :dim] = (grid * spacing + rng.uniform(-0.1, 0.1, grid.shape)) * R0
    n = len(x)
    radius = R0 * rng.uniform(0.9, 1.1, n)
    v = rng.normal(scale=v_scale, size=(n, 3))
    w = rng.normal(scale=w_scale, size=(n, 3))
    if dim == 2:
        v[:, 2] = 0.0
        w[:, :2] = 0.0
    ids = rng.permutation(n) + 1
    return x, radius, v, w, ids


def box_walls(x, law, dim, gap=0.8 * R0):
    """Walls on both sides of every direction (x, y; and z in 3D)."""
    axes = "xyz"[:dim]
    return [ref.FlatWall(a, float(x[:, k].min() - gap), float(x[:, k].max() + gap), law, f"wall{k}")
            for k, a in enumerate(axes)]


def compare(tmp_path, system, nsteps=1000, every=100):
    """Run LAMMPS and the kernel from the same state; return the worst
    relative differences per quantity and some activity counts."""
    frames = lammps_io.run_lammps(system, tmp_path, nsteps, every, start)["frames"]

    worst = {k: 0.0 for k in ("x", "v", "omega", "f", "torque", "wall")}
    activity = {"contacts": 0, "sliding": 0, "wall_touching": 0, "wall_sliding": 0}
    def check(sy):
        activity["contacts"] += sy.n_contacts
        activity["sliding"] += sy.n_sliding
        for w in sy.walls:
            activity["wall_touching"] += w.n_touching
            activity["wall_sliding"] += w.n_sliding
        if sy.step not in frames:
            return
        L = frames[sy.step]
        for name, error in lammps_io.relative_differences(sy, L).items():
            worst[name] = max(worst[name], error)
        for k, w in enumerate(sy.walls):
            theirs = -L[:, 16 + 3 * k:19 + 3 * k].sum(axis=0)     # minus force on particles
            scale = np.abs(theirs).max()
            if scale > 0:
                worst["wall"] = max(worst["wall"],
                                    np.abs(sy.wall_force[w.name] - theirs).max() / scale)
            else:
                assert np.all(sy.wall_force[w.name] == 0.0)

    system.run(nsteps, every=1, callback=check)
    return worst, activity


@pytest.mark.parametrize("dim, n_side, v_scale, w_scale", [(2, 6, 0.02, 20.0), (3, 4, 0.3, 300.0)])
def test_granular_assembly_matches_lammps(tmp_path, dim, n_side, v_scale, w_scale):
    """Frictional contacts + walls, 1000 steps: positions, velocities,
    angular velocities, forces, torques and wall forces agree to RTOL."""
    x, radius, v, w, ids = assembly(dim, n_side, v_scale, w_scale)
    law = ref.GranularContact(k_n=1e3, damping_n=2e-3, k_t=8e2, x_gammat=0.5, mu=0.4)
    m = ref.sphere_mass(radius, 1e3, dim)
    dt = 0.02 * np.sqrt(m.min() / law.k_n)
    s = ref.from_arrays(x, radius, v=v, omega=w, density=1e3, ids=ids, dt=dt, dim=dim,
                        contact=law, walls=box_walls(x, law, dim))
    worst, activity = compare(tmp_path, s)
    # the scene exercised what it should: contacts, sliding at the Coulomb cap, walls
    assert activity["contacts"] > 1000 and activity["sliding"] > 100
    assert activity["wall_touching"] > 100 and activity["wall_sliding"] > 10
    for name, err in worst.items():
        assert err < RTOL, f"{name}: relative difference {err:.2e}"


def test_wall_law_alone_matches_lammps(tmp_path):
    """Spinning spheres thrown onto a floor and a side wall with no
    particle-particle contacts (``pair_style zero``): the wall law of
    ``fix wall/gran`` (infinite radius and mass, per-particle history,
    lever arm r) and the force on the wall agree to RTOL."""
    rng = np.random.default_rng(3)
    n = 12
    x = np.column_stack((rng.uniform(0, 30, n), rng.uniform(0, 30, n), rng.uniform(0.5, 1.5, n))) * R0
    x[:, :2] = (np.arange(n)[:, None] * 3.0 + 0.3 * rng.uniform(size=(n, 2))) * R0
    radius = R0 * rng.uniform(0.8, 1.2, n)
    v = np.column_stack((rng.normal(scale=0.3, size=n), rng.normal(scale=0.3, size=n),
                         -rng.uniform(0.05, 0.5, n)))
    w = rng.normal(scale=500.0, size=(n, 3))
    law = ref.GranularContact(k_n=2e3, damping_n=1e-3, k_t=1e3, x_gammat=0.3, mu=0.3)
    walls = [ref.FlatWall("z", 0.0, None, law, "floor"),
             ref.FlatWall("x", float(x[:, 0].min() - 0.5 * R0), None, law, "side")]
    m = ref.sphere_mass(radius, 1e3, 3)
    dt = 0.02 * np.sqrt(m.min() / law.k_n)
    s = ref.from_arrays(x, radius, v=v, omega=w, density=1e3, dt=dt, dim=3, walls=walls)
    worst, activity = compare(tmp_path, s)
    assert activity["wall_touching"] > 1000 and activity["wall_sliding"] > 100
    for name, err in worst.items():
        assert err < RTOL, f"{name}: relative difference {err:.2e}"


def test_prescribed_velocity_group_matches_lammps(tmp_path):
    """A row of spinning particles driven by ``fix move linear`` into a 2D
    assembly: the driven particles follow x0 + v t exactly, keep their spin
    (fix move linear does not touch omega), and the reaction force on them
    (sum of the forces on the group) agrees with LAMMPS to RTOL."""
    x, radius, v, w, ids = assembly(2, 6, 0.01, 10.0)
    law = ref.GranularContact(k_n=1e3, damping_n=2e-3, k_t=8e2, x_gammat=0.5, mu=0.4)
    bottom = np.flatnonzero(x[:, 1] < 0.5 * R0)
    drive = (0.0, 0.05, 0.0)
    v[bottom] = drive
    m = ref.sphere_mass(radius, 1e3, 2)
    dt = 0.02 * np.sqrt(m.min() / law.k_n)
    s = ref.from_arrays(x, radius, v=v, omega=w, density=1e3, ids=ids, dt=dt, dim=2,
                        contact=law, moving=[ref.MovingGroup(bottom, drive, "punch")])
    w0 = s.omega[bottom].copy()
    x0 = s.x[bottom].copy()
    forces = {}
    frames = lammps_io.run_lammps(s, tmp_path, 1000, 100, start)["frames"]
    in_group = np.isin(np.sort(s.ids), s.ids[bottom])

    def check(sy):
        if sy.step in frames:
            forces[sy.step] = (sy.group_force["punch"].copy(),
                               frames[sy.step][in_group, 10:13].sum(axis=0),
                               frames[sy.step][in_group, 7:10])
    s.run(1000, callback=check)
    np.testing.assert_allclose(s.x[bottom], x0 + np.array(drive) * 1000 * dt, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(s.omega[bottom], w0)
    peak = max(np.abs(theirs).max() for _, theirs, _ in forces.values())
    assert peak > 0
    for ours, theirs, omega_l in forces.values():
        assert np.abs(ours - theirs).max() < RTOL * peak
        np.testing.assert_array_equal(np.sort(omega_l[:, 2]), np.sort(w0[:, 2]))
