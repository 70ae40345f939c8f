"""The report's figures (matplotlib, headless Agg), each saved as PNG and SVG.

- :func:`morphology` -- Fig 2: the sample before and after fracture;
- :func:`initial_state` -- Fig 3: the initial state (particles, bonds, the loaders);
- :func:`load_curves` -- a figure of the scene's profile: e.g. Fig 4 (puncture: stress and strain
  energy against displacement) or Fig 5 (tension: stress-strain with the modulus fit), several runs;
- :func:`broken_bonds` -- broken bonds by mode;
- :func:`energy_budget` -- where the work of the punch/clamps went;
- :func:`speed_error` -- the error of cheaper runs against their cost (workflows/speed_accuracy.py);
- :func:`pareto` -- error against wall time, one curve per knob (workflows/fidelity_study.py);
- :func:`sweep` -- fracture properties against one parameter's value, per gel (workflows/sweep.py).

Every function takes analyses that have been run and returns the figure;
:func:`save` writes ``<name>.png`` and ``<name>.svg``, with every axis in a
model unit (``stress [kPa]``, ``force [mN]``, ``energy [uJ]``) shown in the
unit that suits its range (:func:`human_axes`: MPa, N, J; the report's
tables and the command line's lines use the same rule, :mod:`lmpgel.units`). What a scene's curves
are (x quantity, fit, points, captions) is its profile, read from the run
folder (:attr:`lmpgel.analysis.RunFolder.profile`).
"""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import units  # noqa: E402
from ..analysis.curves import SUMMARY_UNITS, fracture_key  # noqa: E402
from ..analysis.ensemble import NEAR_ZERO  # noqa: E402
from ..fidelity import ABSOLUTE  # noqa: E402

#: Colours by material (the paper's two gels), then a cycle for others.
COLOURS = {"high": "#c92a2a", "low": "#1971c2"}
CYCLE = ["#2b8a3e", "#e67700", "#862e9c", "#495057", "#0c8599"]


def colour(label: str, k: int) -> str:
    return COLOURS.get(label, CYCLE[k % len(CYCLE)])


def labels(analyses) -> list[str]:
    """Legend labels: the material; runs that share one (an ensemble of seeds) get one entry, "high (5 runs)"."""
    names = [a.run_folder.material for a in analyses]
    out, seen = [], set()
    for name in names:
        if names.count(name) == 1:
            out.append(name)
        elif name in seen:
            out.append(f"_{name}")          # matplotlib leaves labels starting with "_" out of the legend
        else:
            seen.add(name)
            out.append(f"{name} ({names.count(name)} runs)")
    return out


def _alone(analyses) -> list[bool]:
    """Whether each run is the only one of its material (else its arrows carry no text, to stay legible)."""
    names = [a.run_folder.material for a in analyses]
    return [names.count(n) == 1 for n in names]


#: An axis label that ends in its unit: "normal stress [kPa]".
_LABEL_UNIT = re.compile(r"^(?P<text>.*)\[(?P<unit>[^\[\]]+)\]\s*$")


def human_axes(fig) -> None:
    """Every linear axis whose label ends in a unit of a family (force, stress, energy, stiffness) shown in the unit
    that suits its largest value (:func:`lmpgel.units.scale`): the ticks say 18.6 where the data are 18,600 kPa,
    the label says MPa, and no offset or 1e6 multiplier is left; the data stay in model units."""
    for ax in fig.axes:
        for axis, limits, label in ((ax.xaxis, ax.get_xlim, ax.set_xlabel), (ax.yaxis, ax.get_ylim, ax.set_ylabel)):
            match = _LABEL_UNIT.match(axis.get_label_text())
            if not match or axis.get_scale() != "linear":
                continue
            largest = max(abs(v) for v in limits())
            shown, f = units.scale(largest, match["unit"])
            if (shown, f) == (match["unit"], 1.0):          # mm, strain, or a value that suits its model unit
                continue
            tiny = 1e-9 * largest                           # a tick at 0 computed as 3e-14
            axis.set_major_formatter(matplotlib.ticker.FuncFormatter(
                lambda v, _, f=f, tiny=tiny: units.number(0.0 if abs(v) < tiny else v * f)))
            label(f"{match['text']}[{shown}]")


