"""The toughness map of each packing kind: the bonds' G_b -> the gel's fracture energy Gamma (pure shear).

    python workflows/toughness_map.py [--kinds hexagonal-2d,random-2d] [--out DIR] [--resolutions 4,2,1]
                                      [--ductilities 1,1.5,2,3,5,8] [--strip K=V,...] [--write-data]

Runs the pure-shear scene (Rivlin and Thomas, docs/scenes.md "Pure shear": Gamma = W(lambda_c) h0) on the gel
E = 40 kPa, tensile strength 20 kPa with cohesive bonds (``g_bond`` = G_b, docs/physics.md "Cohesive bonds")
at each resolution, for each ductility m = G_b / psi_peak, where psi_peak =
sigma_n^2 d / (2 k_n) is what a bond of the mean diameter d holds per unit of its cross-section at its
strength (m < 1 would need a snap-back: the bond breaks brittle; m = d_max / d with d_max = 2 k_n G_b /
sigma_n^2 the longest bond that softens). By dimensional analysis Gamma / G_b depends on m (and on d against
the strip's 10 mm clamp gap: measured, it does, so the map keeps every resolution, as the size tables of
docs/gels.md do). Writes ``DIR/toughness_map.csv`` (one row per run) and, with ``--write-data``, the ratio
Gamma / G_b at each (d, m) into ``lmpgel/data/toughness.json`` (read by :func:`lmpgel.gels.toughness`).
``--strip``: the strip's sizes [mm] (``height``, ``width``, ``notch_length``; default the scene's 100 x 20 with a
40 mm notch, a 10 mm clamp gap h0): the test measures Gamma only below about W(strength) h0, and a random
packing's bonds hold 5-10 times the lattice's psi_peak, so its map takes a taller strip (docs/gels.md).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import pandas as pd

import lmpgel
from lmpgel import gels
from lmpgel.bondlaw import psi_peak
from lmpgel.scenes import scene

#: The checkout's data file (not an installed copy's: a non-editable install would keep the new entries to itself).
TOUGHNESS_FILE = Path(__file__).resolve().parents[1] / "lmpgel" / "data" / gels.TOUGHNESS_FILE.name

KINDS = {"hexagonal-2d": ("hexagonal", 2), "random-2d": ("random", 2), "fcc-3d": ("hexagonal", 3),
         "random-3d": ("random", 3)}
GEL = {"youngs_modulus": 40.0, "tensile_strength": 20.0}       # kPa; l_ch = E Gamma / sigma^2 = 2 mm at 20 J/m^2
#: A run measures a toughness only if its notched strip cracks below this share of the net-section strength (its
#: ligament's share of the unnotched strip's peak): nearer, the ligament fails by strength, W(lambda_c) h0 is the
#: strip's (it grows with h0 and hardly with G_b: random 2D, 1 mm, G_b = psi_peak: 94.9 J/m^2 at h0 10 mm, 158.3 at
#: 30; at 30, 158.3, 161.4, 162.4 for G_b / psi_peak 1, 1.5, 2, all at 0.95-0.99 of the net section).
NET_SECTION = 0.8


def snap_back_limit(packing: str, dim: int, resolution: float, strip: dict | None = None) -> float:
    """psi_peak [J/m^2]: what a bond of the mean diameter holds per unit cross-section at its strength (the strip
    sizes ``strip`` change no bond, but the default strip may be too short for a coarse ``resolution``)."""
    bonds = scene("pure_shear", GEL, packing=packing, dim=dim, resolution=resolution, **(strip or {})).bonds.bonds
    return psi_peak(bonds.n_bond, bonds.kn, resolution)


def net_section(series: pd.DataFrame, ligament: float) -> float:
    """The notched strip's peak stress over its ligament's share (``ligament``: the uncut fraction of the width) of
    the unnotched strip's peak (near 1: the ligament failed by strength, :data:`NET_SECTION`)."""
    return float(series["stress"].max() / (ligament * series["stress_unnotched"].max()))


