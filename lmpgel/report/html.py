"""``report.html``: a Jinja2 page that opens from disk (no server); it links only files written beside it."""

from __future__ import annotations

import html
import os
from pathlib import Path

import pandas as pd
from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape

from .. import __version__


def _env() -> Environment:
    env = Environment(loader=PackageLoader("lmpgel.report", "templates"), autoescape=select_autoescape(["html", "j2"]),
                      undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    env.filters["num"] = _num
    return env


def _num(value, digits: int = 4) -> str:
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (list, tuple)):
        return " – ".join(_num(v, digits) for v in value)
    if isinstance(value, (int,)):
        return str(value)
    try:
        return f"{float(value):.{digits}g}"
    except (TypeError, ValueError):
        return html.escape(str(value))


ROWS = [
    ("peak_force", "peak force (fracture force)"), ("peak_stress", "peak stress"),
    ("fracture_distance", "fracture distance (displacement at the peak)"), ("fracture_strain", "fracture strain"),
    ("modulus", "modulus (initial linear fit)"), ("modulus_fit_strain", "modulus fit range (strain)"),
    ("stiffness", "initial stiffness (force/displacement)"), ("stiffness_fit_displacement", "stiffness fit range"),
    ("initial_fracture_force", "initial fracture force"), ("initial_fracture_distance", "initial fracture distance"),
    ("largest_fall_before_peak", "largest fall of the force before the peak (within 0.5 mm, over the peak)"),
    ("strain_energy_at_fracture", "strain energy at fracture"),
    ("strain_energy_after_fracture", "lowest strain energy after fracture"), ("strain_energy_final", "final strain energy"),
    ("broken_tension", "bonds broken in tension"), ("broken_shear", "bonds broken in shear"),
    ("fractured", "fractured (force fell by 30 % after the peak, bonds broken)"), ("energy_closure_error", "energy closure error"),
    ("last_displacement", "last displacement"), ("partial", "partial run"),
]


ENSEMBLE_COLUMNS = [
    ("peak_force", "peak force", "mN"), ("fracture_distance", "fracture distance", "mm"),
    ("fracture_strain", "fracture strain", "-"), ("stiffness", "stiffness", "mN/mm"), ("modulus", "modulus", "kPa"),
    ("strain_energy_remaining", "strain energy after / at fracture", "-"),
    ("largest_fall_before_peak", "largest fall before the peak / peak", "-"),
]


def _ensemble_rows(table) -> list[dict]:
    """Groups of more than one run, with "mean ± sd (min – max)" per property present."""
    if table is None:
        return []
    rows = []
    for _, g in table[table["runs"] > 1].iterrows():
        cells = [(text, unit, f"{_num(g[f'{k}_mean'])} ± {_num(g[f'{k}_sd'], 2)} "
                              f"({_num(g[f'{k}_min'])} – {_num(g[f'{k}_max'])})")
                 for k, text, unit in ENSEMBLE_COLUMNS if pd.notna(g.get(f"{k}_mean"))]
        rows.append({"name": f"{g['scene']} {g['material']} {g['dim']}d, {g['packing']} {_num(g['resolution'])} mm",
                     "runs": int(g["runs"]), "seeds": g["seeds"], "initial": int(g["initial_fractures"]),
                     "cells": cells})
    return rows


def render_html(items, names, shared, out: Path, comparisons, measured, units, ensemble=None,
                findings=()) -> str:
    def rel(path) -> str:
        return Path(os.path.relpath(Path(path).resolve(), Path(out).resolve())).as_posix()

    def figs(mapping):
        return [{"key": k, "png": rel(v["png"]), "svg": rel(v["svg"]), "caption": v["caption"]}
                for k, v in mapping.items()]

    runs = []
    for item, name in zip(items, names):
        record = item.run.record
        material = record.get("material", {})
        runs.append({
            "name": name, "folder": rel(item.run.folder), "scene": item.run.scene, "material": item.run.material,
            "dim": item.run.dim, "summary": item.summary, "reason": item.run.stop_reason,
            "runner": item.run.summary, "warnings": item.warnings, "figures": figs(item.figures),
            "sample": record.get("sample", {}), "title": record.get("title", name),
            "material_rows": [(k, v.get("value"), v.get("unit"), v.get("description", ""))
                              for k, v in material.items() if isinstance(v, dict)],
            "parameter_rows": [(k, v.get("value"), v.get("unit"))
                               for k, v in record.get("parameters", {}).items() if isinstance(v, dict)],
            "files": [f for f in ("parameters.json", "timeseries.csv", "results.json", "breaks.txt", "in.lammps",
                                  "log.lammps") if (item.run.folder / f).exists()],
        })
    files = [f for f in ("results.csv", "results.json", "ensemble.csv", "findings.json", "comparison.json")
             if (out / f).exists()]
    return _env().get_template("report.html.j2").render(
        runs=runs, shared=figs(shared), rows=ROWS, units=units, comparisons=comparisons,
        measured=measured, files=files, version=__version__, ensemble=_ensemble_rows(ensemble),
        findings=list(findings))