def save(fig, folder: Path, name: str) -> list[Path]:
    human_axes(fig)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "svg"):
        path = folder / f"{name}.{ext}"
        fig.savefig(path, dpi=130 if ext == "png" else None, bbox_inches="tight")
        paths.append(path)
    plt.close(fig)
    return paths


def _style(ax):
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.spines[["top", "right"]].set_visible(False)


def morphology(morph, fracture, label: str = ""):
    """Fig 2: the dump just before the fracture point and the last dump (after fracture), damage coloured."""
    frames = morph.results.frames
    if not frames:
        raise ValueError(f"{morph.run_folder.folder}: no dumps to draw")
    peak_step = int(fracture.results.curve["step"].iloc[fracture.results.fracture.index])
    before = [f for f in frames if f["step"] <= peak_step and f["step"] > 0] or frames[:1]
    chosen = [before[-1], frames[-1]]
    fig, axes = plt.subplots(1, 2, figsize=(10, 5.6), constrained_layout=True)
    names = ["before fracture", "after fracture" if fracture.results.fracture.fractured else "last frame"]
    for ax, f, name in zip(axes, chosen, names):
        broken = "" if f["broken"] is None else f", {f['broken']} bonds broken"
        discs = morph.plot(ax, f, title=f"{name}: u = {f['displacement']:.3g} mm{broken}")
    bar = fig.colorbar(discs, ax=axes, shrink=0.8, label="damage: broken fraction of a particle's bonds")
    bar.ax.tick_params(labelsize=8)
    run = morph.run_folder
    fig.suptitle(f"{run.scene} test, {label or run.material} cross-link: morphology "
                 f"({run.profile['morphology_caption']})", fontsize=11)
    return fig


def initial_state(morph, label: str = ""):
    """Fig 3: the initial state: particles (white), bonds (pink lines), punch and substrate or clamps."""
    frame = morph.results.frames[0]
    fig, ax = plt.subplots(figsize=(5.5, 6.2), constrained_layout=True)
    morph.plot(ax, frame, damage=False, cmap="Greys",
               title=f"initial state: {int(frame['shown'].sum())} particles, {len(frame['bonds'])} bonds")
    run = morph.run_folder
    fig.suptitle(f"{run.scene} test, {label or run.material} ({run.profile['initial_caption']})", fontsize=11)
    return fig


def _experiment(ax, experiment, x_kind, y_kind):
    if experiment is None or experiment.x_kind != x_kind or experiment.y_kind != y_kind:
        return
    ax.plot(experiment.x, experiment.y, color="k", lw=1.2, ls=":", marker=".", ms=3,
            label=f"measured: {experiment.name}")


def load_curves(analyses, figure: dict, experiment=None):
    """One figure of the runs' profile (``figure``: :class:`lmpgel.scenes.profile.Figure` as a mapping): a
    panel per quantity against the profile's x, arrows at the profile's points, and the initial fit
    (thick pale line) on the panel of the fit's quantity."""
    profile = analyses[0].profile
    panels = figure["panels"]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.6 * len(panels) if len(panels) > 1 else 6.5, 4.5),
                             constrained_layout=True, squeeze=False)
    fit = profile["fit"]
    for ax, quantity, letter in zip(axes[0], panels, "abcdef"):
        for k, (fa, name, alone) in enumerate(zip(analyses, labels(analyses), _alone(analyses))):
            c = colour(fa.run_folder.material, k)
            fa.plot(ax, quantity, label=name, color=c, notes=alone)
            if quantity == fit["y"] and fit["x"] == profile["x"]:
                line = fa.results.fit
                xs = np.linspace(line.x_range[0], line.x_range[1], 20)
                ax.plot(xs, line(xs), color=c, lw=3, alpha=0.25,
                        label=f"{name}: {fit['name']} {units.quantity(line.slope, fit['unit'])} (fit {fit['x']} "
                              f"{line.x_range[0]:.2g}-{line.x_range[1]:.2g})")
        _experiment(ax, experiment, profile["x"], quantity)
        if len(panels) > 1:
            ax.set_title(f"({letter}) {quantity.replace('_', ' ')}-{profile['x']} curves", fontsize=10)
        _style(ax)
        ax.legend(fontsize=7.5, frameon=False)
    (fig.suptitle if len(panels) > 1 else axes[0][0].set_title)(figure["title"], fontsize=10)
    return fig


