"""``lmpgel calibrate``: a material file of measured properties that hits targets or a measured curve.

::

    lmpgel calibrate --modulus 40kPa (--fracture-strain 0.5 | --strength 20kPa) [--poisson 0.2]
                     [--fracture-energy 2J/m2] [--dim 2|3] [--packing hexagonal|random] [--resolution MM]
                     [--tolerance 0.02] [--budget 8] [--work DIR] --out gel.toml
    lmpgel calibrate --curve MEASURED.csv [--scene tensile|compression|puncture] [--match peak|position]
                     [--modulus START] [--fracture-strain START] [...] --out gel.toml

Targets: it starts from the micro-macro table (the targets as measured
properties, lmpgel/gels.py: infeasible targets are refused there, naming the
limit), then refines by short runs of the tensile scene at the stated
fidelity (the resolution asked; an unbreakable pull to clamp strain 0.04 for
the modulus by the virtual extensometer, the pull to fracture with 25 000
steps for the fracture strain or strength): each round multiplies each input
by target / achieved, until every residual is within ``tolerance`` or the
run budget is spent.

A measured curve (``--curve``, the CSV ``lmpgel report --experiment``
reads): each round runs the scene the curve comes from and measures the
simulated curve exactly as the measured one (the straight-line fit up to the
peak and the highest value, lmpgel.analysis). Every force of the model
scales with the modulus and the strength together, so two factors fit two
features: the modulus times ``a`` sets the initial slope (a stress-strain
curve's modulus, a force-displacement curve's stiffness), the fracture
strain times ``b`` the peak (strength = modulus x fracture strain, so the
peak moves with a b) or, with ``--match position``, the strain or
displacement at the peak (which moves with b). The third feature is then a
prediction, reported with its error. A stress-strain curve gives its own
start (its slope and the strain at its peak); a puncture curve starts from
``--modulus`` and ``--fracture-strain`` (default 40 kPa, 0.5).

``--fracture-energy G``: brittle bonds have no fracture energy of their own;
the energy released per unit of broken cross-section grows with the
particle size, as d s(d)^2 (docs/gels.md, "The puncture"; s, the bond break
strain, is the same at every d in a lattice and grows as d falls in a
random packing). It is measured on the
calibration's last fracture run (:mod:`lmpgel.analysis.fracture_energy`),
and the fit report gives the resolution at which the calibrated gel has
fracture energy G (``resolution_for_fracture_energy``): the modulus and
fracture strain hold there too, the gel being the same at every resolution.

Both write the corrected inputs as a material file of measured properties
(which keeps the free-face factor at other resolutions, docs/gels.md) with
the targets as comments, and ``<out>.fit.json``: targets, achieved values,
residuals, runs, wall time and what stopped it. The command exits with 1 when
the tolerance (or the fracture energy) was not reached.
"""

from __future__ import annotations

import argparse
import math
import re
import tempfile
import time
from pathlib import Path

from .files import write_json
from .parameters import ParameterError

#: The elastic pull: unbreakable bonds to clamp strain 0.04 in 10 000 steps (more below 2 mm), the modulus
#: from the extensometer dumps at axial strain 0.01-0.04 (docs/gels.md, "The micro-macro table").
ELASTIC_STRAIN, ELASTIC_STEPS, ELASTIC_RANGE = 0.04, 10000, (0.01, 0.04)
#: The pull to fracture: 25 000 steps over 3 x the expected fracture strain (at most strain 1).
FRACTURE_STEPS = 25000
#: The units a value on the command line may carry -> factor to model units, by kind: as written here, or written
#: in any case where the key is lower case (kPa, KPA, ...).
UNITS = {"pressure": {"pa": 1e-3, "kpa": 1.0, "mpa": 1e3, "gpa": 1e6}, "strain": {"": 1.0, "%": 0.01},
         "energy": {"": 1.0, "J/m2": 1.0, "J/m^2": 1.0}}
_UNIT_TEXT = {"pressure": "Pa, kPa, MPa or GPa (e.g. 40kPa)", "strain": "none or % (e.g. 0.5 or 50%)",
              "energy": "none or J/m^2 (e.g. 2J/m2)"}


