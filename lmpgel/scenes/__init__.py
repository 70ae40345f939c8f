"""The scenes (the tests a sample is put through): what each needs, nothing more.

A scene takes a material and its own parameters (validated, with units:
:data:`COMMON` plus the scene's), builds the sample, chooses the time step
(:mod:`lmpgel.timestep`) and renders its LAMMPS script from
``templates/<scene>.lammps.j2``. It never runs anything: the runner does.

Scenes register themselves: every :class:`Scene` subclass with a ``name``
is in :data:`SCENES` once its module is imported, and every module of this
package is imported on the first look-up (:func:`scene_names`), so a new
scene is a new module here (and its template): the command line, ``lmpgel
parameters`` and the workflows take their choices from the registry. Each
scene declares its :meth:`Scene.profile` (:mod:`lmpgel.scenes.profile`),
which the runner writes into the run folder with the resolved geometry
(:meth:`Scene.record`) for the analysis and the report (docs/scenes.md,
"Adding a scene").

>>> from lmpgel.scenes import scene
>>> s = scene("puncture", material="low", resolution=4.0)
>>> s.params.punch_width, s.params.dim
(10.0, 2)
"""

from __future__ import annotations

import importlib
import math
import pkgutil
from dataclasses import replace
from functools import cached_property
from typing import TYPE_CHECKING

from .. import fidelity
from ..bondlaw import BondLaw, bond_law
from ..materials import Material, material as make_material
from ..parameters import Parameter, ParameterError, ParameterSet
from ..layout import CHUNK_SCRIPT, FINISH_SCRIPT, HOLD_SCRIPT, STATE
from ..version import __version__
from ..columns import column_units, series_columns
from .profile import Profile

if TYPE_CHECKING:       # the packing and the time step load scipy: imported where they are used
    from ..samples import Sample
    from ..timestep import LowestMode, Stability