def broken_bonds(analyses):
    """Broken bonds by mode (tension solid, shear dashed) against displacement, several runs."""
    fig, ax = plt.subplots(figsize=(6, 4.2), constrained_layout=True)
    for k, (bb, name) in enumerate(zip(analyses, labels(analyses))):
        bb.plot(ax, label=name, color=colour(bb.run_folder.material, k))
    scene = analyses[0].run_folder.scene
    ax.set_title(f"{scene}: broken bonds by mode", fontsize=10)
    _style(ax)
    ax.legend(fontsize=8, frameon=False)
    return fig


def energy_budget(budget, label: str = ""):
    """Stacked energy terms against the work of the punch/clamps, and the closure error."""
    fig, ax = plt.subplots(figsize=(6.5, 4.4), constrained_layout=True)
    budget.plot(ax)
    run = budget.run_folder
    ax.set_title(f"{run.scene}, {label or run.material}: energy budget "
                 f"(closure error {100 * budget.results.closure_error:.2g} % of the work)", fontsize=10)
    _style(ax)
    ax.legend(fontsize=7.5, frameon=False, loc="upper left")
    return fig


def _knob_label(knob: str, value) -> str:
    return f" {int(value):,}" if knob == "step_budget" else f" {value:g} mm"


def speed_error(summary, scene: str, knob: str = "step_budget"):
    """Relative error of each fracture property against wall time (log-log), one point per value of the knob.

    ``summary`` is :func:`lmpgel.analysis.knob_summary`'s (every ``error_<property>`` column is drawn:
    the seed mean against the reference's); the reference (error 0) is the dotted vertical line.
    """
    fig, ax = plt.subplots(figsize=(6.5, 4.4), constrained_layout=True)
    others = summary[~summary["reference"]]
    errors = [c.removeprefix("error_") for c in summary.columns if c.startswith("error_")]
    for k, name in enumerate(errors):
        error = others[f"error_{name}"].abs().astype(float)
        ax.plot(others["wall_time"], error.where(error > 0), "o-", color=CYCLE[k % len(CYCLE)], lw=1.2,
                label="load curve (RMS / peak)" if name == "curve_error" else
                name.replace("_", " ") + (" (difference)" if name in ABSOLUTE else ""))
    for _, row in others.iterrows():
        ax.text(row["wall_time"], 0.02, _knob_label(knob, row[knob]), transform=ax.get_xaxis_transform(),
                fontsize=7, rotation=90, va="bottom", ha="center", color="#495057")
    ax.axvline(summary.loc[summary["reference"], "wall_time"].iloc[0], ls=":", color="#495057",
               label="reference run")
    ax.set(xscale="log", yscale="log", xlabel="wall time [s]", ylabel="|relative error| against the reference")
    ax.set_title(f"{scene}: speed against error (labels: {knob.replace('_', ' ')})", fontsize=10)
    _style(ax)
    ax.legend(fontsize=7.5, frameon=False)
    return fig


