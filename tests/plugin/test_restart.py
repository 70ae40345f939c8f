"""History, totals and break events survive write_restart / read_restart.

Atom 2 is carried on a generic circle (fix move rotate about an off-centre,
tilted axis) around the held atom 1, so F_n, M and F_s all grow and turn;
the bond breaks in tension near step 65 (n_bond = 9). A run restarted at
step 40 (restart file written between runs, or during a run) must continue
exactly like the uninterrupted one: same forces and torques, bond energy,
GEL_BONDS totals, break step and event list. The comparison is exact to
1e-12 relative: restart files store doubles bit for bit, and the set-up
evaluation of a run does not change the stored state.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import Pair, coeff_line

import lmpgel.lammps

COEFFS = coeff_line(kn=100, ks=50, nbond=9.0, sbond=1e9, etan=0.02, etas=0.03, phi=20, lam=0.7)
MOTION = ["fix hold one move linear 0 0 0", "fix rot two move rotate 0.4 0.3 0.1 0.3 0.2 1 10.0"]
TOTAL_STEPS = 80


def snapshot(p: Pair) -> dict[str, np.ndarray]:
    return {
        "f1": p.atom("f", 1), "f2": p.atom("f", 2),
        "t1": p.atom("torque", 1), "t2": p.atom("torque", 2),
        "ebond": np.array([p.ebond()]),
        "gel": np.array([p.gel(k) for k in range(1, 6)]),
        "events": p.events(),
    }


def continued(path) -> Pair:
    lmp = lmpgel.lammps.start()
    p = Pair(lmp, 0.01, 0.5, 1.0)
    p.cmd(f"read_restart {path}", *MOTION,
          "compute bl all bond/local dist force engpot b1 b2 b3",
          "thermo_style custom step ebond", "thermo_modify norm no", "thermo 1000000")
    return p


@pytest.mark.parametrize("when", ["between runs", "during run"])
def test_restart_continues_as_if_uninterrupted(pair_factory, tmp_path, when):
    straight = pair_factory(COEFFS)
    straight.cmd(*MOTION)
    straight.run(TOTAL_STEPS)
    expected = snapshot(straight)
    assert expected["gel"][2] == 1.0 and expected["events"][0, 0] > 40  # broke after the restart

    first = pair_factory(COEFFS)
    first.cmd(*MOTION)
    if when == "between runs":
        first.run(40)
        first.cmd(f"write_restart {tmp_path / 'gel.restart'}")
        path = tmp_path / "gel.restart"
    else:
        first.cmd(f"restart 40 {tmp_path / 'gel.*.restart'}")
        first.run(50)
        path = tmp_path / "gel.40.restart"

    second = continued(path)
    try:
        assert second.step == 40
        second.run(TOTAL_STEPS - 40)
        got = snapshot(second)
    finally:
        second.close()
    for key, value in expected.items():
        assert got[key] == pytest.approx(value, rel=1e-12, abs=1e-14), key
