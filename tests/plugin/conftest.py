"""Shared helpers of the plugin tests: one bonded pair in a real LAMMPS.

Every test builds two spheres (or discs) of radius ``radius`` whose centres
are ``separation`` apart along x, joined by one ``bond_style gel`` bond, in
LJ units with ``thermo_modify norm no`` (so every reported quantity is the
plain total). Motion is usually prescribed with ``fix move``, which sets
positions, velocities and angular velocities exactly, so that the bond
kinematics (v_n, v_s, w_rel) are known in closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

import lmpgel.lammps

# numbers of the lammps module's constants (avoid importing lammps at collection)
LMP_STYLE_GLOBAL, LMP_STYLE_LOCAL = 0, 2
LMP_TYPE_VECTOR, LMP_TYPE_ARRAY = 1, 2


def coeff_line(kn=100.0, ks=100.0, nbond=1e9, sbond=1e9, etan=0.0, etas=0.0, phi=30.0, lam=1.0):
    """``bond_coeff`` values in the pinned order (type 1)."""
    return f"1 {kn!r} {ks!r} {nbond!r} {sbond!r} {etan!r} {etas!r} {phi!r} {lam!r}"


@dataclass
class Pair:
    """A LAMMPS instance holding one bonded pair (atoms 1 and 2)."""

    lmp: object
    dt: float
    radius: float
    separation: float

    def cmd(self, *lines: str) -> None:
        for line in lines:
            self.lmp.command(line)

    def run(self, n: int) -> None:
        self.lmp.command(f"run {n}")

    @property
    def step(self) -> int:
        return int(self.lmp.get_thermo("step"))

    def gel(self, k: int) -> float:
        """Element k (1-based) of the global vector of fix GEL_BONDS."""
        return self.lmp.numpy.extract_fix("GEL_BONDS", LMP_STYLE_GLOBAL, LMP_TYPE_VECTOR, k - 1)

    def ebond(self) -> float:
        """Bond energy of the last thermo output (end of the last run)."""
        return self.lmp.get_thermo("ebond")

    def atom(self, name: str, ident: int) -> np.ndarray:
        """Per-atom vector (e.g. 'f', 'torque', 'x') of the atom with ID ident."""
        ids = self.lmp.numpy.extract_atom("id")
        nlocal = self.lmp.extract_global("nlocal")
        k = int(np.nonzero(ids[:nlocal] == ident)[0][0])
        return np.array(self.lmp.numpy.extract_atom(name)[k], dtype=float)

    def events(self) -> np.ndarray:
        """Break events: rows (step, id_i, id_j, mode, x, y, z) (serial: all of them)."""
        # the library interface gives no row count of a fix's local array;
        # serially it is the number of breaks, global vector [3] + [4]
        rows = int(self.gel(3) + self.gel(4))
        if not rows:
            return np.zeros((0, 7))
        ptr = self.lmp.extract_fix("GEL_BONDS", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)
        return np.array([[ptr[i][k] for k in range(7)] for i in range(rows)])

    def bond_local(self) -> np.ndarray:
        """Row of ``compute bond/local dist force engpot b1 b2 b3`` (empty if broken)."""
        rows = self.lmp.extract_compute("bl", LMP_STYLE_LOCAL, 3)
        if not rows:
            return np.zeros(0)
        arr = self.lmp.numpy.extract_compute("bl", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)
        return np.array(arr, dtype=float).reshape(-1, 6)[0]

    def close(self) -> None:
        self.lmp.close()


def make_pair(
    coeffs: str | None = None,
    *,
    dim: int = 3,
    radius: float = 0.5,
    separation: float = 1.0,
    dt: float = 0.01,
    criterion: str = "total",
    atom_style: str = "bpm/sphere",
    reverse_bond: bool = False,
) -> Pair:
    """Two bonded particles at (0,0,0) and (separation,0,0), at rest."""
    lmp = lmpgel.lammps.start()
    zlo, zhi = (-0.5, 0.5) if dim == 2 else (-5.0, 5.0)
    density = "density/disc" if dim == 2 else "density"
    bond = "2 1" if reverse_bond else "1 2"
    lines = [
        "units lj",
        f"dimension {dim}",
        f"boundary f f {'p' if dim == 2 else 'f'}",
        f"atom_style {atom_style}",
        "newton on off",
        "comm_modify vel yes",
        f"region box block -5 5 -5 5 {zlo} {zhi}",
        "create_box 1 box bond/types 1 extra/bond/per/atom 2 extra/special/per/atom 2",
        "create_atoms 1 single 0 0 0",
        f"create_atoms 1 single {separation!r} 0 0",
        f"set type 1 diameter {2 * radius!r}",
        f"set type 1 {density} 1.0",
        f"bond_style gel criterion {criterion}",
        f"bond_coeff {coeffs or coeff_line()}",
        f"create_bonds single/bond 1 {bond}",
        "group one id 1",
        "group two id 2",
        f"timestep {dt!r}",
        "compute bl all bond/local dist force engpot b1 b2 b3",
        "thermo_style custom step ebond",
        "thermo_modify norm no",
        "thermo 1000000",
    ]
    pair = Pair(lmp, dt, radius, separation)
    pair.cmd(*lines)
    return pair


@pytest.fixture
def pair_factory():
    """make_pair(...) that closes its LAMMPS instances at the end of the test."""
    made: list[Pair] = []

    def factory(*args, **kwargs) -> Pair:
        p = make_pair(*args, **kwargs)
        made.append(p)
        return p

    yield factory
    for p in made:
        p.close()


def spin(pair: Pair, group: str, omega: float, centre=(0.0, 0.0, 0.0), fix_id: str | None = None):
    """Prescribe rotation of ``group`` about the z axis through ``centre`` at rate omega."""
    period = 2.0 * math.pi / omega
    cx, cy, cz = (float(c) for c in centre)
    pair.cmd(f"fix {fix_id or 'spin_' + group} {group} move rotate {cx!r} {cy!r} {cz!r} 0 0 1 {period!r}")
