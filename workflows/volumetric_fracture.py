"""The fracture of a gel with the volumetric term: its fracture strain and strength against the micro-macro table's.

    python workflows/volumetric_fracture.py [--kinds hexagonal-2d,random-2d,hexagonal-3d,random-3d]
                                            [--poisson KIND=NU,NU,... ...] [--seed 1] [--out DIR] [--write-data]
                                            [--workers N | --scheduler ADDRESS]

The micro-macro table's fracture curve (workflows/micro_macro.py) is measured on pair bonds at k_s = k_n, where nu is
about 0. A gel whose Poisson ratio takes the volumetric term (docs/poisson.md) contracts laterally as it is
pulled: its bonds across the load are sheared more and it breaks earlier. For every bond break strain of the
table and every Poisson ratio of ``--poisson`` (default :data:`POISSON`), this pulls to fracture the tensile scene's
sample (the table's resolution: 2 mm in 2D, 6 mm in 3D) with sliding clamps (the uniaxial stress of a gauge
section; held rigidly the gel breaks at the clamp corners first, at a strain that falls with the particle size),
once with the term (E = 40 kPa at that nu, its bonds breaking at the break strain): the factors are its fracture strain and tensile
strength over the table's at that break strain (so that the mapping gives it the fracture it was measured to
have; a random packing's factor is of its seed, ``--seed``: the table's seed spread is its uncertainty). The
pair-bond gel (k_s = k_n, the same break strain) is pulled alike and printed beside: with sliding clamps it is
the table's within 2.3 % on the lattices up to break strain 0.5 (-10 % at 1.0, a flat-topped curve whose peak
moves; the table was measured with rigid clamps). Writes ``DIR/volumetric_fracture.csv``, prints the markdown table
and, with ``--write-data``, writes the factors into ``lmpgel/data/volumetric_fracture.json`` (read by
:func:`lmpgel.gels.volumetric_fracture`, which the mapping of a gel by measured properties with the term applies).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

import pandas as pd

from lmpgel import gels
from lmpgel.bondlaw import volumetric_bonds
from lmpgel.campaign import Case, add_arguments, finished
from lmpgel.materials import material
from lmpgel.runfolder import RunFolder
from lmpgel.scenes import scene

#: The checkout's data file (not an installed copy's: a non-editable install would keep the new entries to itself).
FRACTURE_FILE = Path(__file__).resolve().parents[1] / "lmpgel" / "data" / gels.VOLUMETRIC_FRACTURE_FILE.name

KINDS = {"hexagonal-2d": ("hexagonal", 2), "random-2d": ("random", 2), "hexagonal-3d": ("hexagonal", 3),
         "random-3d": ("random", 3)}
#: From just above the pair bonds' reach (docs/gels.md) to the packing's map of the term (docs/poisson.md).
POISSON = {"hexagonal-2d": (0.28, 0.35, 0.4, 0.45, 0.49), "random-2d": (0.39, 0.42, 0.45, 0.49),
           "hexagonal-3d": (0.29, 0.35, 0.4, 0.45, 0.49), "random-3d": (0.24, 0.3, 0.35, 0.4, 0.44)}
YOUNGS_MODULUS = 40.0     # kPa: any value (the factors are ratios at one E)


def pull(out: Path, packing: str, dim: int, break_strain: float, nu: float | None, seed: int):
    """The pull to fracture of the gel at ``nu`` (None: the pair-bond gel) whose bonds break at ``break_strain``
    (sigma_n = sigma_s = break strain x k_n: given per bond, k_n and K_v by the elastic map of a gel by measured
    properties, so the fracture mapping under test takes no part), and its row once it ran."""
    c = gels.coefficients(packing, dim)
    d, edge = c.resolution, sample_edge(dim, c.resolution)
    if nu is None:
        kn, k_v = YOUNGS_MODULUS / c.modulus_at(1.0, edge, d), 0.0
    else:           # the elastic map of the term (lmpgel.bondlaw, as a gel by measured properties gets it)
        kn, k_v, _, _ = volumetric_bonds(c, nu, YOUNGS_MODULUS, edge, d)
    gel = material({"name": f"nu{nu}-s{break_strain:g}", "bond_scale": "radii", "kn": kn, "ks": kn, "k_v": k_v,
                    "n_bond": break_strain * kn, "s_bond": break_strain * kn})
    folder = out / f"{packing}-{dim}d-{c.resolution:g}mm-seed{seed}-s{break_strain:g}-nu{'pair' if nu is None else nu}"
    stroke = 2.0 * scene("tensile", gel, packing=packing, dim=dim, resolution=d, seed=seed, clamps="sliding").gauge_length
    case = Case("tensile", gel, folder, params=dict(
        progress=False, report=False, packing=packing, dim=dim, resolution=d, seed=seed, clamps="sliding",
        stroke=stroke, restart_interval=0.0))

    def row() -> dict:
        summary = RunFolder(folder).summary
        return {"kind": f"{packing}-{dim}d", "resolution": d, "seed": seed, "break_strain": break_strain,
                "nu": nu, "fracture_strain": summary["fracture_strain"], "strength": summary["tensile_strength"],
                "broken_tension": summary["broken_tension"],
                "broken_shear": summary["broken_shear"],
                "quasi_static": summary["quasi_static"]["max_kinetic_over_strain_energy_before_peak"]}
    return case, row


def sample_edge(dim: int, resolution: float) -> float:
    """The free-face factor (:func:`lmpgel.gels.edge_factor`) of the tensile scene's sample at ``resolution``."""
    sample = scene("tensile", "high", dim=dim, resolution=resolution)
    return gels.edge_factor(resolution, sample.params.width, sample.depth if dim == 3 else None, dim)


