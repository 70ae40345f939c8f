"""Fidelity presets ``draft``, ``default``, ``fine``: the numerical knobs, chosen from the speed-against-error study.

A preset sets the step budget (the mass scale follows it) and, for a gel that
is the same gel at every resolution (by measured properties or by bond
moduli, docs/gels.md), the resolution. A per-bond gel (the presets ``high``,
``low``) is another gel at another particle size, so for it a preset leaves
the resolution at the dimension's default. An explicit ``step_budget`` or
``resolution`` wins over the preset. The values and their measured errors:
docs/studies/fidelity.md (``workflows/fidelity_study.py``).

>>> from lmpgel.materials import material
>>> step_budget("draft", 2, material("high")), resolution("fine", 2, material("high"))
(20000, 2.0)
"""

from __future__ import annotations

from pathlib import Path

from . import units
from .parameters import at_defaults

LEVELS = ("draft", "default", "fine")
#: The study's measured errors (package data, written by ``workflows/fidelity_study.py --write-data``).
DATA = Path(__file__).resolve().parent / "data" / "fidelity.json"
#: Steps the whole stroke may take, per preset (every scene and dimension). ``default`` is the knee of the
#: default puncture's curve: within 1.2 % (peak force) and 2.4 % (fracture distance) of ``fine`` on every seed
#: measured, at under a tenth of its steps (docs/studies/fidelity.md).
STEP_BUDGETS = {"draft": 20000, "default": 50000, "fine": 600000}
#: Mean particle diameter [mm] of a gel that is the same at every resolution, per dimension and preset. 2D:
#: the tensile test converges within 0.3 % from 4 mm on, the puncture does not converge (docs/studies/fidelity.md). 3D:
#: the tensile test is the asked gel from 6 to 2 mm (the fcc size table); the 3D puncture passes its quasi-static
#: check unheld at 3 mm, at 4 mm only just, at 6 mm not (there it is held).
RESOLUTIONS = {2: {"draft": 4.0, "default": 2.0, "fine": 1.0}, 3: {"draft": 6.0, "default": 3.0, "fine": 2.0}}
#: Mean particle diameter [mm] of a per-bond gel (it is a gel of this particle size).
PER_BOND_RESOLUTION = {2: 2.0, 3: 6.0}


def same_at_every_resolution(mat) -> bool:
    """Whether a material is one gel at every particle size (by measured properties, or bond moduli)."""
    return mat.is_measured or mat["bond_scale"] == "radii"


def _check(level: str) -> str:
    if level not in LEVELS:
        from .parameters import ParameterError  # noqa: PLC0415
        raise ParameterError(f"fidelity = {level!r}: choose one of {', '.join(LEVELS)}")
    return level


def step_budget(level: str, dim: int, mat) -> int:
    """The preset's step budget (the same for every gel: it leaves the gel unchanged)."""
    return STEP_BUDGETS[_check(level)]


def resolution(level: str, dim: int, mat) -> float:
    """The preset's resolution [mm] for a gel the same at every resolution; else the dimension's default."""
    return RESOLUTIONS[dim][_check(level)] if same_at_every_resolution(mat) else PER_BOND_RESOLUTION[dim]


# -- the expected error of a run ------------------------------------------------------
NOT_MEASURED = "not measured"
REFERENCE = "reference"
#: The numbers of results.json after the peak. A brittle fracture under density scaling is a step function
#: of the mass scale after its peak (docs/reports.md, "After the peak"): a remedy need not leave these as
#: they are, but every run states their measured spread, as it does its pre-peak numbers.
POST_PEAK = ("strain_energy_after_fracture", "strain_energy_final", "broken_tension", "broken_shear")
#: The numbers whose error is a difference, not a fraction: a Poisson ratio can be near 0 (the hexagonal lattice's,
#: k_s = k_n), where a fraction of it says nothing.
ABSOLUTE = frozenset({"poisson_ratio"})


