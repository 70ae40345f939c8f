"""Where a run's bond strain energy sits at a restart point: the bonds that hold it, and a map.

    python workflows/bond_energy_map.py RUN_DIR [--restart restart/final.bin] [--top 10] [--out FILE.png]

Reads the restart file into LAMMPS (serially, in this process), evaluates
``compute bond/local`` (energy, normal force, shear force, moment of every
intact bond) and prints: the total (equal to ``ebond``), the share held by
the most loaded tenth of the bonds, the tension / compression split, and the
``--top`` bonds with their midpoint and F_n / n_bond. The map (default
``RUN_DIR/figures/bond_energy_<step>.png``) draws every intact bond as a line
coloured by its energy. docs/reports.md uses it to show where the energy of
a punctured high-gel sample stays after fracture.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

from lmpgel.lammps import start

#: the commands a restart file does not hold that the force evaluation needs (pair_style granular loses its
#: global cutoff in read_restart, docs/contact.md), taken from the run's own script
KEPT = ("special_bonds", "pair_style", "pair_coeff", "comm_modify", "neighbor", "neigh_modify")


def bond_table(folder: Path, restart: str) -> dict:
    """Per intact bond: atom IDs, midpoint, energy [uJ], F_n [mN] (tension positive), |F_s|, |M|; and the step."""
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY  # noqa: PLC0415
    script = [line for line in (folder / "in.lammps").read_text().splitlines() if line.split()[:1]
              and line.split()[0] in KEPT]
    lmp = start()
    cwd = os.getcwd()
    os.chdir(folder)
    try:
        lmp.command(f"read_restart {restart}")
        lmp.commands_list(script)
        lmp.commands_string("thermo_modify norm no\ncompute bl all bond/local engpot b1 b2 b3\n"
                            "compute ids all property/local batom1 batom2\nrun 0 post no")
        values = np.array(lmp.numpy.extract_compute("bl", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY), dtype=float)
        ids = np.array(lmp.numpy.extract_compute("ids", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)).astype(int)
        tags = lmp.numpy.extract_atom("id").copy()
        x = lmp.numpy.extract_atom("x")[:, :3].copy()
        step, ebond = int(lmp.get_thermo("step")), float(lmp.get_thermo("ebond"))
    finally:
        os.chdir(cwd)
        lmp.close()
    where = {t: k for k, t in enumerate(tags)}
    ends = np.array([[where[a], where[b]] for a, b in ids.reshape(-1, 2)], dtype=int)
    return {"step": step, "ebond": ebond, "ids": ids.reshape(-1, 2), "a": x[ends[:, 0]], "b": x[ends[:, 1]],
            "energy": values[:, 0], "fn": values[:, 1], "fs": values[:, 2], "moment": values[:, 3]}


def summary(table: dict, n_bond: float, top: int) -> list[str]:
    e, fn = table["energy"], table["fn"]
    order = np.argsort(-e)
    tenth = max(1, len(e) // 10)
    lines = [f"step {table['step']}: {len(e)} intact bonds, strain energy {e.sum():.6g} uJ (ebond {table['ebond']:.6g})",
             f"the most loaded tenth of the bonds holds {e[order[:tenth]].sum() / e.sum():.3f} of it; bonds in "
             f"tension hold {e[fn > 0].sum() / e.sum():.3f}, in compression {e[fn < 0].sum() / e.sum():.3f}",
             "bond (atom ids)   midpoint [mm]            energy [uJ]   F_n / n_bond   |F_s| [mN]   |M| [mN mm]"]
    for k in order[:top]:
        mid = (table["a"][k] + table["b"][k]) / 2
        lines.append(f"{table['ids'][k][0]:>6} {table['ids'][k][1]:>6}   ({mid[0]:7.2f}, {mid[1]:7.2f}, {mid[2]:6.2f})"
                     f"   {e[k]:11.4g}   {fn[k] / n_bond:12.3f}   {table['fs'][k]:10.4g}   {table['moment'][k]:10.4g}")
    return lines


def draw(table: dict, path: Path, title: str) -> None:
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    from matplotlib.collections import LineCollection  # noqa: PLC0415
    order = np.argsort(table["energy"])
    segments = np.stack([table["a"][order, :2], table["b"][order, :2]], axis=1)
    fig, ax = plt.subplots(figsize=(6, 6.5), constrained_layout=True)
    lines = LineCollection(segments, array=table["energy"][order], cmap="inferno_r", linewidths=1.6)
    ax.add_collection(lines)
    ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title, fontsize=10)
    fig.colorbar(lines, ax=ax, shrink=0.8, label="bond strain energy [uJ]")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--restart", default="restart/final.bin", help="restart file, relative to RUN_DIR")
    parser.add_argument("--top", type=int, default=10, help="bonds to list")
    parser.add_argument("--out", type=Path, help="the map (PNG); default RUN_DIR/figures/bond_energy_<step>.png")
    args = parser.parse_args(argv)
    if not (args.run / args.restart).exists():
        raise SystemExit(f"{args.run / args.restart}: no such restart file")
    table = bond_table(args.run, args.restart)
    n_bond = json.loads((args.run / "parameters.json").read_text())["material"]["n_bond"]["value"]
    print("\n".join(summary(table, n_bond, args.top)))
    path = args.out or args.run / "figures" / f"bond_energy_{table['step']}.png"
    draw(table, path, f"{args.run.name}: bond strain energy at step {table['step']}")
    print(f"map: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
