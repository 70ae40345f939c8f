"""Uniaxial compression between platens (issue 12, item 2): the script, a run through failure with its
report, the default sample's quasi-static check, and the compressive modulus against the tensile one at small
strain, in 2D and 3D."""

from __future__ import annotations

import json

import numpy as np
import pytest

import lmpgel
from lmpgel.analysis import EnergyBudget, FractureAnalysis, Morphology
from lmpgel.parameters import ParameterError
from lmpgel.scenes import scene


def test_platens_start_on_the_sample_and_the_script_holds_only_what_it_uses():
    s = scene("compression", resolution=6.0, width=30.0, height=40.0)
    g = s.geometry()
    assert g["platen_y"] == pytest.approx(s.top) and g["cross_section"] == pytest.approx(30.0 * s.params.thickness)
    assert "strain" in s.columns() and not g["bonded"]
    script = s.render()
    assert "region          upper_platen plane 0.0" in script and "move NULL v_platen_y NULL" in script
    assert "tangential linear_history 90000.0 1.0 0.0 " in script      # lubricated: platen friction 0
    assert "group           lower" not in script and "fcm(" not in script      # no glued layers unless asked
    bonded = scene("compression", resolution=6.0, width=30.0, height=40.0, bonded_platens=True,
                   platen_friction=0.3).render()
    assert "fix             glue_upper upper move linear 0.0 -2.0 0.0" in bonded
    assert "variable        force equal -c_upper_fy+fcm(upper,y)" in bonded
    assert "fix             integrate free nve/sphere disc" in bonded and " 0.3 damping velocity" in bonded
    assert scene("compression", dim=3, resolution=8.0, width=40.0, height=50.0).shape == "cylinder"
    with pytest.raises(ParameterError, match="close the platens"):
        scene("compression", resolution=6.0, stroke=80.0)


def test_a_compression_run_fails_and_is_reported(tmp_path):
    """2D random packing at 4 mm (149 discs, the default 60 x 40 mm sample): the lubricated sample of the low
    gel fails (a fall of the stress of 30 % with bonds broken) and its results carry the tensile keys where they
    mean the same. (The crushed sample carries load on, so the run may end at the stroke rather than on the
    stop rule.)"""
    result = lmpgel.run("compression", "low", out=tmp_path / "run", resolution=4.0, step_budget=20000,
                        progress=False)
    s = json.loads((result.folder / "results.json").read_text())
    assert s["fractured"] and s["broken_tension"] + s["broken_shear"] >= 3
    assert 0 < s["modulus_fit_strain"][1] <= s["fracture_strain"] < 0.45
    assert s["compressive_strength"] == s["peak_stress"] > 0 and s["units"]["modulus"] == "kPa"
    assert s["energy_closure_error"] < 0.01          # each term measured on its own: the platen's work is all there
    for figure in ("compression_curves", "broken_bonds_compression", "compression-low-2d_morphology"):
        assert (result.folder / "figures" / f"{figure}.png").exists(), figure
    frame = Morphology(result.folder).run().results.frames[-1]
    upper = next(c for c in frame["loaders"] if c["name"] == "upper platen")
    top = json.loads((result.folder / "parameters.json").read_text())["geometry"]["platen_y"]
    assert upper["y"] == pytest.approx(top - frame["displacement"])    # the platen drawn where it is
    assert [c["name"] for c in frame["loaders"]] == ["lower platen", "upper platen"]   # no glued layers


@pytest.mark.parametrize("height, quasi_static", [(None, True), (80.0, False)])
def test_the_default_squat_sample_is_quasi_static_where_a_tall_one_buckles(tmp_path, height, quasi_static):
    """`lmpgel run compression` as it runs (2D, high, 2 mm, 50,000 steps, 597 discs, 7 s): the default 60 x 40 mm
    sample passes its quasi-static check (measured 0.0016) with the stress rising to the stroke's end and no
    bond broken. The 60 x 80 mm block of earlier versions sways and snaps between the lubricated platens
    before any bond breaks (measured 2.21; docs/scenes.md, "Compression"): why the default is squat."""
    params = {} if height is None else {"height": height}
    s = lmpgel.run("compression", "high", out=tmp_path / "run", progress=False, report=False, **params).summary
    check = s["quasi_static"]
    assert check["ok"] is quasi_static and (check["max_kinetic_over_strain_energy_before_peak"] < 0.01) is quasi_static
    assert s["broken_tension"] + s["broken_shear"] <= 4 and not s["fractured"]
    if quasi_static:
        assert s["strain_at_peak"] == pytest.approx(0.5, abs=0.01)       # the stress rises to the end


