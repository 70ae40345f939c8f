"""The micro-macro coefficients of each packing kind: bond moduli -> the gel's measured properties.

    python workflows/micro_macro.py [--kinds hexagonal-2d,random-2d,fcc-3d,random-3d] [--out DIR]
                                    [--alphas 0.1,0.25,0.5,1] [--break-strains 0.1,0.25,0.5,1] [--mid 0.25]
                                    [--write-data] [--workers N | --scheduler ADDRESS]

Runs the tensile scene with bonds scaled by their radii (``bond_scale = "radii"``:
``kn`` = k_n = 100 kPa, ``ks`` = alpha k_n, ``n_bond`` = ``s_bond`` = s k_n with the bond
break strain s) for every packing kind:

- at the middle break strain ``--mid`` for every alpha = k_s / k_n of ``--alphas``: the
  Young's modulus E / k_n and the Poisson ratio (virtual extensometer in the middle of the
  gauge, lmpgel/analysis/extensometer.py), the clamp modulus beside it, and the fracture
  strain relative to alpha = 1 (``fracture_factor``);
- at alpha = 1 for every break strain of ``--break-strains``: the fracture strain (clamp
  strain at the peak stress) and the strength / k_n.

The bond law is linear in k_n (stiffness and strength scale together), so one k_n serves
every modulus. Writes ``DIR/micro_macro_elastic.csv`` and ``DIR/micro_macro_fracture.csv`` (one row per
run), prints the markdown tables and, with ``--write-data``, writes the entries into
``lmpgel/data/micro_macro.json`` (read by :func:`lmpgel.gels.micro_macro`): a run of some alphas or break
strains replaces those rows of its packing kind and keeps the others and the size table
(workflows/gel_convergence.py), unless it was measured on another sample (then the entry is replaced).
Resolutions: 2 mm (2D), 6 mm (3D); step budget 25 000 (the tensile test's cheap setting:
peak forces within 0.2 % of the 150 000-step default, tests/report/conftest.py). Every run is one campaign
(``--workers`` / ``--scheduler``, docs/campaigns.md); ``wall_time`` is each run's own (results.json).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

from lmpgel import gels
from lmpgel.analysis.extensometer import moduli
from lmpgel.calibrate import ELASTIC_RANGE, ELASTIC_STEPS, ELASTIC_STRAIN, FRACTURE_STEPS
from lmpgel.campaign import Case, add_arguments, finished
from lmpgel.materials import material
from lmpgel.runfolder import RunFolder
from lmpgel.scenes import scene

#: The checkout's data file (not an installed copy's: a non-editable install would keep the new entries to itself).
MICRO_MACRO_FILE = Path(__file__).resolve().parents[1] / "lmpgel" / "data" / gels.MICRO_MACRO_FILE.name

KINDS = {"hexagonal-2d": ("hexagonal", 2), "random-2d": ("random", 2), "fcc-3d": ("hexagonal", 3),
         "random-3d": ("random", 3)}
RESOLUTION = {2: 2.0, 3: 6.0}
KN = 100.0          # kPa: any value (the model is linear in the bond modulus)
# Elastic runs: unbreakable bonds pulled to clamp strain 0.04 in 10 000 steps, moduli from the dumps at axial
# strain 0.01-0.04 (past the start-up of clamps that start at full speed); fracture runs: a stroke of 4 x the bond
# break strain (at most strain 1; 2 for s > 0.5) in 25 000 steps: lmpgel calibrate's protocol.


def _case(folder: Path, gel, packing: str, dim: int, resolution: float, **params) -> Case:
    return Case("tensile", gel, folder, params=dict(progress=False, report=False, packing=packing, dim=dim,
                                                    resolution=resolution, restart_interval=0.0, **params))


def gauge_length(gel, packing: str, dim: int, resolution: float) -> float:
    """The tensile scene's gauge length (between the innermost clamped particle centres) for this sample."""
    return scene("tensile", gel, packing=packing, dim=dim, resolution=resolution).gauge_length


def sample(packing: str, dim: int, resolution: float) -> dict:
    """The measured sample of a table entry: mean diameter, width and (3D) depth [mm]."""
    s = scene("tensile", packing=packing, dim=dim, resolution=resolution)
    return {"resolution": resolution, "width": s.params.width, **({"depth": s.depth} if dim == 3 else {})}


