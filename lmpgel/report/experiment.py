"""A measured curve (CSV with named columns and units) to overlay on the simulated ones and compare.

The CSV has a header line naming two columns, each with its unit in
brackets or parentheses; lines starting with ``#`` are comments::

    # gelatin 10 %, flat punch 10 mm, 1 mm/s
    displacement [mm], force [N]
    0.0, 0.0
    0.5, 0.21
    ...

The first column is ``displacement`` (length) or ``strain``; the second
``force`` or ``stress``. Units are converted to lmpgel's (mm, mN, kPa;
strain as a fraction): length m, cm, mm, um; force N, mN, kN; stress Pa,
kPa, MPa, N/mm^2; strain -, % . The comparison is the peak value and its
position, measured minus simulated.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

KINDS = {"displacement": "length", "distance": "length", "strain": "strain", "force": "force", "load": "force",
         "stress": "stress"}
CANONICAL = {"distance": "displacement", "load": "force"}
FACTORS = {
    "length": {"mm": 1.0, "m": 1e3, "cm": 10.0, "um": 1e-3, "µm": 1e-3},
    "force": {"mn": 1.0, "n": 1e3, "kn": 1e6},
    "stress": {"kpa": 1.0, "pa": 1e-3, "mpa": 1e3, "n/mm^2": 1e3, "n/mm2": 1e3, "n/m^2": 1e-3},
    "strain": {"-": 1.0, "": 1.0, "1": 1.0, "%": 0.01, "mm/mm": 1.0},
}
BASE = {"length": "mm", "force": "mN", "stress": "kPa", "strain": "-"}
_HEADER = re.compile(r"^\s*([A-Za-z_ ]+?)\s*(?:[\[(]\s*([^\])]*)\s*[\])])?\s*$")


class ExperimentError(ValueError):
    """The measured-curve CSV cannot be used; the message names the file and the problem."""


@dataclass
class Experiment:
    """A measured curve in lmpgel units: ``x_kind`` displacement|strain, ``y_kind`` force|stress."""

    name: str
    path: Path
    x_kind: str
    y_kind: str
    x: np.ndarray
    y: np.ndarray
    units: tuple[str, str]

    @property
    def peak(self) -> tuple[float, float]:
        k = int(np.argmax(self.y))
        return float(self.x[k]), float(self.y[k])

    def compare(self, analysis) -> dict | None:
        """Peak value and position of this curve against a :class:`~lmpgel.analysis.FractureAnalysis`.

        ``None`` if the kinds do not match the run (a strain curve against a puncture run ...).
        """
        r = analysis.results
        x_name = "strain" if self.x_kind == "strain" else "displacement"
        if x_name not in r.curve:
            return None
        k = r.fracture.index
        sim_x, sim_y = float(r.curve[x_name].iloc[k]), float(r.curve[self.y_kind].iloc[k])
        exp_x, exp_y = self.peak
        return {"run": str(analysis.run_folder.folder), "quantity": self.y_kind, "position": x_name,
                "measured_peak": exp_y, "simulated_peak": sim_y, "peak_difference": exp_y - sim_y,
                "peak_ratio": exp_y / sim_y if sim_y else None,
                "measured_position": exp_x, "simulated_position": sim_x, "position_difference": exp_x - sim_x,
                "units": {"peak": BASE["force" if self.y_kind == "force" else "stress"],
                          "position": BASE["strain" if x_name == "strain" else "length"]}}


def _column(path: Path, text: str) -> tuple[str, str, float, str]:
    match = _HEADER.match(text)
    if not match:
        raise ExperimentError(f"{path}: column {text!r}: expected 'name [unit]'")
    name = match.group(1).strip().lower().replace(" ", "_")
    unit = (match.group(2) or "").strip()
    if name not in KINDS:
        raise ExperimentError(f"{path}: column {text!r}: name must be one of {', '.join(KINDS)}")
    kind = KINDS[name]
    factors = FACTORS[kind]
    if unit.lower() not in factors:
        raise ExperimentError(f"{path}: column {text!r}: unit {unit or '(none)'!r} is not a {kind} unit "
                              f"({', '.join(u for u in factors if u)})")
    return CANONICAL.get(name, name), kind, factors[unit.lower()], unit


def read_experiment(path: str | Path) -> Experiment:
    """Read a measured curve (see the module docstring)."""
    path = Path(path)
    if not path.exists():
        raise ExperimentError(f"{path}: no such file")
    lines = [line for line in path.read_text().splitlines() if line.strip() and not line.lstrip().startswith("#")]
    if len(lines) < 3:
        raise ExperimentError(f"{path}: needs a header line and at least two rows")
    header = [h for h in re.split(r"[,;\t]", lines[0])]
    if len(header) < 2:
        raise ExperimentError(f"{path}: header {lines[0]!r} must name two columns")
    (xn, xk, xf, xu), (yn, yk, yf, yu) = _column(path, header[0]), _column(path, header[1])
    if xk not in ("length", "strain") or yk not in ("force", "stress"):
        raise ExperimentError(f"{path}: first column must be displacement or strain, second force or stress")
    rows = []
    for k, line in enumerate(lines[1:], 2):
        words = re.split(r"[,;\t]", line)
        try:
            rows.append((float(words[0]), float(words[1])))
        except (ValueError, IndexError):
            raise ExperimentError(f"{path}: data line {k} {line!r} is not two numbers") from None
    data = np.array(rows)
    return Experiment(path.stem, path, xn, yn, data[:, 0] * xf, data[:, 1] * yf, (xu, yu))
