"""The tensile scene's sliding clamps (``clamps = "sliding"``; issue 30 item 4, docs/poisson.md): carried along y as
the rigid clamps and free in x, so the ends of a gel with a Poisson ratio contract with it. The default scripts are
the rigid ones; a sliding script differs from the rigid one in its two clamp commands (and a comment) only; pure
shear keeps its rigid clamps; a bad value is refused in one line. Runs: the 2D tensile sample at 4 mm (319 discs),
about a second each."""

from __future__ import annotations

import difflib
import runpy
from pathlib import Path

import numpy as np
import pytest

import lmpgel
from lmpgel.calibrate import measure_cases
from lmpgel.materials import material
from lmpgel.parameters import ParameterError
from lmpgel.runner import restart_points
from lmpgel.scenes import scene

GEL = {"youngs_modulus": 40.0, "tensile_strength": 20.0}
VERSIONS = {"lmpgel": "x"}
CASES = [dict(resolution=4.0), dict(resolution=8.0, dim=3), dict(resolution=4.0, hold_tolerance=1e-5)]


def _scripts(**params) -> str:
    """The main script and the loop body the runner includes (the held one also its hold)."""
    built = scene("tensile", **params)
    parts = (None, "parts/chunk.j2") + (("parts/hold.j2",) if built.hold else ())
    return "".join(built.render(versions=VERSIONS, template=t) for t in parts)


@pytest.mark.parametrize("params", CASES, ids=["2d", "3d", "held"])
def test_the_default_clamps_are_the_rigid_ones(params):
    """clamps = "rigid" is the default, and its scripts are today's (checked byte for byte against the scripts
    rendered before the parameter existed: 2D, 3D, held, a gel, notched, resumed, and pure shear's)."""
    assert _scripts(**params) == _scripts(clamps="rigid", **params)
    assert "sliding" not in _scripts(**params)


@pytest.mark.parametrize("dim, resolution, length", [(2, 4.0, 8.0), (3, 8.0, 16.0)])
def test_a_sliding_script_differs_in_its_clamp_commands_only(dim, resolution, length):
    """With the same clamp zone (the rigid clamps' auto length given): x and z NULL in fix move linear (LAMMPS
    integrates them with the forces), y as the rigid clamps'."""
    rigid, sliding = (_scripts(dim=dim, resolution=resolution, clamps=c, clamp_length=length).splitlines()
                      for c in ("rigid", "sliding"))
    diff = [line for line in difflib.ndiff(rigid, sliding) if line[:1] in "+-"]
    removed = [line[2:] for line in diff if line[0] == "-"]
    added = [line[2:] for line in diff if line[0] == "+" and not line.startswith("+ #")]
    assert removed == ["fix             clamp_lower lower move linear 0.0 -1.0 0.0",
                       "fix             clamp_upper upper move linear 0.0 1.0 0.0"]
    assert added == ["fix             clamp_lower lower move linear NULL -1.0 NULL",
                     "fix             clamp_upper upper move linear NULL 1.0 NULL"]
    assert any(line.startswith("+ # sliding clamps:") for line in diff)


@pytest.mark.parametrize("params, rows", [(dict(resolution=4.0), (2.0, 74.75)),
                                          (dict(resolution=6.0, dim=3), (3.0, 75.12)),
                                          (dict(resolution=4.0, packing="random"), None)],
                         ids=["hexagonal", "fcc", "random"])
def test_sliding_clamps_hold_the_end_rows(params, rows):
    """Sliding clamps with the auto clamp_length hold the outermost row (layer) at each end: centres within half a
    mean diameter of the outermost one (the lattices' next rows lie 0.87 d and 0.71 d further in); a given
    clamp_length is kept; the script says which particles the clamps hold."""
    built = scene("tensile", clamps="sliding", **params)
    y, fixed = built.sample.positions[:, 1], built.supports()["fixed"]
    lower, upper = built.clamp_zones
    assert np.all(fixed == ((y <= lower) | (y >= upper)))
    assert lower == pytest.approx(y.min() + built.resolution / 2) and upper == pytest.approx(y.max() - built.resolution / 2)
    if rows is not None:
        assert sorted(set(np.round(y[fixed], 2))) == list(rows)
    assert built.clamp_length == pytest.approx(max(lower, built.params.height - upper))
    assert "clamps hold the outermost row of particles at each end" in built.render(versions=VERSIONS)
    given = scene("tensile", clamps="sliding", clamp_length=8.0, **params)
    assert given.clamp_zones == (8.0, given.params.height - 8.0)


