"""The measurements behind the scene defaults (docs/scenes.md, "Defaults and what they reproduce").

Runs puncture and tension for both presets and both packings at the default
resolution and prints peak force, displacement/strain at the peak, stop
reason, quasi-static check and wall time. About 6 minutes on 2 cores.

    python workflows/scene_defaults.py [--out runs/defaults] [--np 1] [--resolution 2.0]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import lmpgel
from lmpgel.files import write_json

CASES = [
    ("puncture", "random"), ("tensile", "hexagonal"), ("tensile", "random"), ("puncture", "hexagonal"),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/defaults")
    parser.add_argument("--np", type=int, default=1)
    parser.add_argument("--resolution", type=float, default=2.0)
    parser.add_argument("--cases", type=int, default=len(CASES), help="run only the first N scene/packing cases")
    args = parser.parse_args()
    rows = []
    for scene, packing in CASES[: args.cases]:
        for material in ("high", "low"):
            folder = Path(args.out) / f"{scene}-{packing}-{material}"
            result = lmpgel.run(scene, material, out=folder, force=True, nprocs=args.np, progress=False,
                                packing=packing, resolution=args.resolution)
            s = result.summary
            row = {"scene": scene, "packing": packing, "material": material, "reason": s["reason"],
                   "particles": s["particles"], "bonds": s["bonds"], "peak_force_N": s["peak_force"] / 1e3,
                   "displacement_at_peak_mm": s["displacement_at_peak"], "strain_at_peak": s.get("strain_at_peak"),
                   "kinetic_over_strain": s["quasi_static"]["max_kinetic_over_strain_energy_before_peak"],
                   "wall_time_s": s["wall_time"]}
            rows.append(row)
            print(json.dumps(row), flush=True)
    write_json(Path(args.out) / "summary.json", rows)


if __name__ == "__main__":
    main()
