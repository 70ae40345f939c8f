"""The installed plugin is found by LAMMPS without any environment set-up.

Both ways of running LAMMPS know ``bond_style gel`` with a clean
environment (no LAMMPS_PLUGIN_PATH): the wheel's ``lmp`` command and the
in-process module via ``lmpgel.lammps.start()``. The plugin carries the
version string of the LAMMPS it was built against, so an explicit
(re)load prints no "compiled for LAMMPS version ..." mismatch note.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import lmpgel.lammps
from lmpgel.plugin_path import PLUGIN_FILE, plugin_path

LMP = Path(sys.executable).parent / "lmp"


def clean_env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("LAMMPS_PLUGIN_PATH", None)
    return env


def test_plugin_path_points_at_the_plugin():
    assert (Path(plugin_path()) / PLUGIN_FILE).is_file()


def test_lmp_command_knows_bond_style_gel(tmp_path):
    """Plain `lmp -in`: the style exists, and unload + load reports no version mismatch."""
    plugin = Path(plugin_path()) / PLUGIN_FILE
    (tmp_path / "in.load").write_text(
        "units lj\natom_style bpm/sphere\nregion b block 0 1 0 1 0 1\n"
        "create_box 1 b bond/types 1 extra/bond/per/atom 1\n"
        "bond_style gel\nbond_coeff 1 1 1 1 1 0 0 30 1\n"
        "plugin unload bond gel\nplugin unload fix GEL_BONDS\n"
        f"plugin load {plugin}\nplugin list\n"
    )
    done = subprocess.run(
        [str(LMP), "-in", "in.load", "-log", "none", "-nocite"],
        cwd=tmp_path, env=clean_env(), capture_output=True, text=True, timeout=120,
    )
    out = done.stdout + done.stderr
    assert done.returncode == 0, out
    assert "Loading plugin: lmpgel bond style gel" in out
    assert "bond style plugin gel" in out
    assert "compiled for LAMMPS version" not in out
    assert "WARNING" not in out


def test_in_process_knows_bond_style_gel(tmp_path, monkeypatch):
    monkeypatch.delenv("LAMMPS_PLUGIN_PATH", raising=False)
    log = tmp_path / "log.lammps"
    lmp = lmpgel.lammps.start(log=log)
    try:
        assert lmp.has_style("bond", "gel")
        assert lmp.has_style("fix", "GEL_BONDS")
    finally:
        lmp.close()
    assert "compiled for LAMMPS version" not in log.read_text()
