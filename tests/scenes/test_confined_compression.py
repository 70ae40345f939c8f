"""The confined compression (issue 30 item 4): frictionless side walls on the compression scene's sample give the
P-wave modulus; without ``confined`` the scripts are what they were."""

from __future__ import annotations

import re
import runpy
from pathlib import Path

import numpy as np
import pytest

import lmpgel
from lmpgel.analysis import EnergyBudget, FractureAnalysis, Morphology
from lmpgel.files import number
from lmpgel.materials import material
from lmpgel.parameters import ParameterError
from lmpgel.scenes import scene

#: The side-wall lines a confined script adds: the comment, the cylinder's region, the wall fixes, and their
#: entries in fix gel/contact/energy (a continuation " &" and the wall's law and geometry).
SIDE_LINES = re.compile(r"^(# side walls .*|# lubricated mould .*|region {10}side_walls .*|fix {13}side_walls.*)\n"
                        r"| &\n {20}wall side_walls\S* [^&\n]*?(?= &|\n)", re.M)


@pytest.mark.parametrize("params", [dict(resolution=6.0), dict(resolution=6.0, bonded_platens=True),
                                    dict(dim=3, resolution=6.0, width=30.0, height=24.0),
                                    dict(dim=3, resolution=8.0, packing="hexagonal", shape="block")])
def test_confined_adds_only_the_side_walls(params):
    """The default script (confined false, given or not) is the confined one without its side-wall lines."""
    default = scene("compression", **params).render()
    assert scene("compression", confined=False, **params).render() == default
    assert "side_walls" not in default
    confined = scene("compression", confined=True, **params).render()
    assert SIDE_LINES.sub("", confined) == default and confined != default


def test_the_side_walls_touch_the_outermost_particles():
    """2D: planes at the block's sides; 3D cylinder (random packing): a cylindrical region wall about the sample's
    axis; 3D block: the x and z planes. Every wall touches a particle (gap 0) and overlaps none; each has its fix gel/contact/energy
    entry with the platens' frictionless law."""
    flat = scene("compression", resolution=4.0, packing="hexagonal", confined=True)
    script = flat.render()
    law = flat.context()["material"].wall["args"]
    assert " 1.0 0.0 damping" in law                      # frictionless (tangential mu 0)
    assert f"fix             side_walls all wall/gran granular {law} xplane 0.0 60.0 contacts" in script
    assert f"wall side_walls {law} xplane 0.0 60.0\n" in script
    cylinder = scene("compression", dim=3, resolution=6.0, width=30.0, height=24.0, confined=True)    # random
    g, (x, _, z), r = cylinder.geometry(), cylinder.sample.positions.T, cylinder.sample.radii
    gaps = g["side_radius"] - (np.hypot(x - 15.0, z - 15.0) + r)
    assert gaps.min() == pytest.approx(0.0, abs=1e-9) and gaps.min() >= -1e-12
    script = cylinder.render()
    assert (f"region          side_walls cylinder y 15.0 15.0 {number(g['side_radius'])} INF INF side in "
            "units box") in script
    assert "fix             side_walls all wall/gran/region granular" in script and "wall side_walls " in script
    block = scene("compression", dim=3, resolution=8.0, packing="hexagonal", shape="block", confined=True)
    g, script = block.geometry(), block.render()
    for fix, axis, lo, hi in (("side_walls", 0, "side_lo", "side_hi"), ("side_walls_z", 2, "side_z_lo", "side_z_hi")):
        c = block.sample.positions[:, axis]
        assert min(c - block.sample.radii) == g[lo] and max(c + block.sample.radii) == g[hi]
        assert f"fix             {fix} all wall/gran granular " in script and f"wall {fix} " in script
    bonded = scene("compression", resolution=6.0, confined=True, bonded_platens=True).render()
    assert "fix             side_walls free wall/gran granular" in bonded     # as the platens: not on the glued layers


