"""The fidelity study: speed against error on both knobs, and the measured errors of the fidelity presets.

    python workflows/fidelity_study.py [--only SERIES ...] [--out DIR] [--write-data]
                                       [--workers N | --scheduler ADDRESS]

Runs the series of :data:`SERIES` (each one knob of one case over seeds:
workflows/speed_accuracy.py's ``series``), every run kept in
``DIR/<scene>-<gel>/<resolution>mm-b<step budget>-s<seed>`` (a run two series
share is run once; delete a folder to rerun it). Writes
``DIR/fidelity_study.csv`` (one row per run), ``DIR/fidelity_study_summary.csv``
(one row per knob value: error of the seed mean against the reference, the
worst seed, the seed spread), ``DIR/fidelity_study.png`` / ``.svg`` (error
against wall time, one curve per knob) and prints the tables of
docs/studies/fidelity.md. With ``--write-data`` it writes the summary into
``lmpgel/data/fidelity.json``, the package data from which every run states
its expected error (:func:`lmpgel.fidelity.expected_error`). ``--only`` runs
some series (two invocations on two cores run in parallel; the last one,
without ``--only``, keeps every finished run and writes the tables);
``--only ... --write-data`` also writes their tables and figures and puts
those series into the package data in place of their earlier entries,
keeping the others (each series records the date it was measured).
Every run of the chosen series is one campaign first (``--workers`` /
``--scheduler`` spread them, docs/campaigns.md); the tables then read the
kept runs.
"""

from __future__ import annotations

import argparse
import datetime
import json
import sys
from pathlib import Path

import pandas as pd

from lmpgel.analysis.convergence import quantities
from lmpgel.analysis.curves import fracture_key
from lmpgel.campaign import add_arguments, finished
from lmpgel.fidelity import (DATA, LEVELS, PER_BOND_RESOLUTION, RESOLUTIONS, STEP_BUDGETS, error_text, expected_error,
                             gel_key, study_parameters)
from lmpgel.materials import material
from lmpgel.report.figures import pareto, save
from lmpgel.scenes import scene as make_scene, scene_class

sys.path.insert(0, str(Path(__file__).resolve().parent))
from speed_accuracy import markdown, series, series_cases as series_cases_of  # noqa: E402

#: The gels of the resolution knob: by measured properties, the same gel at every resolution. The puncture's
#: fracture strain gives a fracture point within the stroke in every run, from 4 to 1 mm (docs/studies/fidelity.md);
#: the tensile one is docs/gels.md's; the nearly incompressible one is that gel with a hydrogel's Poisson ratio, 0.45
#: (the volumetric term: docs/poisson.md).
GELS = {"puncture": {"name": "E40-fs0.2", "youngs_modulus": 40.0, "fracture_strain": 0.2},
        "tensile": {"name": "E40-fs0.5", "youngs_modulus": 40.0, "fracture_strain": 0.5},
        "tensile-nu": {"name": "E40-fs0.5-nu0.45", "youngs_modulus": 40.0, "fracture_strain": 0.5,
                       "poisson_ratio": 0.45}}
