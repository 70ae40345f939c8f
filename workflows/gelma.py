"""A worked example with measured numbers: a UV-crosslinked GelMA hydrogel, calibrated in tension, predicted in
compression and under a flat punch.

    python workflows/gelma.py [--dim 2|3] [--resolution MM] [--poisson-ratio NU] [--out DIR] [--np N]
                              [--set key=value ...] [--workers N | --scheduler ADDRESS]

The measurements (Int. J. Bioprinting 9(5) (2023) 750, Table 2; mean +- standard deviation):
tension: Young's modulus 33 +- 6 kPa, fracture strain 48.43 +- 4.05 %; compression: modulus 21 +- 6 kPa,
fracture strain 52.12 +- 0.33 %. Steps:

1. ``lmpgel calibrate`` to the tensile numbers (hexagonal packing, the tensile scene's default, at
   ``--resolution``; with ``--poisson-ratio`` that target too, the paper gives none: docs/poisson.md): the
   material file ``DIR/gelma.toml``;
2. the tensile test with it at the scene defaults (the check of the calibration);
3. the compression test in the calibration's packing (hexagonal) on the scene's squat sample, to platen
   strain 0.8 (the gel fails near 0.52; the scene's default stroke, strain 0.5, would stop short): the
   prediction of the compressive modulus and fracture strain (the first failure, ``failure_strain``: crushed
   past it, the sample densifies to a higher stress);
4. the 10 mm flat-punch puncture (random packing, the puncture's default; a prediction with no
   measurement to compare).

Writes ``DIR/gelma.csv`` (quantity, measured, its standard deviation, simulated, the difference in
standard deviations) and prints the markdown table of docs/gels.md. Steps 2-4 run at a step budget of
150,000 (:data:`STEP_BUDGET`, the one docs/gels.md's table was measured at); ``--set`` applies to every run of
steps 2-4 and wins (e.g. ``step_budget=20000`` for a quick look). Runs are kept in ``DIR/<scene>`` (a finished run
of another case there is refused). Steps 2-4 are one campaign (``--workers`` / ``--scheduler``,
docs/campaigns.md); the calibration runs before them.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from lmpgel import units
from lmpgel.calibrate import calibrate, write
from lmpgel.campaign import Case, add_arguments, finished
from lmpgel.materials import material
from lmpgel.scenes import scene
from lmpgel.scenes.settings import split_settings

#: Table 2 of the paper: (mean, standard deviation); moduli in kPa, strains as fractions.
MEASURED = {"tension": {"modulus": (33.0, 6.0), "fracture_strain": (0.4843, 0.0405)},
            "compression": {"modulus": (21.0, 6.0), "fracture_strain": (0.5212, 0.0033)}}

#: The compression stroke as a platen strain.
COMPRESSION_STRAIN = 0.8


#: The step budget of steps 2-4: docs/gels.md's table was measured at it (the compressive failure strain moves
#: with the budget: 57.89 % at 150,000 steps, 65.82 % at the default fidelity's 50,000).
STEP_BUDGET = 150000

def parse(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dim", type=int, choices=(2, 3), default=2)
    parser.add_argument("--resolution", type=float, help="mean particle diameter [mm] (default: the scenes')")
    parser.add_argument("--poisson-ratio", type=float, help="a Poisson ratio to calibrate to as well (not measured)")
    parser.add_argument("--out", default="runs/gelma")
    parser.add_argument("--np", type=int, default=1, dest="nprocs", help="MPI ranks per run")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a scene parameter of every prediction run")
    add_arguments(parser)
    return parser.parse_args(argv)


def rows(tension: dict, compression: dict) -> list[dict]:
    """One row per measured quantity: measured mean and SD, simulated, (simulated - mean) / SD."""
    out = []
    for test, summary in (("tension", tension), ("compression", compression)):
        for key, (mean, sd) in MEASURED[test].items():
            simulated = summary.get(key)
            out.append({"test": test, "quantity": key, "measured": mean, "sd": sd, "simulated": simulated,
                        "difference_in_sd": None if simulated is None else (simulated - mean) / sd})
    return out


def main(argv=None) -> int:
    args = parse(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    resolution = args.resolution
    fit = calibrate({"youngs_modulus": MEASURED["tension"]["modulus"][0],
                     "fracture_strain": MEASURED["tension"]["fracture_strain"][0], "poisson_ratio": args.poisson_ratio},
                    dim=args.dim, resolution=resolution, work=out / "calibration")
    write(fit, out / "gelma.toml")
    gel = material(out / "gelma.toml")
    common = dict(dim=args.dim, step_budget=STEP_BUDGET, **({"resolution": resolution} if resolution else {}))
    cases = []
    for name in ("tensile", "compression", "puncture"):
        params, _ = split_settings(name, args.set)
        params = {**common, **params}
        if name == "compression":
            params = {"packing": "hexagonal", **params}
            params.setdefault("stroke", COMPRESSION_STRAIN * scene(name, gel, **params).params.height)
        cases.append(Case(name, gel, out / name, args.nprocs, dict(progress=False, **params)))
    t, c, p = (run.summary for run in finished(cases, args))
    tension = {"modulus": t.get("modulus"), "fracture_strain": t.get("fracture_strain", t.get("strain_at_peak"))}
    # the first failure: crushed past it, the squat sample densifies above its stress (docs/scenes.md)
    compression = {"modulus": c.get("modulus"), "fracture_strain": c.get("failure_strain")}
    table = pd.DataFrame(rows(tension, compression))
    table.to_csv(out / "gelma.csv", index=False)
    print(f"calibrated: {out / 'gelma.toml'} ({fit['runs']} runs, residuals "
          + ", ".join(f"{k} {100 * v:+.2f} %" for k, v in fit["residuals"].items()) + ")")
    print("\n| test | quantity | measured | simulated | difference |\n|---|---|---|---|---|")
    for r in table.itertuples():
        unit, scale = ("kPa", 1.0) if r.quantity == "modulus" else ("%", 100.0)
        simulated = "n/a" if r.simulated is None or r.simulated != r.simulated else f"{scale * r.simulated:.4g} {unit}"
        diff = "" if r.difference_in_sd is None or r.difference_in_sd != r.difference_in_sd \
            else f"{r.difference_in_sd:+.1f} SD"
        print(f"| {r.test} | {r.quantity} | {scale * r.measured:.4g} +- {scale * r.sd:.3g} {unit} | {simulated} | "
              f"{diff} |")
    force = p.get("peak_force")
    shown = "n/a" if force is None else f"{force / units.factor('N', 'mN'):.4g} N"
    print(f"\npuncture (10 mm flat punch, a prediction): peak force "
          f"{shown} at {p.get('displacement_at_peak')} mm, "
          f"stopped by {p.get('reason')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
