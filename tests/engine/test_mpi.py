"""MPI: LAMMPS's own domain decomposition gives the serial answer.

Under ``mpiexec -n N`` a bond split between two ranks is computed by both,
in atom-ID order, so the physics is identical; what changes is the order in
which the forces on an atom are summed, which moves results by a few units
in the last place each step. Over the few hundred steps of an intact,
damped lattice these differences stay far below 1e-9 (relative to the
particle diameter, 1): that is the tolerance. Fracture is a bifurcation, so
after it only integral outcomes are compared: the final intact-bond count
and the break counts of a notched strip pulled apart.
"""

from __future__ import annotations

import numpy as np
import pytest

from lmpgel.samples import hexagonal, face_centred_cubic
from lammps_scripts import header, gel, integrate, thermo, write_state, run_lmp, read_state, thermo_last

RANKS = [2, 4]
TRAJECTORY_TOLERANCE = 1e-9


def random_motion(n, dim, seed=7, speed=1e-3):
    rng = np.random.default_rng(seed)
    v = speed * rng.standard_normal((n, 3))
    w = speed * rng.standard_normal((n, 3))
    if dim == 2:
        v[:, 2] = 0.0
        w[:, :2] = 0.0
    return v, w


@pytest.fixture(scope="module", params=[2, 3], ids=["2d", "3d"])
def cluster_runs(request, tmp_path_factory):
    """One intact, vibrating cluster run serially and on 2 and 4 ranks."""
    dim = request.param
    sample = hexagonal(16, 16) if dim == 2 else face_centred_cubic(4, 4, 4)
    v, w = random_motion(sample.n_particles, dim)
    root = tmp_path_factory.mktemp(f"cluster{dim}d")
    data = sample.write_lammps_data(root / "cluster.data", velocities=v, omegas=w)
    script = (header(data, dim) + gel("1.0 0.7 1e9 1e9 0.05 0.05 30 0.8")
              + "pair_style zero 1.0\npair_coeff * *\n" + integrate(dim, 0.02)
              + thermo(100, "step ke ebond f_GEL_BONDS[5]") + "run 500\n"
              + write_state("final.dump"))
    states = {}
    for nprocs in [1] + RANKS:
        run_lmp(root / f"np{nprocs}", script, nprocs)
        states[nprocs] = read_state(root / f"np{nprocs}" / "final.dump")
    return states


@pytest.mark.parametrize("nprocs", RANKS)
def test_trajectory_matches_serial(cluster_runs, nprocs):
    serial, parallel = cluster_runs[1], cluster_runs[nprocs]
    assert np.array_equal(serial["id"], parallel["id"])
    moved = np.abs(serial["vx"]).max()
    assert moved > 1e-5, "the cluster must actually move for the comparison to mean anything"
    for column in ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz"):
        np.testing.assert_allclose(parallel[column], serial[column], rtol=0, atol=TRAJECTORY_TOLERANCE,
                                   err_msg=f"{column} differs on {nprocs} ranks")


def notched_strip_script(data, width):
    """Pull a notched 2D strip apart at constant speed until it has broken through."""
    return (
        header(data, 2) + gel("1.0 1.0 0.01 0.02 0.5 0.5 20 0.8")
        + "pair_style zero 1.0\npair_coeff * *\n"
        + "region left block INF 1.5 INF INF INF INF\n"
        + f"region right block {width - 1.5} INF INF INF INF INF\n"
        + "group left region left\ngroup right region right\ngroup free subtract all left right\n"
        + "fix pull_left left move linear -0.002 0 0\nfix pull_right right move linear 0.002 0 0\n"
        + integrate(2, 0.02, "free")
        + thermo(500, "step ebond f_GEL_BONDS[3] f_GEL_BONDS[4] f_GEL_BONDS[5]")
        + "run 4000\n"
    )


def test_rupture_outcome_matches_serial(tmp_path):
    sample = hexagonal(30, 10)
    # a notch: remove the bonds crossing x = 14.75 in the lowest three rows
    x, y = sample.positions[:, 0], sample.positions[:, 1]
    i, j = sample.bonds.T
    crossing = (np.minimum(x[i], x[j]) < 14.75) & (np.maximum(x[i], x[j]) > 14.75) & (np.maximum(y[i], y[j]) < 2.0)
    sample.bonds = sample.bonds[~crossing]
    data = sample.write_lammps_data(tmp_path / "strip.data")
    script = notched_strip_script(data, float(x.max()))
    outcome = {}
    for nprocs in [1] + RANKS:
        log = run_lmp(tmp_path / f"np{nprocs}", script, nprocs)
        outcome[nprocs] = tuple(int(thermo_last(log, f"f_GEL_BONDS[{k}]")) for k in (3, 4, 5))
    tension, shear, intact = outcome[1]
    assert tension + shear > 10, f"the strip must break: {outcome[1]}"
    assert intact + tension + shear == sample.n_bonds
    for nprocs in RANKS:
        assert outcome[nprocs] == outcome[1], f"{nprocs} ranks: {outcome[nprocs]} vs serial {outcome[1]}"
