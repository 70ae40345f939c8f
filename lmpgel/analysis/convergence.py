"""Speed against error: runs of one case at different numerical settings, each against the costliest.

A scene's numerical knob is its step budget: with automatic density scaling
the mass scale follows it (docs/scenes.md, "Time step and the dashpot
remedy"), so a smaller budget is faster and less quasi-static.
:func:`speed_against_error` takes the run folders of one case (same scene,
gel and sample) and gives, per run, its cost (steps, wall time) and its
relative error in each fracture property and in the whole load curve up to
the fracture point, against the run with the most steps.

>>> from lmpgel.analysis import speed_against_error
>>> table = speed_against_error(["runs/b150k", "runs/b600k"])       # doctest: +SKIP
>>> table[["step_budget", "wall_time", "error_peak_force", "curve_error"]]   # doctest: +SKIP
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .curves import FractureAnalysis, fracture_key
from .readers import RunFolder


def quantities(profile: dict) -> tuple[str, ...]:
    """The fracture properties compared (keys of :meth:`FractureAnalysis.summary`): the peak force, where
    the fracture point is, the profile's fit and the strain energy at fracture."""
    return ("peak_force", fracture_key(profile), profile["fit"]["name"], "strain_energy_at_fracture")
#: Scene parameters that are numerics, free to differ between the runs of one case; every other
#: scene parameter and every material parameter must be equal.
NUMERICS = ("step_budget", "mass_scale", "timestep", "safety", "output_interval", "dump_interval",
            "restart_interval", "quasi_static_limit")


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


def speed_against_error(folders, reference: str | Path | None = None) -> pd.DataFrame:
    """One row per run: cost, fracture properties, and their relative errors against ``reference``.

    Parameters
    ----------
    folders
        Finished run folders of one case (same scene, material and sample parameters).
    reference
        The run to compare with (default: the one with the most steps).

    Returns
    -------
    DataFrame
        ``run``, ``reference`` (bool), ``step_budget``, ``mass_scale``, ``timestep`` [s], ``steps``,
        ``wall_time`` [s], ``kinetic_over_strain`` (before the peak), then per quantity of
        :func:`quantities` (of the runs' profile) its value and ``error_<quantity>`` = (value - reference) / reference,
        and ``curve_error`` (:func:`curve_error`). Rows ordered by steps.
    """
    runs = [RunFolder(f) for f in folders]
    if len(runs) < 2:
        raise ValueError(f"speed against error needs two runs or more, got {len(runs)}")
    for run in runs:
        if not run.finished:
            raise ValueError(f"{run.folder}: not finished ({run.stop_reason})")
    _check_one_case(runs)
    analyses = [FractureAnalysis(run).run() for run in runs]
    steps = [run.summary["steps"] for run in runs]
    ref = (int(np.argmax(steps)) if reference is None
           else [run.folder.resolve() for run in runs].index(Path(reference).resolve()))
    compared = quantities(runs[0].profile)
    ref_summary, ref_curve = analyses[ref].summary(), analyses[ref].results.curve
    stop = analyses[ref].results.fracture.position
    rows = []
    for run, analysis in zip(runs, analyses):
        summary, done = analysis.summary(), run.summary
        row = {"run": run.folder.name, "reference": analysis is analyses[ref],
               "step_budget": run.parameter("step_budget"), "mass_scale": done["mass_scale"],
               "timestep": done["timestep"], "steps": done["steps"], "wall_time": done["wall_time"],
               "kinetic_over_strain": done["quasi_static"]["max_kinetic_over_strain_energy_before_peak"]}
        for name in compared:
            value, exact = summary[name], ref_summary[name]
            row[name] = value
            row[f"error_{name}"] = (value - exact) / exact if value is not None and exact else None
        row["curve_error"] = curve_error(analysis.results.curve, ref_curve, stop)
        rows.append(row)
    return pd.DataFrame(rows).sort_values("steps", ignore_index=True)


def _check_one_case(runs) -> None:
    def case(run):        # resolved values (an auto resolution equals its value given)
        record = run.record
        params = {k: v["value"] for k, v in record["parameters"].items() if k not in NUMERICS}
        gel = {f"material {k}": v["value"] for k, v in record["material"].items() if isinstance(v, dict)}
        return {"scene": record["scene"], **gel, **params}
    first = case(runs[0])
    for run in runs[1:]:
        other = case(run)
        for key in sorted(set(first) | set(other)):
            if first.get(key) != other.get(key):
                raise ValueError(f"{run.folder} is not the case of {runs[0].folder}: {key} = {other.get(key)!r} "
                                 f"vs {first.get(key)!r} (only {', '.join(NUMERICS)} may differ)")
