"""Runner: run folders and their files, the punch force, stop after fracture, kill-then-resume,
MPI against serial, atomic results, no overwriting."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import lmpgel
from lmpgel import runner
from lmpgel.lammps import start
from lmpgel.scenes import scene

COARSE = {2: dict(resolution=6.0), 3: dict(resolution=8.0, width=40.0, height=50.0)}
QUICK = dict(step_budget=3000, output_interval=0.5, dump_interval=4.0, restart_interval=4.0)
FILES = ["in.lammps", "sample.data", "parameters.json", "log.lammps", "series.txt", "timeseries.csv",
         "breaks.txt", "results.json"]


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", ["puncture", "tensile"])
def test_short_run_leaves_a_complete_folder(tmp_path, name, dim):
    result = lmpgel.run(name, "high", out=tmp_path / "run", progress=False, dim=dim, **COARSE[dim], **QUICK)
    folder = result.folder
    for file in FILES:
        assert (folder / file).exists(), file
    assert list((folder / "dumps").glob("particles.*.lammpstrj")) and (folder / "restart" / "final.bin").exists()
    series = result.series
    expected = ["step", "time", "displacement", "force", "stress", "strain_energy", "kinetic_energy",
                "dissipated_dashpots", "contact_work", "released_broken", "work", "bonds_intact",
                "broken_tension", "broken_shear"]
    if name == "tensile":
        expected.insert(5, "strain")
    assert list(series.columns) == expected
    assert result.reason in ("fracture", "stroke")
    assert (series.bonds_intact + series.broken_tension + series.broken_shear == result.summary["bonds"]).all()
    assert series.force.max() > 0 and series.strain_energy.max() > 0
    record = result.parameters
    assert record["parameters"]["speed"]["unit"] == "mm/s" and record["material"]["kn"]["unit"] == "mN/mm"
    assert record["versions"]["lammps"] and "plugin" in record["versions"]
    assert record["timestep"]["remedy"].startswith("density scaling")
    summary = result.summary
    assert summary["quasi_static"]["max_kinetic_over_strain_energy_before_peak"] is not None
    # the two ratios, recomputed from the series: before and after the peak force, rows from 10 % of
    # the largest strain energy on
    peak = int(series.force.idxmax())
    loaded = series.strain_energy >= 0.1 * series.strain_energy.max()
    ratio = series.kinetic_energy / series.strain_energy
    for key, rows in (("before", series.index <= peak), ("after", series.index > peak)):
        expected_ratio = ratio[loaded & rows].max() if (loaded & rows).any() else None
        measured = summary["quasi_static"][f"max_kinetic_over_strain_energy_{key}_peak"]
        assert measured == (pytest.approx(expected_ratio, rel=1e-6) if expected_ratio is not None else None), key
    assert summary["timestep"] <= record["timestep"]["limit"]
    if name == "tensile":
        p = record["parameters"]
        gauge = p["height"]["value"] - 2 * p["clamp_length"]["value"]
        np.testing.assert_allclose(series.strain, series.displacement / gauge, rtol=1e-9)


def test_punch_force_is_the_sum_of_the_wall_forces_on_the_particles(tmp_path):
    s = scene("puncture", **COARSE[2], step_budget=2000, output_interval=0.5, restart_interval=0.0)
    folder = runner.prepare(s, tmp_path / "run")
    setup, body, _ = runner.split_script((folder / "in.lammps").read_text())
    lmp = start()
    with runner._inside(folder):
        lmp.commands_string("\n".join(setup))
        for _ in range(6):
            lmp.command(f"run {s.steps()['output_every']} pre no post no")
            per_atom = lmp.numpy.extract_fix("punch", 1, 2)          # per-atom array: flag, fx, fy, fz, ...
            reported = lmp.extract_variable("force")
            assert reported == pytest.approx(-per_atom[:, 2].sum(), rel=1e-12, abs=1e-9)
        assert reported > 0, "the punch pushes into the sample"
    lmp.close()


def test_stop_after_fracture_is_recorded(tmp_path):
    result = lmpgel.run("tensile", "low", out=tmp_path / "run", progress=False, **COARSE[2], **QUICK)
    series = result.series
    assert result.reason == "fracture"
    peak = series.force.max()
    after = series[series.displacement > series.displacement[series.force.idxmax()]]
    low = after[after.force < 0.2 * peak]
    assert not low.empty and series.displacement.iloc[-1] - low.displacement.iloc[0] >= 2.0 - 1e-9
    assert series.displacement.iloc[-1] < result.parameters["parameters"]["stroke"]["value"]
    assert "lmpgel: stopped: fracture" in (result.folder / "log.lammps").read_text()


def test_a_sample_that_tips_over_is_unloaded_not_fractured(tmp_path):
    """Frictionless walls, unbreakable bonds, a narrow sample: it tips away from the punch (0.3 s)."""
    from lmpgel.materials import material
    gel = material("high", wall_friction=0, n_bond=1e9, s_bond=1e9)
    result = lmpgel.run("puncture", gel, out=tmp_path / "run", progress=False, width=30.0, stroke=30.0,
                        resolution=6.0, step_budget=4000, output_interval=0.5)
    assert result.reason == "unloaded"
    assert "lmpgel: stopped: unloaded" in (result.folder / "log.lammps").read_text()
    series = result.series
    assert series.force.iloc[-1] < 0.2 * series.force.max(), "the load fell"
    assert (series.broken_tension + series.broken_shear).max() == 0
    summary = json.loads((result.folder / "results.json").read_text())
    assert summary["fractured"] is False and summary["unloaded"] is True and summary["fracture_distance"] is None
    assert "slid, tipped over or buckled away" in (result.folder / "report.html").read_text()
    # what happened: the sample moved sideways out from under the punch: its centre by more than 2 mm
    # (4.1 mm measured) and some part of it by more than half the punch width (5 mm)
    from lmpgel.analysis import RunFolder
    first, last = (RunFolder(result.folder).frame(k)["columns"]["x"] for k in (0, -1))
    assert abs(last.mean() - first.mean()) > 2.0 and np.abs(last - first).max() > 5.0


def test_kill_then_resume_equals_uninterrupted(tmp_path):
    settings = dict(step_budget=30000, output_interval=0.5, dump_interval=8.0, restart_interval=8.0, stroke=30.0)
    straight = lmpgel.run("puncture", out=tmp_path / "straight", progress=False, **COARSE[2], **settings)
    folder = tmp_path / "killed"
    command = [sys.executable, "-m", "lmpgel.cli", "run", "--out", str(folder), "--quiet", "--resolution", "6"]
    for key, value in settings.items():
        command += ["--set", f"{key}={value}"]
    process = subprocess.Popen(command)
    deadline = time.time() + 120
    # kill once a restart file is complete, i.e. its step's row is in the series (a fixed sleep after the
    # file appears is not enough on a loaded machine: the resume would start from scratch)
    while not (folder / "parameters.json").exists() or not runner.restart_points(folder):
        assert process.poll() is None and time.time() < deadline, "the run ended before its first restart file"
        time.sleep(0.02)
    process.kill()
    process.wait()
    assert not (folder / "results.json").exists(), "killed before it finished"
    resumed = lmpgel.resume(folder, progress=False)
    assert resumed.summary["resumed_from_steps"][0] > 0
    # the contact cutoff after read_restart is the one of the run (LAMMPS leaves pair granular's global
    # cutoff uninitialised in read_restart; the resume script sets it again with pair_style granular)
    cutoffs = set(re.findall(r"master list distance cutoff = (\S+)", (folder / "log.lammps").read_text()))
    assert cutoffs == set(re.findall(r"master list distance cutoff = (\S+)",
                                     (tmp_path / "straight" / "log.lammps").read_text()))
    a, b = straight.series, resumed.series
    assert len(a) == len(b) and resumed.reason == straight.reason
    # the same run: before and through fracture it agrees to ~1e-10 relative (measured; the series is
    # printed with 12 digits, from which the resumed loop takes its work and peak); 1e-7 leaves margin
    np.testing.assert_allclose(b.to_numpy(), a.to_numpy(), rtol=1e-7, atol=1e-7)


@pytest.mark.parametrize("scene_name", ["puncture", "tensile"])
def test_mpi_matches_serial_before_fracture(tmp_path, scene_name):
    # tensile's clamp force is a group function (fcm), collective on every evaluation: the runner must
    # evaluate what it reports on every rank, or rank 0 waits alone in MPI_Allreduce (it hung there)
    settings = dict(**COARSE[2], step_budget=3000, output_interval=0.5, restart_interval=0.0, stroke=12.0)
    serial = lmpgel.run(scene_name, out=tmp_path / "np1", progress=False, **settings)
    parallel = lmpgel.run(scene_name, out=tmp_path / "np2", progress=False, nprocs=2, **settings)
    a, b = serial.series, parallel.series
    intact = (a.bonds_intact == serial.summary["bonds"]) & (b.bonds_intact == serial.summary["bonds"])
    assert intact.sum() >= 5
    # summation order differs between ranks: round-off only while no bond has broken
    for column in ("force", "strain_energy", "kinetic_energy", "work"):
        np.testing.assert_allclose(b[column][intact], a[column][intact], rtol=1e-6, atol=1e-6 * a[column].abs().max())
    assert parallel.summary["nprocs"] == 2


def test_existing_folder_is_not_overwritten_without_force(tmp_path):
    s = scene("tensile", **COARSE[2], **QUICK)
    folder = runner.prepare(s, tmp_path / "run")
    marker = folder / "notes.txt"
    marker.write_text("mine")
    with pytest.raises(FileExistsError, match="--force"):
        runner.prepare(s, folder)
    assert marker.exists()
    runner.prepare(s, folder, force=True)
    assert not marker.exists() and (folder / "in.lammps").exists()


def test_series_reader_drops_a_half_written_row_and_csv_is_atomic(tmp_path):
    (tmp_path / "series.txt").write_text("step force\n10 1.5\n20 2.5\n30 3.")
    header, rows = runner.read_series_rows(tmp_path)
    assert header == ["step", "force"] and rows == [["10", "1.5"], ["20", "2.5"], ["30", "3."]]
    (tmp_path / "series.txt").write_text("step force\n10 1.5\n20 2.5\n30")
    assert runner.write_csv(tmp_path) == 2
    assert pd.read_csv(tmp_path / "timeseries.csv").step.tolist() == [10, 20]
    assert not list(tmp_path.glob(".*.tmp")), "no temporary file left behind"


def test_resume_refuses_a_finished_run(tmp_path):
    result = lmpgel.run("tensile", out=tmp_path / "run", progress=False, **COARSE[2], **QUICK)
    with pytest.raises(runner.RunError, match="finished"):
        lmpgel.resume(result.folder)
    assert json.loads((result.folder / "results.json").read_text())["reason"] == result.reason