P = Parameter
#: Parameters every scene has (geometry of the sample, loading, output, numerics).
COMMON: tuple[Parameter, ...] = (
    P("dim", "-", 2, "dimension: 2 (discs, the paper's figures) or 3 (spheres)", kind=int, choices=(2, 3)),
    P("packing", "-", "random", "sample packing: dense random polydisperse, or hexagonal (fcc in 3D)",
      kind=str, choices=("random", "hexagonal")),
    P("fidelity", "-", "default", "numerical preset (docs/studies/fidelity.md): the step budget and, for a gel the "
      "same at every resolution, the resolution; an explicit step_budget or resolution wins", kind=str,
      choices=("draft", "default", "fine"),
      why="the presets the speed-against-error study measured (lmpgel/fidelity.py)"),
    P("resolution", "mm", None, "mean particle diameter (auto: the fidelity's for a gel by measured properties or "
      "bond moduli, else 2 mm in 2D, 6 mm in 3D)", low=0.05, high=100.0, auto="auto",
      why="50 um to 100 mm; the real limit is the particle count, at most 2,000,000 (the default 2D sample has 1.9 "
      "million at 0.05 mm); runs above 20,000 particles are announced with a cost estimate"),
    P("radius_ratio", "-", 2.0, "largest to smallest particle radius of the random packing", low=1.0, high=2.0,
      why="the random packing's polydispersity: 1 (monodisperse) to 2"),
    P("seed", "-", 1, "random seed of the packing", kind=int, low=0, high=2**31 - 1,
      why="a 32-bit signed seed, as LAMMPS and numpy take it"),
    P("width", "mm", 60.0, "sample width (3D cylinder: diameter)", low=0.1, high=1e4,
      why="0.1 mm to 10 m: from a micro-indentation to a slab; the particle count limits what runs"),
    P("height", "mm", 80.0, "sample height, along the loading axis y", low=0.1, high=1e4, why="as width"),
    P("depth", "mm", None, "3D block depth (auto: = width)", low=0.1, high=1e4, auto="auto", why="as width"),
    P("shape", "-", None, "3D sample shape: cylinder or block (auto: the scene's)", kind=str,
      choices=("cylinder", "block"), auto="auto"),
    P("thickness", "mm", 1.0, "2D: thickness the discs stand for (mass and stress per this thickness)",
      low=1e-3, high=1e4, why="1 um to 10 m: it scales masses and stresses only"),
    P("speed", "mm/s", 2.0, "loading speed (punch speed; tensile: clamp separation speed)", low=1e-4, high=1e5,
      why="0.1 um/s (a creep test) to 100 m/s (an impact): slower or faster are not quasi-static tests of a gel "
      "(and a very slow one needs mass scales beyond floating point)"),
    P("stroke", "mm", None, "largest loading displacement (auto: the scene's)", low=0.0, high=1e4, low_open=True, auto="auto",
      why="at most 10 m (the sample limits it further: puncture < height)"),
    P("output_interval", "mm", 0.05, "displacement between two rows of the time series", low=0.0, high=1e4, low_open=True,
      why="up to 10 m, and at most a tenth of the stroke (checked): the curves need 10 rows at least"),
    P("dump_interval", "mm", 2.0, "displacement between two particle dumps", low=0.0, high=1e4, low_open=True,
      why="as output_interval"),
    P("restart_interval", "mm", 4.0, "displacement between two restart files (0: none)", low=0.0, high=1e4,
      why="0 (no restart files: the run cannot be resumed) to 10 m"),
    P("stop_fraction", "-", 0.2, "stop after fracture: force below this fraction of its peak ...",
      low=0.0, high=1.0, low_open=True, high_open=True, why="a fraction of the peak force"),
    P("stop_displacement", "mm", 2.0, "... over this further displacement", low=0.0, high=1e4, low_open=True,
      why="less than the stroke (checked)"),
    P("timestep", "s", None, "time step (auto: safety x stability limit)", low=0.0, high=1.0, low_open=True, auto="auto",
      why="at most 1 s, and never above the stability limit (checked, with the limit in the message)"),
    P("safety", "-", 0.5, "automatic time step as a fraction of the stability limit", low=0.0, high=1.0,
      low_open=True, why="a fraction of the stability limit"),
    P("mass_scale", "-", None, "density scaling factor (auto: smallest that fits the stroke in step_budget)",
      low=1.0, high=1e30, auto="auto", why="1 (none) to 1e30; a scaled run reports its quasi-static check"),
    P("step_budget", "-", None, "steps the whole stroke may take when mass_scale is auto (auto: the fidelity's)",
      kind=int, low=100, high=10**9, auto="auto",
      why="100 steps at least for a curve; 1e9 at most (days of wall time)"),
    P("quasi_static_limit", "-", 0.05, "largest kinetic / strain energy before and after the peak for a quasi-static run",
      low=0.0, high=10.0, low_open=True, why="a ratio of energies; above 10 the check means nothing"),
    P("lowest_mode_damping", "-", 0.0, "damping ratio of the sample's lowest mode under density scaling: a "
      "mass-proportional drag adds what the scaled dashpots lack (0, the default: no drag; a drag adds a steady "
      "force before any break and a quarter to the wall time; a remedy must leave the answer before the peak, "
      "after it the numbers carry their measured spread: docs/design.md, 'Numerical remedies')",
      low=0.0, high=10.0,
      why="0 (density scaling alone) to 10 (far past critical: the drag would then carry load before the peak)"),
    P("hold_tolerance", "-", None, "bonds break only at rest: breaking is suspended while the loader moves; an "
      "output interval that leaves a bond loaded to its strength holds the loader and relaxes the sample until "
      "kinetic / strain energy is below this, then the bonds at their strength break (auto: 1e-6 for a 3D "
      "puncture whose punch spans fewer than two particle diameters, which fails its quasi-static check "
      "unheld; 0, no hold, elsewhere; docs/scenes.md, 'Holding the loader')", low=0.0, high=0.01, auto="auto",
      why="0 (no hold) to 0.01 (above that the relaxed state is no closer to rest than the loading itself: kinetic "
      "/ strain energy 0.004 before the peak of the default puncture)"),
    P("hold_at", "-", "strength", "when a held run (hold_tolerance > 0) holds the loader and relaxes: 'strength', "
      "after an output interval that leaves a bond loaded to its strength; 'interval', after every output interval "
      "(the sample is at rest at every row, also while it loads; several times the steps)", kind=str,
      choices=("strength", "interval")),
    P("min_breaks", "-", 3, "fewest broken bonds that make a fall of the load a fracture (the stop rule and the "
      "analysis; with fewer the run is 'unloaded')", kind=int, low=1, high=10**6,
      why="at least one bond; at most a million (more than any sample lmpgel runs has)"),
)