def study(path: Path | None = None) -> dict:
    """The study's measured errors (default :data:`DATA`; ``{"series": []}`` where there are none)."""
    import json  # noqa: PLC0415
    path = DATA if path is None else path
    return json.loads(path.read_text()) if path.exists() else {"series": []}


#: Scene parameters a run need not share with a study series for the series' errors to apply: the knobs the
#: study varies or spreads over (the seed, the preset, the resolution, the step budget) and those that change
#: no number (which files are written, the quasi-static check's threshold). Every other one must be the study's.
UNMATCHED = frozenset({"seed", "fidelity", "resolution", "step_budget", "dump_interval", "restart_interval",
                       "quasi_static_limit"})


def study_parameters(built) -> dict:
    """The scene parameters a study series records and a run must share with it (a 10 mm stroke or another
    sample height is another case): as asked, so that what the scene derives from a knob (the tensile stroke
    from the resolution) follows the knob; but a mode left to auto (the tensile clamps) as resolved, since it
    follows the gel (sliding clamps for one with the volumetric term), not a knob. The hold is not among them:
    resolved, it may change with the resolution (auto holds a 3D puncture of coarse spheres), so each point
    records its own (``hold_tolerance``) and a run must share that."""
    return {name: getattr(built, name) if d["value"] is None and name in built.follows_gel else d["value"]
            for name, d in built.params.describe().items() if name not in UNMATCHED and name != "hold_tolerance"}


def same_case(recorded: dict, parameters: dict, scene_parameters) -> bool:
    """Whether a series that recorded ``recorded`` is the case of a run with ``parameters``.

    A parameter the series does not record came after it and ran at its default (the run folders' rule,
    :func:`lmpgel.parameters.at_defaults`): a 3D tensile series that predates ``notch_length`` is the unnotched
    case.
    """
    filled = at_defaults(recorded, scene_parameters)
    return recorded.keys() <= parameters.keys() and all(filled.get(k) == v for k, v in parameters.items())


def gel_key(built) -> str:
    """How the study names a scene's gel: ``measured`` for one by measured properties, ``measured-volumetric`` for
    one whose Poisson ratio takes the volumetric term (another model: its errors are its own), else the
    material's name."""
    if not built.material.is_measured:
        return built.material.name
    return "measured-volumetric" if built.bonds.volumetric else "measured"


