"""fix gel/mean: the mean of a variable over a run, without per-step energy tallies.

The scenes average the loader's power over each output chunk (one ``run N
pre no``) with it; fix ave/time 1 N N did the same but made LAMMPS tally
energies and virials at every step (docs/plugin.md, "Fix gel/mean").
"""

from __future__ import annotations

import pytest
from conftest import make_pair

LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR = 0, 0


@pytest.fixture
def oscillating():
    """A bonded pair set vibrating (atom 2 moving at 0.3 along the bond), integrated."""
    pair = make_pair("1 100.0 100.0 1e9 1e9 0.01 0.01 30.0 1.0", dim=3, dt=0.01)
    pair.cmd("velocity two set 0.3 0.1 0.0", "fix nve all nve/sphere",
             "variable p equal fcm(two,x)*vcm(two,x)+fcm(two,y)")
    yield pair
    pair.close()


def scalar(pair, fix_id: str) -> float:
    return pair.lmp.extract_fix(fix_id, LMP_STYLE_GLOBAL, LMP_TYPE_SCALAR)


def test_chunk_means_are_fix_ave_time_bit_for_bit(oscillating):
    """Runs of N steps starting at multiples of N (the scenes' run loop, pre no): after each run the mean
    equals fix ave/time 1 N N exactly (same samples, same summation order, same division)."""
    n = 7
    oscillating.cmd("fix mean all gel/mean v_p", f"fix ave all ave/time 1 {n} {n} v_p")
    means = []
    for k in range(6):
        oscillating.cmd(f"run {n} pre {'yes' if k in (0, 3) else 'no'} post no")
        means.append(scalar(oscillating, "mean"))
        assert means[-1] == scalar(oscillating, "ave"), k
    assert len(set(means)) == len(means)        # the variable changes: the means are not one value


@pytest.mark.parametrize("fix, tallied", [("gel/mean v_e", False), ("ave/time 1 5 5 v_e", True)])
def test_no_energy_tally_every_step(oscillating, fix, tallied):
    """The point of the fix: it does not ask for energies at steps without output, so a variable of the
    potential energy is refused between thermo steps; fix ave/time switches the tally on every step."""
    oscillating.cmd("variable e equal pe", f"fix mean all {fix}", "thermo 100")
    if tallied:
        oscillating.run(5)
    else:
        with pytest.raises(Exception, match="Energy was not tallied"):
            oscillating.run(5)


@pytest.mark.parametrize("args, message", [
    ("", "expected 1 argument"),
    ("v_p extra", "expected 1 argument"),
    ("p", "must be an equal-style variable v_name"),
])
def test_bad_arguments_refused(oscillating, args, message):
    with pytest.raises(Exception, match=message):
        oscillating.cmd(f"fix mean all gel/mean {args}")


@pytest.mark.parametrize("variable, message", [
    ("", "variable nosuch does not exist"),
    ("variable nosuch atom x", "variable nosuch is not equal-style"),
])
def test_bad_variable_refused_at_run(oscillating, variable, message):
    if variable:
        oscillating.cmd(variable)
    oscillating.cmd("fix mean all gel/mean v_nosuch")
    with pytest.raises(Exception, match=message):
        oscillating.run(1)
