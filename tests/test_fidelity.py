"""Fidelity presets and the expected error every run states (lmpgel/fidelity.py, docs/studies/fidelity.md)."""

from __future__ import annotations

import json

import pytest

import lmpgel
from lmpgel import fidelity
from lmpgel.cli import main
from lmpgel.report.html import expected_error_lines
from lmpgel.scenes import scene

GEL = {"youngs_modulus": 40.0, "fracture_strain": 0.2}
TINY = dict(resolution=6.0, output_interval=0.5, restart_interval=0.0, stroke=30.0, dump_interval=100.0)


@pytest.mark.parametrize("level", fidelity.LEVELS)
def test_a_preset_sets_the_budget_and_only_for_a_gel_by_properties_the_resolution(level):
    per_bond, measured = scene("puncture", "high", fidelity=level), scene("puncture", GEL, fidelity=level)
    assert per_bond.step_budget == measured.step_budget == fidelity.STEP_BUDGETS[level]
    assert per_bond.resolution == 2.0, "a per-bond gel is another gel at another resolution: left alone"
    assert measured.resolution == fidelity.RESOLUTIONS[2][level]
    assert scene("puncture", "high", fidelity=level, dim=3).resolution == 6.0


def test_an_explicit_budget_or_resolution_wins_over_the_preset():
    built = scene("puncture", GEL, fidelity="fine", resolution=3.0, step_budget=1234)
    assert (built.resolution, built.step_budget) == (3.0, 1234)
    assert built.parameters()["step_budget"]["value"] == 1234


def test_an_unknown_preset_is_refused_naming_the_choices():
    with pytest.raises(ValueError, match="fidelity.*draft"):
        scene("puncture", "high", fidelity="ultra")


def study(resolution=2.0, budgets=(1000, 2000, 8000), **measured_on):
    """A study of two series as workflows/fidelity_study.py writes it, with known numbers, of the default puncture
    but for ``measured_on``."""
    def point(value, k):
        return {"value": value, "hold_tolerance": 0.0,
                "error": {"peak_force": round(-0.01 * k, 6), "fracture_distance": round(0.02 * k, 6)},
                "worst": {"peak_force": round(0.03 * k, 6), "fracture_distance": round(0.04 * k, 6)},
                "spread": {"peak_force": round(0.05 * k, 6), "fracture_distance": None}}
    case = {"scene": "puncture", "dim": 2, "packing": "random", "seeds": [1, 2, 3],
            "parameters": fidelity.study_parameters(scene("puncture", "high", **measured_on))}
    return {"command": "python workflows/fidelity_study.py --write-data", "measured": "2026-12-16", "series": [
        {**case, "gel": "high", "measured_with": "high", "knob": "step_budget", "fixed": {"resolution": resolution},
         "reference": float(budgets[-1]), "points": [point(float(b), k + 1) for k, b in enumerate(budgets)]},
        {**case, "gel": "measured", "measured_with": GEL, "knob": "resolution", "fixed": {"step_budget": 150000},
         "reference": 2.0, "points": [point(6.0, 7), point(2.0, 8)]}]}


def test_the_expected_error_is_the_study_s_point_or_says_not_measured():
    data = study()
    e = fidelity.expected_error(scene("puncture", "high", step_budget=2000), data)
    # time step: the worst seed at this budget (point 2); packing: the spread over the seeds there
    assert e["peak_force"] == {"time step": 0.06, "packing": 0.1}
    assert e["fracture_distance"] == {"time step": 0.08, "packing": "not measured"}
    assert e["measured_with"]["time step"] == {"gel": "high", "seeds": [1, 2, 3], "resolution": 2.0}
    assert fidelity.expected_error(scene("puncture", "high", step_budget=8000), data)["peak_force"]["time step"] \
        == "reference"
    # another budget, another gel, another scene or dimension: nothing measured, no number made up
    for other in (scene("puncture", "high", step_budget=3000), scene("puncture", "low", step_budget=2000),
                  scene("tensile", "high", step_budget=2000), scene("puncture", "high", step_budget=2000, dim=3),
                  scene("puncture", "high", step_budget=2000, hold_tolerance=1e-5),     # the study never held
                  scene("puncture", "high", step_budget=2000, stroke=10.0),             # nor stopped at 10 mm
                  scene("puncture", "high", step_budget=2000, height=40.0, width=30.0)):
        assert set(fidelity.expected_error(other, data)["peak_force"].values()) == {"not measured"}
    # a gel by properties: the resolution term (its seed mean's error), measured at another budget too
    g = fidelity.expected_error(scene("puncture", GEL, resolution=6.0, step_budget=2000), data)
    assert g["peak_force"] == {"time step": "not measured", "resolution": -0.07, "packing": 0.35}
    assert fidelity.error_text(g["peak_force"]) == "not measured (time step), ±7 % (resolution), ±35 % (packing)"


