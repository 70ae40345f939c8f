"""Restart of a many-body run: N steps, write_restart, fresh LAMMPS, read_restart, N steps.

The two-particle restart test (tests/plugin/test_restart.py) drives the
atoms with prescribed motion. Here a bonded 2D cluster moves freely under
bonds and frictional contacts, and the restart file is written by 2 MPI
ranks and read by a serial run, against 2N uninterrupted serial steps.

Every LAMMPS `run` starts with a set-up force evaluation. It does not
advance the bond or contact history, so with no velocity-dependent forces
the continued run is the uninterrupted one (to 1e-10 of the diameter: the
rank count and the neighbour-list rebuild at set-up only change the
order of force sums). Dashpots and contact damping are evaluated in set-up
with the full-step velocities v(t) where the uninterrupted run used
v(t - dt/2) (LAMMPS's pair_style granular does the same), so with damping
the runs differ by one step's damping force difference, eta K a dt / 2:
the test bounds that case at 1e-6 of the diameter.
"""

from __future__ import annotations

import numpy as np
import pytest

from lmpgel.samples import hexagonal
from lammps_scripts import header, integrate, write_state, run_lmp, read_state

STEPS = 400


def cluster_script(data, eta, contact_damping):
    return (
        header(data, 2)
        + "bond_style gel\n"
        + f"bond_coeff 1 1.0 0.7 1e9 1e9 {eta} {eta} 30 0.8\n"
        + f"pair_style granular\npair_coeff * * hooke 2.0 {contact_damping} tangential linear_history 1.5 0.5 0.4 damping velocity limit_damping\n"
        + integrate(2, 0.02)
    )


def continued_script(restart, eta, contact_damping):
    return (
        f"read_restart {restart}\ncomm_modify vel yes cutoff 3.0\n"
        + f"pair_style granular\npair_coeff * * hooke 2.0 {contact_damping} tangential linear_history 1.5 0.5 0.4 damping velocity limit_damping\n"
        + integrate(2, 0.02) + f"run {STEPS}\n" + write_state("final.dump")
    )


@pytest.mark.parametrize("eta, damping, tolerance", [(0.0, 0.0, 1e-10), (0.05, 0.05, 1e-6)],
                         ids=["undamped", "damped"])
def test_restart_continues(tmp_path, eta, damping, tolerance):
    sample = hexagonal(12, 12)
    rng = np.random.default_rng(11)
    v, w = 2e-2 * rng.standard_normal((sample.n_particles, 3)), 2e-2 * rng.standard_normal((sample.n_particles, 3))
    v[:, 2], w[:, :2] = 0.0, 0.0
    data = sample.write_lammps_data(tmp_path / "cluster.data", velocities=v, omegas=w)
    base = cluster_script(data, eta, damping)
    run_lmp(tmp_path / "straight", base + f"run {2 * STEPS}\n" + write_state("final.dump"))
    run_lmp(tmp_path / "first", base + f"run {STEPS}\nwrite_restart half.restart\n", nprocs=2)
    log = run_lmp(tmp_path / "second", continued_script(tmp_path / "first" / "half.restart", eta, damping))
    assert "Pair" in log
    straight, resumed = (read_state(tmp_path / d / "final.dump") for d in ("straight", "second"))
    assert np.abs(straight["x"] - sample.positions[:, 0]).max() > 1e-2, "the cluster must move"
    for column in ("x", "y", "vx", "vy", "omegaz"):
        np.testing.assert_allclose(resumed[column], straight[column], rtol=0, atol=tolerance, err_msg=column)
