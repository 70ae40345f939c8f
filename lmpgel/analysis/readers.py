"""Reading run folders: the time series (pandas), bond breaks, the sample and the particle dumps (MDAnalysis).

A run folder (see :mod:`lmpgel.runner`) holds ``parameters.json``,
``timeseries.csv`` (or only ``series.txt`` while a run is going or after it
was killed), ``breaks.txt`` (written when a run finishes), ``sample.data``
and ``dumps/particles.<step>.lammpstrj``. Every reader names the file it
could not use; a partial run (stopped or killed) is read up to its last
complete record.

>>> run = RunFolder("runs/puncture-high-2d-1234abcd")      # doctest: +SKIP
>>> run.series[["displacement", "force"]].tail()          # doctest: +SKIP
>>> u = run.universe()                                    # doctest: +SKIP
>>> u.trajectory.ts.data["c_nbond"]                       # extra dump columns are kept
"""

from __future__ import annotations

import json
import re
import warnings
from functools import cached_property
from pathlib import Path

import numpy as np
import pandas as pd

from ..scenes.profile import COMMON_COLUMNS as COLUMN_UNITS

#: What each energy column is (docs/reports.md, "Energy budget"). ``strain_energy`` is the sample's
#: elastic energy, bonds plus particle contacts; runs made before the contact energies were
#: measured have ``strain_energy`` = bonds only and a ``contact_work`` balance column instead.
ENERGY_COLUMNS = {
    "strain_energy": "elastic energy of the sample: bond_energy + contact_energy",
    "bond_energy": "elastic energy of the intact bonds (ebond)",
    "contact_energy": "elastic energy of the particle-particle contact overlaps",
    "wall_energy": "elastic energy of the particle-wall overlaps (substrate, punch)",
    "kinetic_energy": "translational + rotational kinetic energy of the integrated particles",
    "dissipated_dashpots": "dissipated by the bond dashpots (eq 3), cumulative",
    "dissipated_contacts": "dissipated by particle contacts (damping, sliding, energy of opened contacts), cumulative",
    "dissipated_walls": "dissipated by wall contacts (the same), cumulative",
    "released_broken": "elastic energy of bonds when they broke, cumulative",
    "dissipated_drag": "taken out by the post-peak drag (lowest_mode_damping > 0 only), cumulative",
    "arm_work": "work the contact laws do on the particles beyond their own balance (torque arms), cumulative",
    "contact_onset": "elastic energy contacts hold when they start (a bond broken under compression), cumulative",
    "work": "work of the punch or clamps, summed from the power every step",
}
REQUIRED = ("step", "displacement", "force", "stress", "strain_energy", "bonds_intact",
            "broken_tension", "broken_shear")
#: Break modes in ``breaks.txt`` (docs/plugin.md, fix GEL_BONDS local array).
MODES = {1: "tension", 2: "shear"}


class RunReadError(RuntimeError):
    """A run folder, or one of its files, cannot be read; the message names the file."""


def read_timeseries(folder: str | Path) -> tuple[pd.DataFrame, dict]:
    """The complete rows of a run's time series and how they were read (``table.attrs["units"]``: their units).

    ``timeseries.csv`` is used when present (the runner writes it atomically);
    otherwise, or when it holds fewer rows, ``series.txt`` (space separated,
    as LAMMPS prints it), whose half-written last line, if any, is left out.

    Returns
    -------
    (DataFrame, info)
        ``info`` has ``file`` (the one used), ``rows`` and ``truncated``
        (a trailing incomplete line was dropped).

    Raises
    ------
    RunReadError
        if neither file exists, or the file has no header, no complete row or
        lacks a required column.
    """
    folder = Path(folder)
    csv, txt = folder / "timeseries.csv", folder / "series.txt"
    candidates = []
    for path, sep in ((csv, ","), (txt, r"\s+")):
        if path.exists():
            candidates.append(_read_table(path, sep))
    if not candidates:
        raise RunReadError(f"{folder}: no time series (neither {csv.name} nor {txt.name} exists); "
                           f"is this an lmpgel run folder that has started?")
    table, info = max(candidates, key=lambda c: len(c[0]))
    missing = [c for c in REQUIRED if c not in table.columns]
    if missing:
        raise RunReadError(f"{info['file']}: missing column(s) {', '.join(missing)} "
                           f"(found {', '.join(table.columns)})")
    if table.empty:
        raise RunReadError(f"{info['file']}: no complete row (the run stopped before its first output)")
    units = column_units(folder)
    table.attrs["units"] = {c: units.get(c, "") for c in table.columns}
    return table, info


