"""Speed against error: the curve error on synthetic curves with known answers."""

import numpy as np
import pandas as pd
import pytest

from lmpgel.analysis import curve_error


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