def expected_error(built, data: dict | None = None) -> dict:
    """The expected relative error of a run's fracture properties, as the fidelity study measured it.

    ``built`` is the run's :class:`~lmpgel.scenes.Scene`; a series applies to it where scene, gel and every
    :func:`study_parameters` are the study's, a point where also its hold is the run's (a held loader is
    another case). Per property (the study's), per term:
    ``time step`` -- the worst seed's error at this step budget against the study's finest budget
    (at this resolution); ``resolution`` (a gel the same at every
    resolution only) -- the seed mean's error at this resolution against the finest (measured at one
    step budget, taken for every one); ``packing`` (random packings only) -- the sd over the seeds /
    mean at this resolution and budget. A value is a
    fraction (a difference for :data:`ABSOLUTE`), ``"reference"`` where the run is the study's reference, ``"not measured"`` where the study
    has no such point. Every number of :data:`POST_PEAK` is listed, measured or not, and so is the loader's work
    to a stated depth of a scene that reports it. ``measured_with`` names the
    study's gel, seeds and fixed knob of each term.
    """
    data = study() if data is None else data
    p = built.params
    case = {"scene": built.name, "gel": gel_key(built)}
    parameters = study_parameters(built)
    series = [s for s in data["series"] if all(s[k] == v for k, v in case.items())
              and same_case(s["parameters"], parameters, built.all_parameters())]
    at = {"step_budget": built.step_budget, "resolution": built.resolution}

    def lookup(knob: str, kind: str):
        """(values per property or a word, where measured) of the first series of ``knob`` with a point here.

        A step budget's error is measured at one resolution and holds there only; a resolution's error,
        measured at one step budget, is taken for every budget (the knobs add: docs/studies/fidelity.md).
        """
        for s in series:
            if s["knob"] != knob or (knob == "step_budget" and s["fixed"].get("resolution") != at["resolution"]):
                continue
            for point in s["points"]:
                if point["value"] == at[knob] and point["hold_tolerance"] == built.hold_tolerance:
                    reference = kind != "spread" and point["value"] == s["reference"]
                    values = {q: REFERENCE for q in point[kind]} if reference else point[kind]
                    return values, {"gel": s["measured_with"], "seeds": s["seeds"], **s["fixed"]}
        return NOT_MEASURED, None

    terms = {"time step": lookup("step_budget", "worst")}
    if same_at_every_resolution(built.material):
        terms["resolution"] = lookup("resolution", "error")
    if p.packing == "random":
        terms["packing"] = lookup("step_budget", "spread")
        if terms["packing"][0] == NOT_MEASURED:
            terms["packing"] = lookup("resolution", "spread")
    profile = type(built).profile(built.dim)
    work = [profile.work_to_depth.name] if profile.work_to_depth else []
    work += ["poisson_ratio"] if profile.extensometer else []        # its extensometer's (results.json)
    names = list(dict.fromkeys(["peak_force", *(q for value, _ in terms.values() if isinstance(value, dict)
                                                for q in value), *work, *POST_PEAK]))
    out = {"fidelity": p.fidelity, "resolution": built.resolution, "step_budget": built.step_budget,
           "measured_by": data.get("command"), "measured": data.get("measured"),
           "measured_with": {term: gel for term, (_, gel) in terms.items()}}
    for name in names:
        values = {term: value.get(name) if isinstance(value, dict) else value for term, (value, _) in terms.items()}
        out[name] = {term: NOT_MEASURED if v is None else v for term, v in values.items()}
    return out


#: What each number after the peak is, in words.
POST_PEAK_WORDS = {"strain_energy_after_fracture": "lowest strain energy after fracture",
                   "strain_energy_final": "final strain energy", "broken_tension": "bonds broken in tension",
                   "broken_shear": "bonds broken in shear"}


def post_peak_lines(summary: dict) -> list[str]:
    """Each number after the peak of a run's results.json beside its measured spread (or 'not measured'):
    'lowest strain energy after fracture 141 mJ: ±27 % (time step), ±9 % (packing)'. Each in its unit of the
    summary's ``units`` (lmpgel.analysis.curves.SUMMARY_UNITS, which this module cannot import: the analysis
    imports it)."""
    expected = summary.get("expected_error") or {}
    lines = []
    for name in POST_PEAK:
        value = summary.get(name)
        if value is None:
            continue
        shown = units.quantity(value, summary["units"][name])
        errors = expected.get(name, {"time step": NOT_MEASURED})
        lines.append(f"{POST_PEAK_WORDS[name]} {shown}: {error_text(errors)}")
    return lines


def percent(fraction: float, signed: bool = False) -> str:
    """A relative error in percent to two significant digits, never in e-notation: '0.29 %', '970 %'."""
    return f"{float(f'{100 * fraction:.2g}'):{'+' if signed else ''}g} %"


def difference(value: float, signed: bool = False) -> str:
    """The error of a quantity of :data:`ABSOLUTE` as written: its difference to two significant digits, '+0.0053'."""
    return f"{value:{'+' if signed else ''}.2g}"


def error_text(errors: dict, name: str = "") -> str:
    """One property's expected error as a report says it: '+-0.5 % (time step), +-9 % (packing)'; for a property
    of :data:`ABSOLUTE` (``name``) the difference itself: '+-0.004 (resolution)'."""
    def one(term, value):
        if isinstance(value, str):
            return f"{value} ({term})"
        return f"±{difference(abs(value)) if name in ABSOLUTE else percent(abs(value))} ({term})"
    return ", ".join(one(term, value) for term, value in errors.items())
