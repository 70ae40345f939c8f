"""Speed against error: runs of one case at different numerical settings, each against the costliest.

A scene has two numerical knobs. The step budget: with automatic density
scaling the mass scale follows it (docs/scenes.md, "Time step and the
dashpot remedy"), so a smaller budget is faster and less quasi-static. The
resolution, for a gel that is the same gel at every resolution (by measured
properties, docs/gels.md): fewer particles are faster, and the packing
changes with it. :func:`speed_against_error` takes the run folders of one
case (same scene, gel and sample but for the knob) and gives, per run, its
cost (steps, wall time, particle-steps per second) and its relative error in
each fracture property and in the whole load curve up to the fracture
point, against the costliest run (most particle-steps). :func:`knob_summary`
takes such tables of several seeds and sets each error beside the
seed-to-seed spread (docs/studies/fidelity.md).

>>> from lmpgel.analysis import speed_against_error
>>> table = speed_against_error(["runs/b150k", "runs/b600k"])       # doctest: +SKIP
>>> table[["step_budget", "wall_time", "error_peak_force", "curve_error"]]   # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .curves import FractureAnalysis, fracture_key
from .extensometer import poisson_ratio
from ..fidelity import ABSOLUTE, POST_PEAK
from ..case import with_defaults
from ..runfolder import RunFolder


def quantities(profile: dict) -> tuple[str, ...]:
    """The fracture properties compared (keys of :meth:`FractureAnalysis.summary`, and results.json's Poisson
    ratio): the peak force, where the fracture point is, the profile's fit and the strain energy at fracture, the
    loader's work to a stated depth where the profile has it, the Poisson ratio where it has an extensometer; then
    the numbers after the peak (:data:`lmpgel.fidelity.POST_PEAK`)."""
    work = (profile["work_to_depth"]["name"],) if profile.get("work_to_depth") else ()
    work += ("poisson_ratio",) if profile.get("extensometer") else ()
    return ("peak_force", fracture_key(profile), profile["fit"]["name"], "strain_energy_at_fracture", *work,
            *POST_PEAK)


def error_of(name: str, value, exact) -> float | None:
    """A quantity's error against the reference: :func:`relative_error`, or the difference for a quantity of
    :data:`lmpgel.fidelity.ABSOLUTE` (a Poisson ratio)."""
    if name not in ABSOLUTE:
        return relative_error(value, exact)
    return None if value is None or exact is None else value - exact


def relative_error(value, exact) -> float | None:
    """(value - exact) / exact; 0 where both are 0 (no bond broke in shear in either run), ``None`` where
    there is no value or only the reference is 0."""
    if value is None or exact is None:
        return None
    if exact == 0:
        return 0.0 if value == 0 else None
    return (value - exact) / exact
#: Scene parameters that are numerics, free to differ between the runs of one case; every other
#: scene parameter and every material parameter must be equal (but for the knob studied).
NUMERICS = ("fidelity", "step_budget", "mass_scale", "timestep", "safety", "output_interval", "dump_interval",
            "restart_interval", "quasi_static_limit")
#: The knobs :func:`speed_against_error` studies.
KNOBS = ("step_budget", "resolution")


def curve_error(curve: pd.DataFrame, reference: pd.DataFrame, stop: float) -> float:
    """RMS difference of a force-displacement curve from the reference, over the reference's peak force.

    The curve is interpolated linearly onto the reference's rows from 0 to
    ``stop`` [mm] (the reference's fracture point), and no further than the
    curve's own last row.
    """
    end = min(stop, float(curve["displacement"].iloc[-1]))
    rows = reference[reference["displacement"] <= end]
    if rows.empty:
        raise ValueError(f"no common displacement range up to {stop:g} mm")
    force = np.interp(rows["displacement"], curve["displacement"], curve["force"])
    return float(np.sqrt(np.mean((force - rows["force"]) ** 2)) / reference["force"].max())


def speed_against_error(folders, reference: str | Path | None = None, knob: str = "step_budget") -> pd.DataFrame:
    """One row per run: cost, fracture properties, and their relative errors against ``reference``.

    Parameters
    ----------
    folders
        Finished run folders of one case (same scene, material and sample parameters, but for ``knob``).
    reference
        The run to compare with (default: the costliest, the one with the most particle-steps).
    knob
        The parameter the runs may differ in besides the numerics (:data:`KNOBS`).

    Returns
    -------
    DataFrame
        ``run``, ``reference`` (bool), ``seed``, ``resolution`` [mm], ``step_budget``, ``particles``,
        ``mass_scale``, ``timestep`` [s], ``steps``, ``wall_time`` [s], ``particle_steps_per_second``,
        ``kinetic_over_strain`` (before the peak), then per quantity of :func:`quantities` (of the runs'
        profile) its value and ``error_<quantity>`` = (value - reference) / reference, and ``curve_error``
        (:func:`curve_error`). Rows ordered by particle-steps.
    """
    if knob not in KNOBS:
        raise ValueError(f"knob = {knob!r}: choose one of {', '.join(KNOBS)}")
    runs = [RunFolder(f) for f in folders]
    if len(runs) < 2:
        raise ValueError(f"speed against error needs two runs or more, got {len(runs)}")
    for run in runs:
        if not run.finished:
            raise ValueError(f"{run.folder}: not finished ({run.stop_reason})")
    _check_one_case(runs, knob)
    analyses = [FractureAnalysis(run).run() for run in runs]
    cost = [run.summary["particles"] * run.summary["steps"] for run in runs]
    ref = (int(np.argmax(cost)) if reference is None
           else [run.folder.resolve() for run in runs].index(Path(reference).resolve()))
    compared = quantities(runs[0].profile)
    summaries = [_compared(analysis) for analysis in analyses]
    ref_summary, ref_curve = summaries[ref], analyses[ref].results.curve
    stop = analyses[ref].results.fracture.position
    rows = []
    for run, analysis, summary in zip(runs, analyses, summaries):
        done = run.summary
        row = {"run": run.folder.name, "reference": analysis is analyses[ref], "seed": run.parameter("seed"),
               "resolution": run.parameter("resolution"), "step_budget": run.parameter("step_budget"),
               "particles": done["particles"], "mass_scale": done["mass_scale"], "timestep": done["timestep"],
               "steps": done["steps"], "wall_time": done["wall_time"],
               "particle_steps_per_second": done["particles"] * done["steps"] / done["wall_time"],
               "kinetic_over_strain": done["quasi_static"]["max_kinetic_over_strain_energy_before_peak"]}
        for name in compared:
            value, exact = summary[name], ref_summary[name]
            row[name] = value
            row[f"error_{name}"] = error_of(name, value, exact)
        row["curve_error"] = curve_error(analysis.results.curve, ref_curve, stop)
        rows.append(row)
    table = pd.DataFrame(rows)
    return table.iloc[np.argsort(table["particles"] * table["steps"], kind="stable")].reset_index(drop=True)


def _compared(analysis: FractureAnalysis) -> dict:
    """A run's fracture properties, and its extensometer's Poisson ratio where the profile has one (results.json's,
    :func:`lmpgel.analysis.properties.properties`)."""
    summary = analysis.summary()
    if analysis.profile.get("extensometer"):
        summary["poisson_ratio"] = poisson_ratio(analysis.run_folder.folder)
    return summary


def knob_summary(table: pd.DataFrame, knob: str) -> pd.DataFrame:
    """Tables of :func:`speed_against_error` of several seeds (concatenated) -> one row per value of ``knob``.

    Per value: ``runs``, ``seeds``; the means of ``particles``, ``steps``, ``wall_time`` [s] and
    ``particle_steps_per_second``; the largest ``kinetic_over_strain``; ``wall_time_ratio`` (against the
    reference value's); and per quantity ``<quantity>`` (the mean over the seeds), ``error_<quantity>``
    (that mean against the mean at the reference value: the knob's systematic error), ``worst_<quantity>``
    (the largest |error| of one seed's run against the same seed's reference: what one run may be off) and
    ``spread_<quantity>`` (sd over the seeds / mean: the packing's scatter, NaN for one seed). The
    reference value is the one of the rows marked ``reference``. A quantity of :data:`lmpgel.fidelity.ABSOLUTE`
    has differences for errors and the sd itself for its spread.
    """
    compared = [c.removeprefix("error_") for c in table.columns if c.startswith("error_")]
    reference_value = table.loc[table["reference"], knob].iloc[0]
    rows = []
    for value, runs in table.groupby(knob, sort=True):
        row = {knob: value, "runs": len(runs), "seeds": " ".join(str(s) for s in sorted(runs["seed"])),
               "reference": value == reference_value, "particles": runs["particles"].mean(),
               "steps": runs["steps"].mean(), "wall_time": runs["wall_time"].mean(),
               "particle_steps_per_second": runs["particle_steps_per_second"].mean(),
               "kinetic_over_strain": runs["kinetic_over_strain"].max()}
        for name in compared:
            values = runs[name].astype(float)
            row[name] = values.mean()
            row[f"worst_{name}"] = runs[f"error_{name}"].astype(float).abs().max()
            scale = 1.0 if name in ABSOLUTE else abs(values.mean())
            row[f"spread_{name}"] = values.std(ddof=1) / scale if len(values) > 1 else np.nan
        rows.append(row)
    out = pd.DataFrame(rows)
    ref = out[out["reference"]].iloc[0]
    out["wall_time_ratio"] = out["wall_time"] / ref["wall_time"]
    for name in compared:
        out[f"error_{name}"] = out[name] - ref[name] if name in ABSOLUTE else (out[name] - ref[name]) / ref[name]
    return out


def _check_one_case(runs, knob: str = "step_budget") -> None:
    free = NUMERICS + (knob,)
    def case(run):        # resolved values (an auto resolution equals its value given) ...
        record = run.record
        given = record["spec"]["params"]
        # ... but where the resolution is the knob, an auto value that follows it (a clamp length of two
        # particles) is the same case: compared as given
        # (a scene parameter added after the run was made ran at its default: the rule of keeping a run)
        values = with_defaults(record["scene"], {k: v["value"] for k, v in record["parameters"].items()})
        params = {k: ("auto" if knob == "resolution" and given.get(k) is None else v)
                  for k, v in values.items() if k not in free}
        gel = {f"material {k}": v["value"] for k, v in record["material"].items() if isinstance(v, dict)}
        return {"scene": record["scene"], **gel, **params}
    first = case(runs[0])
    for run in runs[1:]:
        other = case(run)
        for key in sorted(set(first) | set(other)):
            if first.get(key) != other.get(key):
                raise ValueError(f"{run.folder} is not the case of {runs[0].folder}: {key} = {other.get(key)!r} "
                                 f"vs {first.get(key)!r} (only {', '.join(free)} may differ)")