#: Largest particle count a scene may have (estimated from its geometry before the packing is built).
MAX_PARTICLES = 2_000_000
#: The fewest rows of the time series a stroke may have (output_interval at most stroke / MIN_ROWS).
MIN_ROWS = 10
#: The most steps LAMMPS counts in a run, a dump or a restart interval (a 32-bit signed integer).
MAX_STEPS = 2**31 - 1
#: Relative rounding error forgiven when the stroke is counted in output intervals (:meth:`Scene.steps`).
STEP_TOLERANCE = 1e-9
#: Particles per (volume of the sample / volume of a particle of the mean diameter), measured on the packings.
FILL = {("random", 2): 0.78, ("hexagonal", 2): 0.89, ("random", 3): 0.52, ("hexagonal", 3): 0.60}

#: The run loop's variables at step 0; the loop body prints them to state.txt (a resume reads them there).
INITIAL_STATE = {"peak": 0.0, "since": -1.0, "work": 0.0, "held_steps": 0, "dissipated_hold": 0.0}
#: The ones only a run that holds its loader has.
HELD_STATE = ("held_steps", "dissipated_hold")

#: Particle-wall and bond gap tolerance used by the random packing.
BOND_GAP = 0.05


#: The registered scenes by name (:func:`scene_names` fills it with every module of this package).
SCENES: dict[str, type] = {}


