"""Stability over the hydrogel range of moduli, 1 kPa to 100 MPa (verification ladder, rung 5).

A 2D puncture of gels whose 2D modulus E t = sqrt(3) K (K_s = K_n, per
1 mm thickness) is 1 kPa, 1 MPa and 100 MPa, with strengths scaled along
(break elongation 1 mm, as the high cross-link preset), time step and
density scaling chosen automatically. Scaling K, n_bond and the mass by the
same factor leaves the equations of motion unchanged once forces are
divided by it, so a time-step choice that tracks the stiffness must give
the same run at every modulus: same steps, same peak force / K_n at the
same displacement, same quasi-static ratio, to round-off (1e-9 relative:
the numbers pass through different exponents only). A choice that failed
to track the stiffness would blow up (NaN, lost atoms) at one end or
crawl at the other. An instability creates energy: it shows as kinetic
energy beyond the work the punch has done, and, more finely, as an energy
budget that no longer closes (work = stored + dissipated, every term
measured on its own; docs/verification.md, rung 4). The closure must stay
within 5e-3 of the work, the whole-run bound of the energy-budget test
(measured 1.1e-3 without the post-peak drag, 7.2e-4 with it, the same at
every modulus). No particle may be lost: every dump holds every particle
at a finite position, none farther from its start than twice the stroke
(an escaping particle goes without bound; measured at most 1.2 x the
stroke, debris the punch pushes aside).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import lmpgel
from lmpgel.materials import material

MODULI = [1.0, 1e3, 1e5]     # 2D modulus per 1 mm thickness [kPa]
SETTINGS = dict(resolution=6.0, step_budget=12000, output_interval=0.5, dump_interval=10.0, restart_interval=0.0,
                report=False)
#: largest energy-budget closure over the work (tests/report/test_energy_budget.py, whole run)
CLOSURE = 5e-3


#: How each run ends, with the post-peak drag (lowest_mode_damping 1) and without it (0, the default).
#: Measured: without the drag the first burst of breaks (16 bonds, at 14.5 mm) throws the coarse sample
#: apart and the force falls to 0 (stop: fracture); with it the sample stays together under the punch and
#: carries the load to the end of the stroke (22 bonds broken, force still 93 % of its highest: stroke).
ENDS = {0.0: "fracture", 1.0: "stroke"}


@pytest.fixture(scope="module", params=sorted(ENDS), ids=lambda z: f"lowest_mode_damping={z:g}")
def runs(tmp_path_factory, request):
    root = tmp_path_factory.mktemp("stability")
    results = {}
    for modulus in MODULI:
        kn = modulus / math.sqrt(3)           # [mN/mm]: E t = sqrt(3) K_n [mN/mm] = E [kPa] x 1 mm
        gel = material("high", kn=kn, ks=kn, n_bond=kn * 1.0, s_bond=kn * 1.0)
        results[modulus] = (kn, lmpgel.run("puncture", gel, out=root / f"E{modulus:g}", progress=False,
                                           lowest_mode_damping=request.param, **SETTINGS))
    return request.param, results


def test_every_modulus_runs_to_its_end_without_blowing_up(runs):
    zeta, runs = runs
    for modulus, (kn, result) in runs.items():
        series = result.series
        assert result.reason == ENDS[zeta], f"{modulus} kPa: {result.reason}"
        assert result.summary["broken_tension"] + result.summary["broken_shear"] >= 16
        assert np.isfinite(series.to_numpy(dtype=float)).all(), f"{modulus} kPa: non-finite output"
        # an instability creates energy: the kinetic energy would outgrow the work the punch put in
        assert (series.kinetic_energy <= series.work).all(), f"{modulus} kPa: kinetic energy exceeds the work done"
        assert result.summary["energy_closure_error"] < CLOSURE, f"{modulus} kPa: the energy budget does not close"


def test_no_particle_is_lost(runs):
    _, runs = runs
    for modulus, (_, result) in runs.items():
        frames = result.frames()
        start, stroke = frames[0]["columns"], result.summary["last_displacement"]
        assert len(frames) >= 3, f"{modulus} kPa: {len(frames)} dumps"
        for frame in frames:
            atoms = frame["columns"]
            assert np.array_equal(atoms["id"], np.arange(1, result.summary["particles"] + 1)), \
                f"{modulus} kPa, step {frame['step']}: particles missing"
            travel = np.hypot(atoms["x"] - start["x"], atoms["y"] - start["y"])
            assert np.isfinite(travel).all() and travel.max() < 2 * stroke, \
                f"{modulus} kPa, step {frame['step']}: a particle travelled {travel.max():g} mm"


def test_the_run_is_the_same_at_every_modulus_once_forces_are_scaled(runs):
    (kn0, first), *others = runs[1].values()
    for kn, result in others:
        assert result.summary["steps"] == first.summary["steps"]
        assert result.summary["peak_force"] / kn == pytest.approx(first.summary["peak_force"] / kn0, rel=1e-9)
        assert result.summary["displacement_at_peak"] == pytest.approx(first.summary["displacement_at_peak"], rel=1e-9)
        ratio = "max_kinetic_over_strain_energy_before_peak"
        assert result.summary["quasi_static"][ratio] == pytest.approx(first.summary["quasi_static"][ratio], rel=1e-9)
        assert result.summary["mass_scale"] / kn == pytest.approx(first.summary["mass_scale"] / kn0, rel=1e-9)


def test_a_time_step_above_the_limit_is_refused_and_one_below_runs(tmp_path):
    """``timestep`` 10 % above the scene's stability limit is refused before anything runs, with the
    limit in the message; 10 % below it the run (the same density scaling) reaches its end with a
    closed energy budget. That the limit is the true one for a system where both are known is
    tests/engine/test_hard_cases.py (a bonded pair, above and below)."""
    from lmpgel.parameters import ParameterError
    from lmpgel.scenes import scene
    limit = scene("puncture", **{k: v for k, v in SETTINGS.items() if k != "report"}).timestep["limit"]
    with pytest.raises(ParameterError, match=r"timestep = \S+ s is above the stability limit") as refusal:
        lmpgel.run("puncture", out=tmp_path / "above", progress=False, timestep=1.1 * limit, **SETTINGS)
    assert f"{limit:.6g} s" in str(refusal.value)
    below = lmpgel.run("puncture", out=tmp_path / "below", progress=False, timestep=0.9 * limit, **SETTINGS)
    assert below.summary["timestep"] == pytest.approx(0.9 * limit, rel=1e-12)
    assert below.reason in ("fracture", "stroke")
    assert np.isfinite(below.series.to_numpy(dtype=float)).all()
    assert below.summary["energy_closure_error"] < CLOSURE
