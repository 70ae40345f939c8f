"""lmpgel: hydrogel fracture with a bonded discrete element model, on LAMMPS.

This module stays thin on purpose: LAMMPS imports ``lmpgel.plugin_path`` at
start-up (entry point ``lammps.plugins``), and that import must not pull in
numpy, pandas or the scene machinery.
"""

__version__ = "0.1.0"