class Scene:
    """Base class of the scenes.

    A subclass sets :attr:`name` (which registers it in :data:`SCENES`), :attr:`PARAMETERS`,
    :attr:`COLUMNS` (its own time-series columns, declared in :data:`lmpgel.columns.COLUMNS`), and implements
    :meth:`profile`, :meth:`geometry`, :meth:`default_stroke` and :meth:`supports`; its template is
    ``templates/<name>.lammps.j2`` (docs/scenes.md, "Adding a scene").
    """

    name = "scene"
    PARAMETERS: tuple[Parameter, ...] = ()
    #: the scene's own time-series columns (after ``stress``; :data:`lmpgel.columns.COLUMNS` has their units)
    COLUMNS: tuple[str, ...] = ()
    defaults: dict = {}
    #: parameters whose auto value follows the gel, not a numerical knob (the tensile clamps slide for a gel with
    #: the volumetric term): the fidelity study compares them as resolved (:func:`lmpgel.fidelity.study_parameters`)
    follows_gel: tuple[str, ...] = ()

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "name" not in cls.__dict__:
            return
        known = SCENES.get(cls.name)
        if known is not None and (known.__module__, known.__qualname__) != (cls.__module__, cls.__qualname__):
            raise ValueError(f"scene {cls.name!r} is registered twice: {known.__module__}.{known.__qualname__} "
                             f"and {cls.__module__}.{cls.__qualname__}")
        SCENES[cls.name] = cls

    def __init__(self, material: "str | Material | dict | None" = "high", **params):
        self.material = material if isinstance(material, Material) else make_material(material)
        self.params = ParameterSet(self.all_parameters(), params, kind=f"{self.name}")
        self._check()
        self.bonds  # a gel by measured properties is resolved (and refused) before any work

    @cached_property
    def bonds(self) -> BondLaw:
        """The bond law: per bond, or bond moduli scaled by each bond's radii (lmpgel/bondlaw.py)."""
        p = self.params
        return bond_law(self.material, p.packing, self.dim, self.resolution, p.thickness, width=p.width,
                        depth=self.depth)

    # -- parameters ----------------------------------------------------
    @classmethod
    def all_parameters(cls) -> tuple[Parameter, ...]:
        """:data:`COMMON` (with this scene's own defaults, :attr:`defaults`) and the scene's parameters."""
        common = tuple(replace(p, default=cls.defaults[p.name]) if p.name in cls.defaults else p for p in COMMON)
        return common + cls.PARAMETERS

    @property
    def dim(self) -> int:
        return self.params.dim

    @property
    def resolution(self) -> float:
        return self.params.resolution or fidelity.resolution(self.params.fidelity, self.dim, self.material)

    @property
    def step_budget(self) -> int:
        return self.params.step_budget or fidelity.step_budget(self.params.fidelity, self.dim, self.material)

    @property
    def shape(self) -> str:
        if self.dim == 2:
            return "rectangle"
        return self.params.shape or self.default_shape

    default_shape = "cylinder"

    @property
    def depth(self) -> float | None:
        if self.dim == 2:
            return None
        return self.params.width if self.shape == "cylinder" else (self.params.depth or self.params.width)

    @property
    def stroke(self) -> float:
        return self.params.stroke or self.default_stroke()

    @property
    def travel(self) -> float:
        """How far the loader moves at most [mm]: the stroke in whole output intervals (the run loop stops at
        the end of one), up to the rounding of an interval to whole steps."""
        intervals = math.ceil(self.stroke / self.params.output_interval - 1e-9)
        return intervals * self.params.output_interval

    def travel_text(self) -> str:
        """The stroke, and what it becomes in whole output intervals if that is more."""
        if self.travel <= self.stroke * (1 + 1e-9):
            return f"stroke = {self.stroke:g} mm"
        return (f"stroke = {self.stroke:g} mm ({self.travel:g} mm in whole output intervals of "
                f"{self.params.output_interval:g} mm)")

    def default_stroke(self) -> float:
        raise NotImplementedError

    @property
    def hold_tolerance(self) -> float:
        given = self.params.hold_tolerance
        return self.default_hold_tolerance() if given is None else given

    def default_hold_tolerance(self) -> float:
        """No hold: the scene's defaults pass their quasi-static check without (docs/studies/fidelity.md)."""
        return 0.0

    def _check(self) -> None:
        """Geometry checks that need more than one parameter (before any work is done)."""
        p = self.params
        sizes = [p.width, p.height] + ([self.depth] if self.dim == 3 else [])
        largest = self.resolution * (2 * p.radius_ratio / (1 + p.radius_ratio) if p.packing == "random" else 1.0)
        if 2 * largest > min(sizes):
            raise ParameterError(f"resolution = {self.resolution:g} mm: particles up to {largest:g} mm do not fit "
                                 f"twice across the sample (smallest size {min(sizes):g} mm)")
        estimate = self.estimated_particles()
        if estimate > MAX_PARTICLES:
            raise ParameterError(f"resolution = {self.resolution:g} mm: about {estimate:,} particles in this sample, "
                                 f"more than lmpgel's limit of {MAX_PARTICLES:,}; use a coarser resolution or a "
                                 f"smaller sample")
        if p.output_interval > self.stroke / MIN_ROWS * (1 + 1e-9):
            raise ParameterError(f"output_interval = {p.output_interval:g} mm: at most {self.stroke / MIN_ROWS:g} mm, "
                                 f"a {MIN_ROWS}th of the stroke {self.stroke:g} mm (the load curve, its initial fit "
                                 f"and the fracture point need at least {MIN_ROWS} rows of the time series): give a "
                                 f"smaller output_interval or a longer stroke")
        if p.stop_displacement >= self.stroke:
            raise ParameterError(f"stop_displacement = {p.stop_displacement:g} mm must be less than the stroke "
                                 f"{self.stroke:g} mm")
        if p.hold_at == "interval" and self.hold_tolerance <= 0:
            raise ParameterError("hold_at = 'interval' holds the loader at every output interval, which needs a "
                                 "hold: give hold_tolerance > 0 (at most 0.01; 1e-5 is docs/studies/findings.md's)")

    def estimated_particles(self) -> int:
        """The particle count of the packing, estimated from the geometry alone (within ~10 %; instant)."""
        p, d = self.params, self.resolution
        if self.dim == 2:
            volume, particle = p.width * p.height, math.pi * d * d / 4
        else:
            section = math.pi * p.width**2 / 4 if self.shape == "cylinder" else p.width * self.depth
            volume, particle = section * p.height, math.pi * d**3 / 6
        return int(round(FILL[p.packing, self.dim] * volume / particle))

    def parameters(self) -> dict:
        """Every resolved parameter with its unit (for the run folder)."""
        described = self.params.describe()
        described["resolution"]["value"] = self.resolution
        described["stroke"]["value"] = self.stroke
        described["step_budget"]["value"] = self.step_budget
        described["hold_tolerance"]["value"] = self.hold_tolerance
        if self.dim == 3:
            described["shape"]["value"] = self.shape
            described["depth"]["value"] = self.depth
        return described

    # -- sample and numerics ---------------------------------------------
    @cached_property
    def sample(self) -> "Sample":
        from ..packings import packing  # noqa: PLC0415
        p = self.params
        options = dict(radius_ratio=p.radius_ratio, seed=p.seed, bond_gap=BOND_GAP) if p.packing == "random" else {}
        try:
            sample = packing(p.packing, self.dim, p.width, p.height, self.resolution,
                             shape=self.shape if self.dim == 3 else None, depth=self.depth, **options)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None
        if sample.n_bonds == 0:
            raise ParameterError("the packing has no bonds; use a finer resolution")
        return sample

    def sample_description(self) -> str:
        from ..packings import coordination  # noqa: PLC0415
        p = self.params
        kind = (f"random polydisperse, radius ratio {p.radius_ratio:g}, seed {p.seed}" if p.packing == "random"
                else ("hexagonal" if self.dim == 2 else "fcc") + " lattice")
        return (f"{kind}, mean diameter {2 * self.sample.radii.mean():.4g} mm, "
                f"{coordination(self.sample):.2f} bonds per particle")

    @cached_property
    def stability(self) -> "Stability":
        from ..timestep import stability  # noqa: PLC0415
        return stability(self.sample, self.bonds.pair, thickness=self.params.thickness, walls=self.has_walls,
                         bonds=self.bonds, volumetric=self.bonds.volumetric_coeff)

    has_walls = True

    def supports(self) -> dict:
        """Masks of the particles on a wall (``supported``) and of those held rigidly (``fixed``)."""
        raise NotImplementedError

    @cached_property
    def lowest_mode(self) -> "LowestMode":
        from ..timestep import lowest_mode  # noqa: PLC0415
        return lowest_mode(self.sample, self.material, thickness=self.params.thickness, **self.supports())

    @cached_property
    def timestep(self) -> dict:
        """Time step, mass scale and the record of how they were chosen (:func:`lmpgel.timestep.choose`)."""
        from ..timestep import choose  # noqa: PLC0415
        return choose(self.params, self.stroke, self.step_budget, self.hold_tolerance, self.stability,
                      lambda: self.lowest_mode)

    @cached_property
    def hold(self) -> dict | None:
        """How a held loader brings the sample to rest (``hold_tolerance`` > 0; :func:`lmpgel.timestep.hold`)."""
        if self.hold_tolerance <= 0:
            return None
        from ..timestep import hold  # noqa: PLC0415
        return hold(self.hold_tolerance, self.params.hold_at == "interval", self.timestep)

    def dump_format(self) -> dict:
        """The particle dumps' columns and dump_modify options (zero-padded steps: sorted names are in time order)."""
        steps = self.steps()["max_steps"]
        digits = len(str(steps)) + (2 if self.hold else 0)    # a held run takes more steps than its stroke
        return {"columns": "id type radius x y z c_nbond v_ux v_uy v_uz",
                "modify": f"sort id pad {digits} format float %.17g"}

    def steps(self) -> dict:
        """Step counts of the output, dumps, restarts and the whole stroke (refused beyond LAMMPS's counter).

        The stroke takes the fewest whole output intervals that reach it; a quotient a rounding error
        above a whole number is that number (3 mm at 2000/3 steps per mm in intervals of 200 steps:
        10.000000000000002, which ran an eleventh interval, 3.3 mm).
        """
        p, dt = self.params, self.timestep["dt"]
        per_mm = 1.0 / (p.speed * dt)
        output_every = max(1, round(p.output_interval * per_mm))
        def multiple(interval):
            return max(1, round(interval * per_mm / output_every)) * output_every
        intervals = self.stroke * per_mm / output_every
        max_steps = math.ceil(intervals * (1 - STEP_TOLERANCE)) * output_every
        steps = {"output_every": output_every, "dump_every": multiple(p.dump_interval),
                 "restart_every": multiple(p.restart_interval) if p.restart_interval > 0 else 0,
                 "max_steps": max_steps}
        self._check_steps(steps)
        return steps

    def _check_steps(self, steps: dict) -> None:
        """Refuse step counts LAMMPS cannot count (a 32-bit integer), naming what to change."""
        p, t = self.params, self.timestep
        if steps["max_steps"] > MAX_STEPS:
            shortest = 1.02 * self.stroke / (p.speed * MAX_STEPS)     # the time step that fits, with room
            if p.timestep is not None:
                given, change = f"timestep = {p.timestep:g} s", f"give timestep = {shortest:.3g} s or more"
            else:
                needed = self.stability.mass_scale_for(shortest / p.safety)
                given = f"mass_scale = {t['mass_scale']:g}" + ("" if p.mass_scale is not None else " (auto)")
                change = f"give mass_scale = {needed:.3g} or more" + (
                    " (or auto: the stroke then takes step_budget steps)" if p.mass_scale is not None else "")
            raise ParameterError(f"{given}: the stroke of {self.stroke:g} mm at {p.speed:g} mm/s takes "
                                 f"{steps['max_steps']:,} steps of {t['dt']:.3g} s, more than the {MAX_STEPS:,} "
                                 f"LAMMPS can count; {change}")
        for key, name in (("dump_every", "dump_interval"), ("restart_every", "restart_interval")):
            if steps[key] > MAX_STEPS:
                most = p[name] * MAX_STEPS / steps[key]
                raise ParameterError(f"{name} = {p[name]:g} mm is {steps[key]:,} steps, more than the {MAX_STEPS:,} "
                                     f"LAMMPS can count; give at most {most:.3g} mm")

    # -- rendering -------------------------------------------------------
    def geometry(self) -> dict:
        """The resolved geometry: what the template draws on and the profile's loaders name."""
        raise NotImplementedError

    @classmethod
    def profile(cls, dim: int = 2) -> Profile:
        """How this scene's runs are analysed and drawn (:mod:`lmpgel.scenes.profile`)."""
        raise NotImplementedError

    @classmethod
    def column_units(cls) -> dict:
        """Every column the scene can print, with its unit (for :attr:`Profile.columns`)."""
        return column_units(cls.COLUMNS)

    def record(self) -> dict:
        """What ``parameters.json`` holds besides the parameters: the profile and the resolved geometry."""
        return {"profile": self.profile(self.dim).as_dict(), "geometry": self.geometry()}

    def series_columns(self) -> list:
        """The time-series columns (:class:`lmpgel.columns.Column`), the scene's own after ``stress``."""
        return series_columns(self.COLUMNS, drag=self.timestep["drag_rate"] > 0, hold=bool(self.hold),
                              cohesive=self.bonds.cohesive)

    def state_names(self) -> list[str]:
        """The run loop's variables this scene's loop body prints to state.txt (:data:`INITIAL_STATE`)."""
        return [k for k in INITIAL_STATE if self.hold or k not in HELD_STATE]

    def columns(self) -> list[str]:
        """The names of the time-series columns (:meth:`series_columns`; docs/scenes.md)."""
        return [c.name for c in self.series_columns()]

    @property
    def cross_section(self) -> float:
        """The sample's initial cross-section normal to y [mm^2] (2D: width x thickness)."""
        p = self.params
        if self.dim == 2:
            return p.width * p.thickness
        if self.shape == "cylinder":
            return math.pi * p.width**2 / 4
        return p.width * self.depth

    @property
    def top(self) -> float:
        """Height of the sample's highest particle surface [mm] (where a loader from above starts)."""
        return float((self.sample.positions[:, 1] + self.sample.radii).max())

    #: the scene's granular walls as ``fix gel/contact/energy`` names them: (wall fix ID,
    #: geometry), the same as the scene template's fix wall/gran[/region] commands
    contact_walls: tuple = ()

    def context(self, resume: dict | None = None, versions: dict | None = None) -> dict:
        """Everything the template needs."""
        sample, mat, p = self.sample, self.bonds.pair, self.params
        r_max = float(sample.radii.max())
        # a bond is longest just before it breaks; one that breaks only beyond the stroke (n_bond / K_n
        # larger than it: "unbreakable") cannot stretch further than the loader moves
        elongation = self.bonds.longest_break_elongation(sample)
        longest = 2 * r_max * (1 + BOND_GAP) + 2 * min(elongation, self.stroke)
        skin = 0.5 * float(sample.radii.min())
        sample.description = self.sample_description()
        versions = versions or {"lmpgel": __version__}
        return {
            "title": self.title(), "scene": self.name, "dim": self.dim, "versions": versions,
            "boundary": "s s p" if self.dim == 2 else "s s s",
            "comm_cutoff": round(longest + skin, 6), "longest_bond": round(longest, 6), "skin": skin,
            "sample": sample, "data_file": "sample.data", "material": mat, "bonds": self.bonds,
            "thickness": p.thickness,
            "mass_scale": self.timestep["mass_scale"], "dt": self.timestep["dt"], "timestep": self.timestep,
            "integrate_group": "all", "speed": p.speed, "geometry": self.geometry(),
            "loader": "punch", "columns": self.columns(), "series": self.series_columns(),
            "contact_walls": list(self.contact_walls),
            "stop": {"fraction": p.stop_fraction, "displacement": p.stop_displacement, "min_breaks": p.min_breaks},
            "state": (resume or {}).get("state", INITIAL_STATE), "state_file": STATE,
            "state_names": self.state_names(),
            "resume": resume, "chunk_script": CHUNK_SCRIPT, "finish_script": FINISH_SCRIPT, **self.steps(),
            "hold": self.hold, "hold_script": HOLD_SCRIPT, "dump": self.dump_format(),
            "load_time": "v_load_time" if self.hold else "step*dt",
        }

    def title(self) -> str:
        return f"lmpgel {self.name} test, {self.dim}D, material {self.material.name}"

    @property
    def template(self) -> str:
        return f"{self.name}.lammps.j2"

    def render(self, user_templates=None, resume: dict | None = None, versions: dict | None = None,
               template: str | None = None) -> str:
        """The scene's main script, or another ``template`` (a part of the run loop) with the same context."""
        from ..render import render  # noqa: PLC0415
        return render(template or self.template, self.context(resume, versions), user_templates)

    def size_text(self) -> str:
        p = self.params
        if self.dim == 2:
            return f"{p.width:g} x {p.height:g} mm (2D, thickness {p.thickness:g} mm)"
        if self.shape == "cylinder":
            return f"cylinder {p.width:g} mm diameter x {p.height:g} mm"
        return f"block {p.width:g} x {p.height:g} x {self.depth:g} mm"


def scene_names() -> tuple[str, ...]:
    """The names of the registered scenes, after importing every module of this package (once)."""
    for module in pkgutil.iter_modules(__path__):
        if module.name != "profile":
            importlib.import_module(f"{__name__}.{module.name}")
    return tuple(sorted(SCENES))


def scene_class(name: str) -> type:
    """The registered :class:`Scene` subclass called ``name`` (:func:`scene_names`)."""
    names = scene_names()
    if name not in SCENES:
        raise ParameterError(f"unknown scene {name!r}; choose from {', '.join(names)}")
    return SCENES[name]


def scene(name: str, material="high", **params) -> Scene:
    """A registered scene by name (:func:`scene_names`) with its material and parameters."""
    return scene_class(name)(material, **params)


__all__ = ["COMMON", "SCENES", "Scene", "scene", "scene_class", "scene_names"]
