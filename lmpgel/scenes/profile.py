"""What a scene says about itself: how its runs are analysed and drawn (its *profile*).

A scene declares its profile (:meth:`lmpgel.scenes.Scene.profile`); the
runner writes it, with the scene's resolved geometry, into the run folder's
``parameters.json`` (``profile``, ``geometry``), and the analysis and the
report read both from there: they never test a scene's name and never keep
copies of a scene's defaults. Everything here is plain data (JSON through
:func:`dataclasses.asdict`).

>>> from lmpgel.scenes import scene_class
>>> scene_class("tensile").profile(2).fit.name
'modulus'
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

@dataclass(frozen=True)
class Fit:
    """The initial straight-line fit of the load curve: ``y`` against ``x``, its slope reported as ``name``."""

    name: str          #: results.json key of the slope: "modulus" or "stiffness"
    x: str             #: column: "strain" or "displacement"
    y: str             #: column: "stress" or "force"
    unit: str          #: unit of the slope
    text: str          #: what the slope is, for tables

    @property
    def range_key(self) -> str:
        """results.json key of the fit range: ``modulus_fit_strain``, ``stiffness_fit_displacement``."""
        return f"{self.name}_fit_{self.x}"


@dataclass(frozen=True)
class Point:
    """A point of the load curve the scene reports.

    ``rule`` is ``"paper"`` (the highest load, a fracture if it falls by 30 % after it with bonds
    broken), ``"first_fracture"`` (the first peak that rule makes a fracture: a compressed sample's
    failure, which densification may top; none where there is no such peak) or ``"first_peak"``
    (the first peak followed by a fall and a burst of broken bonds: the puncture point of a texture
    analyser; none where there is no such peak). The first
    point of a profile is *the* fracture point, by the paper's rule: ``peak_force``,
    ``peak_stress`` and ``fracture_distance`` (``fracture_strain``) are its values. Every further
    point is reported as ``<name>_force``, ``<name>_stress``, ``<name>_distance`` (and
    ``<name>_strain``), ``None`` where it is not found.
    """

    name: str
    rule: str
    text: str


#: How a point is found (:class:`Point`).
RULES = ("paper", "first_fracture", "first_peak")
#: The paper's fracture point (puncture, tension).
PAPER = Point("fracture", "paper", "fracture point (the paper's: highest force, 30 % fall after it)")


@dataclass(frozen=True)
class DepthWork:
    """The work of the loader up to a stated depth, ``depth`` times a scene parameter (``of``: the punch
    width), reported as ``<name>`` [uJ] with ``<name>_depth`` [mm].

    Where the highest force is one tooth of a serrated plateau (the 3D flat punch cutting a plug), a step
    budget or a seed flips which tooth is highest; the area under the curve to a fixed depth does not depend on
    one tooth (docs/reports.md, "The work of the punch"). ``None`` where the run stopped before that depth.
    """

    name: str
    depth: float
    of: str
    text: str


@dataclass(frozen=True)
class PureShear:
    """Rivlin and Thomas's toughness from a run of two strips (:mod:`lmpgel.scenes.pure_shear`): the strain
    energy density W of the unnotched strip, the integral of its ``stress`` column over the profile's strain,
    at the notched strip's fracture point, times the clamp gap (``gap``, a key of the run's geometry)."""

    stress: str
    gap: str


@dataclass(frozen=True)
class Loader:
    """A loader (punch, substrate, clamp, platen) and how a picture draws it.

    ``draw`` names its :class:`Drawing`: ``"block"`` (a rigid body: a rectangle over ``x`` and ``y``),
    ``"plane"`` (a wall whose face is ``y[0]``, on the ``side`` "below" or "above" it), ``"held"``
    (particles held rigidly: a box around the particles whose initial centres lie in the ``y`` range,
    ``None`` an open end), or one a scene module defines. Entries of ``x`` and ``y`` are numbers or
    keys of the run's geometry. The loader moves by ``motion`` times the loading displacement along
    y. A loader with ``when`` is there only in runs whose geometry has that key true (compression's
    bonded layers).
    """

    name: str
    draw: str
    y: tuple
    x: tuple | None = None
    side: str = ""
    motion: float = 0.0
    when: str | None = None


#: The drawings of loaders by name (:class:`Drawing` subclasses register themselves by being defined).
DRAWINGS: dict[str, "Drawing"] = {}


class Drawing:
    """How a picture places a kind of loader in a frame and draws it (a :class:`Loader`'s ``draw`` names it).

    A subclass with a ``name`` is in :data:`DRAWINGS` once defined, so a new shape (a bending test's
    roller) is one class beside its scene: :meth:`place` finds where the loader is in a frame, from the
    run's geometry and the particles, and :meth:`plot` draws what it placed (:class:`lmpgel.analysis.Morphology`).
    """

    name = ""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.name:
            DRAWINGS[cls.name] = cls()

    def place(self, loader: dict, at, shift: float, initial: dict, positions) -> dict | None:
        """The loader's extent in a frame (``None``: not in it).

        ``loader`` is the profile's entry (:class:`Loader` as a mapping), ``at(entry)`` an entry of its
        ``x`` or ``y`` as a number (``None`` stays ``None``), ``shift`` its displacement along y [mm],
        ``initial`` the sample at step 0 (``positions``, ``radius``), ``positions`` the frame's [mm].
        """
        raise NotImplementedError

    def plot(self, ax, placed: dict, band: float, lo, hi) -> tuple:
        """Draw ``placed`` on ``ax`` (a plane wall ``band`` thick) and return the picture's limits ``lo``, ``hi``
        grown to show it."""
        raise NotImplementedError


def drawing(name: str) -> Drawing:
    """The registered :class:`Drawing` called ``name``."""
    if name not in DRAWINGS:
        raise ValueError(f"unknown drawing {name!r} ({', '.join(DRAWINGS)})")
    return DRAWINGS[name]


#: The colour of a loader a picture draws over the sample (walls are grey).
LOADER_COLOUR = "#4263eb"


class Block(Drawing):
    """A rigid body: a rectangle over ``x`` and ``y``, moving with the loading (a punch)."""

    name = "block"

    def place(self, loader, at, shift, initial, positions):
        (x0, x1), (y0, y1) = (at(e) for e in loader["x"]), (at(e) for e in loader["y"])
        return {"x0": x0, "x1": x1, "y0": y0 + shift, "y1": y1 + shift}

    def plot(self, ax, placed, band, lo, hi):
        return _box(ax, placed, 0.85, lo, hi)


class Plane(Drawing):
    """A wall whose face is ``y[0]``: a grey band beyond its face, on the ``side`` "below" or "above"."""

    name = "plane"

    def place(self, loader, at, shift, initial, positions):
        return {"y": at(loader["y"][0]) + shift, "side": loader["side"]}

    def plot(self, ax, placed, band, lo, hi):
        y, below = placed["y"], placed["side"] == "below"
        ax.axhspan(y - band if below else y, y if below else y + band, color="0.55", alpha=0.6,
                   zorder=0 if below else 3)
        return [lo[0], min(lo[1], y - band)], [hi[0], max(hi[1], y + band)]


class Held(Drawing):
    """Particles held rigidly: a box around those whose initial centres lie in the ``y`` range (a clamp)."""

    name = "held"

    def place(self, loader, at, shift, initial, positions):
        import numpy as np  # noqa: PLC0415
        lo, hi = (at(e) for e in (list(loader["y"]) + [None])[:2])
        y0 = initial["positions"][:, 1]
        mask = (y0 >= (-np.inf if lo is None else lo)) & (y0 <= (np.inf if hi is None else hi))
        if not mask.any():
            return None
        p, rad = positions[mask], initial["radius"][mask]
        return {"x0": float(np.nanmin(p[:, 0] - rad)), "x1": float(np.nanmax(p[:, 0] + rad)),
                "y0": float(np.nanmin(p[:, 1] - rad)), "y1": float(np.nanmax(p[:, 1] + rad)),
                "rows": np.nonzero(mask)[0]}

    def plot(self, ax, placed, band, lo, hi):
        return _box(ax, placed, 0.35, lo, hi)


def _box(ax, placed: dict, alpha: float, lo, hi) -> tuple:
    """A loader's rectangle (``x0``..``x1``, ``y0``..``y1``) over the sample; the limits grown to its top."""
    from matplotlib.patches import Rectangle  # noqa: PLC0415
    ax.add_patch(Rectangle((placed["x0"], placed["y0"]), placed["x1"] - placed["x0"], placed["y1"] - placed["y0"],
                           color=LOADER_COLOUR, alpha=alpha, zorder=3))
    return lo, [hi[0], max(hi[1], placed["y1"])]


@dataclass(frozen=True)
class Figure:
    """A load-curve figure: one panel per quantity of ``panels`` against the profile's x (``<scene>_<name>``)."""

    name: str
    panels: tuple[str, ...]
    title: str
    caption: str


@dataclass(frozen=True)
class Profile:
    """How a scene's runs are analysed and drawn (see the module docstring)."""

    x: str                            #: the load curve's x column: "displacement" or "strain"
    x_label: str                      #: its axis label
    displacement_label: str           #: the loading displacement's axis label
    stress_label: str                 #: the stress's axis label
    fit: Fit
    points: tuple[Point, ...]
    loaders: tuple[Loader, ...]
    figures: tuple[Figure, ...]
    morphology_caption: str           #: "Fig 2a/b style": which of the paper's pictures the morphology mirrors
    initial_caption: str
    loader_text: str                  #: how the pictures colour the loaders, for captions
    columns: dict = field(default_factory=dict)   #: time-series column -> unit (lmpgel.columns.column_units)
    strength: str | None = None       #: a further results.json key for the peak stress ("tensile_strength")
    #: the point (a name of ``points``) before which the quasi-static check is judged where the run has it,
    #: else before the peak force: a crushed sample densifies past its failure, its highest force comes last
    quasi_static_until: str | None = None
    work_to_depth: DepthWork | None = None    #: the loader's work to a stated depth, besides the points
    pure_shear: PureShear | None = None   #: the pure-shear test's fracture energy, where the scene is one
    #: whether results.json has the sample's Poisson ratio by the virtual extensometer in the middle of the gauge
    #: (lmpgel.analysis.extensometer): a uniaxial pull's, the tensile test's
    extensometer: bool = False

    def __post_init__(self):
        if not self.points or self.points[0].rule != "paper":
            raise ValueError(f"a profile's first point is the fracture point, by the paper's rule (got "
                             f"{[p.rule for p in self.points]})")
        unknown = [p.rule for p in self.points if p.rule not in RULES]
        if unknown:
            raise ValueError(f"unknown fracture-point rule(s) {unknown}: {', '.join(RULES)}")
        if self.quasi_static_until not in (None, *(p.name for p in self.points)):
            raise ValueError(f"quasi_static_until {self.quasi_static_until!r} is none of the points "
                             f"{[p.name for p in self.points]}")

    def as_dict(self) -> dict:
        return asdict(self)
