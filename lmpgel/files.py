"""Writing files the way LAMMPS does: readers never see half a file, and the user's umask decides who may read it.

Also the one number formatter (exact for what LAMMPS reads, a few significant
digits for what people read) and the one JSON writer of lmpgel's files.

``tempfile.mkstemp`` and ``mkdtemp`` create private files (0600) and folders
(0700) whatever the umask; a run folder is meant to be shared (a colleague on
the same machine opens its report), so everything made here is given the mode
an ordinary ``open()`` / ``mkdir()`` would have: 0666 / 0777 minus the umask.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path


def umask() -> int:
    """The process's file mode creation mask (read without changing it for long)."""
    try:                                     # Linux: read it without touching it (thread-safe)
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def file_mode() -> int:
    return 0o666 & ~umask()


def folder_mode() -> int:
    return 0o777 & ~umask()


def atomic_write(path: str | Path, text: str, fsync: bool = True) -> Path:
    """Write ``text`` to ``path`` so that readers see the old file or the new one, never half of it."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, file_mode())
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
            handle.flush()
            if fsync:
                os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def make_staging_folder(parent: Path, name: str) -> Path:
    """A new hidden folder beside the final one (``.<name>.XXXX``), with the umask's mode."""
    staging = Path(tempfile.mkdtemp(dir=parent, prefix=f".{name}."))
    os.chmod(staging, folder_mode())
    return staging


def write_json(path: str | Path, data, fsync: bool = True) -> Path:
    """``data`` as indented JSON, atomically; numbers numpy or pandas made are written as floats."""
    return atomic_write(path, json.dumps(data, indent=2, default=jsonable) + "\n", fsync=fsync)


def jsonable(value):
    """What JSON cannot hold as it is: a number as a float, anything else as its text."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def number(value, digits: int | None = None) -> str:
    """A number as text: integers plain; floats exactly (the shortest text that reads back to the same
    double, for LAMMPS and data files) or, with ``digits``, to that many significant digits (for comments
    and messages people read).

    >>> number(0.1 + 0.2), number(0.1 + 0.2, 5), number(7), number(True), number(2.0e-5, 5)
    ('0.30000000000000004', '0.3', '7', '1', '2e-05')
    """
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, int):
        return str(value)
    if digits is None:
        return repr(float(value))
    return f"{float(value):.{digits}g}"
