"""Build a report from run folders: figures, ``results.json`` per run, ``results.csv`` and ``report.html``.

Layout of the output folder (``out``; default: the run folder for one run,
``report/`` for several)::

    report.html            self-contained page (relative links to the files below only)
    results.csv            one row per run: the fracture properties
    results.json           one run: its flat mapping; several runs: a list of them
    ensemble.csv           several runs: per scene, gel and sample kind, mean / sd / min / max over the seeds
    findings.json          the paper's findings checked on the runs of the presets (where they apply)
    figures/<name>.png     every figure, also as .svg

Each finished run folder's ``results.json`` (the runner's summary) is
updated in place, atomically, with the flat keys of
:func:`lmpgel.analysis.curves.summary_units` and ``units``; the runner's own keys
are kept. A run that has not finished (killed, or still running) has no
``results.json``, and a report never makes one there (it would read as
"finished" to ``lmpgel resume``): its flat properties go to
``results.partial.json`` instead.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from ..analysis import (BrokenBonds, EnergyBudget, FractureAnalysis, Morphology, RunFolder, ensemble_table,
                        paper_findings)
from ..analysis.curves import summary_units
from ..files import atomic_write
from . import figures
from .experiment import Experiment, ExperimentError, read_experiment


def _atomic_write(path: Path, text: str) -> None:
    atomic_write(path, text, fsync=False)


def _json(data) -> str:
    def default(value):
        try:
            return float(value)
        except (TypeError, ValueError):
            return str(value)
    return json.dumps(data, indent=2, default=default) + "\n"


@dataclass
class RunReport:
    """The analyses of one run and its flat fracture properties."""

    run: RunFolder
    fracture: FractureAnalysis
    bonds: BrokenBonds
    budget: EnergyBudget
    morphology: Morphology | None
    summary: dict
    figures: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)


def analyse(folder) -> RunReport:
    """Run every analysis of one run folder."""
    run = folder if isinstance(folder, RunFolder) else RunFolder(folder)
    fa = FractureAnalysis(run).run()
    bb = BrokenBonds(run).run()
    notes = []
    try:
        eb = EnergyBudget(run).run()
    except KeyError as exc:
        eb, notes = None, notes + [str(exc)]
    morph = None
    if run.dumps:
        morph = Morphology(run).run()
        if not morph.results.frames:
            morph = None
    else:
        notes.append(f"{run.folder / 'dumps'}: no particle dumps: no morphology figures")
    if run.breaks is None:
        notes.append("no breaks.txt (the run did not finish): morphology figures draw every initial bond; "
                     "damage colours still show the breaks")
    if not run.finished:
        notes.append(f"partial run: no results.json; reported up to its last complete record "
                     f"(u = {fa.results.curve['displacement'].iloc[-1]:.4g} mm, {run.series_info['file']})")
    fp = fa.results.fracture
    if fp.unloaded:
        notes.append(f"the load fell by {100 * fp.drop:.0f} % after its peak, but only {fp.breaks} bond(s) had "
                     f"broken by then: the sample slid, tipped over or buckled away (no fracture; see the "
                     f"morphology; frictionless walls, wall_friction = 0, let a sample slip out from under the punch).")
    return RunReport(run, fa, bb, eb, morph, _flat(fa, eb), warnings=notes)


def _flat(fa: FractureAnalysis, eb: EnergyBudget | None) -> dict:
    summary = fa.summary()
    summary["energy_closure_error"] = eb.results.closure_error if eb is not None else None
    summary["energy_closure_at_fracture"] = eb.results.closure_at_fracture if eb is not None else None
    units = summary_units(fa.profile)
    summary["units"] = {k: units.get(k, "-") for k in summary}
    return summary


def _results_name(folder: Path) -> str:
    """``results.json``, except in an lmpgel run folder that has not finished: ``results.partial.json``."""
    folder = Path(folder)
    if (folder / "parameters.json").exists() and not RunFolder(folder).finished:
        return "results.partial.json"
    return "results.json"


def write_results(item: RunReport) -> Path:
    """Merge the flat fracture properties into the run folder's ``results.json`` (atomically).

    A run that has not finished gets ``results.partial.json`` instead: only the
    runner writes ``results.json``, the mark of a finished run.
    """
    name = _results_name(item.run.folder)
    path = item.run.folder / name
    current = {}
    if name == "results.json" and path.exists():
        try:
            current = json.loads(path.read_text())
        except json.JSONDecodeError:
            current = {}
    current.update(item.summary)
    _atomic_write(path, _json(current))
    return path


def merge_fracture_properties(folder) -> Path:
    """The flat fracture properties of a run (no figures) merged into its ``results.json``."""
    run = RunFolder(folder)
    fa = FractureAnalysis(run).run()
    try:
        eb = EnergyBudget(run).run()
    except KeyError:
        eb = None
    return write_results(RunReport(run, fa, BrokenBonds(run), eb, None, _flat(fa, eb)))


def _fig(item_figs: dict, key: str, fig, folder: Path, name: str, caption: str) -> None:
    paths = figures.save(fig, folder, name)
    item_figs[key] = {"png": paths[0], "svg": paths[1], "caption": caption}


def report(folders, out=None, experiment: str | Path | Experiment | None = None,
           write_run_results: bool = True) -> Path:
    """Analyse run folders and write the report; returns the path of ``report.html``.

    Parameters
    ----------
    folders
        One or more run folders (runs of different scenes may be mixed).
    out
        Output folder (default: the run folder for one run, ``report/`` for several).
    experiment
        A measured curve CSV (:mod:`lmpgel.report.experiment`) to overlay and compare.
    write_run_results
        Also merge the flat properties into each run folder's ``results.json``.
    """
    folders = [folders] if isinstance(folders, (str, Path, RunFolder)) else list(folders)
    if not folders:
        raise ValueError("no run folders given")
    items = [analyse(f) for f in folders]
    out = Path(out) if out is not None else (items[0].run.folder if len(items) == 1 else Path("report"))
    figs = out / "figures"
    measured = read_experiment(experiment) if isinstance(experiment, (str, Path)) else experiment
    if measured is not None and not any(i.run.profile["x"] == measured.x_kind for i in items):
        curves = sorted({f"{i.run.scene} runs against {i.run.profile['x']}" for i in items})
        raise ExperimentError(f"{measured.path}: a {measured.x_kind} curve compares with runs whose load curves "
                              f"are against {measured.x_kind}, and none is one (here: {', '.join(curves)})")

    out.mkdir(parents=True, exist_ok=True)
    names = _unique_names(items)
    shared = {}
    for scene in dict.fromkeys(i.run.scene for i in items):     # each scene's figures, from its profile
        group = [i for i in items if i.run.scene == scene]
        fas = [i.fracture for i in group]
        for figure in group[0].run.profile["figures"]:
            _fig(shared, f"{scene}_{figure['name']}", figures.load_curves(fas, figure, measured), figs,
                 f"{scene}_{figure['name']}", figure["caption"])
        _fig(shared, f"bonds_{scene}", figures.broken_bonds([i.bonds for i in group]), figs, f"broken_bonds_{scene}",
             f"{scene}: cumulative broken bonds, tension (eq 4, solid) and shear (eq 5, dashed).")
    for item, name in zip(items, names):
        label, loaders = item.run.material, item.run.profile["loader_text"]
        if item.morphology is not None:
            _fig(item.figures, "morphology", figures.morphology(item.morphology, item.fracture, label), figs,
                 f"{name}_morphology",
                 f"{item.run.profile['morphology_caption']}: the sample at the last dump before the fracture point "
                 f"and at the last dump. Discs coloured by damage (fraction of a particle's initial bonds that are "
                 f"broken); pink lines: intact bonds; {loaders}.")
            _fig(item.figures, "initial", figures.initial_state(item.morphology, label), figs, f"{name}_initial",
                 f"{item.run.profile['initial_caption']}: the initial state, particles and their bonds, with the "
                 f"loaders ({loaders}).")
        if item.budget is not None:
            _fig(item.figures, "energy", figures.energy_budget(item.budget, label), figs, f"{name}_energy",
                 "Energy budget: the work of the loader (black, summed from the power every step, plus "
                 "the arm work of the contact law) against the stacked terms, each measured on its own: "
                 "elastic energy of bonds, contacts and walls, kinetic energy, dissipation by dashpots, "
                 "contacts and walls, energy released by breaking. The dashed line is the closure error "
                 "(work minus all terms; docs/reports.md).")

    comparisons = []
    if measured is not None:
        for item in items:
            found = measured.compare(item.fracture)
            if found is not None and measured.x_kind == item.run.profile["x"]:
                comparisons.append(found)

    rows = []
    for item, name in zip(items, names):
        if write_run_results:
            write_results(item)
        rows.append({"run": name, "folder": str(item.run.folder), "reason": item.run.stop_reason,
                     **{k: v for k, v in item.summary.items() if k != "units"}})
    table = pd.DataFrame(rows)
    units_row = {k: u for i in items for k, u in summary_units(i.run.profile).items()}
    units_row = {k: units_row.get(k, "") for k in table.columns}
    csv_text = table.to_csv(index=False)
    _atomic_write(out / "results.csv", csv_text)
    if len(items) == 1:
        flat = dict(items[0].summary)
    else:
        flat = [dict(i.summary, folder=str(i.run.folder)) for i in items]
    same = len(items) == 1 and out.resolve() == items[0].run.folder.resolve()
    if not (same and write_run_results):        # else the run's merged results.json is the one
        _atomic_write(out / _results_name(out), _json(flat))
    if comparisons:
        _atomic_write(out / "comparison.json", _json(comparisons))
    summaries = [i.summary for i in items]
    ensemble = ensemble_table(summaries) if len(items) > 1 else None
    if ensemble is not None:
        _atomic_write(out / "ensemble.csv", ensemble.to_csv(index=False))
    findings = paper_findings(summaries)
    if findings:
        _atomic_write(out / "findings.json", _json([dict(vars(f), reproduced=f.reproduced) for f in findings]))

    from .html import render_html  # noqa: PLC0415
    html = render_html(items, names, shared, out, comparisons, measured, units_row, ensemble, findings)
    path = out / "report.html"
    _atomic_write(path, html)
    return path


def _unique_names(items) -> list[str]:
    """``scene-material-dim``; runs that share it are told apart by their seed, else by a counter."""
    bases = [f"{i.run.scene}-{i.run.material}-{i.run.dim}d" for i in items]
    names = []
    for item, base in zip(items, bases):
        name = base if bases.count(base) == 1 else f"{base}-s{item.summary.get('seed')}"
        candidate, k = name, 2
        while candidate in names:
            candidate, k = f"{name}-{k}", k + 1
        names.append(candidate)
    return names