BUDGETS = (20000, 37500, 50000, 75000, 100000, 150000, 600000)
#: name: (scene, gel (a preset name or a GELS key), knob, values, seeds, the other knob fixed)
SERIES = {
    "puncture-high-budget": ("puncture", "high", "step_budget", BUDGETS, (1, 2, 3), {"resolution": 2.0}),
    "puncture-gel-resolution": ("puncture", "puncture", "resolution", (4.0, 3.0, 2.0, 1.5, 1.0), (1, 2, 3),
                                {"step_budget": 150000}),
    "puncture-gel-budget": ("puncture", "puncture", "step_budget", (20000, 37500, 50000, 75000, 150000, 600000),
                            (1, 2, 3), {"resolution": 2.0}),
    "tensile-high-budget": ("tensile", "high", "step_budget", (20000, 37500, 50000, 75000, 150000, 600000), (1,),
                            {"resolution": 2.0}),
    "tensile-gel-budget": ("tensile", "tensile", "step_budget", (20000, 50000, 150000, 600000), (1,),
                           {"resolution": 2.0}),
    "tensile-gel-resolution": ("tensile", "tensile", "resolution", (4.0, 3.0, 2.0, 1.5, 1.0), (1,),
                               {"step_budget": 150000}),
    # 3D (fcc block) and compression (2D, random): the tensile gel by properties at the 3D resolutions and
    # at its 3D default resolution, the per-bond high gel at its 3D default, both gels in compression
    "tensile-gel-resolution-3d": ("tensile", "tensile", "resolution", (6.0, 4.0, 3.0, 2.0), (1,),
                                  {"dim": 3, "step_budget": 150000}),
    "tensile-gel-budget-3d": ("tensile", "tensile", "step_budget", (20000, 50000, 150000, 600000), (1,),
                              {"dim": 3, "resolution": 3.0}),
    "tensile-high-budget-3d": ("tensile", "high", "step_budget", (20000, 50000, 150000, 600000), (1,),
                               {"dim": 3, "resolution": 6.0}),
    "compression-high-budget": ("compression", "high", "step_budget", (20000, 50000, 150000, 600000), (1, 2, 3),
                                {"resolution": 2.0}),
    "compression-low-budget": ("compression", "low", "step_budget", (20000, 50000, 150000, 600000), (1, 2, 3),
                               {"resolution": 2.0}),
    # the puncture's gel by properties in compression (it does not fail within strain 0.5): both knobs
    "compression-gel-resolution": ("compression", "puncture", "resolution", (4.0, 3.0, 2.0, 1.5, 1.0), (1, 2, 3),
                                   {"step_budget": 150000}),
    "compression-gel-budget": ("compression", "puncture", "step_budget", (20000, 50000, 150000, 600000), (1, 2, 3),
                               {"resolution": 2.0}),
    # the default 3D puncture (6 mm, held: docs/studies/fidelity.md), both gels, at the draft and default budgets,
    # four times the default and fine's
    "puncture-high-budget-3d": ("puncture", "high", "step_budget", (20000, 50000, 200000, 600000), (1, 2, 3),
                                {"dim": 3, "resolution": 6.0}),
    "puncture-low-budget-3d": ("puncture", "low", "step_budget", (20000, 50000, 200000, 600000), (1, 2, 3),
                               {"dim": 3, "resolution": 6.0}),
    # the puncture's gel by properties in 3D (random packing, 3 mm its default): the resolution and the seed
    # spread; at 3 mm its budget against four times it
    "puncture-gel-resolution-3d": ("puncture", "puncture", "resolution", (6.0, 4.0, 3.0, 2.0), (1, 2, 3),
                                   {"dim": 3, "step_budget": 150000}),
    "puncture-gel-budget-3d": ("puncture", "puncture", "step_budget", (20000, 50000, 200000), (1, 2, 3),
                               {"dim": 3, "resolution": 3.0}),
    # 3D compression (random cylinder): both per-bond gels at their 3D default, the gel by properties at 6, 4,
    # 3 (its 3D default) and 2 mm (its fine preset), and at 3 mm its budget against four times it
    "compression-high-budget-3d": ("compression", "high", "step_budget", (20000, 50000, 150000, 600000),
                                   (1, 2, 3), {"dim": 3, "resolution": 6.0}),
    "compression-low-budget-3d": ("compression", "low", "step_budget", (20000, 50000, 150000, 600000),
                                  (1, 2, 3), {"dim": 3, "resolution": 6.0}),
    "compression-gel-resolution-3d": ("compression", "puncture", "resolution", (6.0, 4.0, 3.0, 2.0), (1, 2, 3),
                                      {"dim": 3, "step_budget": 150000}),
    "compression-gel-budget-3d": ("compression", "puncture", "step_budget", (20000, 50000, 200000), (1, 2, 3),
                                  {"dim": 3, "resolution": 3.0}),
    # the tensile gel with nu = 0.45 (the volumetric term): both knobs as the tensile gel's, 2D and 3D
    "tensile-nu-resolution": ("tensile", "tensile-nu", "resolution", (4.0, 3.0, 2.0, 1.5, 1.0), (1,),
                              {"step_budget": 150000}),
    "tensile-nu-budget": ("tensile", "tensile-nu", "step_budget", (20000, 50000, 150000, 600000), (1,),
                          {"resolution": 2.0}),
    # (in 3D to the default's resolution and three times its budget: 2 mm and 600,000 steps were not run)
    "tensile-nu-resolution-3d": ("tensile", "tensile-nu", "resolution", (6.0, 4.0, 3.0), (1,),
                                 {"dim": 3, "step_budget": 150000}),
    "tensile-nu-budget-3d": ("tensile", "tensile-nu", "step_budget", (20000, 50000, 150000), (1,),
                             {"dim": 3, "resolution": 3.0}),
}


