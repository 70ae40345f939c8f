"""The small-strain modulus and Poisson ratio of a gel with a Poisson ratio (docs/poisson.md): the elastic pull of
``lmpgel calibrate`` with more steps, read by the extensometer over several axial strain ranges.

    python workflows/poisson_check.py [--nu 0.45] [--resolution 2] [--height 80] [--steps 10] [--dim 2]
                                      [--clamps rigid|sliding] [--out DIR]

The gel E = 40 kPa, tensile strength 20 kPa (hexagonal 2D or fcc 3D, the tensile scene's sample, ``--height``
long), its bonds unbreakable, pulled to clamp strain 0.04 in ``--steps`` times calibrate's step budget (10: no start-up ringing).
Prints E and nu over axial strains 0.002-0.012, 0.01-0.04 (calibrate's) and 0.03-0.04: with the volumetric term the
modulus grows with the strain (docs/poisson.md, "Tension").
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import lmpgel
from lmpgel.analysis.extensometer import moduli
from lmpgel.calibrate import ELASTIC_STRAIN, elastic_steps
from lmpgel.materials import material
from lmpgel.scenes import scene

#: The axial strain ranges the modulus is read over.
RANGES = ((0.002, 0.012), (0.01, 0.04), (0.03, 0.04))


def check(nu: float, resolution: float, height: float, steps: float, out: Path, dim: int = 2,
          clamps: str = "rigid") -> dict:
    """The pull's run folder and its extensometer moduli (:func:`lmpgel.analysis.extensometer.moduli`) per range."""
    gel = material({"youngs_modulus": 40.0, "tensile_strength": 20.0, "poisson_ratio": nu})
    built = scene("tensile", gel, resolution=resolution, height=height, dim=dim, clamps=clamps)
    bonds = built.bonds.bonds
    unbreakable = material({**bonds.as_dict(), "n_bond": 100 * bonds.kn, "s_bond": 100 * bonds.kn})
    stroke = ELASTIC_STRAIN * built.gauge_length
    budget = int(elastic_steps(resolution) * height / 80.0 * steps)
    run = lmpgel.run("tensile", unbreakable, out=out, progress=False, report=False, force=True, resolution=resolution,
                     height=height, dim=dim, clamps=clamps, stroke=stroke, step_budget=budget,
                     output_interval=stroke / 40,
                     dump_interval=stroke / 40, stop_displacement=0.5 * stroke, restart_interval=0.0)
    return {"folder": run.folder, "steps": budget, "moduli": {r: moduli(run.folder, r) for r in RANGES}}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--nu", type=float, default=0.45)
    parser.add_argument("--resolution", type=float, default=2.0)
    parser.add_argument("--height", type=float, default=80.0)
    parser.add_argument("--steps", type=float, default=10.0, help="times calibrate's elastic step budget")
    parser.add_argument("--dim", type=int, default=2, choices=(2, 3))
    parser.add_argument("--clamps", default="rigid", choices=("rigid", "sliding"), help="the tensile scene's clamps")
    parser.add_argument("--out", default="runs/poisson-check")
    args = parser.parse_args(argv)
    d, height = args.resolution, args.height
    out = Path(args.out) / (f"nu{args.nu:g}-d{d:g}-h{height:g}-x{args.steps:g}" + ("-3d" if args.dim == 3 else "")
                            + ("-sliding" if args.clamps == "sliding" else ""))
    result = check(args.nu, d, height, args.steps, out, args.dim, args.clamps)
    print(f"nu {args.nu:g} asked, {args.dim}D, {d:g} mm, height {height:g} mm, {args.clamps} clamps, {result['steps']} "
          f"steps ({result['folder']})")
    for strains, m in result["moduli"].items():
        print(f"  axial strain {strains[0]:g}-{strains[1]:g}: E {m['youngs_modulus']:.4g} kPa "
              f"({100 * (m['youngs_modulus'] / 40.0 - 1):+.2f} %), nu {m['poisson_ratio']:.4f} ({m['dumps']} dumps)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
