"""Scenes register themselves and describe themselves (issue 12, item 1): a toy scene defined here, with
its template in a folder of its own, is in the command line's choices and gets its load curve, its loaders
and its fracture properties in a report, with no file of lmpgel changed."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

import lmpgel
from lmpgel.analysis import Morphology, RunFolder
from lmpgel.cli import _parser, main
from lmpgel.scenes import SCENES, Scene, scene, scene_class, scene_names
from lmpgel.scenes.profile import Figure, Fit, Loader, Point, Profile

#: A ram as wide as the sample pressing it onto a frictional floor (a wall/gran/region block, as the punch).
TOY_TEMPLATE = """{% extends "base.lammps.j2" %}
{% block scene %}
# --- Scene: toy ram ---
fix             floor all wall/gran granular {{ material.wall.args }} yplane 0.0 NULL contacts
variable        displacement equal {{ speed | num }}*step*dt
variable        ram_y equal -v_displacement
region          ram block {{ geometry.ram_lo | num }} {{ geometry.ram_hi | num }} {{ geometry.ram_bottom | num }} {{ geometry.ram_top | num }} -1 1 side out move NULL v_ram_y NULL units box
fix             ram all wall/gran/region granular {{ material.wall.args }} region ram contacts
compute         ram_fy all reduce sum f_ram[3]
variable        force equal -c_ram_fy
variable        stress equal v_force/{{ geometry.area | num }}
variable        power equal v_force*{{ speed | num }}
{% endblock %}
"""


@pytest.fixture
def toy():
    """A scene class registered by being defined (and removed from the registry afterwards)."""
    class Toy(Scene):
        name = "toy"
        contact_walls = (("floor", "yplane 0.0 NULL"), ("ram", "region ram"))

        @classmethod
        def profile(cls, dim=2):
            return Profile(
                x="displacement", x_label="ram travel [mm]", displacement_label="ram travel [mm]",
                stress_label="ram pressure [kPa]", fit=Fit("stiffness", "displacement", "force", "mN/mm", "toy slope"),
                points=(Point("fracture", "paper", "toy fracture"),),
                loaders=(Loader("ram", "block", x=("ram_lo", "ram_hi"), y=("ram_bottom", "ram_top"), motion=-1.0),
                         Loader("floor", "plane", y=(0.0,), side="below")),
                figures=(Figure("curves", ("force",), "toy curve", "The toy's force against its ram travel."),),
                morphology_caption="toy picture", initial_caption="toy start", loader_text="blue: ram",
                columns=cls.column_units())

        def default_stroke(self):
            return 0.25 * self.params.height

        def supports(self):
            return {"supported": self.sample.positions[:, 1] - self.sample.radii <= 0.05 * self.sample.radii}

        def geometry(self):
            p = self.params
            return {"ram_lo": -1.0, "ram_hi": p.width + 1.0, "ram_bottom": self.top, "ram_top": self.top + 5.0,
                    "area": (p.width + 2.0) * p.thickness}

    yield Toy
    SCENES.pop("toy")


def test_a_scene_registers_by_being_defined(toy):
    assert "toy" in scene_names() and scene_class("toy") is toy
    assert {"compression", "puncture", "tensile"} <= set(scene_names())
    args = _parser().parse_args(["run", "toy"])
    assert args.scene == "toy"
    with pytest.raises(ValueError, match="registered twice"):
        type("Other", (Scene,), {"name": "toy"})
    spec = toy.profile(2)
    with pytest.raises(ValueError, match="the paper's rule"):
        replace(spec, points=(Point("fracture", "first_peak", "a first peak first"),))


def test_the_parameters_command_lists_a_new_scene(toy, capsys):
    assert main(["parameters", "toy"]) == 0
    assert "## toy" in capsys.readouterr().out


def test_a_new_scene_gets_its_curve_and_loaders_in_the_report(toy, tmp_path):
    templates = tmp_path / "templates"
    templates.mkdir()
    (templates / "toy.lammps.j2").write_text(TOY_TEMPLATE)
    built = scene("toy", "high", packing="hexagonal", width=24.0, height=24.0, resolution=4.0, step_budget=4000,
                  dump_interval=2.0)
    result = lmpgel.run(built, out=tmp_path / "run", templates=templates, progress=False)
    record = json.loads((result.folder / "parameters.json").read_text())
    assert record["profile"]["fit"]["name"] == "stiffness"
    assert record["geometry"]["ram_bottom"] == pytest.approx(built.top)       # prepare() wrote the geometry
    for figure in ("toy_curves", "broken_bonds_toy", "toy-high-2d_morphology", "toy-high-2d_initial"):
        assert (result.folder / "figures" / f"{figure}.png").exists(), figure
    html = (result.folder / "report.html").read_text()
    assert "figures/toy_curves.png" in html and "toy slope" in html
    summary = json.loads((result.folder / "results.json").read_text())
    assert summary["stiffness"] > 0 and summary["modulus"] is None and summary["units"]["stiffness"] == "mN/mm"
    frames = Morphology(RunFolder(result.folder)).run().results.frames
    last = frames[-1]
    ram, floor = (next(c for c in last["loaders"] if c["name"] == name) for name in ("ram", "floor"))
    assert ram["y0"] == pytest.approx(built.top - last["displacement"])       # the ram moved with the loading
    assert (ram["x0"], ram["x1"]) == (-1.0, 25.0) and floor["y"] == 0.0
    assert np.isfinite(last["positions"]).all()


def test_the_registry_loads_neither_the_analysis_nor_pandas():
    """Issue 12, item 6: the scenes took MIN_BREAKS from the analysis, which loaded it and pandas with them."""
    code = ("import sys, lmpgel.scenes; lmpgel.scenes.scene_names(); "
            "print(sorted(m for m in ('pandas', 'lmpgel.analysis', 'scipy') if m in sys.modules))")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "[]"
    assert "min_breaks" in {p.name for p in scene_class("puncture").all_parameters()}    # a scene parameter now
