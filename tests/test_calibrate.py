"""``lmpgel calibrate`` (lmpgel/calibrate.py): refinement by short tensile runs, refusals before any run."""

from __future__ import annotations

import json
import re

import pytest

from lmpgel import calibrate, cli
from lmpgel.materials import material
from lmpgel.parameters import ParameterError


def test_calibration_at_4mm_hits_the_targets_within_the_tolerance(tmp_path):
    """E = 40 kPa, fracture strain 0.5 at 4 mm (hexagonal 2D, 319 discs): the table alone gives the modulus
    (+0.02 %) but a fracture strain 6.4 % high there (docs/gels.md, convergence), so one correction round is
    needed; measured: 2 rounds, 4 runs, residuals below 0.1 %. Tolerance: the default 2 %."""
    out = tmp_path / "gel.toml"
    assert cli.main(["calibrate", "--modulus", "40kPa", "--fracture-strain", "50%", "--resolution", "4",
                     "--work", str(tmp_path / "work"), "--out", str(out)]) == 0
    fit = json.loads(out.with_suffix(".fit.json").read_text())
    assert fit["stopped_by"] == "tolerance" and fit["runs"] <= 8
    assert all(abs(r) <= 0.02 for r in fit["residuals"].values())
    assert fit["rounds"][0]["residuals"]["fracture_strain"] > 0.02           # the table alone is off at 4 mm
    gel = material(out)                                                       # a usable material file
    assert gel.is_measured and gel["youngs_modulus"] == pytest.approx(fit["inputs"]["youngs_modulus"])


@pytest.mark.parametrize("text, kind, value", [("40kPa", "pressure", 40.0), ("40 kPa", "pressure", 40.0),
                                               ("4e4Pa", "pressure", 40.0), ("0.04MPa", "pressure", 40.0),
                                               ("0.5", "strain", 0.5), ("50%", "strain", 0.5)])
def test_values_carry_units(text, kind, value):
    assert calibrate.quantity(text, "--x", kind) == pytest.approx(value)


@pytest.mark.parametrize("argv, words", [
    (["--modulus", "40", "--fracture-strain", "0.5"], "--modulus = '40': a number with a unit"),
    (["--modulus", "40kPa"], "one of --fracture-strain, --strength"),
    (["--modulus", "40kPa", "--fracture-strain", "0.5", "--strength", "20kPa"], "one of --fracture-strain"),
    (["--modulus", "40kPa", "--fracture-strain", "0.5", "--poisson", "0.45"], r"-0.0056 <= nu <= 0.274"),
    (["--modulus", "40kPa", "--fracture-strain", "5"], "beyond the measured table"),
    (["--modulus", "40kPa", "--fracture-strain", "0.5", "--curve", "x.csv"], "--curve: not available yet"),
])
def test_infeasible_or_incomplete_targets_are_refused_before_any_run(tmp_path, capsys, argv, words):
    assert cli.main(["calibrate", *argv, "--work", str(tmp_path / "w"), "--out", str(tmp_path / "g.toml")]) == 2
    assert re.search(words, capsys.readouterr().err)
    assert not (tmp_path / "w").exists() and not (tmp_path / "g.toml").exists()


def test_a_budget_below_one_round_is_refused():
    with pytest.raises(ParameterError, match="budget = 1"):
        calibrate.calibrate({"youngs_modulus": 40.0, "fracture_strain": 0.5}, budget=1)
