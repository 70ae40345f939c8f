"""A virtual extensometer: the material's modulus and Poisson ratio from a tensile run's particle dumps.

The clamp strain of the tensile scene (clamp separation / gauge length)
includes what the rigid clamps do to the ends of the sample (they hold its
lateral contraction); a laboratory measures the modulus with an
extensometer in the middle of the gauge instead. This module does the same:
in every dump it fits the affine displacement field u = G X + c (least
squares) to the particles whose initial positions lie in the middle third
of the gauge and the middle 80 % of the width (and depth), and reads the
axial strain G_yy and the lateral strains G_xx (and G_zz). Over the dumps in
the linear range it regresses the engineering stress (the run's series, at
the dump's step) on G_yy: the slope is the Young's modulus, and the
regression of the lateral on the axial strain gives the Poisson ratio.
Both are taken from increments, so the constant Kelvin-Voigt stress
(eta E d(eps)/dt) and a start-up offset drop out.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .readers import dump_files, read_dump, read_timeseries


def strains(folder: str | Path) -> "list[dict]":
    """Per dump: step, axial strain G_yy and mean lateral strain of the middle of the gauge."""
    import json  # noqa: PLC0415
    folder = Path(folder)
    record = json.loads((folder / "parameters.json").read_text())
    params = {k: v["value"] for k, v in record["parameters"].items()}
    clamp, height, width = params["clamp_length"], params["height"], params["width"]
    dim = params["dim"]
    depth = params.get("depth") or width
    rows = []
    mask = None
    for path in dump_files(folder):
        dump = read_dump(path)
        frame = dump["columns"]
        u = np.column_stack([frame["v_ux"], frame["v_uy"], frame["v_uz"]])
        x0 = np.column_stack([frame["x"], frame["y"], frame["z"]]) - u
        if mask is None:
            gauge = height - 2 * clamp
            mask = (np.abs(x0[:, 1] - height / 2) < gauge / 6) & (np.abs(x0[:, 0] - width / 2) < 0.4 * width)
            if dim == 3:
                mask &= np.abs(x0[:, 2] - depth / 2) < 0.4 * depth
        ncol = 2 if dim == 2 else 3
        design = np.column_stack([x0[mask, :ncol], np.ones(mask.sum())])
        gradient, *_ = np.linalg.lstsq(design, u[mask, :ncol], rcond=None)
        lateral = gradient[0, 0] if dim == 2 else 0.5 * (gradient[0, 0] + gradient[2, 2])
        rows.append({"step": dump["step"],
                     "axial": float(gradient[1, 1]), "lateral": float(lateral), "particles": int(mask.sum())})
    return rows


#: Default linear range: from 10 % to 40 % of the clamp strain at the peak stress (measured on the 2D
#: hexagonal lattice at 2 mm, bond break strain 0.25: below 2 % the start-up of clamps that start at full
#: speed still shows, secant moduli of 3-12 % strain agree within 2 %).
LINEAR_RANGE = (0.1, 0.4)


def moduli(folder: str | Path, strain_range=None) -> dict:
    """Young's modulus [kPa] and Poisson ratio from the dumps up to the peak stress whose axial strain is in
    ``strain_range``.

    ``strain_range`` defaults to :data:`LINEAR_RANGE` times the clamp strain at the peak stress. Also
    the clamp modulus (stress over clamp strain over the same dumps) for comparison. Dumps after the peak
    are never read: once the sample has broken, its pieces unload and the middle of the gauge passes back
    through the range (a 1.5 mm pull of a nu 0.45 gel read nu 0.57 from them).
    """
    series, _ = read_timeseries(folder)
    at_peak = int(series["stress"].to_numpy().argmax())
    if strain_range is None:
        peak = float(series["strain"].iloc[at_peak])
        strain_range = (LINEAR_RANGE[0] * peak, LINEAR_RANGE[1] * peak)
    steps = set(series["step"].astype(int)[:at_peak + 1])
    rows = [r for r in strains(folder) if strain_range[0] <= r["axial"] <= strain_range[1] and r["step"] in steps]
    if len(rows) < 2:
        raise ValueError(f"{folder}: fewer than two dumps with axial strain in {strain_range} "
                         f"(use a smaller dump_interval)")
    by_step = series.set_index("step")
    stress = np.array([by_step.loc[r["step"], "stress"] for r in rows])
    clamp = np.array([by_step.loc[r["step"], "strain"] for r in rows])
    axial = np.array([r["axial"] for r in rows])
    lateral = np.array([r["lateral"] for r in rows])
    return {"youngs_modulus": float(np.polyfit(axial, stress, 1)[0]),
            "poisson_ratio": float(-np.polyfit(axial, lateral, 1)[0]),
            "clamp_modulus": float(np.polyfit(clamp, stress, 1)[0]),
            "dumps": len(rows), "particles": rows[0]["particles"]}


def poisson_ratio(folder: str | Path) -> float | None:
    """The tensile run's Poisson ratio for ``results.json``: the lateral contraction of the middle of the gauge over
    its axial strain (:func:`moduli`, the dumps in :data:`LINEAR_RANGE` of the peak strain); ``None`` where fewer than
    two dumps lie in that range (a ``dump_interval`` too long for the run)."""
    try:
        return moduli(folder)["poisson_ratio"]
    except ValueError:
        return None
