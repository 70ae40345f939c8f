"""``lmpgel calibrate``: a material file of measured properties that hits the targets in the tensile scene.

::

    lmpgel calibrate --modulus 40kPa (--fracture-strain 0.5 | --strength 20kPa) [--poisson 0.2]
                     [--dim 2|3] [--packing hexagonal|random] [--resolution MM]
                     [--tolerance 0.02] [--budget 8] [--work DIR] --out gel.toml

It starts from the micro-macro table (the targets as measured properties,
lmpgel/gels.py: infeasible targets are refused there, naming the limit),
then refines by short runs of the tensile scene at the stated fidelity (the
resolution asked; an unbreakable pull to clamp strain 0.04 for the modulus
by the virtual extensometer, the pull to fracture with 25 000 steps for
the fracture strain or strength): each round multiplies each input by
target / achieved, until every residual is within ``tolerance`` or the run
budget is spent. It writes the corrected inputs as a material file of
measured properties (which keeps the free-face factor at other resolutions,
docs/gels.md) with the targets as comments, and ``<out>.fit.json``: targets,
achieved values, residuals, runs, wall time and what stopped it.
Not yet: ``--fracture-energy``, ``--curve`` (workflows/calibrate.py).
"""

from __future__ import annotations

import argparse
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
_PRESSURE = {"pa": 1e-3, "kpa": 1.0, "mpa": 1e3, "gpa": 1e6}


def quantity(text: str, what: str, kind: str) -> float:
    """``"40kPa"`` -> 40.0 [kPa]; ``"0.5"`` or ``"50%"`` -> 0.5 (``kind`` ``"pressure"`` or ``"strain"``)."""
    match = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([A-Za-z%]*)\s*", str(text))
    try:
        value = float(match.group(1)) if match else float("nan")
    except ValueError:
        value = float("nan")
    unit = match.group(2).lower() if match else ""
    if kind == "pressure" and unit in _PRESSURE and value == value:
        return value * _PRESSURE[unit]
    if kind == "strain" and unit in ("", "%") and value == value:
        return value / 100 if unit == "%" else value
    units = "Pa, kPa, MPa or GPa (e.g. 40kPa)" if kind == "pressure" else "none or % (e.g. 0.5 or 50%)"
    raise ParameterError(f"{what} = {text!r}: a number with a unit: {units}")


def measure(gel, dim: int, packing: str, resolution: float, folder: Path) -> dict:
    """Young's modulus [kPa], Poisson ratio, fracture strain and strength [kPa] of ``gel`` in the tensile scene."""
    import lmpgel  # noqa: PLC0415
    from .analysis.extensometer import moduli  # noqa: PLC0415
    from .materials import material  # noqa: PLC0415
    from .scenes import scene  # noqa: PLC0415
    built = scene("tensile", gel, dim=dim, packing=packing, resolution=resolution)
    bonds = built.bonds.bonds
    unbreakable = material({**bonds.as_dict(), "name": gel.name + "-elastic", "n_bond": 100 * bonds.kn,
                            "s_bond": 100 * bonds.kn})
    stroke = ELASTIC_STRAIN * built.gauge_length
    common = dict(progress=False, report=False, force=True, dim=dim, packing=packing, resolution=resolution,
                  restart_interval=0.0)
    lmpgel.run("tensile", unbreakable, out=folder / "elastic", stroke=stroke,
               step_budget=int(round(ELASTIC_STEPS * max(1.0, 2.0 / resolution))), output_interval=stroke / 40,
               dump_interval=stroke / 20, stop_displacement=0.5 * stroke, **common)
    m = moduli(folder / "elastic", ELASTIC_RANGE)
    expected = built.bonds.origin["expected_fracture_strain"]
    result = lmpgel.run("tensile", gel, out=folder / "fracture", stroke=min(1.0, 3 * expected) * built.gauge_length,
                        step_budget=FRACTURE_STEPS, dump_interval=10.0, **common)
    return {"youngs_modulus": m["youngs_modulus"], "poisson_ratio": m["poisson_ratio"],
            "fracture_strain": result.summary["strain_at_peak"], "tensile_strength": result.summary["peak_stress"],
            "stop": result.reason}


