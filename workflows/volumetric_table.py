"""The volumetric term's table of the random packings: K_v / k_n -> the packing's E / k_n and Poisson ratio.

    python workflows/volumetric_table.py [--kinds random-2d,random-3d] [--ratios 0,0.5,1,1.5,2,3]
                                         [--seeds 1,2,3] [--out DIR] [--write-data] [--limit KIND=NU:WHY ...]
                                         [--workers N | --scheduler ADDRESS]

A random packing has no lattice theory of the term (lmpgel.gels.hexagonal_volumetric, fcc_volumetric): its map is
measured. At k_s = k_n (the presets' ratio, at which the fracture table is measured), for every K_v / k_n of
``--ratios``, the elastic pull of the micro-macro table (workflows/micro_macro.py: bonds scaled by their radii,
``kn`` = ``ks`` = 100 kPa, ``k_v`` = ratio x ``kn``, unbreakable, clamp strain 0.04 in lmpgel calibrate's step
budget, the virtual extensometer over axial strain 0.01-0.04) on the table's sample (2 mm in 2D, 6 mm in 3D) for
every packing seed of ``--seeds``. Writes ``DIR/volumetric_table.csv``, prints the markdown table and, with
``--write-data``, writes the entries into ``lmpgel/data/volumetric.json`` (read by
:func:`lmpgel.gels.volumetric_tables`): the table is the seeds' mean (the packing kind's, as the micro-macro table's
size table is), their standard deviation beside it. ``--limit`` gives each entry's ``largest_poisson_ratio``, the
largest nu the pulls to fracture at the verified resolutions finished stably, and why it stops there
(docs/poisson.md); without it the file's are kept.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

import pandas as pd

from lmpgel import gels
from lmpgel.analysis.extensometer import moduli
from lmpgel.calibrate import ELASTIC_RANGE, ELASTIC_STEPS, ELASTIC_STRAIN
from lmpgel.campaign import Case, add_arguments, finished
from lmpgel.materials import material
from lmpgel.runfolder import RunFolder
from lmpgel.scenes import scene

#: The checkout's data file (not an installed copy's: a non-editable install would keep the new entries to itself).
VOLUMETRIC_FILE = Path(__file__).resolve().parents[1] / "lmpgel" / "data" / gels.VOLUMETRIC_FILE.name

KINDS = {"random-2d": ("random", 2), "random-3d": ("random", 3)}
RESOLUTION = {2: 2.0, 3: 6.0}
KN = 100.0          # kPa: any value (the model is linear in k_n and K_v together)


def pull(out: Path, packing: str, dim: int, ratio: float, seed: int):
    """The unbreakable elastic pull at K_v / k_n = ``ratio``, and its row once it ran: E / k_n, nu, the clamp
    modulus and the quasi-static ratio."""
    resolution = RESOLUTION[dim]
    gel = material({"name": f"kv{ratio:g}-elastic", "bond_scale": "radii", "kn": KN, "ks": KN, "n_bond": 100 * KN,
                    "s_bond": 100 * KN, "k_v": ratio * KN})
    built = scene("tensile", gel, packing=packing, dim=dim, resolution=resolution, seed=seed, clamps="rigid")
    folder = out / f"{packing}-{dim}d-{resolution:g}mm-seed{seed}-kv{ratio:g}"
    stroke = ELASTIC_STRAIN * built.gauge_length
    case = Case("tensile", gel, folder, params=dict(
        progress=False, report=False, packing=packing, dim=dim, resolution=resolution, seed=seed, clamps="rigid",
        restart_interval=0.0, stroke=stroke, step_budget=ELASTIC_STEPS, output_interval=stroke / 40,
        dump_interval=stroke / 20, stop_displacement=0.5 * stroke))

    def row() -> dict:
        m, summary = moduli(folder, ELASTIC_RANGE), RunFolder(folder).summary
        return {"kind": f"{packing}-{dim}d", "packing": packing, "dim": dim, "resolution": resolution,
                "width": built.params.width, "depth": built.depth if dim == 3 else None, "seed": seed,
                "kv_over_kn": ratio, "E_over_kn": m["youngs_modulus"] / KN, "poisson": m["poisson_ratio"],
                "clamp_E_over_kn": m["clamp_modulus"] / KN,
                "quasi_static": summary["quasi_static"]["max_kinetic_over_strain_energy_before_peak"],
                "wall_time": round(summary["wall_time"], 1)}
    return case, row


def entry(rows: pd.DataFrame, command: str, old: dict | None, limit: str | None) -> dict:
    """The lmpgel/data/volumetric.json entry of one packing kind from its runs: the seeds' mean at each K_v / k_n and
    their standard deviation. ``limit``: ``NU:WHY``, the largest nu the pulls to fracture verified and why it stops
    there (default: kept from the file's entry ``old``)."""
    r4 = lambda values: [round(float(v), 4) for v in values]  # noqa: E731
    table = rows.groupby("kv_over_kn").agg(E=("E_over_kn", "mean"), nu=("poisson", "mean"), E_sd=("E_over_kn", "std"),
                                           nu_sd=("poisson", "std")).reset_index().fillna(0.0)
    first = rows.iloc[0]
    seeds = sorted(int(s) for s in rows.seed.unique())
    if limit is not None:
        upper, why = limit.split(":", 1)
    elif old is not None and "largest_poisson_ratio" in old:
        upper, why = old["largest_poisson_ratio"], old["limit_note"]
    else:
        raise SystemExit(f"--limit: give {first.kind}=NU:WHY (the largest nu its pulls to fracture verified)")
    return {"kv_over_kn": r4(table.kv_over_kn), "modulus": r4(table.E), "poisson": r4(table.nu),
            "modulus_sd": r4(table.E_sd), "poisson_sd": r4(table.nu_sd), "seeds": seeds,
            "largest_poisson_ratio": float(upper), "limit_note": why, "resolution": float(first.resolution),
            "width": float(first.width), **({"depth": float(first.depth)} if first.dim == 3 else {}),
            "command": command, "note": f"k_s = k_n; the elastic pull of the micro-macro table at {first.resolution:g} "
                                        f"mm, the mean of seeds {', '.join(map(str, seeds))} and their standard "
                                        f"deviation"}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kinds", default=",".join(KINDS))
    parser.add_argument("--ratios", default="0,0.5,1,1.5,2,3", help="K_v / k_n, comma-separated")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--out", default="runs/volumetric-table")
    parser.add_argument("--write-data", action="store_true", help=f"write {VOLUMETRIC_FILE}")
    parser.add_argument("--limit", action="append", default=[], metavar="KIND=NU:WHY",
                        help="the largest nu the pulls to fracture verified, and why it stops there (repeatable; "
                             "default: kept from the file)")
    add_arguments(parser)
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    command = ("python workflows/volumetric_table.py " + shlex.join(argv if argv is not None else sys.argv[1:])).strip()
    runs = [pull(out, *KINDS[kind], float(ratio), int(seed)) for kind in args.kinds.split(",")
            for seed in args.seeds.split(",") for ratio in args.ratios.split(",")]
    finished([case for case, _ in runs], args)
    rows = pd.DataFrame([row() for _, row in runs])
    rows.to_csv(out / "volumetric_table.csv", index=False)
    if args.write_data:
        data = json.loads(VOLUMETRIC_FILE.read_text()) if VOLUMETRIC_FILE.exists() else {}
        limits = dict(item.split("=", 1) for item in args.limit)
        for kind, group in rows.groupby("kind", sort=False):
            data[kind] = entry(group, command, data.get(kind), limits.get(kind))
        VOLUMETRIC_FILE.write_text(json.dumps(data, indent=1) + "\n")
        print(f"wrote {VOLUMETRIC_FILE}")
    print("\n| packing | K_v/k_n | E/k_n (seed 1) | nu (seed 1) | E/k_n seeds mean +- sd | nu seeds mean +- sd | "
          "quasi-static ratio |")
    print("|---|---|---|---|---|---|---|")
    for (kind, ratio), group in rows.groupby(["kind", "kv_over_kn"], sort=False):
        one = group[group.seed == 1]
        first = one.iloc[0] if len(one) else group.iloc[0]
        print(f"| {kind} | {ratio:g} | {first.E_over_kn:.4g} | {first.poisson:.3f} | {group.E_over_kn.mean():.4g} +- "
              f"{group.E_over_kn.std():.2g} | {group.poisson.mean():.3f} +- {group.poisson.std():.2g} | "
              f"{group.quasi_static.max():.3g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