def measure(out: Path, packing: str, dim: int, resolution: float, ductility: float, strip: dict | None = None) -> dict:
    """One pure-shear run with G_b = ductility x psi_peak (``strip``: its sizes): Gamma and where the work went."""
    psi = snap_back_limit(packing, dim, resolution, strip)
    g_bond = ductility * psi
    where = dict(packing=packing, dim=dim, resolution=resolution, **(strip or {}))
    size = scene("pure_shear", GEL, **where).params
    start = time.perf_counter()
    run = lmpgel.run("pure_shear", {**GEL, "g_bond": g_bond}, out=out / f"{packing}-{dim}d-{resolution:g}-m{ductility:g}",
                     keep=True, progress=False, report=False, restart_interval=0.0, **where)
    s, series = run.summary, run.series
    gamma = s["fracture_energy"]
    return {"kind": f"{packing}-{dim}d", "packing": packing, "dim": dim, "resolution": resolution,
            "ductility": ductility, "psi_peak": psi, "g_bond": g_bond, "fracture_energy": gamma,
            "ratio": None if gamma is None else gamma / g_bond, "critical_stretch": s["critical_stretch"],
            "unnotched_broke_first": s["unnotched_broke_first"],
            "net_section": net_section(series, 1 - size.notch_length / size.width),
            "dissipated_cohesive": float(series["dissipated_cohesive"].iloc[-1]),
            "released_broken": float(series["released_broken"].iloc[-1]),
            "closure_error": s["energy_closure_error"], "clamp_gap": s["clamp_gap"],
            "wall_time": time.perf_counter() - start}


def entry(rows: pd.DataFrame, command: str) -> dict:
    """The data of one packing kind: (d, m, Gamma / G_b) of every run whose notched strip cracked first and below
    :data:`NET_SECTION`, and the strip's clamp gap h0 [mm]."""
    ok = rows[rows.ratio.notna() & (rows.net_section < NET_SECTION)].sort_values(["resolution", "ductility"])
    return {"gel": GEL, "rows": [[r.resolution, r.ductility, round(r.ratio, 4)] for r in ok.itertuples()],
            "clamp_gap": round(float(rows.clamp_gap.median()), 2), "command": command}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--kinds", default="hexagonal-2d,random-2d")
    parser.add_argument("--out", default="runs/toughness-map")
    parser.add_argument("--ductilities", default="1,1.5,2,3,5,8")
    parser.add_argument("--resolutions", default="4,2,1")
    parser.add_argument("--strip", default="", help="strip sizes [mm], e.g. height=40,width=200,notch_length=80")
    parser.add_argument("--write-data", action="store_true", help=f"write {TOUGHNESS_FILE}")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    strip = {k: float(v) for k, v in (item.split("=") for item in args.strip.split(",") if item)}
    rows = []
    for kind in args.kinds.split(","):
        packing, dim = KINDS[kind]
        for d, m in [(float(d), float(m)) for d in args.resolutions.split(",") for m in args.ductilities.split(",")]:
            rows.append(measure(out, packing, dim, d, m, strip))
            print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in rows[-1].items()),
                  flush=True)
    table = pd.DataFrame(rows)
    table.to_csv(out / "toughness_map.csv", index=False)
    if args.write_data:
        command = "python workflows/toughness_map.py " + " ".join(argv if argv is not None else sys.argv[1:])
        data = json.loads(TOUGHNESS_FILE.read_text()) if TOUGHNESS_FILE.exists() else {}
        for kind, group in table.groupby("kind"):
            data[kind] = entry(group, command)
            if not data[kind]["rows"]:
                raise SystemExit(f"{kind}: no run measured a toughness (none cracked first below {NET_SECTION:g} of "
                                 f"the net section: the strip's strength, not Gamma; try a taller --strip)")
        TOUGHNESS_FILE.write_text(json.dumps(data, indent=1) + "\n")
        print(f"wrote {TOUGHNESS_FILE}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