def quantity(text: str, what: str, kind: str) -> float:
    """``"40kPa"`` -> 40.0 [kPa]; ``"0.5"`` or ``"50%"`` -> 0.5; ``"2J/m2"`` -> 2.0 [J/m^2] (``kind``: a key of
    :data:`UNITS`)."""
    match = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([A-Za-z%/^0-9]*)\s*", str(text))
    try:
        value = float(match.group(1)) if match else float("nan")
    except ValueError:
        value = float("nan")
    unit = match.group(2) if match else ""
    factor = UNITS[kind].get(unit, UNITS[kind].get(unit.lower()))
    if factor is not None and value == value:
        return value * factor
    raise ParameterError(f"{what} = {text!r}: a number with a unit: {_UNIT_TEXT[kind]}")


def elastic_steps(resolution: float) -> int:
    """10 000 steps down to 2 mm, then as 1 / resolution^2: the pull must pass its own quasi-static check
    (kinetic / strain energy below 0.05). Measured on the random 2D packing (seed 2): with steps as 1 /
    resolution, 0.055 at 1.5 mm and 0.063 at 1 mm; as 1 / resolution^2, 0.034 at 1.5 mm and 0.032 at 1 mm,
    the extensometer modulus within 2 % of the slower pulls' (32.95 against 33.31 kPa at 1.5 mm)."""
    return int(round(ELASTIC_STEPS * max(1.0, 2.0 / resolution) ** 2))


def measure(gel, dim: int, packing: str, resolution: float, folder: Path, seed: int = 1, keep: bool = False) -> dict:
    """Young's modulus [kPa], Poisson ratio, fracture strain and strength [kPa] of ``gel`` in the tensile scene.

    Two runs in ``folder``: ``elastic`` and ``fracture`` (``keep``: finished ones are kept, else replaced).
    Also returns the stop reason, the fracture run, the particles and the quasi-static ratio before the peak.
    """
    import lmpgel  # noqa: PLC0415
    from .analysis.extensometer import moduli  # noqa: PLC0415
    from .materials import material  # noqa: PLC0415
    from .scenes import scene  # noqa: PLC0415
    built = scene("tensile", gel, dim=dim, packing=packing, resolution=resolution, seed=seed)
    bonds = built.bonds.bonds
    # the same bonds, unbreakable over the short pull: the resolved bond moduli with 100 x the strength
    unbreakable = material({**bonds.as_dict(), "name": gel.name + "-elastic", "n_bond": 100 * bonds.kn,
                            "s_bond": 100 * bonds.kn})
    stroke = ELASTIC_STRAIN * built.gauge_length
    common = dict(progress=False, report=False, dim=dim, packing=packing, resolution=resolution, seed=seed,
                  restart_interval=0.0, **({"keep": True} if keep else {"force": True}))
    lmpgel.run("tensile", unbreakable, out=folder / "elastic", stroke=stroke, step_budget=elastic_steps(resolution),
               output_interval=stroke / 40, dump_interval=stroke / 20, stop_displacement=0.5 * stroke, **common)
    m = moduli(folder / "elastic", ELASTIC_RANGE)
    expected = built.bonds.origin["expected_fracture_strain"]
    result = lmpgel.run("tensile", gel, out=folder / "fracture", stroke=min(1.0, 3 * expected) * built.gauge_length,
                        step_budget=FRACTURE_STEPS, dump_interval=10.0, **common)
    s = result.summary
    return {"youngs_modulus": m["youngs_modulus"], "poisson_ratio": m["poisson_ratio"],
            "fracture_strain": s["strain_at_peak"], "tensile_strength": s["peak_stress"],
            "stop": result.reason, "fracture_run": str(folder / "fracture"), "particles": len(built.sample.radii),
            "quasi_static": s["quasi_static"]["max_kinetic_over_strain_energy_before_peak"]}


