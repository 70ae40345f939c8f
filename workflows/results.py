"""The current results (docs/results.md): the runs behind the page, and the page.

    python workflows/results.py [--out runs/results] [--seeds 10] [--np 1]   # the runs -> docs/data/results.json
    python workflows/results.py --page                                       # docs/results.md

The runs: every scene in 2D and 3D for both presets exactly as ``lmpgel run SCENE --material M --dim D`` runs
it, and the default puncture of both gels over packing seeds 1..K, on which the paper's findings are counted
(with the 2D tensile defaults). They write docs/data/results.json: the numbers that need a run (peak force,
fracture point, stiffness or modulus, steps, the quasi-static check) and the summaries the findings are counted
from. About 25 min on one core. The page is made from that file and from the code (the expected errors of
lmpgel/data/fidelity.json through :func:`lmpgel.fidelity.expected_error`, the presets, the finding rules), so
tests/test_results_page.py can check it against both; it reruns the 2D default job and checks it against the
file too.
"""

from __future__ import annotations

import argparse
import datetime
import json
import subprocess
from pathlib import Path

import lmpgel
from lmpgel import fidelity, units
from lmpgel.analysis import paper_findings
from lmpgel.files import write_json
from lmpgel.parameters import ParameterError
from lmpgel.scenes import scene, scene_names

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "docs" / "data" / "results.json"
PAGE = ROOT / "docs" / "results.md"
GELS = ("high", "low")
#: What a default's row keeps of its results.json besides the profile's fit and points.
KEPT = ("peak_force", "displacement_at_peak", "strain_at_peak", "fracture_distance", "fracture_strain",
        "fracture_energy", "punch_work")
#: What the paper's findings read of a run (lmpgel.analysis.ensemble).
FINDINGS_KEYS = ("scene", "material", "dim", "packing", "resolution", "seed", "stiffness", "modulus", "peak_force",
                 "fracture_distance", "fracture_strain", "largest_fall_before_peak", "fractured",
                 "strain_energy_at_fracture", "strain_energy_after_fracture", "initial_fracture_distance")


# -- the runs ------------------------------------------------------------------------------------------------
def default_row(name: str, gel: str, dim: int, result) -> dict:
    """One default's numbers, in model units, with the keys its profile reads them under."""
    s, profile = result.summary, result.profile
    points = [p["name"] for p in profile["points"]]
    keys = [*KEPT, profile["fit"]["name"], *(f"{p}_{q}" for p in points[1:] for q in ("force", "distance"))]
    quasi = s["quasi_static"]
    return {"scene": name, "dim": dim, "material": gel, "x": profile["x"], "fit": profile["fit"]["name"],
            "particles": s["particles"], "bonds": s["bonds"], "steps": s["steps"], "reason": s["reason"],
            "held": result.record["parameters"]["hold_tolerance"]["value"] > 0,
            "values": {k: s[k] for k in keys if s.get(k) is not None},
            "units": {k: s["units"][k] for k in keys if s.get(k) is not None},
            "kinetic_over_strain": quasi["max_kinetic_over_strain_energy_before_peak"],
            "quasi_static": quasi["ok"], "wall_time_s": round(s["wall_time"], 1)}


def run_defaults(out: Path, nprocs: int) -> tuple[list[dict], list[dict]]:
    """Every scene's default job in 2D and 3D for both presets: (rows, summaries of the 2D ones)."""
    rows, summaries = [], []
    for dim in (2, 3):
        for name in scene_names():
            for gel in GELS:
                try:
                    scene(name, gel, dim=dim)
                except ParameterError as refusal:
                    rows.append({"scene": name, "dim": dim, "material": gel, "refused": str(refusal)})
                    continue
                result = lmpgel.run(name, gel, out=out / f"{name}-{dim}d-{gel}", force=True, nprocs=nprocs,
                                    progress=False, report=False, dim=dim)
                rows.append(default_row(name, gel, dim, result))
                if dim == 2:
                    summaries.append(result.summary)
                print(json.dumps(rows[-1]), flush=True)
    return rows, summaries


