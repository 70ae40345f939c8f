"""Fracture point, initial fracture and the modulus fit on synthetic curves with known answers.

The curves are sampled like a run's time series (0.05 mm rows). Tolerances:
positions to one row (the sampling), values exact where the peak is a sample,
within the noise amplitude where noise is added.
"""

import numpy as np
import pytest

from lmpgel.analysis import fracture_point, initial_fracture, largest_fall_before_peak, linear_fit
from lmpgel.analysis.fracture import _longest_fit, first_fracture, first_peak, prominent_peaks

U = np.arange(0.05, 40.0, 0.05)          # displacement [mm], as the time series rows
ROW = 0.05


def ramp_drop(u, peak_at, peak, tail=0.1, width=0.5):
    """Linear rise to ``peak`` at ``peak_at``, a fall over ``width`` to ``tail`` x peak, then flat."""
    rise = peak * u / peak_at
    fall = peak - (1 - tail) * peak * (u - peak_at) / width
    return np.where(u <= peak_at, rise, np.maximum(fall, tail * peak))


def test_single_peak():
    f = ramp_drop(U, 14.0, 1.0e5)
    fp = fracture_point(U, f)
    assert fp.fractured
    assert fp.position == pytest.approx(14.0, abs=ROW)
    assert fp.value == pytest.approx(1.0e5, rel=ROW / 14.0)
    assert fp.drop == pytest.approx(0.9, abs=0.01)
    assert initial_fracture(U, f) is None            # one peak only: no initial fracture


def test_double_peak_initial_then_final():
    """An initial-fracture peak (8 mm, 60 kN... units mN) with a burst of breaks, then the final, higher peak."""
    first = np.where(U <= 8.0, 6.0e4 * U / 8.0, np.maximum(6.0e4 - 4.0e4 * (U - 8.0), 4.0e4))
    recover = 4.0e4 + 1.0e4 * np.clip(U - 8.5, 0, None)           # stiffens again after the first drop
    f = np.where(U < 8.5, first, np.minimum(recover, ramp_drop(U, 14.0, 1.0e5) + 0 * U))
    f = np.where(U > 14.0, ramp_drop(U, 14.0, 1.0e5), f)
    broken = np.where(U >= 8.0, 12, 0) + np.where(U >= 14.0, 80, 0)   # a burst at each peak
    fp = fracture_point(U, f)
    assert fp.position == pytest.approx(14.0, abs=ROW) and fp.fractured
    init = initial_fracture(U, f, broken)
    assert init is not None
    assert init.position == pytest.approx(8.0, abs=ROW)
    assert init.value == pytest.approx(6.0e4, rel=0.01)
    assert init.burst >= 12
    # the same drop without a burst of broken bonds is not an initial fracture
    assert initial_fracture(U, f, np.where(U >= 14.0, 80, 0)) is None
    # whatever the thresholds: the first peak falls by 2e4 mN (6e4 to 4e4 over 0.5 mm), a fifth of 1e5
    fall, at = largest_fall_before_peak(U, f)
    assert fall == pytest.approx(0.2, rel=1e-9) and at == pytest.approx(8.0, abs=ROW)
    assert largest_fall_before_peak(U, 1.0e3 * U) == (0.0, None), "a rising curve never falls"


def test_initial_fracture_does_not_depend_on_the_output_interval():
    """The window and lead are distances: the same curve sampled every 0.01 mm or 0.2 mm gives the same answer
    (a window of 10 rows would be 0.1 mm at 0.01 mm rows, shorter than this 0.2 mm fall of 8 %)."""
    for row in (0.01, 0.05, 0.2):
        u = np.arange(row, 40.0, row)
        first = np.where(u <= 8.0, 6.0e4 * u / 8.0, np.maximum(6.0e4 - 4.0e4 * (u - 8.0), 4.0e4))
        f = np.where(u > 14.0, ramp_drop(u, 14.0, 1.0e5), np.maximum(first, np.minimum(
            4.0e4 + 1.0e4 * np.clip(u - 8.5, 0, None), 1.0e5)))
        broken = np.where(u >= 8.0, 12, 0) + np.where(u >= 14.0, 80, 0)
        init = initial_fracture(u, f, broken)
        assert init is not None, f"rows every {row} mm"
        assert init.position == pytest.approx(8.0, abs=row) and init.burst == 12


def test_noisy_plateau_then_fracture():
    """Rise, a noisy plateau (noise 1 %), a fall: the peak lies on the plateau, the noise is no initial fracture."""
    rng = np.random.default_rng(4)
    level = 5.0e4
    f = np.where(U < 5.0, level * U / 5.0, level)
    f = np.where(U > 20.0, np.maximum(level - level * (U - 20.0), 0.05 * level), f)
    f = f * (1 + 0.01 * rng.standard_normal(U.size))
    broken = np.cumsum(rng.random(U.size) < 0.02)        # a few scattered breaks, no burst
    fp = fracture_point(U, f)
    assert fp.fractured
    assert 5.0 <= fp.position <= 20.0
    assert fp.value == pytest.approx(level, rel=0.05)
    assert initial_fracture(U, f, broken) is None