def test_a_gel_with_the_volumetric_term_is_its_own_case_and_states_its_poisson_ratio_s_error():
    """A gel whose Poisson ratio takes the volumetric term is another model: a study of the pair-bond gel by
    properties does not speak for it, nor its study for the pair-bond gel; each tensile run lists the Poisson
    ratio of its extensometer with the error its own study measured."""
    pair, bulk = {"youngs_modulus": 40.0, "fracture_strain": 0.5}, {"youngs_modulus": 40.0, "fracture_strain": 0.5,
                                                                   "poisson_ratio": 0.45}
    assert fidelity.gel_key(scene("tensile", pair)) == "measured"
    assert fidelity.gel_key(scene("tensile", bulk)) == "measured-volumetric"
    assert fidelity.gel_key(scene("tensile", "high")) == "high"

    def series(gel, k, given):       # each as the study records it: its gel's clamps as resolved (rigid, sliding)
        point = {"value": 4.0, "hold_tolerance": 0.0, "error": {"peak_force": 0.01 * k, "poisson_ratio": 0.001 * k}}
        return {"scene": "tensile", "dim": 2, "packing": "hexagonal", "seeds": [1], "gel": gel, "measured_with": gel,
                "knob": "resolution", "fixed": {"step_budget": 150000}, "reference": 1.0, "points": [point],
                "parameters": fidelity.study_parameters(scene("tensile", given))}
    data = {"series": [series("measured", 1, pair), series("measured-volumetric", 2, bulk)]}
    assert data["series"][1]["parameters"]["clamps"] == "sliding"
    for gel, k in ((pair, 1), (bulk, 2)):
        e = fidelity.expected_error(scene("tensile", gel, resolution=4.0), data)
        assert e["peak_force"]["resolution"] == pytest.approx(0.01 * k)
        assert e["poisson_ratio"]["resolution"] == pytest.approx(0.001 * k)
    # the puncture has no extensometer: no Poisson ratio to state
    assert "poisson_ratio" not in fidelity.expected_error(scene("puncture", "high"), data)
    # a Poisson ratio's error is a difference (near 0 a fraction of it says nothing), a force's a fraction
    assert fidelity.error_text({"resolution": -0.0042}, "poisson_ratio") == "±0.0042 (resolution)"
    assert fidelity.error_text({"resolution": -0.0042}, "peak_force") == "±0.42 % (resolution)"