def calibrate(targets: dict, dim: int = 2, packing: str = "hexagonal", resolution: float | None = None,
              tolerance: float = 0.02, budget: int = 8, work: Path | None = None) -> dict:
    """Refine the measured-property inputs until the tensile scene gives ``targets`` (see the module doc).

    ``targets``: ``youngs_modulus`` [kPa], one of ``fracture_strain`` / ``tensile_strength``, optionally
    ``poisson_ratio``. Returns the fit report (``inputs`` is the material to write).
    """
    from .materials import material  # noqa: PLC0415
    from .scenes import scene  # noqa: PLC0415
    if budget < 2:
        raise ParameterError(f"budget = {budget}: a round takes 2 runs (modulus and fracture); give at least 2")
    resolution = resolution or (2.0 if dim == 2 else 6.0)
    fitted = [k for k in ("youngs_modulus", "fracture_strain", "tensile_strength") if targets.get(k) is not None]
    inputs = {k: v for k, v in targets.items() if v is not None}
    scene("tensile", material(inputs), dim=dim, packing=packing, resolution=resolution)   # refusals before runs
    work = Path(work) if work is not None else Path(tempfile.mkdtemp(prefix="lmpgel-calibrate-"))
    start, rounds, stopped = time.time(), [], "budget"
    while 2 * (len(rounds) + 1) <= budget:
        gel = material({"name": f"calibrate-{len(rounds) + 1}", **inputs})
        achieved = measure(gel, dim, packing, resolution, (work / f"round{len(rounds) + 1}").resolve())
        residuals = {k: achieved[k] / targets[k] - 1 for k in fitted}
        rounds.append({"inputs": dict(inputs), "achieved": achieved, "residuals": residuals})
        if all(abs(r) <= tolerance for r in residuals.values()):
            stopped = "tolerance"
            break
        for key in fitted:
            inputs[key] = inputs[key] * targets[key] / achieved[key]
        try:
            scene("tensile", material(inputs), dim=dim, packing=packing, resolution=resolution)
        except ParameterError as exc:
            stopped = f"the next inputs leave the micro-macro table: {exc}"
            break
    best = min(rounds, key=lambda r: max(abs(v) for v in r["residuals"].values()))
    return {"targets": {k: targets[k] for k in fitted + (["poisson_ratio"] if targets.get("poisson_ratio") is not None
                                                         else [])},
            "inputs": best["inputs"], "achieved": best["achieved"], "residuals": best["residuals"],
            "tolerance": tolerance, "runs": 2 * len(rounds), "rounds": rounds, "stopped_by": stopped,
            "wall_time": round(time.time() - start, 1),
            "fidelity": {"scene": "tensile", "dim": dim, "packing": packing, "resolution": resolution,
                         "fracture_steps": FRACTURE_STEPS, "elastic_steps": ELASTIC_STEPS}, "work": str(work)}


def write(report: dict, out: Path) -> Path:
    """The material file (TOML, model units) of ``report["inputs"]`` and ``<out>.fit.json`` beside it."""
    out = Path(out)
    lines = [f"# lmpgel calibrate: {report['fidelity']['packing']} {report['fidelity']['dim']}D tensile scene at "
             f"{report['fidelity']['resolution']:g} mm, {report['runs']} runs, stopped by {report['stopped_by']}"]
    for key, target in report["targets"].items():
        achieved = report["achieved"].get(key)
        lines.append(f"# target {key} = {target:.6g}" + (f", achieved {achieved:.6g}" if achieved is not None else ""))
    lines.append("# the values below are the inputs that give the targets (docs/gels.md, lmpgel calibrate)")
    lines += [f"{key} = {value!r}" for key, value in report["inputs"].items()]
    out.write_text("\n".join(lines) + "\n")
    fit = out.with_suffix(".fit.json")
    return write_json(fit, report)


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser("calibrate", help="a material file of measured properties that hits targets")
    parser.add_argument("--modulus", required=True, help="Young's modulus with its unit (e.g. 40kPa)")
    parser.add_argument("--fracture-strain", help="tensile fracture strain (e.g. 0.5 or 50%%)")
    parser.add_argument("--strength", help="tensile strength with its unit (instead of --fracture-strain)")
    parser.add_argument("--poisson", help="Poisson ratio (limited by the packing, docs/gels.md)")
    parser.add_argument("--fracture-energy", help="not yet available")
    parser.add_argument("--curve", help="not yet available (workflows/calibrate.py fits a measured curve)")
    parser.add_argument("--dim", type=int, choices=(2, 3), default=2)
    parser.add_argument("--packing", choices=("hexagonal", "random"), default="hexagonal")
    parser.add_argument("--resolution", type=float, help="mean particle diameter [mm] (default 2 in 2D, 6 in 3D)")
    parser.add_argument("--tolerance", type=float, default=0.02, help="largest relative residual (default 0.02)")
    parser.add_argument("--budget", type=int, default=8, help="most runs (2 per round; default 8)")
    parser.add_argument("--work", help="folder for the runs (default: a temporary folder)")
    parser.add_argument("--out", required=True, help="the material file to write (TOML)")
    parser.set_defaults(func=main)
    return parser


def main(args) -> int:
    for option in ("fracture_energy", "curve"):
        if getattr(args, option):
            raise ParameterError(f"--{option.replace('_', '-')}: not available yet (docs/gels.md, lmpgel calibrate)")
    if (args.fracture_strain is None) == (args.strength is None):
        raise ParameterError("give one of --fracture-strain, --strength")
    targets = {"youngs_modulus": quantity(args.modulus, "--modulus", "pressure"),
               "fracture_strain": None if args.fracture_strain is None else
               quantity(args.fracture_strain, "--fracture-strain", "strain"),
               "tensile_strength": None if args.strength is None else quantity(args.strength, "--strength", "pressure"),
               "poisson_ratio": None if args.poisson is None else float(args.poisson)}
    report = calibrate(targets, args.dim, args.packing, args.resolution, args.tolerance, args.budget, args.work)
    fit = write(report, Path(args.out))
    residuals = ", ".join(f"{k} {100 * v:+.2f} %" for k, v in report["residuals"].items())
    print(f"lmpgel calibrate: {args.out} ({residuals}; {report['runs']} runs, {report['wall_time']:.0f} s, "
          f"stopped by {report['stopped_by']}); fit report {fit}")
    return 0
