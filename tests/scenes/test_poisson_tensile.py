"""A gel with the volumetric term, pulled (issue 30 item 4, hexagonal 2D and fcc 3D; docs/poisson.md): the Poisson
ratio and modulus asked, and results.json's ``poisson_ratio``. Cheap settings: the 2D tensile sample at 4 mm (319
discs), a few seconds each; the 3D one at 6 mm (slow).
"""

from __future__ import annotations

import json
import runpy
from pathlib import Path

import pytest

import lmpgel
from lmpgel import fidelity
from lmpgel.analysis.extensometer import moduli, poisson_ratio
from lmpgel.calibrate import ELASTIC_RANGE, ELASTIC_STEPS, ELASTIC_STRAIN
from lmpgel.materials import material
from lmpgel.scenes import scene

GEL = {"youngs_modulus": 40.0, "tensile_strength": 20.0}


@pytest.mark.parametrize("clamps, nu_tolerance, e_tolerance", [("sliding", 0.01, 0.03), ("rigid", 0.02, 0.04)])
def test_the_elastic_pull_has_the_poisson_ratio_and_modulus_asked(tmp_path, clamps, nu_tolerance, e_tolerance):
    """nu = 0.45 asked (K_v from hexagonal lattice theory), 4 mm: the extensometer (lmpgel calibrate's elastic pull,
    axial strain 0.01-0.04) measures, with sliding clamps (the end rows free to contract), nu 0.447 and E -2.1 %
    (-2.0, -1.9 % at 2, 1 mm), asserted within the issue's 0.02 (here 0.01) and 3 %; with the scene's rigid clamps
    nu 0.439 and E -3.5 % (-3.2, -3.3 % at 2, 1 mm: not the particles but the short strip's clamped ends and the
    finite strain, docs/poisson.md, "Tension"), asserted within 0.02 and 4 %."""
    built = scene("tensile", material({**GEL, "poisson_ratio": 0.45}), resolution=4.0, clamps=clamps)
    bonds = built.bonds.bonds
    assert bonds["k_v"] > 0
    unbreakable = material({**bonds.as_dict(), "n_bond": 100 * bonds.kn, "s_bond": 100 * bonds.kn})
    stroke = ELASTIC_STRAIN * built.gauge_length
    result = lmpgel.run("tensile", unbreakable, out=tmp_path / "elastic", progress=False, report=False,
                        resolution=4.0, clamps=clamps, stroke=stroke, step_budget=ELASTIC_STEPS,
                        output_interval=stroke / 40, dump_interval=stroke / 20, stop_displacement=0.5 * stroke,
                        restart_interval=0.0)
    assert "volumetric" in (result.folder / "in.lammps").read_text()
    m = moduli(result.folder, ELASTIC_RANGE)
    assert m["poisson_ratio"] == pytest.approx(0.45, abs=nu_tolerance)
    assert m["youngs_modulus"] == pytest.approx(40.0, rel=e_tolerance)


@pytest.mark.parametrize("nu, low, high", [(None, -0.05, 0.05), (0.45, 0.4, 0.5)])
def test_results_hold_the_tensile_poisson_ratio(tmp_path, nu, low, high):
    """The default pull to fracture at 4 mm (1 s of a fast pull): results.json's poisson_ratio is the extensometer's
    over the dumps from 10 % to 40 % of the peak strain (measured -0.021 and 0.476: the fast default pull, not the
    quasi-static elastic one), with the expected error the fidelity study measured for its gel at 4 mm (the pair-bond
    gel's and the volumetric one's apart: lmpgel/data/fidelity.json, docs/studies/fidelity.md), a difference."""
    gel = {**GEL, **({} if nu is None else {"poisson_ratio": nu})}
    run = lmpgel.run("tensile", material(gel), out=tmp_path / "run", progress=False, report=False, resolution=4.0,
                     restart_interval=0.0)
    summary = json.loads((run.folder / "results.json").read_text())
    assert summary["poisson_ratio"] == poisson_ratio(run.folder)
    assert low < summary["poisson_ratio"] < high
    assert summary["units"]["poisson_ratio"] == "-"
    expected = summary["expected_error"]["poisson_ratio"]
    assert expected["time step"] == "not measured"            # the budget series ran at 2 mm
    series = "tensile-gel-resolution" if nu is None else "tensile-nu-resolution"
    point = next(p for s in fidelity.study()["series"] if s["name"] == series for p in s["points"] if p["value"] == 4.0)
    assert expected["resolution"] == point["error"]["poisson_ratio"] and abs(expected["resolution"]) < 0.03