def test_a_run_carries_its_fidelity_s_expected_error_into_results_and_its_summary(tmp_path, monkeypatch, capsys):
    """lmpgel run --fidelity with an explicit budget (it wins); results.json and the printed summary carry the
    study's numbers at that budget (the report's row: test_report.py)."""
    path = tmp_path / "fidelity.json"
    path.write_text(json.dumps(study(resolution=6.0, stroke=30.0, output_interval=0.5)))
    monkeypatch.setattr(fidelity, "DATA", path)
    out = tmp_path / "run"
    assert main(["run", "--fidelity", "draft", "--out", str(out), "--quiet", "--no-report", "--resolution", "6",
                 "--set", "stroke=30", "--set", "step_budget=2000", "--set", "output_interval=0.5",
                 "--set", "restart_interval=0"]) == 0
    params = json.loads((out / "parameters.json").read_text())["parameters"]
    assert params["fidelity"]["value"] == "draft" and params["step_budget"]["value"] == 2000
    expected = json.loads((out / "results.json").read_text())["expected_error"]
    assert expected["fidelity"] == "draft" and expected["step_budget"] == 2000
    assert expected["peak_force"] == {"time step": 0.06, "packing": 0.1}
    assert expected["fracture_distance"] == {"time step": 0.08, "packing": "not measured"}
    printed = capsys.readouterr().out
    assert "peak force ±6 % (time step), ±10 % (packing)" in printed
    # every number after the peak is listed, and says where the study has no spread for it
    for name in fidelity.POST_PEAK:
        assert expected[name] == {"time step": "not measured", "packing": "not measured"}, name
    summary = json.loads((out / "results.json").read_text())
    assert f"bonds broken in shear {summary['broken_shear']}: not measured (time step)" in printed
    lines = expected_error_lines(expected)
    assert lines == ("draft", ["peak force: ±6 % (time step), ±10 % (packing)",
                                 "fracture distance: ±8 % (time step), not measured (packing)"])


def test_the_packaged_study_measures_every_preset_of_the_default_job():
    """The default puncture's presets are points of the shipped study (workflows/fidelity_study.py)."""
    for level in fidelity.LEVELS:
        e = fidelity.expected_error(scene("puncture", "high", fidelity=level))
        terms = e["peak_force"]
        assert terms["time step"] != "not measured" and isinstance(terms["packing"], float), level
        assert level != "fine" or terms["time step"] == "reference"
    default = fidelity.expected_error(scene("puncture", "high"))
    assert default["peak_force"]["time step"] <= 0.05 and default["fracture_distance"]["time step"] <= 0.10


def test_the_packaged_study_measures_the_3d_tensile_and_compression_defaults():
    """The 3D tensile defaults (per bond at 6 mm; a gel by properties at 3 mm), the held 3D puncture and the
    low gel's compression are points of the shipped study: each states a number for every term it has, and
    'reference' at fine; an unheld 3D puncture is not one (the study held it)."""
    tensile_gel = {"youngs_modulus": 40.0, "fracture_strain": 0.5}
    for built, terms in ((scene("tensile", "high", dim=3), ("time step",)),
                         (scene("puncture", "high", dim=3), ("time step",)),        # held: the held study runs
                         (scene("tensile", tensile_gel, dim=3), ("time step", "resolution")),
                         (scene("compression", "low"), ("time step", "packing"))):
        e = fidelity.expected_error(built)["peak_force"]
        assert all(isinstance(e[t], float) for t in terms), (built.name, built.dim, e)
    fine = fidelity.expected_error(scene("tensile", tensile_gel, dim=3, fidelity="fine"))["peak_force"]
    assert fine["resolution"] == "reference"
    unheld = fidelity.expected_error(scene("puncture", "high", dim=3, hold_tolerance=0))["peak_force"]
    assert unheld["time step"] == "not measured"


def test_the_packaged_study_measures_the_3d_puncture_and_compression_over_seeds():
    """The default and draft 3D puncture and both gels' 3D compression state a packing spread (seeds 1-3); a gel by
    properties in 3D states its resolution term at draft (6 mm) and at its 3 mm default, is the reference
    at 2 mm (fine) in puncture and compression alike, and states its time step's error at that default."""
    gel = {"youngs_modulus": 40.0, "fracture_strain": 0.2}
    for built in (scene("puncture", "high", dim=3), scene("puncture", "low", dim=3, fidelity="draft"),
                  scene("compression", "high", dim=3), scene("compression", "low", dim=3)):
        e = fidelity.expected_error(built)["peak_force"]
        assert isinstance(e["time step"], float) and isinstance(e["packing"], float), (built.name, e)
    for name in ("puncture", "compression"):
        e = {level: fidelity.expected_error(scene(name, gel, dim=3, fidelity=level))["peak_force"]
             for level in ("draft", "default", "fine")}
        for level in ("draft", "default"):
            assert isinstance(e[level]["resolution"], float) and isinstance(e[level]["packing"], float), (name, e)
        assert e["fine"]["resolution"] == "reference" and isinstance(e["fine"]["packing"], float), (name, e)
        # and its 3 mm default states its step budget's error (the study's 3D gel budget series)
        default = fidelity.expected_error(scene(name, gel, dim=3))["peak_force"]
        assert isinstance(default["time step"], float) and default["time step"] <= 0.05, (name, default)


