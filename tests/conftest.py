"""Test support modules shared by the test folders (tests/lammps_io.py) are imported by name."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
