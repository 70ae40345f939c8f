"""Speed against error: the curve error on synthetic curves with known answers."""

import numpy as np
import pandas as pd
import pytest

from lmpgel.analysis import curve_error
from lmpgel.scenes import scene_class


def curve(x, y):
    return pd.DataFrame({"displacement": x, "force": y})


X = np.linspace(0.0, 10.0, 101)
REFERENCE = curve(X, 3.0 * X)           # peak 30 at x = 10


def test_identical_curves_have_no_error():
    assert curve_error(REFERENCE, REFERENCE, stop=10.0) == 0.0


def test_constant_offset_is_offset_over_peak():
    # force + 1.5 everywhere: RMS difference 1.5, over the peak 30
    assert curve_error(curve(X, 3.0 * X + 1.5), REFERENCE, stop=10.0) == pytest.approx(0.05, rel=1e-12)


def test_other_rows_are_interpolated_onto_the_reference():
    # a coarser curve of the same straight line: linear interpolation is exact
    coarse = np.linspace(0.0, 10.0, 7)
    assert curve_error(curve(coarse, 3.0 * coarse), REFERENCE, stop=10.0) == pytest.approx(0.0, abs=1e-12)


def test_only_up_to_stop_and_to_the_curve_s_end():
    # differs only beyond x = 5: no error up to 5; a curve ending at 4 is compared up to 4 only
    bent = curve(X, np.where(X > 5.0, 0.0, 3.0 * X))
    assert curve_error(bent, REFERENCE, stop=5.0) == 0.0
    assert curve_error(bent[X <= 4.0], REFERENCE, stop=10.0) == 0.0
    # a relative slope error e gives RMS e * 3 * sqrt(mean(x^2)) over the peak 30
    e, x = 0.1, X[X <= 5.0]
    expected = e * 3.0 * np.sqrt(np.mean(x**2)) / 30.0
    assert curve_error(curve(X, (1 + e) * 3.0 * X), REFERENCE, stop=5.0) == pytest.approx(expected, rel=1e-12)


def test_no_common_range_is_an_error():
    with pytest.raises(ValueError, match="no common displacement range"):
        curve_error(curve([-2.0, -1.0], [1.0, 2.0]), curve([0.5, 1.0], [1.0, 2.0]), stop=1.0)


def test_knob_summary_sets_the_error_of_the_seed_mean_beside_the_seed_spread():
    from lmpgel.analysis import knob_summary
    # two seeds at two budgets: seed values (10, 12) at the reference, (11, 12) at the cheaper one
    table = pd.DataFrame({
        "seed": [1, 1, 2, 2], "step_budget": [100, 400, 100, 400], "reference": [False, True, False, True],
        "particles": [10] * 4, "steps": [100, 400, 100, 400], "wall_time": [1.0, 4.0, 3.0, 4.0],
        "particle_steps_per_second": [1e3, 1e3, 1e3, 1e3], "kinetic_over_strain": [0.02, 0.01, 0.03, 0.01],
        "peak_force": [11.0, 10.0, 12.0, 12.0], "error_peak_force": [0.1, 0.0, 0.0, 0.0],
        "poisson_ratio": [0.01, 0.0, 0.03, 0.02], "error_poisson_ratio": [0.01, 0.0, 0.01, 0.0]})
    s = knob_summary(table, "step_budget").set_index("step_budget")
    assert s.loc[100, "error_peak_force"] == pytest.approx(11.5 / 11.0 - 1, rel=1e-12)   # means 11.5 against 11
    assert s.loc[100, "worst_peak_force"] == pytest.approx(0.1) and s.loc[400, "worst_peak_force"] == 0.0
    assert s.loc[400, "spread_peak_force"] == pytest.approx(np.std([10, 12], ddof=1) / 11.0, rel=1e-12)
    assert s.loc[100, "wall_time_ratio"] == pytest.approx(0.5) and s.loc[100, "kinetic_over_strain"] == 0.03
    assert bool(s.loc[400, "reference"]) and s.loc[100, "seeds"] == "1 2"
    # a Poisson ratio (near 0 here): the mean's difference and the sd itself, not fractions of 0.01
    assert s.loc[100, "error_poisson_ratio"] == pytest.approx(0.02 - 0.01, abs=1e-12)
    assert s.loc[400, "spread_poisson_ratio"] == pytest.approx(np.std([0.0, 0.02], ddof=1), rel=1e-12)


def test_the_study_compares_the_numbers_after_the_peak_and_zero_against_zero_is_no_error():
    from lmpgel.analysis.convergence import error_of, quantities, relative_error
    from lmpgel.fidelity import POST_PEAK
    profile = {"x": "displacement", "fit": {"name": "stiffness"}}
    assert quantities(profile) == ("peak_force", "fracture_distance", "stiffness", "strain_energy_at_fracture",
                                   *POST_PEAK)
    # the tensile test's extensometer: its Poisson ratio is compared too (results.json's)
    tensile = scene_class("tensile").profile(2).as_dict()
    assert quantities(tensile) == ("peak_force", "fracture_strain", "modulus", "strain_energy_at_fracture",
                                   "poisson_ratio", *POST_PEAK)
    assert error_of("poisson_ratio", 0.012, -0.02) == pytest.approx(0.032)     # a difference: nu may be near 0
    assert error_of("peak_force", 3.0, 2.0) == 0.5
    assert relative_error(0, 0) == 0.0           # no bond broke in shear in either run
    assert relative_error(3, 0) is None          # only the reference is 0: no relative error
    assert relative_error(None, 2.0) is None
    assert relative_error(3.0, 2.0) == 0.5