def _refine(inputs: dict, measure_round, residuals_of, step, runs_per_round: int, budget: int,
            tolerance: float, check) -> tuple[list[dict], str]:
    """Rounds of measure -> residuals -> corrected inputs, until the tolerance, the budget or a refusal."""
    from .materials import material  # noqa: PLC0415
    if budget < runs_per_round:
        raise ParameterError(f"budget = {budget}: a round takes {runs_per_round} run(s); "
                             f"give at least {runs_per_round}")
    rounds, stopped = [], "budget"
    while runs_per_round * (len(rounds) + 1) <= budget:
        k = len(rounds) + 1
        achieved = measure_round(material({"name": f"calibrate-{k}", **inputs}), k)
        residuals = residuals_of(achieved)
        rounds.append({"inputs": dict(inputs), "achieved": achieved, "residuals": residuals})
        if all(abs(r) <= tolerance for r in residuals.values()):
            stopped = "tolerance"
            break
        inputs = step(inputs, achieved)
        try:
            check(inputs)
        except ParameterError as exc:
            stopped = f"the next inputs leave the micro-macro table: {exc}"
            break
    return rounds, stopped


def _work(work) -> Path:
    return (Path(work) if work is not None else Path(tempfile.mkdtemp(prefix="lmpgel-calibrate-"))).resolve()


def _report(targets: dict, rounds: list[dict], stopped: str, tolerance: float, runs_per_round: int, start: float,
            fidelity: dict, work: Path) -> dict:
    best = min(rounds, key=lambda r: max(abs(v) for v in r["residuals"].values()))
    return {"targets": targets, "inputs": best["inputs"], "achieved": best["achieved"],
            "residuals": best["residuals"], "tolerance": tolerance, "runs": runs_per_round * len(rounds),
            "rounds": rounds, "stopped_by": stopped, "wall_time": round(time.time() - start, 1),
            "fidelity": fidelity, "work": str(work)}


def calibrate(targets: dict, dim: int = 2, packing: str = "hexagonal", resolution: float | None = None,
              tolerance: float = 0.02, budget: int = 8, work: Path | None = None) -> dict:
    """Refine the measured-property inputs until the tensile scene gives ``targets`` (see the module doc).

    ``targets``: ``youngs_modulus`` [kPa], one of ``fracture_strain`` / ``tensile_strength``, optionally
    ``poisson_ratio``. Returns the fit report (``inputs`` is the material to write).
    """
    from .materials import material  # noqa: PLC0415
    from .scenes import scene  # noqa: PLC0415
    resolution = resolution or (2.0 if dim == 2 else 6.0)
    fitted = [k for k in ("youngs_modulus", "fracture_strain", "tensile_strength") if targets.get(k) is not None]
    inputs = {k: v for k, v in targets.items() if v is not None}

    def check(values):
        scene("tensile", material(values), dim=dim, packing=packing, resolution=resolution)

    check(inputs)                                                            # refusals before any run
    start, work = time.time(), _work(work)
    rounds, stopped = _refine(
        inputs, lambda gel, k: measure(gel, dim, packing, resolution, work / f"round{k}"),
        lambda achieved: {k: achieved[k] / targets[k] - 1 for k in fitted},
        lambda values, achieved: {**values, **{k: values[k] * targets[k] / achieved[k] for k in fitted}},
        2, budget, tolerance, check)
    kept = fitted + (["poisson_ratio"] if targets.get("poisson_ratio") is not None else [])
    return _report({k: targets[k] for k in kept}, rounds, stopped, tolerance, 2, start,
                   {"scene": "tensile", "dim": dim, "packing": packing, "resolution": resolution,
                    "fracture_steps": FRACTURE_STEPS, "elastic_steps": elastic_steps(resolution)}, work)


#: Features of a curve a calibration compares: the initial slope, the peak value and its position.
FEATURES = ("slope", "peak", "position")


def features(x, y) -> dict:
    """The initial slope (straight-line fit up to the peak), the peak value and its position."""
    from .analysis import fracture_point, linear_fit  # noqa: PLC0415
    peak = fracture_point(x, y)
    return {"slope": linear_fit(x, y, stop=peak.index).slope, "peak": peak.value, "position": peak.position}


def simulated(folder: Path, experiment) -> dict:
    """The features of a run's curve, in the measured curve's kinds (strain or displacement, force or stress)."""
    from .analysis import FractureAnalysis  # noqa: PLC0415
    curve = FractureAnalysis(folder).run().results.curve
    x_name = "strain" if experiment.x_kind == "strain" else "displacement"
    if x_name not in curve:
        raise ParameterError(f"--curve {experiment.path}: a {experiment.x_kind} curve cannot be compared with "
                             f"this scene (its runs have no {x_name}); give the --scene it was measured in")
    return features(curve[x_name].to_numpy(), curve[experiment.y_kind].to_numpy())


