"""Convergence of a gel given by measured properties: the same gel at every resolution?

    python workflows/gel_convergence.py [--gel E=40,fracture_strain=0.5] [--resolutions 4,3,2] [--dim 2]
                                        [--packing hexagonal] [--seeds 1,2,3] [--scene tensile|compression|puncture]
                                        [--stroke MM] [--clamps auto|rigid|sliding] [--clamp-lengths MM,...] [--out DIR]
                                        [--workers N | --scheduler ADDRESS]

For each resolution, the tensile scene twice: a short pull of the gel with unbreakable
bonds (clamp strain 0.04: Young's modulus and Poisson ratio by the virtual extensometer,
lmpgel/analysis/extensometer.py) and the pull to fracture (fracture strain = clamp strain at
the peak stress, tensile strength = the peak stress); each against the asked value (the
modulus, the fracture strain or strength, and the strength the micro-macro table expects).
With ``--scene puncture`` the puncture scene instead (random packing, 2D): peak force,
fracture distance and the fracture energy (elastic energy released by broken bonds per new
crack area, the summed cross-sections of the broken bonds, J/m^2; ``--stroke``: the punch's,
default the scene's). With ``--scene compression`` the compression test to platen strain 0.8
(compressive modulus, strength and failure strain). ``--seeds``: packing seeds of the tensile runs
(a random packing's seed-to-seed spread); with more than one, also the seed means and standard
deviations. ``--clamps``: the tensile scene's ``clamps`` (default auto: sliding for a gel with the volumetric
term, else rigid; a gel with a Poisson ratio breaks at rigid clamps' corners, docs/poisson.md), given, its case
folders and CSV named ``...-sliding`` or ``...-rigid``; ``--clamp-lengths``: the tensile scene's ``clamp_length``, one
per resolution (e.g. the end row only). Writes ``DIR/gel_convergence_<case>.csv`` and
``DIR/gel_convergence.png`` and prints the markdown tables of docs/gels.md. Every run is one campaign
(``--workers`` / ``--scheduler``, docs/campaigns.md); ``wall_time`` is the runs' own (results.json).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import pandas as pd

from lmpgel import units
from lmpgel.analysis.fracture_energy import fracture_energy
from lmpgel.calibrate import measure_cases, measured
from lmpgel.campaign import Case, add_arguments, finished
from lmpgel.runfolder import RunFolder
from lmpgel.gels import KINDS
from lmpgel.materials import material


ALIASES = {"E": "youngs_modulus", "nu": "poisson_ratio", "strength": "tensile_strength"}


def parse_gel(text: str) -> dict:
    values = {}
    for item in text.split(","):
        key, value = item.split("=")
        values[ALIASES.get(key.strip(), key.strip())] = float(value)
    return values


#: The step budget of the puncture and compression runs: the one docs/gels.md's tables were measured at (the
#: scenes' default before the fidelity presets; their default budget is no longer it).
STEP_BUDGET = 150000


def _case(folder: Path, name, gel, **params) -> Case:
    return Case(name, gel, folder, params=dict(progress=False, report=False, restart_interval=0.0,
                                               step_budget=STEP_BUDGET, **params))


def _wall_time(cases: list[Case]) -> float:
    """The runs' own wall time [s] (results.json): in a campaign they run side by side."""
    return round(sum(RunFolder(case.out).summary["wall_time"] for case in cases), 1)


def tensile(out: Path, gel, dim: int, packing: str, resolution: float, seed: int = 1, clamps: dict | None = None):
    """The elastic pull and the pull to fracture (lmpgel.calibrate.measure_cases), and their row against the asked
    values once they ran; ``clamps``: tensile-scene parameters of both runs (``clamps``, ``clamp_length``), named
    in the case folder (none: the cases as measure_cases makes them)."""
    clamps = clamps or {}
    case = (f"tensile-{packing}-{dim}d-{resolution:g}mm" + (f"-seed{seed}" if seed != 1 else "")
            + "".join(f"-{v}" if k == "clamps" else f"-{k}{v:g}" for k, v in clamps.items()))
    built, cases = measure_cases(gel, dim, packing, resolution, out / case, seed=seed, keep=True)
    if clamps:
        cases = [replace(c, params={**c.params, **clamps}) for c in cases]

    def row() -> dict:
        law, m = built.bonds, measured(built, out / case)
        expected_strain = law.origin["expected_fracture_strain"]
        return {"scene": "tensile", "dim": dim, "packing": packing, "resolution": resolution, "seed": seed,
                "particles": m["particles"], "youngs_modulus": m["youngs_modulus"],
                "modulus_error": m["youngs_modulus"] / gel["youngs_modulus"] - 1, "poisson_ratio": m["poisson_ratio"],
                "fracture_strain": m["fracture_strain"],
                "fracture_strain_error": m["fracture_strain"] / expected_strain - 1,
                "tensile_strength": m["tensile_strength"],
                "strength_error": m["tensile_strength"] / law.origin["expected_tensile_strength"] - 1,
                "quasi_static": m["quasi_static"], "reason": m["stop"], "wall_time": _wall_time(cases)}
    return cases, row