def column_units(folder: str | Path) -> dict:
    """Units of a run's time-series columns: its scene's profile in ``parameters.json`` (a folder made
    before profiles were written: the registered scene's; no folder: :data:`COLUMN_UNITS`)."""
    path = Path(folder) / "parameters.json"
    if not path.exists():
        return dict(COLUMN_UNITS)
    return RunFolder(folder).profile["columns"]


def _read_table(path: Path, sep: str) -> tuple[pd.DataFrame, dict]:
    lines = path.read_text().splitlines()
    if not lines or not lines[0].strip():
        raise RunReadError(f"{path}: empty file, no header line")
    header = lines[0].replace(",", " ").split()
    rows, truncated = [], False
    for k, line in enumerate(lines[1:]):
        words = line.replace(",", " ").split()
        try:
            values = [float(w) for w in words]
        except ValueError:
            values = None
        if values is None or len(values) != len(header):
            if k == len(lines) - 2:      # the last line: a record being written when the run stopped
                truncated = True
                break
            raise RunReadError(f"{path}: line {k + 2} is malformed ({len(words)} fields, {len(header)} expected)")
        rows.append(values)
    table = pd.DataFrame(rows, columns=header)
    for column in ("step", "bonds_intact", "broken_tension", "broken_shear"):
        if column in table:
            table[column] = table[column].astype(np.int64)
    return table, {"file": str(path), "rows": len(table), "truncated": truncated}


def read_breaks(folder: str | Path) -> pd.DataFrame | None:
    """Bond-break events of ``breaks.txt`` (step, id_i, id_j, mode, x, y, z), sorted by step.

    Returns ``None`` when the file does not exist (the runner writes it when a
    run finishes: a killed run has none). ``mode`` is ``"tension"`` or ``"shear"``.
    """
    path = Path(folder) / "breaks.txt"
    if not path.exists():
        return None
    lines = path.read_text().splitlines()
    try:
        start = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ENTRIES")) + 1
    except StopIteration:
        raise RunReadError(f"{path}: no 'ITEM: ENTRIES' line (not a LAMMPS local dump)") from None
    rows = []
    for k, line in enumerate(lines[start:], start + 1):
        words = line.split()
        if len(words) < 8:
            raise RunReadError(f"{path}: line {k} has {len(words)} fields, 8 expected (truncated file?)")
        rows.append([int(float(w)) for w in words[1:5]] + [float(w) for w in words[5:8]])
    frame = pd.DataFrame(rows, columns=["step", "id_i", "id_j", "mode", "x", "y", "z"])
    frame["mode"] = frame["mode"].map(MODES).fillna("unknown")
    return frame.sort_values("step", kind="stable").reset_index(drop=True)


def read_data_file(path: str | Path) -> dict:
    """Atoms (id, radius, x, y, z) and bonds (id_i, id_j) of an lmpgel ``sample.data`` (bpm/sphere)."""
    path = Path(path)
    if not path.exists():
        raise RunReadError(f"{path}: the sample data file does not exist")
    lines = path.read_text().splitlines()
    sections, current = {"Atoms": [], "Bonds": []}, None
    for line in lines[1:]:
        words = line.split("#")[0].split()
        if not words:
            continue
        if words[0] in ("Atoms", "Bonds", "Velocities", "Masses") and len(words) == 1:
            current = words[0]
            continue
        if current in sections and words[0][0].isdigit():
            sections[current].append(words)
        elif current is not None and not words[0][0].isdigit() and not words[0][0] == "-":
            current = None
    if not sections["Atoms"]:
        raise RunReadError(f"{path}: no Atoms section")
    atoms = np.array([[float(w) for w in row[:8]] for row in sections["Atoms"]])
    order = np.argsort(atoms[:, 0])
    atoms = atoms[order]
    bonds = np.array([[int(row[2]), int(row[3])] for row in sections["Bonds"]], dtype=np.int64).reshape(-1, 2)
    # bpm/sphere: id molecule type diameter density x y z
    return {"ids": atoms[:, 0].astype(np.int64), "radius": atoms[:, 3] / 2, "positions": atoms[:, 5:8],
            "bonds": np.sort(bonds, axis=1)}


_STEP = re.compile(r"\.(\d+)\.lammpstrj$")