def calibrate_curve(curve: str | Path, scene_name: str = "tensile", match: str = "peak", start: dict | None = None,
                    dim: int = 2, packing: str = "hexagonal", resolution: float | None = None,
                    tolerance: float = 0.02, budget: int = 4, work: Path | None = None, nprocs: int = 1,
                    **params) -> dict:
    """Refine the modulus and fracture strain until ``scene_name`` reproduces a measured curve (module doc).

    ``start``: the first ``youngs_modulus`` [kPa] and ``fracture_strain`` (default: a stress-strain curve's own
    slope and strain at its peak; else 40 kPa and 0.5); ``params``: other scene parameters of every run.
    """
    import lmpgel  # noqa: PLC0415
    from .materials import material  # noqa: PLC0415
    from .report.experiment import ExperimentError, read_experiment  # noqa: PLC0415
    from .scenes import scene  # noqa: PLC0415
    if match not in ("peak", "position"):
        raise ParameterError(f"--match = {match!r}: peak or position")
    try:
        experiment = read_experiment(curve)
    except ExperimentError as exc:
        raise ParameterError(f"--curve: {exc}") from None
    measured = features(experiment.x, experiment.y)
    own = experiment.x_kind == "strain" and experiment.y_kind == "stress"
    inputs = {"youngs_modulus": measured["slope"] if own else 40.0,
              "fracture_strain": measured["position"] if own else 0.5, **(start or {})}
    resolution = resolution or (2.0 if dim == 2 else 6.0)
    where = dict(dim=dim, packing=packing, resolution=resolution, **params)

    def check(values):
        scene(scene_name, material(values), **where)

    def measure_round(gel, k):
        folder = work / f"round{k}"
        lmpgel.run(scene_name, gel, out=folder, nprocs=nprocs, progress=False, report=False, force=True, **where)
        return {**simulated(folder, experiment), "fracture_run": str(folder)}

    def step(values, got):
        a = measured["slope"] / got["slope"]
        b = measured[match] / got[match] / (a if match == "peak" else 1.0)
        return {**values, "youngs_modulus": values["youngs_modulus"] * a,
                "fracture_strain": values["fracture_strain"] * b}

    check(inputs)
    start_time, work = time.time(), _work(work)
    rounds, stopped = _refine(inputs, measure_round,
                              lambda got: {f: got[f] / measured[f] - 1 for f in ("slope", match)},
                              step, 1, budget, tolerance, check)
    report = _report({f"curve_{f}": measured[f] for f in FEATURES}, rounds, stopped, tolerance, 1, start_time,
                     {"scene": scene_name, **where}, work)
    other = "position" if match == "peak" else "peak"
    report["prediction"] = {other: report["achieved"][other],
                            "error": report["achieved"][other] / measured[other] - 1}
    report["curve"] = str(Path(curve).resolve())
    return report


def with_fracture_energy(report: dict, target: float) -> dict:
    """Add the resolution at which the calibrated gel has fracture energy ``target`` [J/m^2] (module doc)."""
    from .analysis.fracture_energy import fracture_energy  # noqa: PLC0415
    run = report["achieved"]["fracture_run"]                 # the best round's
    measured = fracture_energy(run)
    resolution = report["fidelity"]["resolution"]
    if not measured.energy > 0:
        raise ParameterError(f"--fracture-energy: no bond broke in {run}; "
                             f"the fracture energy cannot be measured there")
    needed = resolution_for_energy_ratio(report, target / measured.energy)
    ok = RESOLUTION_RANGE[0] <= needed <= RESOLUTION_RANGE[1]
    report["fracture_energy"] = {"target": target, "measured": measured.energy, "at_resolution": resolution,
                                 "resolution_for_fracture_energy": needed, "reachable": ok,
                                 "allowed_resolutions": list(RESOLUTION_RANGE)}
    return report


#: The resolutions a scene accepts [mm] (lmpgel parameters: 50 um to 100 mm).
RESOLUTION_RANGE = (0.05, 100.0)