def table_fracture(packing: str, dim: int, break_strain: float) -> tuple[float, float]:
    """The micro-macro table's fracture strain and strength [kPa] of the pair-bond gel (E = 40 kPa, k_s = k_n) at
    ``break_strain`` on the tensile scene's sample at the table's resolution (its size and free-face factors)."""
    c = gels.coefficients(packing, dim)
    d = c.resolution
    edge = sample_edge(dim, d)
    strength = YOUNGS_MODULUS * c.strength_at(break_strain, 1.0, edge, d) / c.modulus_at(1.0, edge, d)
    return c.fracture_strain_at(break_strain, 1.0, d), strength


def factors(rows: pd.DataFrame) -> pd.DataFrame:
    """Each run with the term: its fracture strain and strength over the table's (:func:`table_fracture`)."""
    term = rows[rows.nu.notna()].copy()
    table = [table_fracture(*KINDS[kind], s) for kind, s in zip(term.kind, term.break_strain)]
    term["table_fracture_strain"], term["table_strength"] = zip(*table) if table else ((), ())
    term["fracture_factor"] = term.fracture_strain / term.table_fracture_strain
    term["strength_factor"] = term.strength / term.table_strength
    return term


def entry(table: pd.DataFrame, command: str) -> dict:
    """The lmpgel/data/volumetric_fracture.json entry of one packing kind: per nu, the factors at each break strain."""
    r4 = lambda values: [round(float(v), 4) for v in values]  # noqa: E731
    nus = sorted(table.nu.unique())
    strains = sorted(table.break_strain.unique())
    grid = table.set_index(["nu", "break_strain"])
    first = table.iloc[0]
    return {"poisson": r4(nus), "break_strain": r4(strains),
            "fracture_strain": [r4(grid.loc[[(nu, s) for s in strains], "fracture_factor"]) for nu in nus],
            "strength": [r4(grid.loc[[(nu, s) for s in strains], "strength_factor"]) for nu in nus],
            "resolution": float(first.resolution), "seed": int(first.seed), "command": command,
            "note": f"sliding clamps, the tensile scene's sample at {first.resolution:g} mm, seed {first.seed}: the "
                    f"gel with the term over the micro-macro table (k_s = k_n) at the same E and bond break strain"}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kinds", default=",".join(KINDS))
    parser.add_argument("--poisson", action="append", default=[], metavar="KIND=NU,NU,...",
                        help="the Poisson ratios of a kind (repeatable; default: POISSON)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default="runs/volumetric-fracture")
    parser.add_argument("--write-data", action="store_true", help=f"write {FRACTURE_FILE}")
    add_arguments(parser)
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    command = ("python workflows/volumetric_fracture.py " + shlex.join(argv if argv is not None else sys.argv[1:])).strip()
    poisson = {**POISSON, **{k: tuple(float(v) for v in nus.split(","))
                             for k, nus in (item.split("=", 1) for item in args.poisson)}}
    runs = []
    for kind in args.kinds.split(","):
        packing, dim = KINDS[kind]
        for s in gels.coefficients(packing, dim).break_strain:
            runs += [pull(out, packing, dim, s, nu, args.seed) for nu in (None, *poisson[kind])]
    finished([case for case, _ in runs], args)
    rows = pd.DataFrame([row() for _, row in runs])
    rows.to_csv(out / "volumetric_fracture.csv", index=False)
    table = pd.concat([factors(group) for _, group in rows.groupby("kind", sort=False)])
    if args.write_data:
        data = json.loads(FRACTURE_FILE.read_text()) if FRACTURE_FILE.exists() else {}
        for kind, group in table.groupby("kind", sort=False):
            data[kind] = entry(group, command)
        FRACTURE_FILE.write_text(json.dumps(data, indent=1) + "\n")
        print(f"wrote {FRACTURE_FILE}")
    print("\n| packing | nu | bond break strain | fracture strain: table, pair bonds sliding | with the term | "
          "factor | strength [kPa]: table, pair bonds sliding | with the term | factor | breaks tension / shear |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    pair = rows[rows.nu.isna()].set_index(["kind", "break_strain"])
    for _, r in table.iterrows():
        p = pair.loc[(r.kind, r.break_strain)]
        print(f"| {r.kind} | {r.nu:g} | {r.break_strain:g} | {r.table_fracture_strain:.4g}, {p.fracture_strain:.4g} | "
              f"{r.fracture_strain:.4g} | {r.fracture_factor:.3f} | {r.table_strength:.4g}, {p.strength:.4g} | "
              f"{r.strength:.4g} | {r.strength_factor:.3f} | {r.broken_tension:.0f} / {r.broken_shear:.0f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