def test_at_small_strain_the_modulus_is_the_asked_one(tmp_path):
    """workflows/poisson_check.py at 4 mm, nu 0.45, 10 x calibrate's steps, on a sample twice the scene's length (60 x
    160 mm: the clamped ends' hold on the lateral contraction stays out of the gauge's middle): E -0.80 % over axial
    strains 0.002-0.012 and nu 0.4545, -2.33 % over 0.01-0.04 and -3.17 % over 0.03-0.04 (the modulus falls with the
    strain, as a rubber's; the former theta rose: docs/poisson.md); asserted: within 1.5 % and 0.01 at small strain,
    and falling with the strain."""
    workflow = runpy.run_path(str(Path(__file__).resolve().parents[2] / "workflows" / "poisson_check.py"))
    result = workflow["check"](0.45, 4.0, 160.0, 10.0, tmp_path / "check")
    small, table, late = (result["moduli"][r]["youngs_modulus"] for r in workflow["RANGES"])
    assert small == pytest.approx(40.0, rel=0.015)
    assert result["moduli"][workflow["RANGES"][0]]["poisson_ratio"] == pytest.approx(0.45, abs=0.01)
    assert small > table > late


@pytest.mark.slow
def test_the_fcc_3d_pull_has_the_modulus_asked_at_small_strain(tmp_path):
    """The 3D tensile sample (fcc, 6 mm, 1521 spheres; 30 s), nu 0.45 asked (K_v from lmpgel.gels.fcc_volumetric and
    the cut lattice's softness): workflows/poisson_check.py --dim 3 measures E -2.10 % over axial strains 0.002-0.012
    and nu 0.4533, -4.14 % over 0.01-0.04 and -5.20 % over 0.03-0.04 (the modulus falls with the strain; the
    continuum of this clamped block reads -4.3 %, docs/poisson.md, "fcc 3D"); asserted: E within 3 % and nu within
    0.02 at small strain, and falling with the strain."""
    workflow = runpy.run_path(str(Path(__file__).resolve().parents[2] / "workflows" / "poisson_check.py"))
    result = workflow["check"](0.45, 6.0, 80.0, 10.0, tmp_path / "check", dim=3)
    assert "volumetric" in (result["folder"] / "in.lammps").read_text()
    small, table, late = (result["moduli"][r]["youngs_modulus"] for r in workflow["RANGES"])
    assert small == pytest.approx(40.0, rel=0.03)
    assert small > table > late
    assert result["moduli"][workflow["RANGES"][0]]["poisson_ratio"] == pytest.approx(0.45, abs=0.02)


def test_a_gel_with_the_term_breaks_at_the_fracture_it_asks(tmp_path):
    """nu 0.45, fracture strain 0.3 asked, the default pull at 4 mm: its clamps slide (auto) and the break strain
    comes from the fracture table times the measured factors of lmpgel/data/volumetric_fracture.json (measured at
    2 mm). Measured: fracture strain 0.2972 / 0.2982 / 0.2989 and strength 10.68 / 10.68 / 10.70 kPa at 4 / 2 / 1
    mm against the expected 0.3 and 10.64 (before the factors: 16-17 % and 25-30 % short, docs/poisson.md);
    asserted at 4 mm within 2 %."""
    gel = material({"youngs_modulus": 40.0, "fracture_strain": 0.3, "poisson_ratio": 0.45})
    run = lmpgel.run("tensile", gel, out=tmp_path / "run", progress=False, report=False, resolution=4.0,
                     restart_interval=0.0)
    origin = run.record["bond_law"]["origin"]
    assert run.record["parameters"]["clamps"]["value"] == "sliding"
    assert origin["volumetric"]["fracture"].startswith("measured")
    assert run.summary["fracture_strain"] == pytest.approx(0.3, rel=0.02)
    assert run.summary["tensile_strength"] == pytest.approx(origin["expected_tensile_strength"], rel=0.02)