def test_a_kept_run_of_another_preset_value_is_not_taken_for_this_one(tmp_path, monkeypatch):
    from lmpgel.layout import RunFolderError
    from lmpgel.prepare import finished_run
    settings = TINY
    monkeypatch.setitem(fidelity.STEP_BUDGETS, "default", 2000)
    done = lmpgel.run("puncture", "high", out=tmp_path / "run", progress=False, report=False, **settings)
    assert finished_run(done.folder, scene("puncture", "high", **settings)) is not None
    monkeypatch.setitem(fidelity.STEP_BUDGETS, "default", 3000)       # the same spec ("auto"), another budget
    with pytest.raises(RunFolderError, match="step_budget 2000 there, 3000 asked"):
        finished_run(done.folder, scene("puncture", "high", **settings))
    # nor one whose gel this lmpgel maps to other bonds (the same spec)
    monkeypatch.setitem(fidelity.STEP_BUDGETS, "default", 2000)
    original = (done.folder / "parameters.json").read_text()
    record = json.loads(original)
    record["bond_law"]["coefficients"] = "older"
    (done.folder / "parameters.json").write_text(json.dumps(record))
    with pytest.raises(RunFolderError, match="bond law there is not the one"):
        finished_run(done.folder, scene("puncture", "high", **settings))
    # nor one held where this lmpgel does not hold (hold_tolerance auto: the 3D puncture only)
    record = json.loads(original)
    record["parameters"]["hold_tolerance"]["value"] = 1e-5
    (done.folder / "parameters.json").write_text(json.dumps(record))
    with pytest.raises(RunFolderError, match="hold_tolerance 1e-05 there, 0.0 asked"):
        finished_run(done.folder, scene("puncture", "high", **settings))


def test_a_parameter_the_study_predates_is_its_default_there():
    """The 3D tensile series were measured before ``notch_length`` existed: they are the case of the unnotched
    sample (its default, 0), and a notched sample is another case."""
    assert isinstance(fidelity.expected_error(scene("tensile", "high", dim=3))["peak_force"]["time step"], float)
    notched = fidelity.expected_error(scene("tensile", "high", dim=3, notch_length=10.0))
    assert set(notched["peak_force"].values()) == {"not measured"}
    known = scene("tensile", "high").all_parameters()
    assert fidelity.same_case({"stroke": 5.0}, {"stroke": 5.0, "notch_length": 0.0}, known)
    assert not fidelity.same_case({"stroke": 5.0}, {"stroke": 5.0, "notch_length": 2.0}, known)
    assert not fidelity.same_case({"stroke": 5.0, "seed": 3}, {"stroke": 5.0}, known)   # a knob the run lacks


def test_the_numbers_after_the_peak_are_shown_in_the_units_their_summary_records():
    """post_peak_lines reads each unit from the summary's units (SUMMARY_UNITS), not from the key's name."""
    from lmpgel.analysis.curves import SUMMARY_UNITS
    summary = {"strain_energy_after_fracture": 141000.0, "broken_shear": 12, "units": SUMMARY_UNITS}
    assert fidelity.post_peak_lines(summary) == ["lowest strain energy after fracture 141 mJ: not measured (time step)",
                                                 "bonds broken in shear 12: not measured (time step)"]
    in_mj = {**summary, "units": {**SUMMARY_UNITS, "strain_energy_after_fracture": "mJ"}}
    assert fidelity.post_peak_lines(in_mj)[0] == "lowest strain energy after fracture 141 J: not measured (time step)"
