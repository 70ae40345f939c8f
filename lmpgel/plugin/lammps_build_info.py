"""Build-time facts about the installed LAMMPS wheel, for CMake.

Run by ``lmpgel/plugin/CMakeLists.txt`` with the Python of the build
environment (which holds the pinned ``lammps[mpi]`` wheel). Prints a CMake
list ``<lammps include dir>;<mpi.h dir>;<LAMMPS version string>``.

The wheel's own CMake package config is broken (its targets file points
at a missing ``lmp``), so we locate things ourselves:

- headers: ``<site-packages>/lammps/include/lammps``;
- ``mpi.h``: listed in the installed files of the ``mpich`` distribution;
- version string: what LAMMPS stores in ``LAMMPS::version`` (e.g.
  ``22 Jul 2025``) and compares with the plugin's string when loading it.
  Read from the banner of ``lmp -h``; if the executable cannot run, from
  the same banner text inside ``liblammps.so``. Checked against the date
  in the wheel's version number (2025.7.22.x -> 22 Jul 2025).
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

MONTHS = "Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec".split()
BANNER = re.compile(rb"Massively Parallel Simulator - (\d{1,2} [A-Z][a-z]{2} \d{4})")


def fail(message: str) -> None:
    print(f"lammps_build_info: {message}", file=sys.stderr)
    raise SystemExit(1)


def lammps_dir() -> Path:
    spec = importlib.util.find_spec("lammps")  # no import: it would load plugins
    if spec is None or not spec.submodule_search_locations:
        fail("the 'lammps' package is not installed in this Python")
    return Path(list(spec.submodule_search_locations)[0])


def mpich_file(name: str) -> Path:
    try:
        files = metadata.files("mpich") or []
    except metadata.PackageNotFoundError:
        fail("the 'mpich' package is not installed (lammps[mpi] brings it)")
    for entry in files:
        if entry.name == name:
            return Path(entry.locate()).resolve()
    fail(f"the 'mpich' package ships no {name}")


def version_from_banner(root: Path) -> str | None:
    exe = root / "lmp"
    if not exe.exists():
        return None
    env = dict(os.environ)
    libdir = str(mpich_file("libmpi.so.12").parent)
    env["LD_LIBRARY_PATH"] = os.pathsep.join(filter(None, [libdir, env.get("LD_LIBRARY_PATH")]))
    env.pop("LAMMPS_PLUGIN_PATH", None)
    try:
        out = subprocess.run(
            [str(exe), "-h"], capture_output=True, env=env, timeout=60, check=False
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    match = BANNER.search(out)
    return match.group(1).decode() if match else None


def version_from_library(root: Path) -> str | None:
    for name in ("liblammps.so", "liblammps.so.0"):
        lib = root / name
        if lib.exists():
            match = BANNER.search(lib.read_bytes())
            if match:
                return match.group(1).decode()
    return None


def expected_date() -> str | None:
    """'22 Jul 2025' from the wheel version 2025.7.22.4.0."""
    try:
        parts = metadata.version("lammps").split(".")
        year, month, day = int(parts[0]), int(parts[1]), int(parts[2])
    except (metadata.PackageNotFoundError, ValueError, IndexError):
        return None
    return f"{day} {MONTHS[month - 1]} {year}"


def main() -> None:
    root = lammps_dir()
    include = root / "include" / "lammps"
    if not (include / "bond.h").exists():
        fail(f"no LAMMPS headers in {include}")
    mpi_include = mpich_file("mpi.h").parent
    version = version_from_banner(root) or version_from_library(root)
    if not version:
        fail("could not read the LAMMPS version string from the wheel")
    expected = expected_date()
    if expected and expected != version:
        fail(f"LAMMPS reports version '{version}' but the wheel is {expected}")
    print(f"{include};{mpi_include};{version}", end="")


if __name__ == "__main__":
    main()