def puncture(out: Path, gel, resolution: float, stroke: float | None = None):
    folder = out / f"puncture-random-2d-{resolution:g}mm"
    case = _case(folder, "puncture", gel, resolution=resolution, stroke=stroke)

    def row() -> dict:
        result = RunFolder(folder)
        s = result.summary
        energy = fracture_energy(folder)
        return {"scene": "puncture", "dim": 2, "packing": "random", "resolution": resolution,
                "particles": s.get("particles"), "peak_force_N": s["peak_force"] / units.factor("N", "mN"),
                "fracture_distance": s["displacement_at_peak"], "broken_bonds": energy.broken,
                "released_energy_per_broken_area": energy.energy,
                "quasi_static": s["quasi_static"]["max_kinetic_over_strain_energy_before_peak"],
                "reason": result.reason, "wall_time": _wall_time([case])}
    return [case], row


#: The compression sample's height [mm]: the 60 x 80 mm sample of docs/gels.md's compression tables.
HEIGHT = 80.0


def compression(out: Path, gel, dim: int, packing: str, resolution: float):
    """The compression test of a 60 x 80 mm sample to platen strain 0.8: compressive modulus (the initial fit),
    strength, failure strain. (Not the scene's squat default: crushed past its failure, near strain 0.6, that
    one densifies to a stress above its strength within the stroke, so the highest stress is not the failure.)"""
    folder = out / f"compression-{packing}-{dim}d-{resolution:g}mm"
    case = _case(folder, "compression", gel, dim=dim, packing=packing, resolution=resolution, height=HEIGHT,
                 stroke=0.8 * HEIGHT)

    def row() -> dict:
        result = RunFolder(folder)
        s = result.summary
        return {"scene": "compression", "dim": dim, "packing": packing, "resolution": resolution,
                "particles": s.get("particles"), "compressive_modulus": s["modulus"],
                "modulus_error": s["modulus"] / gel["youngs_modulus"] - 1, "compressive_strength": s["peak_stress"],
                "fracture_strain": s.get("fracture_strain"),
                "quasi_static": s["quasi_static"]["max_kinetic_over_strain_energy_before_peak"],
                "reason": result.reason, "wall_time": _wall_time([case])}
    return [case], row


def _strain(value) -> str:
    """A failure strain, or 'none' where the sample did not fail within the stroke."""
    return "none" if value is None or value != value else f"{value:.4g}"


