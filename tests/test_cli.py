"""The command line: a finished run from a tiny scene; clear errors and no run folder for bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from lmpgel.cli import main, split_settings
from lmpgel.parameters import ParameterError

TINY = ["--resolution", "6", "--set", "step_budget=2000", "--set", "output_interval=0.5",
        "--set", "restart_interval=0"]


def test_run_writes_a_finished_folder_and_reports(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "tensile", "--material", "low", "--out", str(out), "--quiet",
                 "--set", "kn=5000", "--set", "speed=3.0", *TINY]) == 0
    printed = capsys.readouterr().out
    assert "stopped" in printed and "particles" in printed and "quasi-static check" in printed
    record = json.loads((out / "parameters.json").read_text())
    assert record["material"]["kn"]["value"] == 5000.0 and record["material"]["name"] == "low"
    assert record["parameters"]["speed"]["value"] == 3.0
    assert json.loads((out / "results.json").read_text())["reason"] in ("fracture", "stroke")
    # the same folder again: refused, untouched; --force overwrites
    assert main(["run", "tensile", "--out", str(out), "--quiet", *TINY]) == 2
    assert "exists" in capsys.readouterr().err
    assert main(["run", "tensile", "--out", str(out), "--quiet", "--force", *TINY]) == 0


@pytest.mark.parametrize("arguments, message", [
    (["--set", "punch_width=70"], "punch_width = 70 mm is not narrower than the sample"),
    (["--resolution", "50"], "do not fit"),
    (["--set", "speed=-1"], "speed = '-1' mm/s: out of range"),
    (["--set", "no_such_key=1"], "unknown parameter"),
    (["--set", "kn"], "expected key=value"),
    (["--material", "nowhere.toml"], "does not exist"),
    (["--set", "n_bond=0"], "n_bond"),
    (["--set", "timestep=1.0"], "above the stability limit"),
])
def test_bad_input_is_refused_and_leaves_no_folder(tmp_path, capsys, arguments, message):
    out = tmp_path / "run"
    assert main(["run", "puncture", "--out", str(out), "--quiet", *arguments]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()
    assert list(tmp_path.iterdir()) == [], "no staging folder left behind either"


def test_timestep_refusal_names_the_limit(tmp_path, capsys):
    main(["run", "--out", str(tmp_path / "r"), "--resolution", "6", "--set", "mass_scale=1", "--set", "timestep=1e-6"])
    err = capsys.readouterr().err
    assert "stability limit" in err and " s " in err


def test_settings_are_split_between_scene_and_material():
    scene_values, material_values = split_settings("puncture", ["punch_width=8", "ks=100", "lambda=0.5"])
    assert scene_values == {"punch_width": "8"} and material_values == {"ks": "100", "lambda": "0.5"}
    with pytest.raises(ParameterError, match="clamp_length"):
        split_settings("puncture", ["clamp_length=3"])          # a tensile parameter


def test_parameters_lists_every_key_with_units(capsys):
    assert main(["parameters", "tensile"]) == 0
    text = capsys.readouterr().out
    for key in ("clamp_length", "speed", "mm/s", "kn", "mN/mm", "friction_angle"):
        assert key in text


def test_console_entry_runs_as_a_module():
    done = subprocess.run([sys.executable, "-m", "lmpgel.cli", "--help"], capture_output=True, text=True)
    assert done.returncode == 0 and "resume" in done.stdout