def elastic(out: Path, packing: str, dim: int, alpha: float, resolution: float | None = None):
    """A short unbreakable pull (clamp strain 0.04), and its row once it ran: E / k_n, nu, the clamp modulus."""
    resolution = resolution or RESOLUTION[dim]
    gel = material({"name": f"k{alpha:g}-elastic", "bond_scale": "radii", "kn": KN, "ks": alpha * KN,
                    "n_bond": 100 * KN, "s_bond": 100 * KN})
    folder = out / f"{packing}-{dim}d-{resolution:g}mm-alpha{alpha:g}-elastic"
    stroke = ELASTIC_STRAIN * gauge_length(gel, packing, dim, resolution)
    case = _case(folder, gel, packing, dim, resolution, stroke=stroke, step_budget=ELASTIC_STEPS,
                 output_interval=stroke / 40, dump_interval=stroke / 20, stop_displacement=0.5 * stroke)

    def row() -> dict:
        m, summary = moduli(folder, ELASTIC_RANGE), RunFolder(folder).summary
        return {"kind": f"{packing}-{dim}d", "packing": packing, "dim": dim, "resolution": resolution,
                "alpha": alpha, "E_over_kn": m["youngs_modulus"] / KN, "poisson": m["poisson_ratio"],
                "clamp_E_over_kn": m["clamp_modulus"] / KN, "extensometer_dumps": m["dumps"],
                "quasi_static": summary["quasi_static"]["max_kinetic_over_strain_energy_before_peak"],
                "wall_time": round(summary["wall_time"], 1)}
    return case, row


def fracture(out: Path, packing: str, dim: int, alpha: float, s: float, resolution: float | None = None):
    """A pull to fracture at bond break strain ``s``, and its row once it ran: the fracture strain (clamp strain
    at the peak stress) and strength / k_n."""
    resolution = resolution or RESOLUTION[dim]
    gel = material({"name": f"k{alpha:g}-s{s:g}", "bond_scale": "radii", "kn": KN, "ks": alpha * KN,
                    "n_bond": s * KN, "s_bond": s * KN})
    folder = out / f"{packing}-{dim}d-{resolution:g}mm-alpha{alpha:g}-s{s:g}"
    # 4 x the break strain, at most strain 1 (the scene's default stroke) up to s = 0.5 and 2 beyond
    # (hexagonal lattices with s = 1 stretch past strain 1)
    stroke = min(1.0 if s <= 0.5 else 2.0, 4 * s) * gauge_length(gel, packing, dim, resolution)
    case = _case(folder, gel, packing, dim, resolution, stroke=stroke, step_budget=FRACTURE_STEPS, dump_interval=10.0)

    def row() -> dict:
        result = RunFolder(folder)
        summary = result.summary
        return {"kind": f"{packing}-{dim}d", "packing": packing, "dim": dim, "resolution": resolution,
                "alpha": alpha, "break_strain": s, "fracture_strain": summary["strain_at_peak"],
                "strength_over_kn": summary["peak_stress"] / KN, "reason": result.reason,
                "quasi_static": summary["quasi_static"]["max_kinetic_over_strain_energy_before_peak"],
                "wall_time": round(summary["wall_time"], 1)}
    return case, row


def entry(elastic_rows: pd.DataFrame, fracture_rows: pd.DataFrame, mid: float, command: str) -> dict:
    """The lmpgel/data/micro_macro.json entry of one packing kind from its runs."""
    el = elastic_rows.sort_values("alpha")
    at_mid = fracture_rows[fracture_rows.break_strain == mid].sort_values("alpha")
    at_one = fracture_rows[fracture_rows.alpha == 1.0].sort_values("break_strain")
    reference = float(at_mid[at_mid.alpha == 1.0].fracture_strain.iloc[0])
    r4 = lambda values: tuple(round(float(v), 4) for v in values)  # noqa: E731
    return {"alpha": r4(el.alpha), "modulus": r4(el.E_over_kn), "poisson": r4(el.poisson),
            "break_strain": r4(at_one.break_strain), "fracture_strain": r4(at_one.fracture_strain),
            "strength": r4(at_one.strength_over_kn), "fracture_factor": r4(at_mid.fracture_strain / reference),
            "command": command, "note": f"tensile scene at {el.resolution.iloc[0]:g} mm, seed 1",
            **sample(el.packing.iloc[0], int(el.dim.iloc[0]), float(el.resolution.iloc[0]))}


#: The table's columns by the value they are measured at: the alphas' rows and the break strains' rows.
ROWS = {"alpha": ("modulus", "poisson", "fracture_factor"), "break_strain": ("fracture_strain", "strength")}