def test_no_fracture():
    """A rising curve that never falls: the maximum is the last point and it is not a fracture."""
    f = 1.0e3 * U + 50.0 * U**2
    fp = fracture_point(U, f)
    assert not fp.fractured
    assert fp.index == U.size - 1 and fp.drop == 0.0
    assert initial_fracture(U, f) is None


def test_a_fall_without_broken_bonds_is_unloaded_not_a_fracture():
    """The same load curve: a fracture with a burst of breaks at the peak, unloading with none or two."""
    f = ramp_drop(U, 14.0, 1.0e5)
    burst = np.where(U >= 14.0, 40, 0)
    fp = fracture_point(U, f, broken=burst)
    assert fp.fractured and not fp.unloaded and fp.breaks == 40
    for few in (0, 2):                  # fewer than MIN_BREAKS (3): the sample slid or tipped away
        fp = fracture_point(U, f, broken=np.where(U >= 14.0, few, 0))
        assert not fp.fractured and fp.unloaded and fp.breaks == few
        assert fp.position == pytest.approx(14.0, abs=ROW), "the peak is still the highest load"
    rising = fracture_point(U, 1.0e3 * U, broken=np.zeros_like(U))
    assert not rising.fractured and not rising.unloaded, "no fall: neither"


def plateau(u, cut_at=5.0, cut=1.0e5, fall=0.15, level=0.9, top_at=20.0, top=1.05e5, end_fall_at=None):
    """A 3D flat punch: a rise to ``cut`` at ``cut_at``, a ``fall`` over 0.3 mm as the plug is cut (a burst
    of breaks), then a plateau near ``level`` x cut with a gentle bump to ``top`` at ``top_at``; optionally
    a final 60 % fall at ``end_fall_at``. Returns force and the cumulative broken bonds."""
    force = np.where(u <= cut_at, cut * u / cut_at, cut * (1 - fall * np.clip((u - cut_at) / 0.3, 0, 1)))
    settle = u > cut_at + 0.3
    bump = (top - level * cut) * np.exp(-((u - top_at) / 3.0) ** 2)
    force = np.where(settle, level * cut + bump, force)
    broken = np.where(u < cut_at - 0.05, 0, 12 + 2 * (u - cut_at)).astype(int)     # a burst, then steady breaks
    if end_fall_at is not None:
        force = np.where(u > end_fall_at, force * 0.4, force)
        broken = broken + np.where(u > end_fall_at, 40, 0)
    return force, broken


def test_puncture_point_on_a_plateau_where_the_papers_point_is_not_found():
    """The paper's fracture point is the highest force on the plateau, with no 30 % fall after it; the puncture
    point is where the punch cut in (exact peak rows: the values are samples)."""
    force, broken = plateau(U)
    paper = fracture_point(U, force, broken=broken)
    assert not paper.fractured and paper.position == pytest.approx(20.0, abs=ROW)
    found = first_peak(U, force, broken)
    assert found.position == pytest.approx(5.0, abs=ROW) and found.value == pytest.approx(1.0e5, rel=1e-9)
    assert found.fractured and found.breaks >= 12 and found.drop == pytest.approx(0.15, abs=0.01)


def test_puncture_point_and_the_papers_point_on_the_plateau():
    force, broken = plateau(U, end_fall_at=30.0)
    paper = fracture_point(U, force, broken=broken)
    assert paper.fractured and paper.position == pytest.approx(20.0, abs=ROW)     # somewhere on the plateau
    assert first_peak(U, force, broken).position == pytest.approx(5.0, abs=ROW)


def test_puncture_point_needs_a_burst_and_a_fall():
    force, broken = plateau(U)
    assert first_peak(U, force, np.zeros_like(broken)) is None             # a fall with no breaks: not a cut
    assert first_peak(U, *plateau(U, fall=0.02, level=0.98)) is None     # a 2 % dip (below 8 %) is noise
    single = ramp_drop(U, 14.0, 1.0e5)                     # 2D: one peak, the sample splits: the same point
    counts = np.where(U > 14.0, 50, 0)
    assert first_peak(U, single, counts).index == fracture_point(U, single, broken=counts).index


@pytest.mark.parametrize("seed", range(40))
def test_prominent_peaks_are_scipy_s(seed):
    # the peaks and right bases scipy.signal.find_peaks gives, row for row: noisy load curves with
    # plateaus (rounded values repeat), ties at the bases, and prominences around the threshold
    from scipy.signal import find_peaks
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 400))
    y = np.round(np.cumsum(rng.normal(0.2, 1.0, n)) + rng.normal(0, 0.5, n), int(rng.integers(0, 2)))
    threshold = float(rng.uniform(0, 0.3) * np.ptp(y))
    peaks, props = find_peaks(y, prominence=threshold)
    assert prominent_peaks(y, threshold) == list(zip(peaks.tolist(), props["right_bases"].tolist()))