def resolution_for_energy_ratio(report: dict, ratio: float) -> float:
    """The mean diameter at which the calibrated gel releases ``ratio`` times the energy it did in the fit.

    A broken bond releases s^2 k_n L A / 2 (docs/gels.md, "The puncture"), so per area the energy grows as
    d s(d)^2: as d where the bond break strain s is the same at every resolution (the lattices), more slowly
    in a random packing, whose size table raises s as d falls. Beyond the scenes' range: extrapolated as d.
    """
    import numpy as np  # noqa: PLC0415
    from .gels import bond_law  # noqa: PLC0415
    from .materials import material  # noqa: PLC0415
    f = report["fidelity"]
    gel = material(report["inputs"])

    def released(d):
        try:
            return d * bond_law(gel, f["packing"], f["dim"], resolution=d).origin["bond_break_strain"] ** 2
        except ParameterError:           # the asked fracture strain is beyond the packing's table there
            return float("nan")

    grid = np.geomspace(*RESOLUTION_RANGE, 241)
    energy = np.array([released(d) for d in grid]) / released(f["resolution"])
    grid, energy = grid[np.isfinite(energy)], energy[np.isfinite(energy)]
    if not energy[0] <= ratio <= energy[-1]:
        end = 0 if ratio < energy[0] else -1
        return float(grid[end] * ratio / energy[end])
    return float(np.exp(np.interp(math.log(ratio), np.log(energy), np.log(grid))))


def write(report: dict, out: Path) -> Path:
    """The material file (TOML, model units) of ``report["inputs"]`` and ``<out>.fit.json`` beside it."""
    out = Path(out)
    f = report["fidelity"]
    lines = [f"# lmpgel calibrate: {f['packing']} {f['dim']}D {f['scene']} scene at {f['resolution']:g} mm, "
             f"{report['runs']} runs, stopped by {report['stopped_by']}"]
    for key, target in report["targets"].items():
        achieved = report["achieved"].get(key.removeprefix("curve_"))
        lines.append(f"# target {key} = {target:.6g}" + (f", achieved {achieved:.6g}" if achieved is not None else ""))
    if "fracture_energy" in report:
        g = report["fracture_energy"]
        lines.append(f"# fracture energy {g['target']:.4g} J/m^2 at --resolution "
                     f"{g['resolution_for_fracture_energy']:.4g} mm ({g['measured']:.4g} J/m^2 at "
                     f"{g['at_resolution']:g} mm; brittle bonds: proportional to the particle size)")
    lines.append("# the values below are the inputs that give the targets (docs/gels.md, lmpgel calibrate)")
    lines += [f"{key} = {value!r}" for key, value in report["inputs"].items()]
    out.write_text("\n".join(lines) + "\n")
    fit = out.with_suffix(".fit.json")
    return write_json(fit, report)