#: The package data the study writes (this checkout's, whichever lmpgel is imported).
DATA_FILE = Path(__file__).resolve().parents[1] / "lmpgel" / "data" / DATA.name


def label(gel: str) -> str:
    return GELS[gel]["name"] if gel in GELS else gel


def gel_of(name: str):
    return material(GELS[name]) if name in GELS else material(name)


def parse(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", choices=tuple(SERIES), metavar="SERIES",
                        help=f"run only these series (of {', '.join(SERIES)}); no tables")
    parser.add_argument("--out", default="runs/fidelity-study")
    parser.add_argument("--write-data", action="store_true", help=f"write the measured errors to {DATA_FILE}")
    add_arguments(parser)
    return parser.parse_args(argv)


def case_of(name: str) -> tuple[str, int, str]:
    """(scene, dimension, packing) of a series: the scene's defaults unless the series fixes them."""
    scene, _, _, _, _, fixed = SERIES[name]
    defaults = {p.name: p.default for p in scene_class(scene).all_parameters()}
    return scene, fixed.get("dim", defaults["dim"]), fixed.get("packing", defaults["packing"])


def run_series(name: str, out: Path):
    return series(*_series_arguments(name, out), name=_run_name)


def series_cases(name: str, out: Path) -> list:
    """Every run of a series as a campaign's cases (:func:`speed_accuracy.series_cases`)."""
    return [case for cases in series_cases_of(*_series_arguments(name, out), name=_run_name) for case in cases]


def _series_arguments(name: str, out: Path) -> tuple:
    scene, gel, knob, values, seeds, fixed = SERIES[name]
    dim = case_of(name)[1]
    folder = out / f"{scene}-{_folder_gel(gel)}{'-3d' if dim == 3 else ''}"
    return scene, gel_of(gel), knob, values, seeds, folder, 1, fixed


def _folder_gel(gel: str) -> str:
    """How a series' folder names its gel: a preset by name, a gel by properties 'gel' (with its Poisson ratio
    where it gives one: 'gel-nu0.45')."""
    if gel not in GELS:
        return gel
    nu = GELS[gel].get("poisson_ratio")
    return "gel" if nu is None else f"gel-nu{nu:g}"


def _run_name(s) -> str:
    return f"{s.resolution:g}mm-b{s.step_budget}-s{s.params.seed}"


