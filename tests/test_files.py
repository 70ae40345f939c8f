"""Files: atomic writes with the umask's mode, the one JSON writer, the one number formatter."""

from __future__ import annotations

import doctest
import json
import os
import stat

import numpy as np
import pytest

from lmpgel import files


def test_number_is_exact_for_lammps_and_short_for_people():
    assert doctest.testmod(files).failed == 0
    for value in (0.1 + 0.2, 1 / 3, 6.02214076e23, -2.5e-300, np.float64(1.1e-6)):
        assert float(files.number(value)) == value                   # reads back to the same double
    assert files.number(np.int64(3)) == "3.0" and files.number(3) == "3"   # numpy ints are data-file floats
    assert files.number(1 / 3, 5) == "0.33333" and files.number(123456.789, 4) == "1.235e+05"


def test_write_json_is_atomic_and_takes_numpy_values(tmp_path):
    path = tmp_path / "a.json"
    previous = os.umask(0o022)
    try:
        files.write_json(path, {"x": np.float64(1.5), "n": np.int64(2), "path": tmp_path})
    finally:
        os.umask(previous)
    assert json.loads(path.read_text()) == {"x": 1.5, "n": 2.0, "path": str(tmp_path)}
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    with pytest.raises(TypeError):
        files.atomic_write(path, None)                               # a failed write leaves the old file
    assert json.loads(path.read_text())["x"] == 1.5 and not list(tmp_path.glob(".*.tmp"))
