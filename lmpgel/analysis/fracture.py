"""Fracture points and the initial linear fit of load curves (pure numpy/scipy, no run folder needed).

Definitions (the paper, section 3, and docs/reports.md):

- **fracture point**: the highest force (stress) of the curve; its
  displacement is the *fracture distance* (strain: the *fracture strain*).
  The curve counts as fractured when, after that peak, the force falls by at
  least ``drop`` (default 30 %) of the peak and (where the broken bonds are
  known) at least ``MIN_BREAKS`` bonds have broken by the bottom of that
  fall; otherwise the maximum is only the largest load reached
  (``fractured = False``). A load that falls with fewer breaks is
  ``unloaded``: the sample slid, tipped over or buckled away from the punch.
- **initial fracture**: the first significant peak *before* the fracture
  point that is followed by a drop (its prominence is at least
  ``prominence`` x the peak force) together with a burst of broken bonds (at
  least ``min_burst`` bonds break between shortly before that peak and the
  bottom of the drop, and the drop happens within a few rows). Without a broken-bond count only the drop is checked.
- **crack length**: the total length of the crack network, the minimum
  spanning tree of the broken-bond midpoints without its edges longer than
  ``link`` (:func:`crack`; also the extent of the largest cluster).
- **quasi-static check**: the largest kinetic over strain energy before and
  after the peak, over the rows whose strain energy is at least ``floor``
  (10 %) of its largest value (:func:`kinetic_over_strain`).
- **modulus**: the slope of a straight line fitted (with intercept) to the
  initial part of the curve, from its first point to the furthest point
  before the peak for which the line still fits within ``tolerance``: both
  the root-mean-square residual and the mean residual of the last three
  points, over the range of the fitted values, stay below it. Where no
  range from the first point fits (a start-up transient, a toe region:
  the loader's start-up wave in a stiff compression), the fit starts at the
  first later row, within the first quarter of the rows before the peak,
  from which a line fits over at least a quarter of the curve's range to
  the peak (toe compensation, as test standards do; the quarter keeps the
  fit off a short plateau inside the toe). The fit range is part of the
  result.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

#: Fewest broken bonds that make a fall of the load a fracture, and an initial-fracture drop a burst
MIN_BREAKS = 3


@dataclass(frozen=True)
class FracturePoint:
    """The highest load of a curve and what happened after it.

    Attributes
    ----------
    index
        Row of the peak.
    position
        Displacement [mm] (or strain [-]) at the peak.
    value
        Peak force [mN] (or stress [kPa]).
    fractured
        Whether the load fell by at least the ``drop`` fraction after the peak, and (where the broken
        bonds are known) at least ``min_breaks`` bonds had broken by the bottom of that fall: a load
        that falls with no bond broken is a sample that slid, tipped over or buckled away from the
        punch, not a fracture.
    drop
        Largest fall after the peak as a fraction of the peak value.
    breaks
        Bonds broken from the start to the bottom of the fall (``None`` where not known).
    unloaded
        The load fell by ``drop`` but too few bonds had broken: not a fracture.
    """

    index: int
    position: float
    value: float
    fractured: bool
    drop: float
    breaks: int | None = None
    unloaded: bool = False

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class InitialFracture:
    """An initial-fracture peak: position, value, relative drop and bonds broken in its burst."""

    index: int
    position: float
    value: float
    drop: float
    burst: int | None

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class LinearFit:
    """A straight line ``y = slope x + intercept`` fitted over ``x_range`` (rows ``start``..``stop`` inclusive)."""

    slope: float
    intercept: float
    start: int
    stop: int
    x_range: tuple[float, float]
    y_range: tuple[float, float]
    r2: float
    tolerance: float

    @property
    def points(self) -> int:
        return self.stop - self.start + 1

    def __call__(self, x):
        return self.slope * np.asarray(x) + self.intercept

    def as_dict(self) -> dict:
        return asdict(self)


def _arrays(position, value):
    x = np.asarray(position, dtype=float)
    y = np.asarray(value, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"position and value must be 1-D of the same length ({x.shape} vs {y.shape})")
    if x.size == 0:
        raise ValueError("empty curve")
    return x, y


def fracture_point(position, value, drop: float = 0.3, broken=None, min_breaks: int = MIN_BREAKS) -> FracturePoint:
    """The fracture point of a load curve: the highest value and whether the load fell after it.

    Parameters
    ----------
    position
        Displacement [mm] or strain [-], increasing.
    value
        Force [mN] or stress [kPa].
    drop
        Fall after the peak, as a fraction of the peak, that makes the peak a fracture.
    broken
        Cumulative count of broken bonds per row (optional: without it only the fall is checked).
    min_breaks
        Fewest bonds broken by the bottom of the fall for a fracture.

    Examples
    --------
    >>> fp = fracture_point([0, 1, 2, 3], [0, 5, 10, 1])
    >>> fp.position, fp.value, fp.fractured
    (2.0, 10.0, True)
    >>> fracture_point([0, 1, 2, 3], [0, 5, 10, 1], broken=[0, 0, 0, 1]).unloaded
    True
    """
    x, y = _arrays(position, value)
    k = int(np.argmax(y))
    peak = float(y[k])
    bottom = k + int(np.argmin(y[k:]))
    fall = (peak - float(y[bottom])) / peak if peak > 0 else 0.0
    fell = bool(peak > 0 and fall >= drop)
    breaks = None if broken is None else int(np.asarray(broken)[bottom])
    enough = breaks is None or breaks >= min_breaks
    return FracturePoint(k, float(x[k]), peak, fell and enough, float(fall), breaks, fell and not enough)


def first_fracture(position, value, drop: float = 0.3, broken=None,
                   min_breaks: int = MIN_BREAKS) -> FracturePoint | None:
    """The first peak the paper's rule makes a fracture: the load falls by ``drop`` of it, with at least
    ``min_breaks`` bonds broken by the bottom of that fall (where ``broken`` is known), before it climbs above
    the peak again.

    The failure of a compressed sample: crushed past it, a squat sample densifies and its stress may climb
    above the failure's, so that the highest load (:func:`fracture_point`) is no failure at all. Where the
    highest load is the first such peak, both are the same point. ``None`` where no peak is one.

    >>> first_fracture([0, 1, 2, 3, 4, 5], [0, 5, 3, 8, 12, 13]).position
    1.0
    >>> first_fracture([0, 1, 2, 3], [0, 5, 4, 6]) is None
    True
    """
    x, y = _arrays(position, value)
    counts = None if broken is None else np.asarray(broken)
    for k in range(1, y.size - 1):
        if not (y[k] > 0 and y[k] >= y[k - 1] and y[k] > y[k + 1]):       # a peak (a plateau's last row)
            continue
        above = np.nonzero(y[k + 1:] > y[k])[0]
        end = k + 1 + int(above[0]) if above.size else y.size
        bottom = k + int(np.argmin(y[k:end]))
        fall = float((y[k] - y[bottom]) / y[k])
        breaks = None if counts is None else int(counts[bottom])
        if fall >= drop and (breaks is None or breaks >= min_breaks):
            return FracturePoint(k, float(x[k]), float(y[k]), True, fall, breaks, False)
    return None


def initial_fracture(position, value, broken=None, prominence: float = 0.08, min_burst: int = MIN_BREAKS,
                     lead: float = 0.1, window: float = 0.5) -> InitialFracture | None:
    """The first significant peak before the highest one, followed by a drop and a burst of breaks.

    Parameters
    ----------
    position, value
        The load curve.
    broken
        Cumulative count of broken bonds per row (optional: without it only the drop is checked).
    prominence
        Smallest prominence of the peak (scipy's: height above the higher of the two bases), and
        smallest fall within ``window`` after it, as fractions of the curve's highest value.
    min_burst
        Fewest bonds that must break from ``lead`` before the peak to the bottom of the drop.
    lead
        Distance (units of ``position``, mm) before the peak included in the burst, and at least
        the row before it (breaks start as the load peaks).
    window
        Distance after the peak within which the drop must happen (a fracture is sudden). Both
        are distances, not rows, so the answer does not depend on the output interval.

    Returns
    -------
    InitialFracture or None
        ``None`` where there is no such peak.
    """
    x, y = _arrays(position, value)
    top = int(np.argmax(y))
    if top < 2 or y[top] <= 0:
        return None
    found = _first_peak_with_burst(x, y, top, broken, prominence, min_burst, lead, window)
    return None if found is None else InitialFracture(*found)


def first_peak(position, value, broken=None, prominence: float = 0.08, min_burst: int = MIN_BREAKS,
               lead: float = 0.1, window: float = 0.5) -> FracturePoint | None:
    """The first peak of the whole curve followed by a fall and a burst of broken bonds.

    The puncture point of a texture-analysis test (the punch cuts in: in 3D the force then settles
    on a plateau, where the highest force of :func:`fracture_point` is anywhere or nowhere) and the
    failure of a compressed sample. The same rule as :func:`initial_fracture` (``prominence``,
    ``min_burst``, ``lead``, ``window``), over every row instead of those before the highest value.
    ``None`` where there is no such peak.

    >>> first_peak([0, 1, 2, 3, 4, 5, 6], [0, 5, 10, 8, 9, 9.5, 9], broken=[0, 0, 1, 9, 12, 14, 15],
    ...            window=1.0).position
    2.0
    """
    x, y = _arrays(position, value)
    if x.size < 3 or y.max() <= 0:
        return None
    found = _first_peak_with_burst(x, y, x.size - 1, broken, prominence, min_burst, lead, window)
    if found is None:
        return None
    k, at, peak, fall, burst = found
    return FracturePoint(k, at, peak, True, fall, burst)


def prominent_peaks(y, prominence: float) -> list[tuple[int, int]]:
    """(peak row, right base row) of every local maximum of ``y`` with at least this prominence.

    What ``scipy.signal.find_peaks(y, prominence=...)`` returns with its ``right_bases`` (a plateau's
    peak is its middle row, rounded down; a base is the lowest row before the curve rises above the
    peak, the nearest one where several are as low), without importing scipy.signal: that import
    took 1.2 s of every run and report (tests/analysis/test_fracture.py compares both).
    """
    y = np.asarray(y, dtype=float)
    found, i, last = [], 1, y.size - 1
    while i < last:
        if y[i - 1] < y[i]:
            ahead = i + 1
            while ahead < last and y[ahead] == y[i]:
                ahead += 1
            if y[ahead] < y[i]:
                peak = (i + ahead - 1) // 2
                (_, left_min), (right, right_min) = _base(y, peak, -1), _base(y, peak, 1)
                if y[peak] - max(left_min, right_min) >= prominence:
                    found.append((peak, right))
                i = ahead
        i += 1
    return found


def _base(y, peak: int, step: int) -> tuple[int, float]:
    """(row, value) of the lowest point from ``peak`` in direction ``step`` before the curve rises above it."""
    row, lowest, i = peak, y[peak], peak
    while 0 <= i < y.size and y[i] <= y[peak]:
        if y[i] < lowest:
            row, lowest = i, y[i]
        i += step
    return row, lowest


def _first_peak_with_burst(x, y, top, broken, prominence, min_burst, lead, window):
    """(row, position, value, fall, burst) of the first peak up to row ``top`` with a fall of at least
    ``prominence`` x the highest value within ``window`` after it and ``min_burst`` breaks; else ``None``."""
    head = y[:top + 1]
    highest = float(y.max())
    counts = None if broken is None else np.asarray(broken, dtype=float)
    for k, right in prominent_peaks(head, prominence * highest):
        if k >= top:
            continue
        slack = 1e-9 * max(abs(x[k]), 1.0)     # rows exactly window / lead away are in (round-off)
        end = min(right, int(np.searchsorted(x, x[k] + window + slack, side="right")) - 1)
        bottom = k + int(np.argmin(head[k:end + 1]))
        if head[k] - head[bottom] < prominence * highest:
            continue
        fall = (head[k] - head[bottom]) / head[k] if head[k] > 0 else 0.0
        burst = None
        if counts is not None:
            start = min(int(np.searchsorted(x, x[k] - lead - slack)), max(k - 1, 0))   # at least one row back
            burst = int(counts[bottom] - counts[start])
            if burst < min_burst:
                continue
        return int(k), float(x[k]), float(head[k]), float(fall), burst
    return None


def largest_fall_before_peak(position, value, window: float = 0.5) -> tuple[float, float | None]:
    """The largest fall of the load within ``window`` after any row before its highest value, over that value,
    and where it starts (``None`` for a curve that never falls before its peak).

    The threshold-free measure behind :func:`initial_fracture`: whether the high gel's dips before its
    final peak are larger than the low gel's does not depend on the 8 % prominence chosen there.

    >>> largest_fall_before_peak([0, 1, 2, 3, 4], [0, 4, 3, 10, 1], window=1.0)
    (0.1, 1.0)
    """
    x, y = _arrays(position, value)
    top = int(np.argmax(y))
    if top < 1 or y[top] <= 0:
        return 0.0, None
    slack = 1e-9 * max(abs(float(x[top])), 1.0)
    ends = np.minimum(np.searchsorted(x, x[:top] + window + slack, side="right"), top + 1)
    falls = np.array([y[i] - y[i:end].min() for i, end in enumerate(ends)])
    k = int(np.argmax(falls))
    return (float(falls[k] / y[top]), float(x[k])) if falls[k] > 0 else (0.0, None)


def linear_fit(position, value, stop: int | None = None, tolerance: float = 0.02, min_points: int = 5,
               start: int = 0) -> LinearFit:
    """Fit the initial linear part of a curve (see the module docstring).

    Parameters
    ----------
    position, value
        The curve (e.g. strain [-] and stress [kPa]).
    stop
        Last row that may be used (default: the row of the highest value).
    tolerance
        Largest root-mean-square residual, as a fraction of the fitted values' range.
    min_points
        Fewest rows in the fit.
    start
        First row of the fit (where nothing from it fits, the fit may start later: the module docstring).

    Examples
    --------
    >>> fit = linear_fit(np.linspace(0, 1, 11), 3 * np.linspace(0, 1, 11))
    >>> round(fit.slope, 6), fit.x_range
    (3.0, (0.0, 1.0))
    """
    x, y = _arrays(position, value)
    if stop is None:
        stop = int(np.argmax(y))
    stop = min(stop, x.size - 1)
    if stop - start + 1 < min_points:
        stop = min(x.size - 1, start + min_points - 1)
    if stop - start + 1 < 2:
        raise ValueError(f"too few points for a linear fit ({stop - start + 1})")
    first = start
    end, a, b, fits = _longest_fit(x[first:stop + 1], y[first:stop + 1], tolerance, min_points)
    if not fits:        # from the first later row a line fits from, over at least a quarter of the curve to the
        # peak (past the toe, and not along a plateau within it); else the fewest rows from the first row
        for k in range(start + 1, start + 1 + (stop - start) // 4):
            later = _longest_fit(x[k:stop + 1], y[k:stop + 1], tolerance, min_points)
            if later[3] and x[k + later[0]] - x[k] >= 0.25 * (x[stop] - x[start]):
                first, (end, a, b, _) = k, later
                break
    xs, ys = x[first:first + end + 1], y[first:first + end + 1]
    fitted = a * xs + b
    ss_tot = float(((ys - ys.mean()) ** 2).sum())
    r2 = 1.0 - float(((ys - fitted) ** 2).sum()) / ss_tot if ss_tot > 0 else 1.0
    return LinearFit(float(a), float(b), first, first + end, (float(xs[0]), float(xs[-1])),
                     (float(ys.min()), float(ys.max())), r2, tolerance)


def _longest_fit(xs: np.ndarray, ys: np.ndarray, tolerance: float,
                 min_points: int) -> tuple[int, float, float, bool]:
    """(last row, slope, intercept, whether it fits within ``tolerance``) of the longest range from row 0 that a
    straight line fits; where none does, the fewest rows allowed (and False)."""
    # running sums: every candidate end in one pass
    n = np.arange(1, xs.size + 1, dtype=float)
    sx, sy = np.cumsum(xs), np.cumsum(ys)
    sxx, sxy, syy = np.cumsum(xs * xs), np.cumsum(xs * ys), np.cumsum(ys * ys)
    with np.errstate(invalid="ignore", divide="ignore"):
        vx = sxx - sx * sx / n
        slope = (sxy - sx * sy / n) / vx
        intercept = (sy - slope * sx) / n
        sse = syy - 2 * slope * sxy - 2 * intercept * sy + slope**2 * sxx + 2 * slope * intercept * sx + n * intercept**2
        rms = np.sqrt(np.maximum(sse, 0.0) / n)
        span = np.abs(slope) * (xs - xs[0])          # range of the fitted values over each candidate range
        # mean residual of the last `tail` points: a curve that bends away from the line shows it there first
        tail = 3
        lag = np.concatenate([np.zeros(tail), sx[:-tail]]) if xs.size > tail else np.zeros(xs.size)
        lag_y = np.concatenate([np.zeros(tail), sy[:-tail]]) if xs.size > tail else np.zeros(xs.size)
        m = np.minimum(n, tail)
        end_residual = ((sy - lag_y) - slope * (sx - lag) - intercept * m) / m
        ratio = np.maximum(rms, np.abs(end_residual)) / span
    ok = np.nonzero((n >= min(min_points, xs.size)) & np.isfinite(ratio) & (ratio <= tolerance))[0]
    end = int(ok[-1]) if ok.size else min(min_points, xs.size) - 1
    return end, float(slope[end]), float(intercept[end]), bool(ok.size)


@dataclass(frozen=True)
class Crack:
    """The cracks traced by the broken-bond midpoints.

    Attributes
    ----------
    length
        Total length of the crack network [mm]: the minimum spanning tree of the midpoints, without its
        edges longer than ``link`` (so the branches of a V-shaped crack add up whether or not they meet,
        and a stray break far from the crack adds nothing).
    extent
        Largest distance between two midpoints of the largest cluster [mm] (0 for fewer than two).
    breaks
        Broken bonds in the largest cluster.
    clusters
        Number of clusters of the broken bonds (midpoints linked when closer than ``link``).
    lowest
        Lowest y of a midpoint of the largest cluster [mm] (how deep the crack reaches).
    """

    length: float
    extent: float
    breaks: int
    clusters: int
    lowest: float | None

    def as_dict(self) -> dict:
        return asdict(self)


def crack(points, link: float) -> Crack:
    """The cracks of a set of broken-bond midpoints (``breaks.txt`` x, y[, z]).

    Parameters
    ----------
    points
        Midpoints [mm], shape (n, 2) or (n, 3).
    link
        Two midpoints closer than this [mm] are on the same crack. Neighbouring broken bonds of one
        crack are less than a particle diameter apart; the post-peak study uses two mean diameters.

    >>> c = crack([[0, 0], [1, 0], [2, 0], [10, 0]], link=1.5)
    >>> c.length, c.extent, c.breaks, c.clusters
    (2.0, 2.0, 3, 2)
    """
    from scipy.sparse import coo_matrix  # noqa: PLC0415
    from scipy.sparse.csgraph import connected_components, minimum_spanning_tree  # noqa: PLC0415
    from scipy.spatial import cKDTree  # noqa: PLC0415
    from scipy.spatial.distance import pdist  # noqa: PLC0415
    p = np.asarray(points, dtype=float).reshape(len(points), -1) if len(points) else np.zeros((0, 2))
    if len(p) == 0:
        return Crack(0.0, 0.0, 0, 0, None)
    pairs = cKDTree(p).query_pairs(link, output_type="ndarray")
    lengths = np.linalg.norm(p[pairs[:, 0]] - p[pairs[:, 1]], axis=1) if len(pairs) else np.zeros(0)
    # coincident midpoints (length 0) would be dropped by the sparse graph: give them a tiny length
    graph = coo_matrix((np.maximum(lengths, 1e-12 * link), (pairs[:, 0], pairs[:, 1])), shape=(len(p), len(p)))
    count, label = connected_components(graph, directed=False)
    tree = minimum_spanning_tree(graph.tocsr())
    largest = p[label == int(np.bincount(label).argmax())]
    extent = float(pdist(largest).max()) if len(largest) > 1 else 0.0
    return Crack(float(tree.sum()), extent, int(len(largest)), int(count), float(largest[:, 1].min()))


def kinetic_over_strain(kinetic, strain, peak: int, floor: float = 0.1) -> tuple[float | None, float | None]:
    """The largest kinetic / strain energy before (rows up to ``peak``) and after the peak (rows after it).

    Only rows whose strain energy is at least ``floor`` of its largest value count: the punch or clamps
    start at full speed (a start-up transient), and after a complete fracture little strain energy is
    left to compare with. ``None`` where no row counts. The ``quasi_static`` check of ``results.json``
    (:class:`~lmpgel.analysis.QuasiStatic`, docs/scenes.md) is this rule about the peak force: the ratio
    before it is judged against ``quasi_static_limit``, the one after it reported.

    >>> kinetic_over_strain([0, 1, 1, 5, 0], [0, 10, 20, 10, 1], peak=2)
    (0.1, 0.5)
    """
    k, e = np.asarray(kinetic, dtype=float), np.asarray(strain, dtype=float)
    counted = e >= floor * (e.max() if e.size else 0.0)
    counted &= e > 0
    def worst(rows):
        return float((k[rows] / e[rows]).max()) if rows.any() else None
    index = np.arange(e.size)
    return worst(counted & (index <= peak)), worst(counted & (index > peak))


def moved_apart(a, b, distance: float) -> float:
    """The fraction of particles whose positions in two pictures of the same sample differ by more than
    ``distance`` [mm] (rows are the same particles; rows with a NaN in either are left out)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    shown = np.isfinite(a).all(axis=1) & np.isfinite(b).all(axis=1)
    if not shown.any():
        return float("nan")
    return float((np.linalg.norm(a[shown] - b[shown], axis=1) > distance).mean())
