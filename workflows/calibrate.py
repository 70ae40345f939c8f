"""Calibrate the bonds to a measured curve: K_n, K_s to its initial slope, n_bond, s_bond to its peak.

    python workflows/calibrate.py EXPERIMENT.csv [--scene tensile|puncture] [--material high|low|FILE]
                                  [--match peak|position] [--iterations 4] [--tolerance 0.02]
                                  [--out DIR] [--np N] [--set key=value ...]

The paper leaves calibration to future work. In this model every force
scales with the bond stiffnesses and strengths together, so two factors fit
two features of a curve: ``a`` multiplies K_n and K_s and sets the initial
slope (stress-strain: the modulus; force-displacement: the stiffness), and
``b`` multiplies n_bond and s_bond on top of ``a`` and sets the peak
(``--match position``: the strain or displacement at the peak instead).
Each iteration runs the scene with the current factors, measures both
features on the simulated curve exactly as on the measured one (the
straight-line fit and the highest value of lmpgel.analysis), and multiplies
each factor by measured / simulated, until both agree within the tolerance.
The third feature is then a prediction, reported with its error.

The measured CSV is the one ``lmpgel report --experiment`` reads (named
columns with units, docs/reports.md). Writes ``DIR/iter-<k>/`` (the runs,
kept when finished), ``DIR/calibration.csv`` (one row per iteration),
``DIR/calibrated.json`` (a material file: ``lmpgel run --material
DIR/calibrated.json``) and ``DIR/report/`` (the last run against the
measured curve). Exits with status 1 if the features do not agree after the
last iteration.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

from lmpgel.analysis import FractureAnalysis, fracture_point, linear_fit
from lmpgel.cli import split_settings
from lmpgel.materials import Material, material
from lmpgel.report import report
from lmpgel.report.experiment import read_experiment
from lmpgel.scenes import scene_names

sys.path.insert(0, str(Path(__file__).resolve().parent))
from paper_puncture import run_kept  # noqa: E402

FEATURES = ("slope", "peak", "position")


def parse(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiment", help="measured curve CSV (displacement or strain, force or stress)")
    parser.add_argument("--scene", choices=scene_names(), default="tensile")
    parser.add_argument("--material", default="high", help="starting material: high, low or a material file")
    parser.add_argument("--match", choices=("peak", "position"), default="peak",
                        help="what n_bond and s_bond are fitted to: the peak value (default) or its position")
    parser.add_argument("--iterations", type=int, default=4, help="most runs (default 4)")
    parser.add_argument("--tolerance", type=float, default=0.02,
                        help="largest relative difference of slope and matched feature (default 0.02)")
    parser.add_argument("--out", default="runs/calibration")
    parser.add_argument("--np", type=int, default=1, dest="nprocs", help="MPI ranks per run")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="any other scene or material parameter (not kn, ks, n_bond, s_bond)")
    args = parser.parse_args(argv)
    if args.iterations < 1:
        parser.error(f"--iterations {args.iterations}: must be at least 1")
    if not 0 < args.tolerance < 1:
        parser.error(f"--tolerance {args.tolerance:g}: must be > 0 and < 1")
    return args


def features(x, y) -> dict:
    """The initial slope (straight-line fit up to the peak), the peak value and its position."""
    peak = fracture_point(x, y)
    return {"slope": linear_fit(x, y, stop=peak.index).slope, "peak": peak.value, "position": peak.position}


def simulated(folder: Path, experiment) -> dict:
    """The features of a run's curve, in the measured curve's kinds (strain or displacement, force or stress)."""
    curve = FractureAnalysis(folder).run().results.curve
    x_name = "strain" if experiment.x_kind == "strain" else "displacement"
    if x_name not in curve:
        raise SystemExit(f"{experiment.path}: a {experiment.x_kind} curve cannot be compared with this scene "
                         f"(its runs have no {x_name})")
    return features(curve[x_name].to_numpy(), curve[experiment.y_kind].to_numpy())


def scaled(start: Material, a: float, b: float) -> Material:
    """The starting material with its stiffnesses times ``a`` and strengths times ``a b``."""
    values = start.as_dict()
    values.update(kn=a * values["kn"], ks=a * values["ks"], n_bond=a * b * values["n_bond"],
                  s_bond=a * b * values["s_bond"])
    return Material(values, name="calibrated")


def main(argv=None) -> int:
    args = parse(argv)
    params, overrides = split_settings(args.scene, args.set)
    fitted = sorted({"kn", "ks", "n_bond", "s_bond"} & set(overrides))
    if fitted:
        raise SystemExit(f"--set {', '.join(fitted)}: these are what the calibration fits")
    experiment = read_experiment(args.experiment)
    measured = features(experiment.x, experiment.y)
    start, out = material(args.material, **overrides), Path(args.out)
    a = b = 1.0
    rows = []
    for k in range(1, args.iterations + 1):
        gel = scaled(start, a, b)
        folder = run_kept(args.scene, gel, out / f"iter-{k}", args.nprocs, **params)
        got = simulated(folder, experiment)
        error = {f: got[f] / measured[f] - 1 for f in FEATURES}
        rows.append({"iteration": k, "a": a, "b": b, **{p: gel[p] for p in ("kn", "ks", "n_bond", "s_bond")},
                     **{f"simulated_{f}": got[f] for f in FEATURES}, **{f"measured_{f}": measured[f] for f in FEATURES},
                     **{f"error_{f}": error[f] for f in FEATURES}})
        print(f"iteration {k}: K_n {gel['kn']:.5g}, n_bond {gel['n_bond']:.5g}; slope {100 * error['slope']:+.2f} %, "
              f"peak {100 * error['peak']:+.2f} %, position {100 * error['position']:+.2f} %", flush=True)
        converged = abs(error["slope"]) <= args.tolerance and abs(error[args.match]) <= args.tolerance
        if converged:
            break
        step_a = measured["slope"] / got["slope"]
        a *= step_a
        b *= measured[args.match] / got[args.match] / (step_a if args.match == "peak" else 1.0)
    pd.DataFrame(rows).to_csv(out / "calibration.csv", index=False)
    (out / "calibrated.json").write_text(json.dumps({"name": "calibrated", **gel.as_dict()}, indent=2) + "\n")
    html = report([folder], out=out / "report", experiment=args.experiment)
    other = "position" if args.match == "peak" else "peak"
    print(f"{'converged' if converged else 'NOT converged'} after {k} run(s): slope and {args.match} within "
          f"{100 * max(abs(error['slope']), abs(error[args.match])):.2f} % (tolerance {100 * args.tolerance:g} %); "
          f"predicted {other}: {100 * error[other]:+.2f} %")
    print(f"material: {out / 'calibrated.json'}; table: {out / 'calibration.csv'}; report: {html}")
    return 0 if converged else 1


if __name__ == "__main__":
    sys.exit(main())