def test_held_clamps_are_held_or_free_in_x_and_z_as_asked():
    """The held loader's clamps follow the loading time in y; sliding ones are integrated in x and z (NULL, NULL in
    fix move variable), rigid ones are held there (a zero displacement and velocity: NULL would integrate them)."""
    script = _scripts(resolution=4.0, hold_tolerance=1e-5, clamps="sliding")
    assert "fix             clamp_lower lower move variable NULL v_lower_dy NULL NULL v_lower_vy NULL" in script
    assert "# sliding clamps:" in script
    rigid = _scripts(resolution=4.0, hold_tolerance=1e-5)
    assert "fix             clamp_lower lower move variable v_clamp_zero v_lower_dy NULL v_clamp_zero v_lower_vy NULL" \
        in rigid                                                      # 2D: LAMMPS refuses a z variable
    rigid = _scripts(resolution=8.0, dim=3, hold_tolerance=1e-5)
    assert ("fix             clamp_lower lower move variable v_clamp_zero v_lower_dy v_clamp_zero v_clamp_zero "
            "v_lower_vy v_clamp_zero") in rigid


def test_pure_shear_keeps_rigid_clamps():
    script = scene("pure_shear", resolution=2.0).render(versions=VERSIONS)
    assert "fix             clamp_lower lower move linear 0.0 -1.0 0.0" in script and "sliding" not in script
    with pytest.raises(ParameterError, match="unknown pure_shear parameter 'clamps'"):
        scene("pure_shear", clamps="sliding")


def test_a_bad_value_is_refused_in_one_line():
    with pytest.raises(ParameterError) as error:
        scene("tensile", clamps="loose")
    message = str(error.value)
    assert "\n" not in message
    assert message.startswith("clamps = 'loose'") and "allowed: one of rigid, sliding (or 'auto')" in message


def _pull(tmp_path, gel: dict, clamps: str, **params):
    params = {"restart_interval": 0.0, **params}
    return lmpgel.run("tensile", material(gel), out=tmp_path / clamps, progress=False, report=False, resolution=4.0,
                      clamps=clamps, **params)


def _clamp_x(run) -> tuple[np.ndarray, list[np.ndarray]]:
    """Which particles are clamped (initial centres in the clamp zones) and their x in every dump."""
    geometry = run.record["geometry"]
    frames = run.frames()
    y0 = frames[0]["columns"]["y"]
    clamped = (y0 <= geometry["lower_top"]) | (y0 >= geometry["upper_bottom"])
    return clamped, [np.asarray(f["columns"]["x"])[clamped] for f in frames]


def _spread(run) -> tuple[list[float], list[float], int]:
    """The clamp particles' x spread and mean x in every dump, and the last dump before the peak."""
    clamped, xs = _clamp_x(run)
    peak = run.series.step[run.series.force.idxmax()]
    before = [k for k, f in enumerate(run.frames()) if f["step"] < peak][-1]
    return [float(x.max() - x.min()) for x in xs], [float(x.mean()) for x in xs], before


def test_sliding_clamps_contract_with_a_gel_with_a_poisson_ratio(tmp_path):
    """nu 0.45 (the volumetric term), the default pull to fracture at 4 mm. Measured: the sliding clamps' end rows
    contract from 56.0 to 46.0 mm by the dump before the peak (rigid: not at all), their mean x stays on the sample's
    mirror line to 1e-12 mm (the symmetric lattice and its zero x momentum: no sideways drift), and the peak stress
    is 20.48 kPa (the asked 20: the break strain of the term's measured fracture, docs/poisson.md, "Fracture in
    tension") against the rigid clamps' 16.11 (x 1.27: the rigid clamps' corners break first; with the pair-bond
    table's break strain 14.41 against 11.01). The sliding clamps' strength converges, the rigid ones' does not.
    Asserted: sliding at least 1.2 x rigid. The first bonds to break are
    shear breaks (Mohr-Coulomb) between the second and third rows (the held end row the first), next to the free
    faces, at both ends at once (the symmetric lattice)."""
    gel = {**GEL, "poisson_ratio": 0.45}
    sliding, rigid = (_pull(tmp_path, gel, c) for c in ("sliding", "rigid"))
    for run, shrinks in ((sliding, True), (rigid, False)):
        spread, mean, before = _spread(run)
        assert (spread[0] - spread[before] > 8.0) if shrinks else spread[before] == pytest.approx(spread[0], abs=1e-9)
        assert all(abs(m - mean[0]) < 1e-6 for m in mean)
    assert sliding.summary["peak_stress"] > 1.2 * rigid.summary["peak_stress"]
    geometry, start = sliding.record["geometry"], sliding.frame(0)["columns"]
    x0, y0 = (dict(zip(start["id"], start[axis])) for axis in ("x", "y"))
    width, d = sliding.record["parameters"]["width"]["value"], 4.0
    for _, bond in sliding.breaks.iloc[:2].iterrows():
        ends = (bond["id_i"], bond["id_j"])
        assert bond["mode"] == "shear"
        assert all(y0[i] < geometry["lower_top"] + 1.5 * d or y0[i] > geometry["upper_bottom"] - 1.5 * d for i in ends)
        assert min(min(x0[i], width - x0[i]) for i in ends) <= d, "next to a free face"