def data(summaries: dict) -> dict:
    """What lmpgel/data/fidelity.json holds: the presets and, per series, every point's measured errors."""
    out = {"command": "python workflows/fidelity_study.py --write-data",
           "measured": datetime.date.today().isoformat(),
           "presets": {"step_budget": STEP_BUDGETS, "resolution": RESOLUTIONS,
                       "per_bond_resolution": PER_BOND_RESOLUTION, "levels": list(LEVELS)},
           "series": []}
    for name, summary in summaries.items():
        scene, gel, knob, values, seeds, fixed = SERIES[name]
        _, dim, packing = case_of(name)
        properties = quantities(scene_class(scene).profile(dim).as_dict())
        built = make_scene(scene, gel_of(gel), **fixed)
        out["series"].append({
            "name": name, "scene": scene, "dim": dim, "packing": packing, "measured": out["measured"],
            "gel": gel_key(built), "measured_with": GELS.get(gel, gel), "knob": knob,
            "fixed": fixed, "seeds": list(seeds),
            "parameters": study_parameters(built),      # what else it held
            "reference": float(summary.loc[summary["reference"], knob].iloc[0]),
            "points": [{"value": float(row[knob]),
                        "hold_tolerance": make_scene(scene, gel_of(gel), **fixed,
                                                     **{knob: _knob(knob, row)}).hold_tolerance,
                        "wall_time": round(float(row["wall_time"]), 2),
                        "wall_time_ratio": round(float(row["wall_time_ratio"]), 4),
                        "particles": round(float(row["particles"])),
                        "kinetic_over_strain": float(row["kinetic_over_strain"]),
                        **{kind: {q: _number(row[f"{kind}_{q}"]) for q in properties}
                           for kind in ("error", "worst", "spread")}}
                       for _, row in summary.iterrows()]})
    return out


def presets_table(study: dict) -> str:
    """Each preset of each studied case with its expected error (:func:`lmpgel.fidelity.expected_error` of the
    study just measured) and its wall time against ``fine``'s, where the study ran both."""
    def cost(series_name, built):      # the wall time of the series' point at the preset's value of its knob
        series = next((s for s in study["series"] if s["name"] == series_name), None)
        point = next((p for p in series["points"] if p["value"] == getattr(built, series["knob"])), None) \
            if series else None
        return point["wall_time"] if point else None
    lines = ["| case | preset | resolution | step budget | wall time [s] | / fine's | peak force | fracture point |",
             "|---|---|---|---|---|---|---|---|"]
    for case, (scene_name, gel, series_name) in {
            "puncture, high": ("puncture", "high", "puncture-high-budget"),
            "tensile, high": ("tensile", "high", "tensile-high-budget"),
            f"puncture, {GELS['puncture']['name']}": ("puncture", "puncture", "puncture-gel-resolution"),
            f"tensile, {GELS['tensile']['name']}": ("tensile", "tensile", "tensile-gel-resolution"),
            "tensile 3D, high": ("tensile", "high", "tensile-high-budget-3d"),
            f"tensile 3D, {GELS['tensile']['name']}": ("tensile", "tensile", "tensile-gel-resolution-3d"),
            f"tensile, {GELS['tensile-nu']['name']}": ("tensile", "tensile-nu", "tensile-nu-resolution"),
            f"tensile 3D, {GELS['tensile-nu']['name']}": ("tensile", "tensile-nu", "tensile-nu-resolution-3d"),
            "compression, high": ("compression", "high", "compression-high-budget"),
            f"compression, {GELS['puncture']['name']}": ("compression", "puncture", "compression-gel-resolution"),
            "compression, low": ("compression", "low", "compression-low-budget"),
            "puncture 3D, high": ("puncture", "high", "puncture-high-budget-3d"),
            "puncture 3D, low": ("puncture", "low", "puncture-low-budget-3d"),
            f"puncture 3D, {GELS['puncture']['name']}": ("puncture", "puncture", "puncture-gel-resolution-3d"),
            "compression 3D, high": ("compression", "high", "compression-high-budget-3d"),
            "compression 3D, low": ("compression", "low", "compression-low-budget-3d"),
            f"compression 3D, {GELS['puncture']['name']}": ("compression", "puncture",
                                                            "compression-gel-resolution-3d")}.items():
        if not any(s["name"] == series_name for s in study["series"]):
            continue
        dim = case_of(series_name)[1]
        built = {level: make_scene(scene_name, gel_of(gel), fidelity=level, dim=dim) for level in LEVELS}
        fine = cost(series_name, built["fine"])
        where = fracture_key(scene_class(scene_name).profile(dim).as_dict())
        for level, b in built.items():
            e, time = expected_error(b, study), cost(series_name, b)
            ratio = f"{time / fine:.2f}" if time and fine else "not measured"
            lines.append(f"| {case} | {level} | {b.resolution:g} mm | {b.step_budget:,} | "
                         f"{'-' if time is None else f'{time:.1f}'} | {ratio} | "
                         f"{error_text(e['peak_force'])} | {error_text(e.get(where, {'time step': 'not measured'}))} |")
    return "\n".join(lines)