def test_bad_values_are_refused():
    with pytest.raises(ParameterError, match="confined"):
        scene("compression", resolution=6.0, confined="sides")
    with pytest.raises(ParameterError, match=r"platen_friction = 0.3: a confined compression has lubricated platens"):
        scene("compression", resolution=6.0, confined=True, platen_friction=0.3)
    with pytest.raises(ParameterError, match=r"confined = true: the fcc lattice .* give shape = 'block'"):
        scene("compression", dim=3, resolution=8.0, packing="hexagonal", confined=True)


def _elastic(gel, **params):
    """The scene's gel with unbreakable bonds (as lmpgel calibrate's elastic pull makes them)."""
    bonds = scene("compression", gel, **params).bonds.bonds
    return material({**bonds.as_dict(), "name": "gel45-elastic", "n_bond": 100 * bonds.kn, "s_bond": 100 * bonds.kn,
                     "g_bond": 0.0})


def test_a_confined_gel_has_the_p_wave_modulus(tmp_path):
    """E 40 kPa, nu 0.45 (the volumetric term), hexagonal 2D at 4 mm (160 discs), bonds unbreakable, platen strain
    0.02 in 10,000 steps (1 s each). Plane stress: M = E / (1 - nu^2) = 50.16 kPa. Measured: the core's modulus
    (workflows/confined_compression.py's: platen stress over the middle third's axial strain) 50.15 kPa confined
    (-0.01 %), 40.56 unconfined (+1.4 % of E), their ratio 1.2366 against 1 / (1 - nu^2) = 1.2539 (-1.4 %); the
    scene's linear fit 53.83 kPa (+7.3 %): the platen strain counts the rigid half particles at the ends (+d /
    height at most, 10.8 % here) less the walls' contact compliance. Tolerances: 2 % for the core (the lattice's own
    confined modulus is within 1.2 %: tests/test_poisson_confined.py), the issue's 5 % for the cores' ratio (where
    the ends cancel), 11 % for the scene's fit (the ends' bound); confined at least 15 % stiffer than unconfined
    (without the walls the two are the same run). The energy budget closes as the unconfined run's."""
    workflow = runpy.run_path(str(Path(__file__).resolve().parents[2] / "workflows" / "confined_compression.py"))
    gel = material({"youngs_modulus": 40.0, "tensile_strength": 20.0, "poisson_ratio": 0.45, "name": "gel45"})
    params = dict(packing="hexagonal", resolution=4.0)
    elastic = _elastic(gel, **params)
    height = scene("compression", elastic, **params).params.height
    stroke = 0.02 * height
    moduli, cores = {}, {}
    for confined in (True, False):
        result = lmpgel.run("compression", elastic, out=tmp_path / f"confined-{confined}", confined=confined,
                            stroke=stroke, stop_displacement=stroke / 2, output_interval=stroke / 100,
                            dump_interval=stroke / 20, restart_interval=0.0, step_budget=10000, progress=False,
                            report=False, **params)
        moduli[confined] = FractureAnalysis(result.folder).run().summary()["modulus"]
        cores[confined] = workflow["core"](result.folder)["core_modulus"]
    p_wave = 40.0 / (1 - 0.45 ** 2)
    assert cores[True] == pytest.approx(p_wave, rel=0.02)
    assert cores[True] / cores[False] == pytest.approx(1 / (1 - 0.45 ** 2), rel=0.05)
    assert moduli[True] == pytest.approx(p_wave, rel=0.11)
    assert moduli[True] > 1.15 * moduli[False]
    # the side walls' elastic energy is in the budget (their fix gel/contact/energy entries): measured 1.4e-5
    assert EnergyBudget(tmp_path / "confined-True").run().results.closure_error < 1e-3
    morph = Morphology(tmp_path / "confined-True").run()
    walls = next(c for c in morph.results.frames[-1]["loaders"] if c["name"] == "side walls")
    assert (walls["x0"], walls["x1"]) == (0.0, 60.0)          # drawn where they stand
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    morph.plot()
    assert not [c["name"] for c in Morphology(tmp_path / "confined-False").run().results.frames[-1]["loaders"]
                if c["name"] == "side walls"]
