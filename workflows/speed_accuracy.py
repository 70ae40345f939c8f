"""Speed against error: one case at several values of one knob, over seeds, each run against the costliest.

    python workflows/speed_accuracy.py [--scene SCENE] [--material high|low|FILE]
                                       [--knob step_budget|resolution] [--values V ...] [--seeds 1 2 3]
                                       [--out DIR] [--np N] [--set key=value ...] [--workers N | --scheduler ADDRESS]

The two knobs (lmpgel/analysis/convergence.py): the step budget (the mass
scale follows it) and, for a gel that is the same gel at every resolution
(a material file by measured properties, docs/gels.md), the resolution; a
per-bond gel (high, low) is another gel at another resolution, so for it the
step budget is the only knob. Each run goes into ``DIR/<knob>-<value>-s<seed>``
(kept when finished: delete it to rerun). Writes ``DIR/speed_accuracy.csv``
(one row per run: :func:`lmpgel.analysis.speed_against_error` of each seed),
``DIR/speed_accuracy_summary.csv`` (one row per value:
:func:`lmpgel.analysis.knob_summary`, the error beside the seed spread) and
``DIR/speed_accuracy.png`` / ``.svg``, and prints the table. The whole study
of both knobs, with the fidelity presets taken from it: workflows/fidelity_study.py.
With ``--workers`` / ``--scheduler`` the runs are a campaign (docs/campaigns.md): the errors are the same;
the wall times are comparable only where each run had a core to itself (at most one worker per core).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from lmpgel.analysis import knob_summary, speed_against_error
from lmpgel.campaign import Case, add_arguments, finished
from lmpgel.fidelity import ABSOLUTE, POST_PEAK, difference, percent, same_at_every_resolution
from lmpgel.materials import material
from lmpgel.report.figures import save, speed_error
from lmpgel.scenes import scene as make_scene, scene_names
from lmpgel.scenes.settings import split_settings

#: Default values of each knob (the largest or finest is the reference).
VALUES = {"step_budget": (37500, 75000, 150000, 300000, 1200000), "resolution": (4.0, 3.0, 2.0, 1.5, 1.0)}
#: What a knob's values are parsed as.
KIND = {"step_budget": int, "resolution": float}
#: Parameters the workflow sets itself (the knob's and the numerics that would override it).
OWN = {"step_budget": ("step_budget", "mass_scale", "timestep", "fidelity"), "resolution": ("resolution", "fidelity")}


def parse(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", choices=scene_names(), default="puncture")
    parser.add_argument("--material", default="high", help="high, low or a material file")
    parser.add_argument("--knob", choices=tuple(VALUES), default="step_budget")
    parser.add_argument("--values", nargs="+", metavar="V",
                        help="the knob's values (default: step budgets "
                             f"{' '.join(map(str, VALUES['step_budget']))}; resolutions "
                             f"{' '.join(f'{v:g}' for v in VALUES['resolution'])} mm)")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1], metavar="S", help="packing seeds (default 1)")
    parser.add_argument("--out", default="runs/speed-accuracy")
    parser.add_argument("--np", type=int, default=1, dest="nprocs", help="MPI ranks per run")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="any other scene or material parameter, as for 'lmpgel run' (the same for every run)")
    add_arguments(parser)
    args = parser.parse_args(argv)
    args.values = sorted({KIND[args.knob](v) for v in args.values or VALUES[args.knob]})
    if len(args.values) < 2:
        parser.error(f"--values {' '.join(map(str, args.values))}: give two different values or more")
    return args


def series(scene: str, gel, knob: str, values, seeds, out: Path, nprocs: int = 1, params: dict | None = None,
           name=None, campaign=None):
    """Run (or keep) every value of ``knob`` for every seed; -> (one row per run, one row per value).

    Every run of a seed is compared with the same seed's costliest (:func:`speed_against_error`), the
    values over the seeds by :func:`knob_summary`. ``name(built scene)`` names a run's folder in ``out``
    (default ``<knob>-<value>-s<seed>``). ``campaign``: a workflow's ``--workers`` / ``--scheduler``
    (:func:`lmpgel.campaign.finished`); by default the runs go one after another in this process.
    """
    per_seed = series_cases(scene, gel, knob, values, seeds, out, nprocs, params, name)
    flat = [case for cases in per_seed for case in cases]
    folders = [r.folder for r in finished(flat, campaign)] if campaign else [case.run().folder for case in flat]
    runs = pd.concat([speed_against_error(folders[k:k + len(values)], knob=knob)
                      for k in range(0, len(folders), len(values))], ignore_index=True)
    return runs, knob_summary(runs, knob)


def series_cases(scene: str, gel, knob: str, values, seeds, out: Path, nprocs: int = 1, params: dict | None = None,
                 name=None) -> list[list[Case]]:
    """The runs of :func:`series` as a campaign's cases, per seed (every value of the knob)."""
    params = dict(params or {})
    taken = [key for key in OWN[knob] if key in params]
    if taken:
        raise SystemExit(f"--set {' / '.join(taken)}: the {knob.replace('_', ' ')} is this workflow's variable")
    gel = material(gel) if isinstance(gel, str) else gel
    if knob == "resolution" and not same_at_every_resolution(gel):
        raise SystemExit(f"--knob resolution: material {gel.name!r} is a per-bond gel, another gel at every "
                         "resolution; give a gel by measured properties (docs/gels.md) or use --knob step_budget")
    name = name or (lambda built: f"{knob}-{built.params[knob]:g}-s{built.params.seed}")
    built = [[make_scene(scene, gel, **{**params, "seed": seed, knob: value}) for value in values] for seed in seeds]
    return [[Case(b, None, out / name(b), nprocs, dict(progress=False, report=False)) for b in row] for row in built]