def test_held_rigid_clamps_do_not_move_sideways(tmp_path):
    """The held loader's rigid clamps (fix move variable) kept x and z NULL, which LAMMPS integrates with the forces:
    they slid. Held now: over 10 mm of a held pull of the nu 0.45 gel at 4 mm the clamp rows' x spread stays 56.0 mm
    to 1e-9 (it fell to 53.95 mm before the fix)."""
    run = _pull(tmp_path, {**GEL, "poisson_ratio": 0.45}, "rigid", hold_tolerance=1e-5, stroke=10.0)
    clamped, xs = _clamp_x(run)
    assert len(xs) >= 5
    assert all(np.allclose(x, xs[0], atol=1e-9) for x in xs)


def test_the_force_is_the_clamp_force(tmp_path):
    """A gel without a Poisson ratio (k_s = k_n, nu -0.006) has no lateral contraction for the clamps to hold: the
    sliding clamps' force column (the sum of the forces on the clamp particles in y; the rigid clamps' zone) is the
    rigid ones' at every
    row of the pull at the same strain: measured within 2.7e-5 (the slight lateral motion nu -0.006 leaves),
    asserted within 1e-3."""
    sliding, rigid = (_pull(tmp_path, GEL, c, stroke=8.0, output_interval=0.4, clamp_length=8.0)
                       for c in ("sliding", "rigid"))
    a, b = sliding.series, rigid.series
    assert len(a) == len(b) and np.array_equal(a.step, b.step) and np.array_equal(a.strain, b.strain)
    loaded = b.force > 0.1 * b.force.max()
    assert loaded.sum() >= 15
    np.testing.assert_allclose(a.force[loaded], b.force[loaded], rtol=1e-3)


def test_a_sliding_run_resumes_from_a_restart_file_as_it_ran(tmp_path):
    """The clamps' fix move (its x integrated) continues from a restart file: a run resumed from its restart at
    16 mm, before the peak (22.7 mm), repeats the rows it had bit for bit."""
    run = _pull(tmp_path, {**GEL, "poisson_ratio": 0.45}, "sliding", restart_interval=8.0, stroke=30.0)
    straight = run.series.copy()
    points = restart_points(run.folder)
    for step in points[2:]:
        (run.folder / "restart" / f"restart.{step}.bin").unlink()
    (run.folder / "results.json").unlink()               # as if killed after the restart file at 16 mm
    resumed = lmpgel.resume(run.folder, progress=False, report=False)
    assert resumed.summary["resumed_from_steps"] == [points[1]]
    assert straight.displacement[straight.force.idxmax()] > straight.displacement[straight.step == points[1]].iloc[0]
    assert resumed.series.equals(straight)


def test_the_convergence_workflow_pulls_with_sliding_clamps_when_asked(tmp_path):
    """workflows/gel_convergence.py --clamps sliding (and --clamp-lengths): both tensile runs get clamps = sliding
    (and the clamp_length), in their own folders; its default (auto: the scene's) cases are lmpgel.calibrate's,
    without the key."""
    workflow = runpy.run_path(str(Path(__file__).resolve().parents[2] / "workflows" / "gel_convergence.py"))
    gel = material({**GEL, "poisson_ratio": 0.45})
    auto, _ = workflow["tensile"](tmp_path, gel, 2, "hexagonal", 4.0)
    sliding, _ = workflow["tensile"](tmp_path, gel, 2, "hexagonal", 4.0, clamps={"clamps": "sliding"})
    row, _ = workflow["tensile"](tmp_path, gel, 2, "hexagonal", 4.0, clamps={"clamps": "sliding", "clamp_length": 5.3})
    calibrate = measure_cases(gel, 2, "hexagonal", 4.0, tmp_path, keep=True)[1]
    assert [c.params for c in auto] == [c.params for c in calibrate]
    assert all("clamps" not in c.params for c in auto)
    assert [c.params for c in sliding] == [{**c.params, "clamps": "sliding"} for c in auto]
    assert [c.out.parent.name for c in sliding] == ["tensile-hexagonal-2d-4mm-sliding"] * 2
    assert [c.params for c in row] == [{**c.params, "clamp_length": 5.3} for c in sliding]
    assert row[0].out.parent.name == "tensile-hexagonal-2d-4mm-sliding-clamp_length5.3"
