"""The virtual extensometer (lmpgel/analysis/extensometer.py) reads only the dumps before the peak stress."""

from __future__ import annotations

import numpy as np
import pytest

import lmpgel
from lmpgel.analysis.extensometer import LINEAR_RANGE, moduli, strains
from lmpgel.analysis.readers import read_timeseries

GEL = {"youngs_modulus": 40.0, "fracture_strain": 0.5, "poisson_ratio": 0.45}


def test_no_dump_after_the_peak_enters_the_poisson_ratio(tmp_path):
    """A nu 0.45 gel pulled to fracture at 3 mm by rigid clamps (it breaks at their corners, at strain 0.33): after
    the break the pieces unload and the middle of the gauge passes back through the linear range; that dump must
    not count (a 1.5 mm pull read nu 0.57 from such dumps, docs/studies/fidelity.md). The Poisson ratio is the
    regression over the range's dumps before the peak, recomputed here from the dumps; taking the later one too
    gives another number (the case exercises the rule)."""
    run = lmpgel.run("tensile", GEL, out=tmp_path / "pull", progress=False, report=False, resolution=3.0,
                     restart_interval=0.0, clamps="rigid")
    series, _ = read_timeseries(run.folder)
    peak = int(series["stress"].to_numpy().argmax())
    low, high = (f * series["strain"].iloc[peak] for f in LINEAR_RANGE)
    rows = [r for r in strains(run.folder) if low <= r["axial"] <= high]
    before = [r for r in rows if r["step"] <= series["step"].iloc[peak]]
    assert len(rows) > len(before) >= 2, "the pull has no dump in the range after its peak: it tests nothing"

    def nu(chosen):
        return -np.polyfit([r["axial"] for r in chosen], [r["lateral"] for r in chosen], 1)[0]
    m = moduli(run.folder)
    assert m["dumps"] == len(before)
    assert m["poisson_ratio"] == pytest.approx(nu(before), rel=1e-12)
    assert abs(nu(rows) - nu(before)) > 1e-3
    # and it is the gel's: within 0.03 of the asked 0.45 with rigid clamps (measured 0.426; docs/poisson.md)
    assert m["poisson_ratio"] == pytest.approx(0.45, abs=0.03)
    assert run.summary["poisson_ratio"] == pytest.approx(m["poisson_ratio"], rel=1e-12)