def add_parser(subparsers) -> argparse.ArgumentParser:
    from .scenes import scene_names  # noqa: PLC0415
    parser = subparsers.add_parser("calibrate", help="a material file of measured properties that hits targets")
    parser.add_argument("--modulus", help="Young's modulus with its unit (e.g. 40kPa); with --curve: the start")
    parser.add_argument("--fracture-strain", help="tensile fracture strain (e.g. 0.5 or 50%%); with --curve: the start")
    parser.add_argument("--strength", help="tensile strength with its unit (instead of --fracture-strain)")
    parser.add_argument("--poisson", help="Poisson ratio (limited by the packing, docs/gels.md)")
    parser.add_argument("--fracture-energy", help="fracture energy with its unit (e.g. 2J/m2): gives the resolution "
                                                  "at which the gel has it")
    parser.add_argument("--curve", help="a measured curve (CSV, as lmpgel report --experiment reads) to fit")
    parser.add_argument("--scene", default="tensile", choices=scene_names(),
                        help="with --curve: the scene it was measured in (default tensile)")
    parser.add_argument("--match", choices=("peak", "position"), default="peak",
                        help="with --curve: what the fracture strain is fitted to (default: the peak value)")
    parser.add_argument("--dim", type=int, choices=(2, 3), default=2)
    parser.add_argument("--packing", choices=("hexagonal", "random"), default="hexagonal")
    parser.add_argument("--resolution", type=float, help="mean particle diameter [mm] (default 2 in 2D, 6 in 3D)")
    parser.add_argument("--tolerance", type=float, default=0.02, help="largest relative residual (default 0.02)")
    parser.add_argument("--budget", type=int, help="most runs (targets: 2 per round, default 8; --curve: 1 per "
                                                   "round, default 4)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="with --curve: another scene parameter of every run (e.g. step_budget=50000)")
    parser.add_argument("--np", type=int, default=1, dest="nprocs",
                        help="with --curve: MPI ranks per run (at most as many as cores are idle)")
    parser.add_argument("--np-exact", action="store_true", help="start --np ranks even on busy cores")
    parser.add_argument("--work", help="folder for the runs (default: a temporary folder)")
    parser.add_argument("--out", required=True, help="the material file to write (TOML)")
    parser.set_defaults(func=main)
    return parser


def _targets(args) -> dict:
    if args.curve is None and args.modulus is None:
        raise ParameterError("give --modulus (and --fracture-strain or --strength), or --curve FILE.csv")
    if args.curve is None and (args.fracture_strain is None) == (args.strength is None):
        raise ParameterError("give one of --fracture-strain, --strength")
    if args.curve is not None and args.strength is not None:
        raise ParameterError("--strength with --curve: the curve's peak gives the strength; start with "
                             "--fracture-strain instead")
    return {"youngs_modulus": None if args.modulus is None else quantity(args.modulus, "--modulus", "pressure"),
            "fracture_strain": None if args.fracture_strain is None else
            quantity(args.fracture_strain, "--fracture-strain", "strain"),
            "tensile_strength": None if args.strength is None else quantity(args.strength, "--strength", "pressure"),
            "poisson_ratio": None if args.poisson is None else float(args.poisson)}


def main(args) -> int:
    from .cli import split_settings  # noqa: PLC0415
    from .runner import ranks_to_use  # noqa: PLC0415
    targets = _targets(args)
    energy = None if args.fracture_energy is None else quantity(args.fracture_energy, "--fracture-energy", "energy")
    if energy is not None and not energy > 0:
        raise ParameterError(f"--fracture-energy = {args.fracture_energy!r}: a positive number in J/m^2 (e.g. 2J/m2)")
    if args.curve is None:
        if args.set:
            raise ParameterError("--set: only with --curve (the targets' runs have fixed settings, docs/gels.md)")
        report = calibrate(targets, args.dim, args.packing, args.resolution, args.tolerance,
                           8 if args.budget is None else args.budget, args.work)
    else:
        params, overrides = split_settings(args.scene, args.set)
        if overrides:
            raise ParameterError(f"--set {', '.join(sorted(overrides))}: material parameters; the calibration "
                                 f"fits the material (start values: --modulus, --fracture-strain, --poisson)")
        start = {k: v for k, v in targets.items() if v is not None}
        report = calibrate_curve(args.curve, args.scene, args.match, start, args.dim, args.packing, args.resolution,
                                 args.tolerance, 4 if args.budget is None else args.budget, args.work,
                                 ranks_to_use(args.nprocs, args.np_exact), **params)
    if energy is not None:
        report = with_fracture_energy(report, energy)
    fit = write(report, Path(args.out))
    residuals = ", ".join(f"{k} {100 * v:+.2f} %" for k, v in report["residuals"].items())
    print(f"lmpgel calibrate: {args.out} ({residuals}; {report['runs']} runs, {report['wall_time']:.0f} s, "
          f"stopped by {report['stopped_by']}); fit report {fit}")
    if "prediction" in report:
        (name, value), error = next(iter(report["prediction"].items())), report["prediction"]["error"]
        print(f"  predicted {name}: {value:.5g} ({100 * error:+.2f} % from the curve)")
    converged = report["stopped_by"] == "tolerance"
    if energy is not None:
        g = report["fracture_energy"]
        print(f"  fracture energy {energy:g} J/m^2: at --resolution {g['resolution_for_fracture_energy']:.4g} mm "
              f"({g['measured']:.4g} J/m^2 at {g['at_resolution']:g} mm)"
              + ("" if g["reachable"] else f"; NOT reachable: resolutions are {RESOLUTION_RANGE[0]:g} to "
                                           f"{RESOLUTION_RANGE[1]:g} mm"))
        converged = converged and g["reachable"]
    return 0 if converged else 1
