"""Real short runs shared by the report tests (one session, coarse resolution: seconds each).

Puncture: resolution 4 mm (298 particles), stroke 30 mm, 50 000 steps
(density scaling; the runner's quasi-static check stays well inside its limit).
Tensile: resolution 4 mm, default stroke (stops after fracture).
"""

import pytest

import lmpgel

CHEAP = {
    "puncture": dict(resolution=4.0, stroke=30.0, step_budget=50000),
    "tensile": dict(resolution=4.0, step_budget=50000),
}


@pytest.fixture(scope="session")
def paper_runs(tmp_path_factory):
    """``{(scene, material): run folder}`` for puncture and tensile, high and low cross-link."""
    base = tmp_path_factory.mktemp("paper-runs")
    runs = {}
    for scene, params in CHEAP.items():
        for material in ("high", "low"):
            result = lmpgel.run(scene, material, out=base / f"{scene}-{material}", progress=False, **params)
            runs[scene, material] = result.folder
    return runs