#: The markdown table of docs/gels.md for each scene's rows: its header, and the cells of a row.
TABLES = {
    "tensile": (("resolution [mm]", "particles", "E [kPa]", "error", "nu", "fracture strain", "error",
                 "strength [kPa]", "error", "quasi-static"),
                lambda r: (f"{r.resolution:g}", f"{r.particles}", f"{r.youngs_modulus:.4g}",
                           f"{100 * r.modulus_error:+.1f} %", f"{r.poisson_ratio:.3f}", f"{r.fracture_strain:.4g}",
                           f"{100 * r.fracture_strain_error:+.1f} %", f"{r.tensile_strength:.4g}",
                           f"{100 * r.strength_error:+.1f} %", f"{r.quasi_static:.3g}")),
    "puncture": (("resolution [mm]", "particles", "peak force [N]", "at [mm]", "stop", "broken bonds",
                  "released energy per broken area [J/m^2]"),
                 lambda r: (f"{r.resolution:g}", f"{r.particles}", f"{r.peak_force_N:.4g}",
                            f"{r.fracture_distance:.3g}", f"{r.reason}", f"{r.broken_bonds}",
                            f"{r.released_energy_per_broken_area:.3g}")),
    "compression": (("resolution [mm]", "particles", "compressive modulus [kPa]", "error", "strength [kPa]",
                     "failure strain", "stop", "quasi-static"),
                    lambda r: (f"{r.resolution:g}", f"{r.particles}", f"{r.compressive_modulus:.4g}",
                               f"{100 * r.modulus_error:+.1f} %", f"{r.compressive_strength:.4g}",
                               _strain(r.fracture_strain), f"{r.reason}", f"{r.quasi_static:.3g}")),
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--gel", default="E=40,fracture_strain=0.5")
    parser.add_argument("--resolutions", default="4,3,2")
    parser.add_argument("--dim", type=int, default=2)
    parser.add_argument("--packing", default="hexagonal")
    parser.add_argument("--seeds", default="1", help="packing seeds of the tensile runs, comma-separated")
    parser.add_argument("--scene", default="tensile", choices=tuple(TABLES))
    parser.add_argument("--stroke", type=float, default=None, help="puncture: the punch's stroke [mm]")
    parser.add_argument("--clamps", default="auto", choices=("auto", "rigid", "sliding"),
                        help="tensile runs: the scene's clamps (sliding: free to contract laterally; auto: the scene's)")
    parser.add_argument("--clamp-lengths", default=None,
                        help="tensile runs: clamp_length [mm] at each resolution, comma-separated (default: auto)")
    parser.add_argument("--out", default="runs/gel-convergence")
    add_arguments(parser)
    args = parser.parse_args(argv)
    resolutions = [float(r) for r in args.resolutions.split(",")]
    if (args.clamps != "auto" or args.clamp_lengths) and args.scene != "tensile":
        parser.error("--clamps and --clamp-lengths: only the tensile scene has such clamps (give --scene tensile)")
    lengths = [float(x) for x in args.clamp_lengths.split(",")] if args.clamp_lengths else [None] * len(resolutions)
    if len(lengths) != len(resolutions):
        parser.error(f"--clamp-lengths {args.clamp_lengths}: one per resolution ({args.resolutions})")
    out = Path(args.out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    gel = material({"name": "gel", **parse_gel(args.gel)})
    rows = []
    seeds = [int(s) for s in args.seeds.split(",")]
    tag = {"puncture": "puncture_random_2d", "tensile": f"{args.packing}_{args.dim}d"}.get(
        args.scene, f"{args.scene}_{args.packing}_{args.dim}d") + ("" if args.clamps == "auto" else f"_{args.clamps}") + (
        "_clamp_lengths" if args.clamp_lengths else "")
    csv = out / f"gel_convergence_{tag}.csv"
    planned = []
    for seed in seeds if args.scene == "tensile" else [1]:
        for resolution, length in zip(resolutions, lengths):
            if args.scene == "puncture":
                planned.append(puncture(out, gel, resolution, args.stroke))
            elif args.scene == "compression":
                planned.append(compression(out, gel, args.dim, args.packing, resolution))
            else:
                clamps = {"clamps": args.clamps} if args.clamps != "auto" else {}
                planned.append(tensile(out, gel, args.dim, args.packing, resolution, seed,
                                       {**clamps, **({"clamp_length": length} if length else {})}))
    finished([case for cases, _ in planned for case in cases], args)
    for _, row in planned:
        rows.append(row())
        print(rows[-1], flush=True)
    table = pd.DataFrame(rows)
    table.to_csv(csv, index=False)
    header, cells = TABLES[args.scene]
    many = len(seeds) > 1 and args.scene == "tensile"
    print(f"\n| {'seed | ' if many else ''}{' | '.join(header)} |\n" + "|---" * (len(header) + many) + "|")
    for _, r in table.iterrows():
        print(f"| {f'{r.seed} | ' if many else ''}{' | '.join(cells(r))} |")
    if many:
        print(seed_means(table))
    figure(out)
    return 0


#: The seed statistics of a tensile table: each quantity's mean and standard deviation over the seeds.
MEAN_COLUMNS = (("youngs_modulus", "E [kPa]"), ("modulus_error", "error"), ("fracture_strain", "fracture strain"),
                ("fracture_strain_error", "error"), ("tensile_strength", "strength [kPa]"),
                ("strength_error", "error"))


def seed_means(table: pd.DataFrame) -> str:
    """The markdown table of seed means (+- standard deviation; errors +- the standard error of the mean)."""
    groups = table.groupby("resolution", sort=False)
    lines = ["", "| resolution [mm] | seeds | " + " | ".join(name for _, name in MEAN_COLUMNS) + " |",
             "|---" * (2 + len(MEAN_COLUMNS)) + "|"]
    for resolution, g in groups:
        cells = []
        for column, _ in MEAN_COLUMNS:
            mean, sd = g[column].mean(), g[column].std()
            if column.endswith("error"):
                cells.append(f"{100 * mean:+.1f} +- {100 * sd / len(g) ** 0.5:.1f} %")
            else:
                cells.append(f"{mean:.4g} +- {sd:.2g}")
        lines.append(f"| {resolution:g} | {len(g)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def figure(out: Path) -> Path | None:
    """Errors of modulus, fracture strain and strength against the resolution, every tensile CSV in ``out``."""
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415
    tables = [pd.read_csv(p) for p in sorted(out.glob("gel_convergence_*.csv"))
              if "puncture" not in p.name and "compression" not in p.name]
    if not tables:
        return None
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4), sharey=True)
    for (column, title), ax in zip((("modulus_error", "Young's modulus (extensometer)"),
                                    ("fracture_strain_error", "fracture strain"),
                                    ("strength_error", "tensile strength")), axes):
        for t in tables:
            label = KINDS[t.packing.iloc[0], int(t.dim.iloc[0])]
            g = t.groupby("resolution")[column]
            seeds = int(g.size().max())
            sem = (g.std() / g.size() ** 0.5).fillna(0.0)
            ax.errorbar(g.mean().index, 100 * g.mean(), yerr=100 * sem, fmt="o-", capsize=3,
                        label=label + (f" (mean of {seeds} seeds)" if seeds > 1 else ""))
        ax.axhspan(-5, 5, color="0.9", zorder=0)
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set(title=title, xlabel="resolution (mean diameter) [mm]")
        ax.invert_xaxis()
    axes[0].set_ylabel("error against the asked value [%]")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    path = out / "gel_convergence.png"
    fig.savefig(path, dpi=120)
    return path


if __name__ == "__main__":
    sys.exit(main())
