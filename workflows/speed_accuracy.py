"""Speed against error: one case at several step budgets, each run against the costliest.

    python workflows/speed_accuracy.py [--scene puncture|tensile] [--material high|low]
                                       [--budgets 37500 75000 150000 300000 1200000]
                                       [--out DIR] [--np N] [--set key=value ...]

With automatic density scaling the step budget sets the mass scale (the
dashpot's time-step limit grows like it), so it is the scene's one
speed/accuracy knob. Each budget runs into ``DIR/budget-<N>`` (kept when
finished: delete it to rerun, and rerun all of them for wall times measured
side by side). Writes ``DIR/speed_accuracy.csv`` (the table of
:func:`lmpgel.analysis.speed_against_error`) and ``DIR/speed_accuracy.png``
and ``.svg`` (error against wall time), and prints the table. Measured
numbers: docs/reports.md, "Speed against error".
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lmpgel.analysis import speed_against_error
from lmpgel.cli import split_settings
from lmpgel.materials import material
from lmpgel.report.figures import save, speed_error
from lmpgel.scenes import scene_names

sys.path.insert(0, str(Path(__file__).resolve().parent))
from paper_puncture import run_kept  # noqa: E402

BUDGETS = (37500, 75000, 150000, 300000, 1200000)


def parse(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", choices=scene_names(), default="puncture")
    parser.add_argument("--material", default="high", help="high, low or a material file")
    parser.add_argument("--budgets", type=int, nargs="+", default=list(BUDGETS), metavar="N",
                        help=f"step budgets (default {' '.join(map(str, BUDGETS))}; the largest is the reference)")
    parser.add_argument("--out", default="runs/speed-accuracy")
    parser.add_argument("--np", type=int, default=1, dest="nprocs", help="MPI ranks per run")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="any other scene or material parameter, as for 'lmpgel run' (the same for every run)")
    args = parser.parse_args(argv)
    if len(set(args.budgets)) < 2:
        parser.error(f"--budgets {' '.join(map(str, args.budgets))}: give two different budgets or more")
    return args


def markdown(table) -> str:
    """The table as docs/reports.md shows it: cost, then signed relative errors (curve error unsigned)."""
    errors = [c for c in table.columns if c.startswith("error_")] + ["curve_error"]
    def pct(value, signed=True):      # two significant digits: errors span orders of magnitude
        return "-" if value is None or value != value else f"{100 * value:{'+' if signed else ''}.2g} %"
    lines = ["| step budget | mass scale | steps | wall time [s] | kinetic / strain | "
             + " | ".join(c.removeprefix("error_") for c in errors) + " |", "|---" * (5 + len(errors)) + "|"]
    for _, row in table.iterrows():
        cells = [pct(row[c], signed=c != "curve_error") for c in errors]
        lines.append(f"| {row['step_budget']:,} | {row['mass_scale']:.3g} | {row['steps']:,} | "
                     f"{row['wall_time']:.1f} | {row['kinetic_over_strain']:.2g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    args = parse(argv)
    params, overrides = split_settings(args.scene, args.set)
    if "step_budget" in params or "mass_scale" in params or "timestep" in params:
        raise SystemExit("--set step_budget / mass_scale / timestep: the budgets are this workflow's variable")
    gel = material(args.material, **overrides)
    out = Path(args.out)
    folders = [run_kept(args.scene, gel, out / f"budget-{budget}", args.nprocs, progress=False,
                        **params, step_budget=budget) for budget in sorted(set(args.budgets))]
    table = speed_against_error(folders)
    table.to_csv(out / "speed_accuracy.csv", index=False)
    save(speed_error(table, args.scene), out, "speed_accuracy")
    print(markdown(table))
    print(f"table: {out / 'speed_accuracy.csv'}; figure: {out / 'speed_accuracy.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