#: Small-strain runs (engineering strain 0.03, slow enough that the platen's start-up wave is small
#: against the elastic stress) on hexagonal lattices, the same sample in both scenes. Measured
#: compression / tension: 1.024 in both (docs/scenes.md); the tolerance, the issue's 10 %, is above
#: what the platen strain's view of the ends may add, up to d / height (3.8 % in 2D, 5.6 % in 3D here).
SMALL_STRAIN = {
    2: dict(dim=2, resolution=3.0, width=30.0, height=80.0, step_budget=10000),       # 285 discs
    3: dict(dim=3, resolution=4.0, width=24.0, height=72.0, shape="cylinder", step_budget=8000),   # 463 spheres
}


@pytest.mark.parametrize("dim", [2, 3])
def test_compressive_modulus_is_the_tensile_modulus_at_small_strain(tmp_path, dim):
    params = dict(SMALL_STRAIN[dim], packing="hexagonal", speed=0.2)
    moduli = {}
    for name in ("tensile", "compression"):
        built = scene(name, "high", **params)
        length = built.gauge_length if name == "tensile" else built.params.height
        result = lmpgel.run(name, "high", out=tmp_path / name, stroke=0.03 * length, stop_displacement=0.015 * length,
                            output_interval=0.0005 * length, progress=False, report=False, **params)
        fa = FractureAnalysis(result.folder).run()
        assert fa.results.fit.x_range[1] > 0.02          # the fit is the initial linear part, not a transient
        moduli[name] = fa.summary()["modulus"]
    assert moduli["compression"] == pytest.approx(moduli["tensile"], rel=0.10)


def test_bonded_platens_carry_the_load_through_the_glued_layers(tmp_path):
    """With bonded platens the force is the platen's push plus the sample's pull on the glued layer: the work
    summed from it every step closes the energy budget (each term measured on its own) as the lubricated
    run's does (1e-4 measured, tolerance 1e-3), and the pictures draw the glued layers moving with the platen."""
    result = lmpgel.run("compression", "high", out=tmp_path / "run", resolution=4.0, packing="hexagonal", stroke=6.0,
                        stop_displacement=2.0, speed=0.5, step_budget=6000, bonded_platens=True, progress=False,
                        report=False)
    assert EnergyBudget(result.folder).run().results.closure_error < 1e-3
    assert FractureAnalysis(result.folder).run().summary()["modulus"] > 0
    frames = Morphology(result.folder).run().results.frames
    first, last = frames[0], frames[-1]
    names = [c["name"] for c in last["loaders"]]
    assert names == ["lower platen", "upper platen", "lower bonded layer", "upper bonded layer"]
    top = [next(c for c in f["loaders"] if c["name"] == "upper bonded layer") for f in (first, last)]
    assert top[0]["y1"] - top[1]["y1"] == pytest.approx(last["displacement"] - first["displacement"], rel=1e-6)


def test_held_bonded_platens_hold_their_layers_in_x(tmp_path):
    """The held loader moves the upper glued layer with fix move variable, whose x (and z) were NULL: LAMMPS
    integrated them and the glued layer slid outwards with the bulging sample. Now it is held: its particles' x
    stay as they started to 1e-9 mm over a held compression to 2 mm (hexagonal 2D, 4 mm)."""
    result = lmpgel.run("compression", "high", out=tmp_path / "run", resolution=4.0, packing="hexagonal", stroke=4.0,
                        stop_displacement=2.0, speed=0.5, step_budget=6000, bonded_platens=True, hold_tolerance=1e-5,
                        progress=False, report=False)
    frames = result.frames()
    geometry = result.record["geometry"]
    start = frames[0]["columns"]
    glued = np.asarray(start["y"]) >= geometry["upper_bottom"]
    assert glued.sum() >= 10 and len(frames) >= 3
    x0 = np.asarray(start["x"])[glued]
    assert all(np.allclose(np.asarray(f["columns"]["x"])[glued], x0, atol=1e-9) for f in frames)