def sample_of(entry: dict) -> dict:
    """The sample an entry was measured on (its rows are comparable with another's on the same one)."""
    return {k: entry[k] for k in ("resolution", "width", "depth") if k in entry}


def merge(old: dict | None, new: dict) -> dict:
    """``new`` over the file's ``old`` entry: its alphas' and break strains' rows replace those of ``old``.

    The other rows, the size table and the key order of ``old`` stay; an entry measured on another sample
    (or none) is replaced whole (its size table is relative to its sample).
    """
    if old is None or any(old.get(k) != v for k, v in sample_of(new).items()):
        return new
    merged, kept = {**old, **new}, False
    for index, columns in ROWS.items():
        rows = {v: row for v, *row in zip(old[index], *(old[c] for c in columns))}
        kept |= bool(set(rows) - set(new[index]))
        rows.update({v: row for v, *row in zip(new[index], *(new[c] for c in columns))})
        merged[index] = tuple(sorted(rows))
        for i, c in enumerate(columns):
            merged[c] = tuple(rows[v][i] for v in merged[index])
    merged["command"] = f"{old['command']}; {new['command']}" if kept else new["command"]
    return merged


def written(data: dict) -> str:
    """lmpgel/data/micro_macro.json's text (as lmpgel/data/toughness.json's)."""
    return json.dumps(data, indent=1) + "\n"


def _print(row: dict) -> None:
    print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()), flush=True)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kinds", default=",".join(KINDS))
    parser.add_argument("--out", default="runs/micro-macro")
    parser.add_argument("--alphas", default="0.1,0.25,0.5,1")
    parser.add_argument("--break-strains", default="0.1,0.25,0.5,1")
    parser.add_argument("--mid", type=float, default=0.25)
    parser.add_argument("--write-data", action="store_true", help=f"write {MICRO_MACRO_FILE}")
    add_arguments(parser)
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()      # the runner needs an absolute folder (a relative one failed mid-run)
    out.mkdir(parents=True, exist_ok=True)
    alphas = [float(a) for a in args.alphas.split(",")]
    strains = [float(s) for s in args.break_strains.split(",")]
    command = ("python workflows/micro_macro.py " + " ".join(argv if argv is not None else sys.argv[1:])).strip()
    elastic_runs, fracture_runs = [], []
    for kind in args.kinds.split(","):
        packing, dim = KINDS[kind]
        elastic_runs += [elastic(out, packing, dim, alpha) for alpha in alphas]
        fracture_runs += [fracture(out, packing, dim, alpha, s)
                          for alpha, s in sorted({(a, args.mid) for a in alphas} | {(1.0, s) for s in strains})]
    finished([case for case, _ in elastic_runs + fracture_runs], args)
    tables = {}
    for name, runs in (("elastic", elastic_runs), ("fracture", fracture_runs)):
        rows = [row() for _, row in runs]
        for row in rows:
            _print(row)
        tables[name] = pd.DataFrame(rows)
        tables[name].to_csv(out / f"micro_macro_{name}.csv", index=False)
    el, fr = tables["elastic"], tables["fracture"]
    if args.write_data:
        data = json.loads(MICRO_MACRO_FILE.read_text()) if MICRO_MACRO_FILE.exists() else {}
        for kind, group in el.groupby("kind", sort=False):
            data[kind] = merge(data.get(kind), entry(group, fr[fr.kind == kind], args.mid, command))
        MICRO_MACRO_FILE.write_text(written(data))
        print(f"wrote {MICRO_MACRO_FILE}")
    print("\n| packing | k_s/k_n | E/k_n | nu | clamp E/k_n | fracture strain at s = " + args.mid.__repr__() + " |")
    print("|---|---|---|---|---|---|")
    for _, r in el.iterrows():
        f = fr[(fr.kind == r.kind) & (fr.alpha == r.alpha) & (fr.break_strain == args.mid)]
        print(f"| {r.kind} | {r.alpha:g} | {r.E_over_kn:.4g} | {r.poisson:.3f} | {r.clamp_E_over_kn:.4g} | "
              f"{float(f.fracture_strain.iloc[0]) if len(f) else float('nan'):.4g} |")
    print("\n| packing | s = sigma_n/k_n | fracture strain | strength/k_n | quasi-static ratio |")
    print("|---|---|---|---|---|")
    for _, r in fr[fr.alpha == 1.0].iterrows():
        print(f"| {r.kind} | {r.break_strain:g} | {r.fracture_strain:.4g} | {r.strength_over_kn:.4g} | "
              f"{r.quasi_static:.3g} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
