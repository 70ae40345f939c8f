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
strain as a fraction): length m, cm, mm, um (µm); force mN, N, kN, MN;
stress Pa, kPa, MPa, GPa, N/mm^2; strain -, % . Unit symbols are
case-sensitive, as in SI (``mN`` is a millinewton, ``MN`` a meganewton).

What a spreadsheet writes is read too: a UTF-8 byte-order mark, ``;`` or
tab as the separator (found from the header line) and then a decimal comma
(``0,5``). Refused, with the file and the column named: a missing or
non-numeric value (``NaN`` included), fewer than two rows, an unknown name
or unit. The comparison is the peak value and its position, measured minus
simulated; a report refuses a curve that matches none of its runs (a
displacement curve needs a run whose load curve is against displacement,
e.g. puncture; a strain curve one against strain: tension, compression).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

KINDS = {"displacement": "length", "distance": "length", "strain": "strain", "force": "force", "load": "force",
         "stress": "stress"}
CANONICAL = {"distance": "displacement", "load": "force"}
#: unit symbol (case-sensitive) -> factor to lmpgel's unit of the kind
FACTORS = {
    "length": {"mm": 1.0, "m": 1e3, "cm": 10.0, "um": 1e-3, "µm": 1e-3, "μm": 1e-3},
    "force": {"mN": 1.0, "N": 1e3, "kN": 1e6, "MN": 1e9},
    "stress": {"kPa": 1.0, "Pa": 1e-3, "MPa": 1e3, "GPa": 1e6, "N/mm^2": 1e3, "N/mm2": 1e3, "N/m^2": 1e-3},
    "strain": {"-": 1.0, "": 1.0, "1": 1.0, "%": 0.01, "mm/mm": 1.0},
}
BASE = {"length": "mm", "force": "mN", "stress": "kPa", "strain": "-"}
_HEADER = re.compile(r"^\s*([A-Za-z_ ]+?)\s*(?:[\[(]\s*([^\])]*)\s*[\])])?\s*$")
_DECIMAL_COMMA = re.compile(r"^\s*[-+]?\d*,\d+(?:[eE][-+]?\d+)?\s*$")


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
    match = _HEADER.match(str(text))
    if not match:
        raise ExperimentError(f"{path}: column {text!r}: expected 'name [unit]'")
    name = match.group(1).strip().lower().replace(" ", "_")
    unit = (match.group(2) or "").strip()
    if name not in KINDS:
        raise ExperimentError(f"{path}: column {text!r}: name must be one of {', '.join(KINDS)}")
    kind = KINDS[name]
    factors = FACTORS[kind]
    if unit not in factors:
        near = [u for u in factors if u.lower() == unit.lower()]
        hint = f" (unit symbols are case-sensitive: did you mean {' or '.join(near)}?)" if near else ""
        raise ExperimentError(f"{path}: column {text!r}: unit {unit or '(none)'!r} is not a {kind} unit "
                              f"({', '.join(u for u in factors if u)}){hint}")
    return CANONICAL.get(name, name), kind, factors[unit], unit


def _header_line(path: Path, text: str) -> str:
    for line in text.splitlines():
        if line.strip() and not line.lstrip().startswith("#"):
            return line
    raise ExperimentError(f"{path}: no header line (only comments or empty)")


def read_experiment(path: str | Path) -> Experiment:
    """Read a measured curve (see the module docstring) with pandas."""
    import pandas as pd  # noqa: PLC0415
    path = Path(path)
    if not path.is_file():
        raise ExperimentError(f"{path}: no such file" if not path.exists() else f"{path}: not a file")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ExperimentError(f"{path}: not a UTF-8 text file ({exc.reason} at byte {exc.start})") from None
    header = _header_line(path, text)
    sep = ";" if ";" in header else "\t" if "\t" in header else ","
    names = header.split(sep)
    if len([n for n in names if n.strip()]) < 2:
        raise ExperimentError(f"{path}: header {header!r} must name two columns (separated by , ; or a tab)")
    body = [line.split(sep) for line in text.splitlines()[text.splitlines().index(header) + 1:]
            if line.strip() and not line.lstrip().startswith("#")]
    decimal = "," if sep != "," and any(_DECIMAL_COMMA.match(w) for row in body for w in row[:2]) else "."
    try:
        table = pd.read_csv(path, sep=sep, decimal=decimal, encoding="utf-8-sig", comment="#", skipinitialspace=True,
                            skip_blank_lines=True, dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, ValueError) as exc:
        raise ExperimentError(f"{path}: cannot be read as a table ({str(exc).strip()})") from None
    table.columns = [str(c).strip() for c in table.columns]
    (xn, xk, xf, xu), (yn, yk, yf, yu) = _column(path, table.columns[0]), _column(path, table.columns[1])
    if xk not in ("length", "strain") or yk not in ("force", "stress"):
        raise ExperimentError(f"{path}: first column must be displacement or strain, second force or stress "
                              f"(found {table.columns[0]!r}, {table.columns[1]!r})")
    if len(table) < 2:
        raise ExperimentError(f"{path}: needs a header line and at least two rows")
    values = []
    for k, column in enumerate(table.columns[:2]):
        raw = table[column].str.strip()
        if decimal == ",":
            raw = raw.str.replace(",", ".", regex=False)
        numbers = pd.to_numeric(raw, errors="coerce")
        bad = numbers.isna() | ~np.isfinite(numbers.fillna(0.0))
        if bad.any():
            row = int(np.flatnonzero(bad.to_numpy())[0])
            raise ExperimentError(f"{path}: column {column!r}: value {table[column].iloc[row]!r} in data row "
                                  f"{row + 1} is not a finite number ({int(bad.sum())} such row(s); remove them)")
        values.append(numbers.to_numpy(dtype=float))
    return Experiment(path.stem, path, xn, yn, values[0] * xf, values[1] * yf, (xu, yu))
