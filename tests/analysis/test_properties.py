"""The properties of results.json from the analysis: the quasi-static check on a run folder's series."""

from __future__ import annotations

import json

import pytest

from lmpgel.analysis import QuasiStatic

COLUMNS = ("step", "displacement", "force", "stress", "strain_energy", "kinetic_energy", "bonds_intact",
           "broken_tension", "broken_shear")


def test_quasi_static_is_judged_before_the_peak_force_and_reported_after(tmp_path):
    """Rows from 10 % of the largest strain energy: before the peak (row 3) 0.5/10 and 0.2/20 count, 0.9/0.5
    does not (start-up); after it 4/8 counts and 1/1 does not. Exact ratios of the written numbers."""
    (tmp_path / "parameters.json").write_text(json.dumps({"scene": "puncture",
                                                          "parameters": {"quasi_static_limit": {"value": 0.04}}}))
    rows = [(10, 0.1, 1.0, 0.5, 0.9), (20, 0.2, 2.0, 10.0, 0.5), (30, 0.3, 3.0, 20.0, 0.2),
            (40, 0.4, 5.0, 20.0, 0.1), (50, 0.5, 1.0, 8.0, 4.0), (60, 0.6, 0.5, 1.0, 1.0)]
    lines = [" ".join(COLUMNS)] + [f"{s} {u} {f} {f} {e} {k} 10 0 0" for s, u, f, e, k in rows]
    (tmp_path / "series.txt").write_text("\n".join(lines) + "\n")
    check = QuasiStatic(tmp_path).run().summary()
    assert check == {"max_kinetic_over_strain_energy_before_peak": pytest.approx(0.05), "limit": 0.04,
                     "ok": False, "max_kinetic_over_strain_energy_after_peak": pytest.approx(0.5)}


def test_results_give_the_fracture_energy_of_the_broken_cross_sections(tmp_path):
    """A hexagonal 2D lattice has one diameter d, so every broken bond opens d x t: the fracture energy in
    results.json is the released energy over (broken bonds x d x t), counted here from breaks.txt's rows and the
    resolution, not from the radii the analysis reads. Exact up to round-off (1e-9)."""
    import lmpgel
    from lmpgel.runfolder import RunFolder
    result = lmpgel.run("tensile", "high", out=tmp_path / "t", progress=False, report=False, resolution=4.0,
                        step_budget=8000, restart_interval=0.0)
    broken = len(RunFolder(result.folder).breaks)
    released = float(result.series["released_broken"].iloc[-1])
    assert broken > 0 and result.summary["broken_cross_section"] == pytest.approx(broken * 4.0 * 1.0, rel=1e-9)
    assert result.summary["fracture_energy"] == pytest.approx(released / (broken * 4.0), rel=1e-9)
    assert result.summary["units"]["fracture_energy"] == "J/m^2"