def dump_files(folder: str | Path) -> list[Path]:
    """The particle dumps of a run, in step order."""
    files = [p for p in (Path(folder) / "dumps").glob("*.lammpstrj") if _STEP.search(p.name)]
    return sorted(files, key=lambda p: int(_STEP.search(p.name).group(1)))


def read_dump(path: str | Path) -> dict:
    """One particle dump (a single frame): step, box lower corner and its per-atom columns, sorted by id.

    Raises :class:`RunReadError` for a truncated or malformed file.
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    try:
        step = int(lines[lines.index("ITEM: TIMESTEP") + 1])
        n = int(lines[lines.index("ITEM: NUMBER OF ATOMS") + 1])
        k_box = next(k for k, line in enumerate(lines) if line.startswith("ITEM: BOX BOUNDS"))
        lo = np.array([float(lines[k_box + d].split()[0]) for d in (1, 2, 3)])
        k_atoms = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    except (ValueError, IndexError, StopIteration):
        raise RunReadError(f"{path}: not a complete LAMMPS dump (header)") from None
    names = lines[k_atoms].split()[2:]
    body = [line.split() for line in lines[k_atoms + 1:k_atoms + 1 + n]]
    if len(body) != n or any(len(row) != len(names) for row in body):
        raise RunReadError(f"{path}: truncated dump ({len(body)} of {n} atom lines)")
    values = np.array(body, dtype=float)
    values = values[np.argsort(values[:, names.index("id")])]
    columns = {name: values[:, k] for k, name in enumerate(names)}
    columns["id"] = columns["id"].astype(np.int64)
    return {"step": step, "origin": lo, "columns": columns}


class RunFolder:
    """A run folder, read lazily. Every property names the file it failed on.

    Parameters
    ----------
    folder
        The run folder (made by :func:`lmpgel.run` / ``lmpgel run``).
    """

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise RunReadError(f"{self.folder}: no such run folder")
        if not (self.folder / "parameters.json").exists():
            raise RunReadError(f"{self.folder / 'parameters.json'}: missing; {self.folder} is not an lmpgel run "
                               f"folder")

    def __repr__(self):
        return f"RunFolder({str(self.folder)!r})"

    @cached_property
    def record(self) -> dict:
        """``parameters.json``."""
        path = self.folder / "parameters.json"
        try:
            return json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise RunReadError(f"{path}: not valid JSON ({exc})") from None

    def parameter(self, name: str, default=None):
        """The resolved value of a scene parameter (``dim``, ``resolution``, ``punch_width`` ...)."""
        entry = self.record.get("parameters", {}).get(name)
        if isinstance(entry, dict) and "value" in entry:
            return entry["value"]
        return self.record.get("spec", {}).get("params", {}).get(name, default)

    @property
    def scene(self) -> str:
        return self.record["scene"]

    @cached_property
    def profile(self) -> dict:
        """How the run's scene is analysed and drawn (``parameters.json``, ``profile``;
        :class:`lmpgel.scenes.profile.Profile` as a mapping)."""
        if "profile" in self.record:
            return self.record["profile"]
        from ..scenes import scene_class  # noqa: PLC0415   (a run folder made before profiles were written)
        return scene_class(self.scene).profile(self.dim).as_dict()

    @cached_property
    def geometry(self) -> dict:
        """The scene's resolved geometry (``parameters.json``, ``geometry``: punch, clamps, platens ...)."""
        if "geometry" in self.record:
            return self.record["geometry"]
        from ..runner import scene_from_spec  # noqa: PLC0415   (a run folder made before geometries were written)
        return scene_from_spec(self.record["spec"]).geometry()

    @property
    def material(self) -> str:
        return self.record.get("spec", {}).get("material", {}).get("name", "?")

    @property
    def dim(self) -> int:
        return int(self.parameter("dim", 2))

    @property
    def label(self) -> str:
        """A short label for legends: ``high``, ``low`` (with the folder name if needed)."""
        return self.material

    @cached_property
    def _series(self):
        return read_timeseries(self.folder)

    @property
    def series(self) -> pd.DataFrame:
        """The complete rows of the time series (units: :data:`COLUMN_UNITS`)."""
        return self._series[0]

    @property
    def series_info(self) -> dict:
        return self._series[1]

    @cached_property
    def summary(self) -> dict:
        """The runner's ``results.json`` (empty for a run that has not finished)."""
        path = self.folder / "results.json"
        if not path.exists():
            return {}
        try:
            return json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise RunReadError(f"{path}: not valid JSON ({exc})") from None

    @property
    def finished(self) -> bool:
        return bool(self.summary.get("reason"))

    @property
    def stop_reason(self) -> str:
        return self.summary.get("reason") or "partial (no results.json: the run was stopped or is running)"

    @cached_property
    def breaks(self) -> pd.DataFrame | None:
        """Bond breaks (``breaks.txt``) or ``None`` if the run did not write them."""
        return read_breaks(self.folder)

    @cached_property
    def sample(self) -> dict:
        """Atoms and the initial bonds of ``sample.data``."""
        return read_data_file(self.folder / "sample.data")

    @property
    def dumps(self) -> list[Path]:
        return dump_files(self.folder)

    def frame(self, index: int) -> dict:
        """Dump ``index`` (Python indexing over :attr:`dumps`) as a dict (step, origin, columns)."""
        files = self.dumps
        if not files:
            raise RunReadError(f"{self.folder / 'dumps'}: no particle dumps")
        return read_dump(files[index])

    def frames(self) -> list[dict]:
        """Every complete dump, in step order (a truncated last dump of a killed run is left out)."""
        frames, files = [], self.dumps
        for k, path in enumerate(files):
            try:
                frames.append(read_dump(path))
            except RunReadError:
                if k == len(files) - 1:
                    break
                raise
        return frames

    def universe(self):
        """An MDAnalysis Universe over ``sample.data`` (topology, bonds) and the dumps (trajectory).

        ``u.atoms.radii`` are the particle radii [mm] and ``u.atoms.masses``
        the masses [kg] LAMMPS integrated (with the run's ``mass_scale``;
        divide by ``record["timestep"]["mass_scale"]`` for the gel's own; 2D
        discs stand for the sample ``thickness``). Extra per-atom dump columns
        (``radius``, ``c_nbond``, ``v_ux`` ...) are kept in
        ``u.trajectory.ts.data``. Note that MDAnalysis shifts dump
        coordinates so that the box starts at the origin; :meth:`frame`
        keeps LAMMPS's own coordinates.
        """
        import MDAnalysis as mda  # noqa: PLC0415
        files = [str(p) for p in self.dumps]
        if not files:
            raise RunReadError(f"{self.folder / 'dumps'}: no particle dumps")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            # sample.data is atom_style bpm/sphere: id molecule type diameter density x y z
            u = mda.Universe(str(self.folder / "sample.data"), files if len(files) > 1 else files[0],
                             format="LAMMPSDUMP", atom_style="id resid type diameter density x y z",
                             additional_columns=True, lammps_coordinate_convention="unscaled")
        radii = self.sample["radius"]
        u.add_TopologyAttr("radii", radii)
        masses = self.masses()
        if hasattr(u.atoms, "masses"):
            u.atoms.masses = masses
        else:
            u.add_TopologyAttr("masses", masses)
        return u

    def masses(self) -> np.ndarray:
        """Mass [kg] of every particle (id order) as LAMMPS integrated it: gel density x area x thickness
        (2D discs) or x volume (3D spheres), times the run's mass scale."""
        r = self.sample["radius"]
        density = self.record["material"]["density"]["value"]
        scale = self.record["timestep"]["mass_scale"]
        if self.dim == 2:
            return density * float(self.parameter("thickness", 1.0)) * np.pi * r**2 * scale
        return density * 4.0 / 3.0 * np.pi * r**3 * scale

    # -- derived quantities ---------------------------------------------------
    def displacement_at_step(self, step: int) -> float:
        """The loading displacement [mm] at ``step`` (linear in time: constant speed)."""
        table = self.series
        return float(np.interp(step, [0, *table["step"]], [0.0, *table["displacement"]]))

    def broken_by(self, step: int) -> np.ndarray:
        """Initial bonds (rows of ``sample['bonds']``) broken at or before ``step``; needs ``breaks.txt``."""
        bonds = self.sample["bonds"]
        broken = np.zeros(len(bonds), dtype=bool)
        if self.breaks is None or bonds.size == 0:
            return broken
        done = self.breaks[self.breaks["step"] <= step]
        key = bonds[:, 0] * (bonds.max() + 1) + bonds[:, 1]
        gone = np.minimum(done["id_i"], done["id_j"]) * (bonds.max() + 1) + np.maximum(done["id_i"], done["id_j"])
        return np.isin(key, gone.to_numpy())