def pct(value, signed=True, name: str = "") -> str:
    """A relative error in percent, two significant digits (errors span orders of magnitude); a quantity of
    :data:`lmpgel.fidelity.ABSOLUTE` (``name``) its difference; '-' for none."""
    if value is None or value != value:
        return "-"
    return difference(value, signed) if name in ABSOLUTE else percent(value, signed)


def markdown(summary: pd.DataFrame, knob: str, after_the_peak: bool = False) -> str:
    """The summary as docs/studies/fidelity.md shows it: cost, then per property the error of the seed mean, the
    worst single seed and the seed spread; the properties before the peak, or with ``after_the_peak`` those
    after it (:data:`lmpgel.fidelity.POST_PEAK`)."""
    names = [c.removeprefix("error_") for c in summary.columns if c.startswith("error_") and c != "error_curve_error"
             and (c.removeprefix("error_") in POST_PEAK) == after_the_peak]
    head = ("| " + knob.replace("_", " ") + " | particles | steps | wall time [s] | particle-steps / s | "
            "/ reference time | kinetic / strain | "
            + " | ".join(f"{n.replace('_', ' ')}: error, worst seed, seed spread" for n in names) + " |")
    lines = [head, "|---" * (7 + len(names)) + "|"]
    for _, row in summary.iterrows():
        value = f"{row[knob]:,}" if knob == "step_budget" else f"{row[knob]:g} mm"
        if row["reference"]:
            cells = [f"reference: {row[n]:.4g}" for n in names]
        else:
            cells = [f"{pct(row[f'error_{n}'], name=n)}, {pct(row[f'worst_{n}'], False, n)}, "
                     f"{pct(row[f'spread_{n}'], False, n)}" for n in names]
        lines.append(f"| {value} | {row['particles']:,.0f} | {row['steps']:,.0f} | {row['wall_time']:.1f} | "
                     f"{row['particle_steps_per_second']:.3g} | {row['wall_time_ratio']:.2f} | "
                     f"{row['kinetic_over_strain']:.2g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    args = parse(argv)
    params, overrides = split_settings(args.scene, args.set)
    out = Path(args.out)
    runs, summary = series(args.scene, material(args.material, **overrides), args.knob, args.values, args.seeds,
                           out, args.nprocs, params, campaign=args)
    runs.to_csv(out / "speed_accuracy.csv", index=False)
    summary.to_csv(out / "speed_accuracy_summary.csv", index=False)
    save(speed_error(summary, args.scene, args.knob), out, "speed_accuracy")
    print(markdown(summary, args.knob))
    print(f"tables: {out / 'speed_accuracy.csv'}, {out / 'speed_accuracy_summary.csv'}; "
          f"figure: {out / 'speed_accuracy.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
