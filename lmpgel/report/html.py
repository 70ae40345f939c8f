"""``report.html``: a Jinja2 page that opens from disk (no server); it links only files written beside it."""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd
from jinja2 import Environment, PackageLoader, StrictUndefined, select_autoescape

from .. import units
from ..analysis.curves import SUMMARY_UNITS
from ..analysis.extensometer import LINEAR_RANGE
from ..fidelity import POST_PEAK, POST_PEAK_WORDS, error_text
from ..materials import PRESETS, is_measured
from ..version import __version__


def _env() -> Environment:
    env = Environment(loader=PackageLoader("lmpgel.report", "templates"), autoescape=select_autoescape(["html", "j2"]),
                      undefined=StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    env.filters["num"] = units.number
    env.filters["qty"] = units.quantity
    env.globals["NO_VALUE"] = units.NO_VALUE
    return env


#: The table rows every scene shares (summary key, text), in order; a run's profile adds its own
#: (:func:`rows`), and a run without a fracture point words them as what happened (:data:`NO_FRACTURE`).
ROWS = [
    ("peak_force", "peak force (fracture force)"), ("peak_stress", "peak stress"),
    ("fracture_distance", "fracture distance (displacement at the fracture point)"),
    ("fracture_strain", "fracture strain"),
    ("initial_fracture_force", "initial fracture force"), ("initial_fracture_distance", "initial fracture distance"),
    ("largest_fall_before_peak", "largest fall of the force before the peak (within 0.5 mm, over the peak)"),
    ("strain_energy_at_fracture", "strain energy at fracture (bonds + contacts)"),
    *((key, POST_PEAK_WORDS[key]) for key in ("strain_energy_after_fracture", "strain_energy_final")),
    ("bond_energy_at_fracture", "bond energy at fracture (bonds alone)"),
    ("bond_energy_after_fracture", "lowest bond energy after fracture"),
    *((key, POST_PEAK_WORDS[key]) for key in ("broken_tension", "broken_shear")),
    ("fractured", "fractured (force fell by 30 % after the peak, bonds broken)"),
    ("energy_closure_error", "energy closure error (largest, over the work)"),
    ("energy_closure_at_fracture", "energy closure error at fracture"),
    ("last_displacement", "last displacement"), ("partial", "partial run"),
]
#: The rows of :data:`ROWS` a run without a fracture point has instead: its highest force and where it was
#: (``{where}``: at the end of the stroke, or before it where the force fell without bonds breaking).
NO_FRACTURE = {
    "peak_force": ("peak_force", "highest force ({where}: no fracture)"),
    "fracture_distance": ("displacement_at_peak", "displacement at the highest force (no fracture)"),
    "fracture_strain": ("strain_at_peak", "strain at the highest force (no fracture)"),
    "strain_energy_at_fracture": ("strain_energy_at_fracture", "strain energy at the highest force (bonds + contacts)"),
    "strain_energy_after_fracture": ("strain_energy_after_fracture", "lowest strain energy after the highest force"),
    "bond_energy_at_fracture": ("bond_energy_at_fracture", "bond energy at the highest force (bonds alone)"),
    "bond_energy_after_fracture": ("bond_energy_after_fracture", "lowest bond energy after the highest force"),
    "energy_closure_at_fracture": ("energy_closure_at_fracture", "energy closure error at the highest force"),
}


#: The row a tensile run adds (its extensometer's range: :data:`lmpgel.analysis.extensometer.LINEAR_RANGE`).
POISSON_ROW = ("poisson_ratio", "Poisson ratio (extensometer, mid-gauge, "
               f"{100 * LINEAR_RANGE[0]:g}-{100 * LINEAR_RANGE[1]:g} % of the peak strain)")

#: The rows a pure-shear run adds: Gamma = W(lambda_c) h0 and its factors.
PURE_SHEAR_ROWS = [
    ("fracture_energy", "fracture energy Gamma = W(lambda_c) h0 (pure shear)"),
    ("critical_stretch", "critical stretch lambda_c (the notched strip's crack runs)"),
    ("strain_energy_density_at_critical", "strain energy density W(lambda_c) of the unnotched strip"),
    ("clamp_gap", "clamp gap h0"),
]


def peak_at_end(summary: dict) -> bool:
    """Whether a run's highest force was at its last displacement (the end of the stroke: nothing came after it)."""
    peak, last = summary.get("displacement_at_peak"), summary.get("last_displacement")
    return peak is not None and last is not None and abs(peak - last) <= 1e-6 * max(abs(last), 1.0)


def where_highest(summary: dict) -> str:
    """Where an unfractured run had its highest force: at the end of the stroke, or before it."""
    return "at the end of the stroke" if peak_at_end(summary) else "before the end of the stroke"


def rows(profile: dict, summary: dict | None = None) -> list[tuple[str, str]]:
    """The (summary key, text) rows of one run: :data:`ROWS` with what its profile adds (its fit and the fit's
    range after the fracture strain, each further point after that, its strength key), the fracture strain only
    where its curve is against strain, and worded as what happened: a run of ``summary`` with no fracture point
    has its highest force (:data:`NO_FRACTURE`), and no "after" rows where that force was its last."""
    fractured = summary is None or bool(summary.get("fractured"))
    fit = profile["fit"]
    extra = [(fit["name"], fit["text"]), (f"{fit['name']}_fit_{fit['x']}", f"{fit['name']} fit range ({fit['x']})")]
    for point in profile["points"][1:]:
        extra += [(f"{point['name']}_{key}", f"{point['text']}: {key}")
                  for key in ("force", "stress", "distance") + (("strain",) if profile["x"] == "strain" else ())]
    work = profile.get("work_to_depth")
    if work:            # the 3D puncture's number a budget cannot flip (docs/reports.md, "The work of the punch")
        extra += [(work["name"], work["text"]), (f"{work['name']}_depth", f"{work['text']}: the depth")]
    if profile.get("pure_shear"):     # the scene's one number and what it is made of (docs/scenes.md, "Pure shear")
        extra += PURE_SHEAR_ROWS
    if summary is not None and summary.get("poisson_ratio") is not None:
        extra.append(POISSON_ROW)
    if profile.get("strength"):
        words = profile["strength"].replace("_", " ")
        extra.append((profile["strength"], f"{words} (peak stress)" if fractured else
                      f"highest stress (no fracture: no {words} reached)"))
    at = [k for k, _ in ROWS].index("fracture_strain") + 1
    shown = [row for row in ROWS[:at] + extra + ROWS[at:] if row[0] != "fracture_strain" or profile["x"] == "strain"]
    if fractured:
        return shown
    if peak_at_end(summary):        # nothing came after the highest force
        shown = [(k, text) for k, text in shown
                 if k not in ("strain_energy_after_fracture", "bond_energy_after_fracture")]
    where = where_highest(summary)
    return [(NO_FRACTURE[k][0], NO_FRACTURE[k][1].format(where=where)) if k in NO_FRACTURE else (k, text)
            for k, text in shown]


#: The row of :data:`ROWS` a no-fracture row stands in for (``displacement_at_peak``: ``fracture_distance``).
_SLOT = {key: original for original, (key, _) in NO_FRACTURE.items()}


def _merged(per_run: list[list[tuple[str, str]]]) -> list[tuple[str, str]]:
    """The rows of every run in one order: each run's in its own order, and a row another run words otherwise
    right after it (a tensile run's "modulus" and a compression run's "compressive modulus" are two rows, as
    are a fractured run's "peak force (fracture force)" and an unfractured one's "highest force")."""
    slots: list[str] = []
    for run_rows in per_run:
        at = 0
        for key, _ in run_rows:
            slot = _SLOT.get(key, key)
            if slot in slots:
                at = slots.index(slot) + 1
            else:
                slots.insert(at, slot)
                at += 1
    rows_of = {slot: list(dict.fromkeys(row for run_rows in per_run for row in run_rows if _SLOT.get(row[0], row[0])
                                        == slot)) for slot in slots}
    return [row for slot in slots for row in rows_of[slot]]


def property_table(runs: list[dict], units_of: dict) -> list[dict]:
    """The fracture-properties table: one row per (key, title) of :func:`_merged`, a cell per run with its value
    (:func:`lmpgel.units.quantity`) and expected error where the row is that run's, empty where it is another's."""
    table = []
    for key, text in _merged([r["rows"] for r in runs]):
        cells = []
        for r in runs:
            value = r["summary"].get(key)
            mine = (key, text) in r["rows"]
            cells.append({"value": units.quantity(value, units_of.get(key, "")) if mine else "",
                          "error": r["errors"].get(key, "") if mine and value is not None else ""})
        table.append({"text": text, "cells": cells})
    return table


#: The ensemble table's columns (summary key, text); each key's unit is its results.json one (SUMMARY_UNITS).
ENSEMBLE_COLUMNS = [
    ("peak_force", "peak force"), ("fracture_distance", "fracture distance"), ("fracture_strain", "fracture strain"),
    ("stiffness", "stiffness"), ("modulus", "modulus"), ("strain_energy_remaining", "strain energy after / at fracture"),
    ("largest_fall_before_peak", "largest fall before the peak / peak"),
]


def _ensemble_rows(table) -> list[dict]:
    """Groups of more than one run, with "mean ± sd (min – max)" per property present."""
    if table is None:
        return []
    rows = []
    for _, g in table[table["runs"] > 1].iterrows():
        cells = []
        for k, text in ENSEMBLE_COLUMNS:
            if not pd.notna(g.get(f"{k}_mean")):
                continue
            shown, f = units.scale(g[f"{k}_mean"], SUMMARY_UNITS.get(k, "-"))   # one unit for mean, sd and range
            num = units.number
            cells.append((text, "" if shown in ("-", "") else shown,
                          f"{num(g[f'{k}_mean'] * f)} ± {num(g[f'{k}_sd'] * f, 2)} "
                          f"({num(g[f'{k}_min'] * f)} – {num(g[f'{k}_max'] * f)})"))
        resolution = units.quantity(g["resolution"], SUMMARY_UNITS["resolution"])
        rows.append({"name": f"{g['scene']} {g['material']} {g['dim']}d, {g['packing']} {resolution}",
                     "runs": int(g["runs"]), "seeds": g["seeds"], "initial": int(g["initial_fractures"]),
                     "cells": cells})
    return rows


def expected_error_lines(expected: dict | None) -> tuple[str, list[str]]:
    """(the fidelity, one line per property before the peak: 'peak force: +-0.5 % (time step), +-9 % (packing)')
    of a run's ``expected_error`` (lmpgel.fidelity); ('', []) for a run made before it was recorded. The numbers
    after the peak have theirs beside their values (:func:`errors_beside_values`)."""
    if not expected:
        return "", []
    return expected["fidelity"], [f"{name.replace('_', ' ')}: {error_text(terms, name)}"
                                  for name, terms in expected.items()
                                  if isinstance(terms, dict) and name not in ("measured_with", *POST_PEAK)]


def errors_beside_values(expected: dict | None) -> dict:
    """{results.json key: its expected error as text} of every property the run states one for (the numbers
    after the peak included, 'not measured' where the study has none); {} for a run made before it was
    recorded."""
    if not expected:
        return {}
    return {name: error_text(terms, name) for name, terms in expected.items()
            if isinstance(terms, dict) and name != "measured_with"}


#: The paper's findings the model is known not to reproduce (docs/studies/findings.md, "The paper's findings, with 95 %
#: intervals"; the xfails of tests/report/test_paper_findings.py), by key (and scope where only one fails), each
#: with the sentence the report says beside it.
NOT_REPRODUCED = {       # counts over seeds 1-10 of the default puncture (docs/results.md, measured 2026-12-24)
    ("initial_fracture", None): "The model is known not to reproduce this: over seeds 1-10 of the default puncture "
                                "the high gel shows an initial fracture in 0 of 10 runs (95 % interval 0.00-0.28).",
    ("smoother_low", None): "The model is known not to reproduce this: over seeds 1-10 the low gel is the smoother "
                            "in 4 of 10 pairs (mean largest fall before the peak: high 0.045, low 0.057 of the peak).",
    ("energy_near_zero", "puncture high"): "The model is known not to reproduce this in every run: 8 of 10 seeds "
                                           "at the default 2 mm (95 % interval 0.49-0.94), none of the coarse "
                                           "4 mm runs, and the number read carries the spread beside it.",
    ("energy_near_zero", "puncture low"): "The model is known not to reproduce this in every run: 9 of 10 seeds "
                                          "at the default 2 mm (95 % interval 0.60-0.98), and the number read "
                                          "carries the spread beside it.",
}
#: Where the findings are measured, from the source tree a run is made with (an installed copy has no docs).
FINDINGS_PAGE = Path(__file__).resolve().parents[2] / "docs" / "studies" / "findings.md"


def _finding_rows(findings, rel) -> list[dict]:
    """The findings as the template shows them; one not reproduced here that the model is known not to reproduce
    with its sentence and a link to docs/studies/findings.md (text only where the docs are not beside the package)."""
    link = rel(FINDINGS_PAGE) if FINDINGS_PAGE.exists() else None
    shown = []
    for f in findings:
        note = None if f.reproduced else NOT_REPRODUCED.get((f.key, f.scope)) or NOT_REPRODUCED.get((f.key, None))
        shown.append({**vars(f), "reproduced": f.reproduced, "note": note, "link": link})
    return shown


def _preset_runs(items, names) -> list[str]:
    """'puncture-high-2d: peak stress 18.6 MPa, stiffness 9.5 kN/m' of each run of the paper's per-bond presets."""
    lines = []
    for item, name in zip(items, names):
        values = {k: v.get("value") for k, v in item.run.record.get("material", {}).items() if isinstance(v, dict)}
        if item.run.material not in PRESETS or is_measured(values):
            continue
        fit, s, of = item.run.profile["fit"], item.summary, item.summary.get("units", {})
        stress = units.quantity(s.get("peak_stress"), SUMMARY_UNITS["peak_stress"])
        lines.append(f"{name}: peak stress {stress}, {fit['name']} "
                     f"{units.quantity(s.get(fit['name']), of.get(fit['name'], fit['unit']))}")
    return lines


def _comparison_rows(comparisons, items, names) -> list[dict]:
    """The measured-curve comparison as people read it: each run by its case name (as the tables), each value in
    the unit that suits its size (comparison.json keeps the model units and the run folder)."""
    name_of = {str(i.run.folder): n for i, n in zip(items, names)}
    shown = []
    for c in comparisons:
        peak, at = c["units"]["peak"], c["units"]["position"]
        shown.append({"run": name_of.get(c["run"], c["run"]),
                      **{k: units.quantity(c[k], peak) for k in ("measured_peak", "simulated_peak", "peak_difference")},
                      **{k: units.quantity(c[k], at)
                         for k in ("measured_position", "simulated_position", "position_difference")},
                      "peak_ratio": units.number(c["peak_ratio"], 3)})
    return shown


def render_html(items, names, shared, out: Path, comparisons, measured, units_of, ensemble=None,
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
            "rows": rows(item.run.profile, item.summary),
            "runner": item.run.summary, "warnings": item.warnings, "figures": figs(item.figures),
            "expected_error": expected_error_lines(item.run.summary.get("expected_error")),
            "errors": errors_beside_values(item.run.summary.get("expected_error")),
            "sample": record.get("sample", {}), "title": record.get("title", name),
            "material_rows": [(k, v.get("value"), v.get("unit"), v.get("description", ""))
                              for k, v in material.items() if isinstance(v, dict)],
            "parameter_rows": [(k, v.get("value"), v.get("unit"))
                               for k, v in record.get("parameters", {}).items() if isinstance(v, dict)],
            "files": [f for f in ("parameters.json", "timeseries.csv", "timeseries.units.csv", "results.json",
                                  "results.partial.json", "breaks.txt", "in.lammps",
                                  "log.lammps") if (item.run.folder / f).exists()],
        })
    files = [f for f in ("results.csv", "results.json", "results.partial.json", "runs.json", "ensemble.csv",
                         "findings.json", "comparison.json") if (out / f).exists()]
    return _env().get_template("report.html.j2").render(
        runs=runs, shared=figs(shared), table=property_table(runs, units_of),
        comparisons=_comparison_rows(comparisons, items, names), measured=measured, files=files,
        version=__version__, ensemble=_ensemble_rows(ensemble), findings=_finding_rows(findings, rel),
        presets=_preset_runs(items, names))
