"""Peer check: the gel bond's central force is LAMMPS's own `bond_style harmonic`.

With K_s -> 0 (1e-9 K_n: the validation refuses 0), no dashpots, no
rotations and small strains, the gel bond is a central spring of stiffness
K_n, i.e. `bond_style harmonic` with K = K_n / 2 (LAMMPS's harmonic energy
is K (r - r0)^2) and r0 the initial length. Both styles see the same
prescribed motion (every disc moves at its own constant random velocity,
`fix move`), so they face identical configurations. The gel force is
incremental, sum of K_n v_n dt with n taken at the end of each step, which
differs from K_n (r - r0) by |dd_perp|^2 / (2 r) per step (dd_perp: the
relative displacement of the step across the bond). Summed over the steps
and the 6 bonds of a disc this bounds the force difference; the test
asserts the measured difference is within that bound (and that it is
small: below 1e-4 of the largest force).
"""

from __future__ import annotations

import numpy as np

from lmpgel.samples import hexagonal
from lammps_scripts import header, write_state, run_lmp, read_state

STEPS = 200
DT = 0.01


def prescribed_motion(style_lines: str, data) -> str:
    return (
        header(data, 2) + style_lines
        + "pair_style zero 1.0\npair_coeff * *\n"
        + "fix v0 all store/state 0 vx vy\n"
        + "variable vx atom f_v0[1]\nvariable vy atom f_v0[2]\n"
        + "fix move all move variable NULL NULL NULL v_vx v_vy NULL\n"
        + f"timestep {DT}\n"
        + "compute bonds all bond/local dist force\n"
        + f"run {STEPS}\n" + write_state("final.dump")
    )


def test_central_force_matches_harmonic(tmp_path):
    sample = hexagonal(8, 8)
    rng = np.random.default_rng(3)
    v = 5e-4 * rng.standard_normal((sample.n_particles, 3))
    v[:, 2] = 0.0
    data = sample.write_lammps_data(tmp_path / "cluster.data", velocities=v)
    gel = "bond_style gel\nbond_coeff 1 1.0 1e-9 1e9 1e9 0.0 0.0 30 0.01\n"
    harmonic = "bond_style harmonic\nbond_coeff 1 0.5 1.0\n"
    run_lmp(tmp_path / "gel", prescribed_motion(gel, data))
    run_lmp(tmp_path / "harmonic", prescribed_motion(harmonic, data))
    a, b = read_state(tmp_path / "gel" / "final.dump"), read_state(tmp_path / "harmonic" / "final.dump")
    np.testing.assert_array_equal(a["x"], b["x"])        # same prescribed configuration
    assert np.abs(b["fx"]).max() > 1e-4, "the harmonic bonds must be loaded"
    i, j = sample.bonds.T
    step = DT * np.linalg.norm(v[j] - v[i], axis=1).max()     # largest relative displacement per step
    bound = 6 * STEPS * step**2 / 2 * 1.0                      # K_n = 1, r ~ 1
    difference = max(np.abs(a[c] - b[c]).max() for c in ("fx", "fy"))
    assert difference <= bound
    assert difference <= 1e-4 * np.abs(b["fx"]).max()