def test_modulus_fit_linear_then_failing():
    """Linear (E = 800 kPa) to strain 0.2, then softening to a peak at 0.3 and failure: the fit finds E and stops
    in the softening, and states its range."""
    strain = np.arange(0.0, 0.4, 0.002)
    E = 800.0
    soft = E * 0.2 + E * (strain - 0.2) - 4000.0 * (strain - 0.2) ** 2
    stress = np.where(strain <= 0.2, E * strain, soft)
    stress = np.where(strain > 0.3, 0.0, stress)
    k_peak = int(np.argmax(stress))
    assert strain[k_peak] == pytest.approx(0.3, abs=0.003)
    fit = linear_fit(strain, stress)
    assert fit.slope == pytest.approx(E, rel=0.02)
    assert fit.x_range[0] == 0.0
    assert 0.19 <= fit.x_range[1] <= 0.26          # the fit ends where the softening shows
    assert fit.stop < k_peak and fit.r2 > 0.999
    # a coarser tolerance keeps more of the softening and a lower slope, never beyond the peak
    loose = linear_fit(strain, stress, tolerance=0.1)
    assert fit.x_range[1] <= loose.x_range[1] <= strain[k_peak]


def test_fit_ignores_an_offset_start():
    """A start-up offset (contact not yet closed) does not bias the slope: the fit has an intercept."""
    u = np.arange(0.0, 10.0, 0.05)
    f = 5.0e3 * u + 1.0e3
    assert linear_fit(u, f).slope == pytest.approx(5.0e3, rel=1e-9)


def test_fit_starts_after_a_start_up_plateau():
    """The loader's start-up wave holds the stress on a plateau before the rise (the default compression of a
    stiff gel: about 110 kPa to strain 0.015), and the rise stiffens (contacts close): no range from the first
    row fits, and the five rows the fit would fall back to lie on the plateau (a slope of 2 MPa). The fit
    starts past the toe instead: the initial slope E within 12 % (the curve's own tangent grows from E to
    1.24 E over the fitted range), over more than a quarter of the curve; a curve that fits from its first row
    keeps that start."""
    strain = np.arange(0.0, 0.4, 0.00125)
    E = 1.0e4
    stress = np.where(strain < 0.015, 110.0 + 2.0e3 * strain, E * strain * (1.0 + strain))
    stress[0] = 0.0
    assert not _longest_fit(strain, stress, 0.02, 5)[3]
    fit = linear_fit(strain, stress)
    assert fit.slope == pytest.approx(E, rel=0.12) and fit.start > 0
    assert fit.x_range[1] - fit.x_range[0] >= 0.25 * strain[-1] and fit.r2 > 0.99
    assert linear_fit(strain, E * strain).start == 0


def test_first_fracture_is_the_failure_a_densified_sample_tops():
    """A compression crushed past its failure: 28.6 kPa at strain 0.6, a fall to 12.6 (56 %) with 228 bonds
    broken, then densification to 52 kPa at the stroke's end (the GelMA example's hexagonal compression). The
    highest load has no fall after it; the first fracture is the failure. A fall with too few breaks, or one
    that the load climbs back above before 30 % of it, is no fracture; on a curve that rises to one peak and
    falls, it is the paper's fracture point."""
    strain = np.array([0.0, 0.2, 0.4, 0.6, 0.65, 0.7, 0.75, 0.8, 0.835])
    stress = np.array([0.0, 6.9, 13.5, 28.6, 12.6, 19.7, 30.0, 34.0, 52.5])
    broken = np.array([0, 0, 0, 0, 228, 228, 242, 350, 360])
    assert not fracture_point(strain, stress, broken=broken).fractured
    first = first_fracture(strain, stress, broken=broken)
    assert (first.index, first.value, first.breaks) == (3, 28.6, 228) and first.drop == pytest.approx(1 - 12.6 / 28.6)
    assert first_fracture(strain, stress, broken=np.minimum(broken, 2)) is None          # slid, not broke
    assert first_fracture([0, 1, 2, 3, 4], [0, 10, 8, 11, 2]).index == 3                 # 20 % only, then 82 %
    x, y = np.linspace(0, 1, 21), np.concatenate([np.linspace(0, 10, 15), np.linspace(9, 1, 6)])
    assert first_fracture(x, y).index == fracture_point(x, y).index == 14


def test_bad_input():
    with pytest.raises(ValueError, match="same length"):
        fracture_point([0, 1], [1])
    with pytest.raises(ValueError, match="empty"):
        fracture_point([], [])