def pareto(curves: dict, properties: tuple, title: str):
    """Error against wall time, one curve per knob, one panel per property (log-log): the fidelity study.

    ``curves`` maps a label to ``(knob, summary)`` (:func:`lmpgel.analysis.knob_summary`); each panel
    draws |error of the seed mean| (solid) and the seed spread (dotted, same colour) of ``properties``
    (``(column, label)``) against the mean wall time, each point labelled with its knob value.
    """
    fig, axes = plt.subplots(1, len(properties), figsize=(4.6 * len(properties) + 2.2, 4.2), constrained_layout=True,
                             squeeze=False)
    for ax, (name, label) in zip(axes[0], properties):
        measured = False
        for k, (curve, (knob, summary)) in enumerate(curves.items()):
            rows, c = summary[~summary["reference"]], CYCLE[k % len(CYCLE)]
            error = rows[f"error_{name}"].abs().astype(float)
            ax.plot(rows["wall_time"], error.where(error > 0), "o-", color=c, lw=1.2, label=curve)
            spread = summary[f"spread_{name}"].astype(float)
            if spread.notna().any():
                ax.plot(summary["wall_time"], spread, ":", color=c, lw=1.0, label=f"{curve}: seed spread")
            measured |= bool((error > 0).any() or (spread > 0).any())
            for _, row in rows[rows[f"error_{name}"].astype(float).notna()].iterrows():     # a point per value measured
                ax.annotate(_knob_label(knob, row[knob]), (row["wall_time"], max(abs(row[f"error_{name}"]), 1e-6)),
                            fontsize=6.5, color=c, xytext=(2, 2), textcoords="offset points")
        ax.set(xscale="log", xlabel="wall time per run [s]", ylabel=f"|relative error| of the {label}")
        if not measured:        # no run of these curves has this property (no fracture point in the stroke)
            ax.text(0.5, 0.5, f"no run here has a {label}", transform=ax.transAxes, ha="center", fontsize=8)
            ax.yaxis.set_major_locator(matplotlib.ticker.NullLocator())
            _style(ax)
            continue
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):       # labels at 1, 2, 5 x 10^k, none overlapping; a range within
            lo, hi = sorted(axis.get_view_interval())           # a factor 3 gets four plain ones instead
            short = hi < 3 * lo
            axis.set_major_locator(matplotlib.ticker.MaxNLocator(4) if short else
                                   matplotlib.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
            axis.set_major_formatter(matplotlib.ticker.ScalarFormatter() if short else
                                     matplotlib.ticker.LogFormatterSciNotation(labelOnlyBase=False))
            axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        _style(ax)
    # beside the panels: with several curves a legend inside covers some of them
    axes[0][-1].legend(*axes[0][0].get_legend_handles_labels(), fontsize=7, frameon=False, loc="upper left",
                       bbox_to_anchor=(1.02, 1.0))
    fig.suptitle(title, fontsize=10)
    return fig


def sweep_panels(profile: dict) -> tuple:
    """(column, axis label, scale to the label's unit) of the first two sweep panels: the peak force and
    where the fracture point is (the runs' profile)."""
    where = fracture_key(profile)
    return (("peak_force", "peak force [N]", units.factor(SUMMARY_UNITS["peak_force"], "N")),
            (where, "fracture strain [-]" if where == "fracture_strain" else "fracture distance [mm]", 1.0))


def sweep(properties, profile: dict):
    """Fracture properties (mean and sd over the seeds) against the swept value, one line per gel.

    ``properties`` is :func:`lmpgel.analysis.sweep_tables`'s first table, ``profile`` the runs'
    (:attr:`lmpgel.analysis.RunFolder.profile`); the values sit evenly along x in the order swept
    (they may be words, e.g. a criterion).
    """
    values = list(dict.fromkeys(properties["value"]))
    scene = properties["scene"].iloc[0]
    panels = (*sweep_panels(profile), ("strain_energy_remaining", "strain energy left after fracture [-]", 1.0),
              ("initial_fractures", "runs with an initial fracture [-]", 1.0))
    fig, axes = plt.subplots(2, 2, figsize=(8.5, 6.2), constrained_layout=True, sharex=True)
    for k, (gel, rows) in enumerate(properties.groupby("material", sort=False)):
        x = [values.index(v) for v in rows["value"]]
        for ax, (name, label, scale) in zip(axes.flat, panels):
            if name == "initial_fractures":
                mean, sd = rows[name] / rows["runs"], None
            else:
                mean, sd = rows.get(f"{name}_mean"), rows.get(f"{name}_sd")
                if mean is None:
                    continue
            ax.errorbar(x, mean * scale, yerr=None if sd is None else sd * scale, fmt="o-", capsize=3, lw=1.2,
                        color=colour(gel, k), label=gel)
            ax.set_ylabel(label, fontsize=9)
    axes.flat[2].axhline(NEAR_ZERO, ls=":", color="#495057", label=f"'near zero' ({NEAR_ZERO:g})")
    parameter = properties["parameter"].iloc[0]
    for ax in axes.flat:
        ax.set_xticks(range(len(values)), [str(v) for v in values])
        _style(ax)
    for ax in axes[1]:
        ax.set_xlabel(parameter)
    axes.flat[2].legend(fontsize=7.5, frameon=False)
    runs = int(properties["runs"].max())
    fig.suptitle(f"{scene}: sweep of {parameter} (mean and sd over {runs} run{'s' * (runs > 1)} per point)",
                 fontsize=10)
    return fig
