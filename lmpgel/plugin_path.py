"""Where LAMMPS finds the ``bond_style gel`` plugin.

Entry point of group ``lammps.plugins``: the lammps wheel calls
:func:`plugin_path` when ``lammps`` is imported (also for its ``lmp``
command) and adds the result to ``LAMMPS_PLUGIN_PATH``; LAMMPS then loads
every ``*plugin.so`` found there. This module must stay cheap to import:
standard library only, nothing from the rest of lmpgel.
"""

import os

PLUGIN_FILE = "gelplugin.so"


def plugin_path() -> str:
    """Directory that holds the installed ``gelplugin.so``."""
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "plugin")
    if os.path.exists(os.path.join(here, PLUGIN_FILE)):
        return here
    # editable installs keep the compiled file apart from the sources
    from importlib import metadata  # noqa: PLC0415

    try:
        for entry in metadata.files("lmpgel") or []:
            if entry.name == PLUGIN_FILE:
                return os.path.dirname(os.path.abspath(str(entry.locate())))
    except metadata.PackageNotFoundError:
        pass
    return here