def _knob(knob: str, row):
    """A summary row's value of ``knob`` as a scene takes it (a step budget is a whole number)."""
    return int(row[knob]) if knob == "step_budget" else float(row[knob])


def _number(value):
    return None if value is None or value != value else round(float(value), 6)


def figures(summaries: dict, out: Path) -> list[Path]:
    """One Pareto figure per scene and dimension of the series at hand (error against wall time per knob)."""
    made = []
    for scene, dim in dict.fromkeys(case_of(n)[:2] for n in summaries):
        curves = {f"{label(SERIES[n][1])}: {SERIES[n][2].replace('_', ' ')}": (SERIES[n][2], s)
                  for n, s in summaries.items() if case_of(n)[:2] == (scene, dim)}
        where = fracture_key(scene_class(scene).profile(dim).as_dict())
        stem = f"fidelity_study_{scene}{'_3d' if dim == 3 else ''}"
        save(pareto(curves, (("peak_force", "peak force"), (where, where.replace("_", " "))),
                    f"{scene} ({dim}D defaults): speed against error"), out, stem)
        made.append(out / f"{stem}.png")
    return made


def merged(measured: dict) -> dict:
    """The package data with the series just measured in place of their earlier entries (``--only``)."""
    kept = json.loads(DATA_FILE.read_text()) if DATA_FILE.exists() else {"series": []}
    names = {s["name"] for s in measured["series"]}
    earlier = [{"measured": kept.get("measured"), **s} for s in kept["series"] if s["name"] not in names]
    return {**measured, "series": earlier + measured["series"]}


def main(argv=None) -> int:
    args = parse(argv)
    out = Path(args.out)
    chosen = args.only or tuple(SERIES)
    finished([case for name in chosen for case in series_cases(name, out)], args)     # all of them, one campaign
    if args.only and not args.write_data:
        return 0
    runs, summaries = [], {}
    for name in chosen:
        table, summary = run_series(name, out)
        runs.append(table.assign(series=name))
        summaries[name] = summary
        print(f"\n### {name}\n\n{markdown(summary, SERIES[name][2])}\n\nAfter the peak:\n\n"
              f"{markdown(summary, SERIES[name][2], after_the_peak=True)}")
    suffix = "_" + "+".join(chosen) if args.only else ""
    pd.concat(runs, ignore_index=True).to_csv(out / f"fidelity_study{suffix}.csv", index=False)
    pd.concat([s.assign(series=n) for n, s in summaries.items()], ignore_index=True).to_csv(
        out / f"fidelity_study_summary{suffix}.csv", index=False)
    made = figures(summaries, out)
    measured = data(summaries)
    if args.only:
        measured = merged(measured)
    print(f"\n### The presets\n\n{presets_table(measured)}")
    if args.write_data:
        DATA_FILE.write_text(json.dumps(measured, indent=1) + "\n")
        print(f"measured errors: {DATA_FILE}")
    print(f"tables: {out / f'fidelity_study{suffix}.csv'}, {out / f'fidelity_study_summary{suffix}.csv'}; "
          f"figures: {', '.join(map(str, made))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