def run_seeds(out: Path, nprocs: int, seeds: int) -> list[dict]:
    """The default puncture of both gels at seeds 2..K (seed 1 is the default job)."""
    return [lmpgel.run("puncture", gel, out=out / f"puncture-2d-{gel}-s{seed}", force=True, nprocs=nprocs,
                       progress=False, report=False, seed=seed).summary
            for seed in range(2, seeds + 1) for gel in GELS]


def measure(args) -> dict:
    out = Path(args.out)
    rows, summaries = run_defaults(out, args.np)
    summaries += run_seeds(out, args.np, args.seeds)
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    return {"command": f"python workflows/results.py --seeds {args.seeds}", "measured": str(datetime.date.today()),
            "commit": commit, "seeds": args.seeds, "defaults": rows,
            "findings_runs": [{k: s.get(k) for k in FINDINGS_KEYS}
                              for s in summaries if s["scene"] in ("puncture", "tensile")]}


# -- the page ------------------------------------------------------------------------------------------------
def fracture_key(row: dict) -> str:
    """The results key of a default's fracture point: a distance where its curve is over displacement."""
    return "fracture_distance" if row["x"] == "displacement" else "fracture_strain"


def shown(row: dict, key: str) -> str:
    value = row["values"].get(key)
    return "none" if value is None else units.quantity(value, row["units"].get(key, "-"))


def expected(name: str, gel: str, dim: int, keys, level: str = "default") -> str:
    """The expected error the package states for these results of a default (lmpgel.fidelity.expected_error)."""
    errors = fidelity.expected_error(scene(name, gel, dim=dim, fidelity=level))
    return "; ".join(f"{key.replace('_', ' ')} {fidelity.error_text(errors[key], key)}" for key in keys if key in errors)


