"""The paper's puncture test (Fig 2a/b, Fig 3a, Fig 4): high and low cross-link, then the report.

    python workflows/paper_puncture.py [--resolution MM] [--dim 2|3] [--np N] [--out DIR] [--set key=value ...]

Runs ``puncture`` for the ``high`` and ``low`` presets into ``DIR/high`` and
``DIR/low`` (skipped when a run there has finished: delete it to rerun) and
writes ``DIR/report/report.html`` with Fig 4 (stress- and strain
energy-displacement, fracture points marked), the morphology before/after
fracture (Fig 2) and the initial state (Fig 3). Run times: docs/reports.md.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import lmpgel
from lmpgel.report import report


def parse(argv, scene: str, default_out: str):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolution", type=float, help="mean particle diameter [mm] (scene default)")
    parser.add_argument("--dim", type=int, choices=(2, 3), default=2)
    parser.add_argument("--np", type=int, default=1, dest="nprocs", help="MPI ranks per run")
    parser.add_argument("--out", default=default_out)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="further scene parameters (numbers), e.g. step_budget=50000")
    parser.add_argument("--experiment", help="measured curve CSV to overlay")
    return parser.parse_args(argv)


def run_pair(scene: str, args) -> list[Path]:
    params = {"dim": args.dim}
    if args.resolution is not None:
        params["resolution"] = args.resolution
    for item in args.set:
        key, _, value = item.partition("=")
        params[key.strip()] = value.strip()
    folders = []
    for material in ("high", "low"):
        folder = Path(args.out) / material
        done = folder / "results.json"
        if done.exists() and json.loads(done.read_text()).get("reason"):
            print(f"{scene} {material}: {folder} is finished; kept")
        else:
            started = time.perf_counter()
            result = lmpgel.run(scene, material, out=folder, nprocs=args.nprocs, force=True, **params)
            print(f"{scene} {material}: {result.reason} in {time.perf_counter() - started:.0f} s")
        folders.append(folder)
    return folders


def main(argv=None, scene: str = "puncture", default_out: str = "runs/paper-puncture") -> int:
    args = parse(argv, scene, default_out)
    folders = run_pair(scene, args)
    html = report(folders, out=Path(args.out) / "report", experiment=args.experiment)
    for folder in folders:
        s = json.loads((folder / "results.json").read_text())
        extra = (f", fracture strain {s['fracture_strain']}, modulus {s['modulus']:.4g} kPa" if scene == "tensile"
                 else f", fracture distance {s['fracture_distance']} mm")
        print(f"{s['material']}: peak force {s['peak_force'] / 1000:.4g} N, peak stress {s['peak_stress']:.4g} kPa"
              f"{extra}; strain energy at fracture {s['strain_energy_at_fracture']:.4g} uJ, lowest after "
              f"{s['strain_energy_after_fracture']:.4g} uJ")
    print(f"report: {html}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
