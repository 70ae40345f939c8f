"""Small LAMMPS scripts and runners shared by the engine tests.

The engine tests drive `bond_style gel` directly (no scenes): a sample is
written as a data file, one of the scripts below is run through the wheel's
``lmp`` command (serial, or under ``mpiexec -n N``) or in-process, and the
final state is read back from a sorted ``write_dump``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from lmpgel.lammps import mpiexec
from lammps_io import DUMP_COLUMNS  # tests/lammps_io.py

BIN = Path(sys.executable).parent
LMP = BIN / "lmp"

#: Dump columns read back by :func:`read_state` (the comparison dumps' columns).
STATE_COLUMNS = " ".join(DUMP_COLUMNS)


def header(data: Path, dim: int, cutoff: float = 3.0, density: float = 1.0) -> str:
    """Units, box, atom style and data file of an engine test (bonds off in newton).

    In 2D the discs get mass ``density`` x pi r^2; in 3D the data file's density stands."""
    lines = [
        "units           lj",
        f"dimension       {dim}",
        f"boundary        s s {'p' if dim == 2 else 's'}",
        "atom_style      bpm/sphere",
        "newton          on off",
        "special_bonds   lj 0 1 1 coul 1 1 1",
        f"comm_modify     vel yes cutoff {cutoff}",
        f"read_data       {data}",
    ]
    if dim == 2:
        lines.append(f"set             group all density/disc {density!r}")
    return "\n".join(lines) + "\n"


def gel(coeffs: str, criterion: str = "total") -> str:
    return f"bond_style      gel criterion {criterion}\nbond_coeff      1 {coeffs}\n"


def integrate(dim: int, dt: float, group: str = "all") -> str:
    disc = " disc" if dim == 2 else ""
    return f"fix             integrate {group} nve/sphere{disc}\ntimestep        {dt}\n"


def thermo(every: int, columns: str) -> str:
    """Thermo output of whole-system totals (``norm no``: LJ units would divide by atoms)."""
    return f"thermo          {every}\nthermo_style    custom {columns}\nthermo_modify   norm no\n"


def write_state(path: Path) -> str:
    return (f"write_dump      all custom {path} {STATE_COLUMNS} "
            "modify sort id format float %.17g\n")


def run_lmp(directory: Path, script: str, nprocs: int = 1, name: str = "in.test") -> str:
    """Run ``script`` with the wheel's ``lmp`` (under ``mpiexec -n nprocs`` if > 1); return the log."""
    directory.mkdir(parents=True, exist_ok=True)
    (directory / name).write_text(script)
    command, environment = mpiexec([str(LMP), "-in", name, "-log", "log.lammps", "-nocite"], nprocs)
    done = subprocess.run(command, cwd=directory, env=environment, capture_output=True, text=True, timeout=600)
    log = (directory / "log.lammps").read_text() if (directory / "log.lammps").exists() else ""
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed ({done.returncode}):\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    return log


def read_state(path: Path) -> dict[str, np.ndarray]:
    """Columns of a ``write_dump`` made by :func:`write_state`, sorted by atom ID."""
    names = STATE_COLUMNS.split()
    table = np.loadtxt(path, skiprows=9, ndmin=2)
    return {name: table[:, k] for k, name in enumerate(names)}


def thermo_table(log: str, name: str) -> np.ndarray:
    """Every value of thermo column ``name`` in a LAMMPS log, over all runs that print it
    (rows between "Step" and "Loop time")."""
    columns, values = None, []
    for line in log.splitlines():
        words = line.split()
        if words and words[0] == "Step":
            columns = words
        elif line.startswith("Loop time"):
            columns = None
        elif columns and len(words) == len(columns) and name in columns:
            values.append(float(words[columns.index(name)]))
    if not values:
        raise ValueError(f"no thermo column {name!r} in log")
    return np.array(values)


def thermo_last(log: str, name: str) -> float:
    """Last value of thermo column ``name`` in a LAMMPS log."""
    return float(thermo_table(log, name)[-1])