def default_lines(rows: list[dict]) -> list[str]:
    lines = ["| scene | dim | gel | particles | steps | stop | peak force | fracture point | stiffness / modulus | "
             "other points | kinetic / strain energy before the peak | expected error (fidelity default) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        case = f"| {r['scene']} | {r['dim']}D | {r['material']} |"
        if "refused" in r:
            lines.append(f"{case} - | - | refused: {r['refused']} | | | | | | | |")
            continue
        others = [k for k in r["values"] if k not in (*KEPT, r["fit"])] + ["fracture_energy", "punch_work"]
        other = "; ".join(f"{k.replace('_', ' ')} {shown(r, k)}" for k in others if k in r["values"]) or "-"
        keys = ("peak_force", fracture_key(r), r["fit"])
        check = f"{units.number(r['kinetic_over_strain'], 2)}{'' if r['quasi_static'] else ' (fails)'}"
        lines.append(f"{case} {r['particles']:,} | {r['steps']:,}{' (held)' if r['held'] else ''} | {r['reason']} | "
                     f"{shown(r, 'peak_force')} | {shown(r, fracture_key(r))} | {r['fit']} {shown(r, r['fit'])} | "
                     f"{other} | {check} | {expected(r['scene'], r['material'], r['dim'], keys)} |")
    return lines


def finding_lines(runs: list[dict]) -> list[str]:
    lines = ["| scope | finding | holds in | 95 % interval |", "|---|---|---|---|"]
    for f in paper_findings(runs):
        lo, hi = f.interval
        lines.append(f"| {f.scope} | {f.claim} | {f.holds} of {f.cases} | {lo:.2f}-{hi:.2f} |")
    return lines


def preset_lines(rows: list[dict]) -> list[str]:
    lines = ["| preset | step budget | resolution, a gel the same at every resolution (2D / 3D) | "
             "resolution, a per-bond gel (2D / 3D) |", "|---|---|---|---|"]
    for level in fidelity.LEVELS:
        lines.append(f"| {level} | {fidelity.STEP_BUDGETS[level]:,} | {fidelity.RESOLUTIONS[2][level]:g} mm / "
                     f"{fidelity.RESOLUTIONS[3][level]:g} mm | {fidelity.PER_BOND_RESOLUTION[2]:g} mm / "
                     f"{fidelity.PER_BOND_RESOLUTION[3]:g} mm |")
    lines += ["", "The expected error of the peak force of each default at each preset:", "",
              "| scene | dim | gel | " + " | ".join(fidelity.LEVELS) + " |",
              "|---|---|---|" + "---|" * len(fidelity.LEVELS)]
    for r in rows:
        if "refused" not in r:
            cells = [expected(r["scene"], r["material"], r["dim"], ["peak_force"], level).removeprefix("peak force ")
                     for level in fidelity.LEVELS]
            lines.append(f"| {r['scene']} | {r['dim']}D | {r['material']} | " + " | ".join(cells) + " |")
    return lines


def page(data: dict) -> str:
    """docs/results.md from the runs' file and the code."""
    study = fidelity.study()
    head = [
        "# Results: what the current code gives",
        "",
        "This page is generated: `python workflows/results.py --page` writes it from",
        f"[data/results.json](data/results.json) (the runs: `{data['command']}`, measured {data['measured']} on",
        f"commit `{data['commit']}`) and from the code: the expected errors are those every run states",
        "(`lmpgel.fidelity.expected_error`, from `lmpgel/data/fidelity.json`: "
        f"`{study.get('command')}`, measured {study.get('measured')}), the presets are `lmpgel.fidelity`'s and the",
        "findings are counted by `lmpgel.analysis.paper_findings`. tests/test_results_page.py checks the page",
        "against both and reruns the 2D default job against the file. The studies behind these numbers, dated,",
        "with their commands, are listed at the end.",
        "Quantities are defined in [reports.md](reports.md); scenes and parameters in [scenes.md](scenes.md).",
        "",
        "## The default job of each scene",
        "",
        "`lmpgel run SCENE --material high|low --dim 2|3` with nothing else set (fidelity `default`). The",
        "expected error is the package's: the worst seed against the study's finest step budget (time step) and",
        "the seed spread (packing), or \"not measured\" where the fidelity study has no series for the case.",
        "",
    ]
    findings = [
        "", "## The paper's findings",
        "",
        f"Counted over packing seeds 1-{data['seeds']} of the default 2D puncture (paired findings: the two gels",
        "of the same seed) and the 2D tensile defaults (a lattice: one run per gel); the interval is the 95 %",
        "Wilson interval of the fraction. The findings that read a number after the peak (strain energy near",
        "zero) carry its measured spread: docs/reports.md, \"After the peak\".",
        "",
    ]
    presets = ["", "## The fidelity presets", "",
               "`--fidelity draft|default|fine` (lmpgel/fidelity.py; chosen in [studies/fidelity.md]"
               "(studies/fidelity.md)):", ""]
    body = head + default_lines(data["defaults"]) + findings + finding_lines(data["findings_runs"])
    return "\n".join(body + presets + preset_lines(data["defaults"]) + study_lines()) + "\n"


def study_lines() -> list[str]:
    """The studies of docs/studies/, each by its title."""
    lines = ["", "## The studies", "", "Dated, append-only, each with the command that made it:", ""]
    for path in sorted((PAGE.parent / "studies").glob("*.md")):
        title = path.read_text().split("\n", 1)[0].lstrip("# ")
        lines.append(f"- [studies/{path.name}](studies/{path.name}): {title}")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="runs/results")
    parser.add_argument("--np", type=int, default=1)
    parser.add_argument("--seeds", type=int, default=10, help="packing seeds 1..K of the default puncture")
    parser.add_argument("--page", action="store_true", help="write docs/results.md from docs/data/results.json")
    args = parser.parse_args()
    if not args.page:
        write_json(DATA, measure(args))
    PAGE.write_text(page(json.loads(DATA.read_text())))


if __name__ == "__main__":
    main()
