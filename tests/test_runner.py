"""Runner: run folders and their files, the punch force, stop after fracture, kill-then-resume,
MPI against serial, atomic results, no overwriting."""

from __future__ import annotations

import glob
import json
import os
import re
import stat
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
    expected = ["step", "time", "displacement", "force", "stress", "strain_energy", "bond_energy",
                "contact_energy", "wall_energy", "kinetic_energy", "dissipated_dashpots", "dissipated_contacts",
                "dissipated_walls", "released_broken", "arm_work", "contact_onset", "work", "bonds_intact",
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
        gauge = record["geometry"]["gauge_length"]       # between the innermost clamped centres (resolved)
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
    for column in ("force", "strain_energy", "kinetic_energy", "work", "contact_energy", "wall_energy",
                   "dissipated_contacts", "dissipated_walls", "arm_work"):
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
    # --force replaces a run folder only while it holds nothing but lmpgel's files (issue 11, item 1)
    with pytest.raises(runner.RunFolderError, match="notes.txt"):
        runner.prepare(s, folder, force=True)
    assert marker.read_text() == "mine"
    marker.unlink()
    (folder / "in.lammps").write_text("# edited")
    runner.prepare(s, folder, force=True)
    assert (folder / "in.lammps").read_text() != "# edited"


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


# -- issue 11: never lose a user's files, a clear error for every bad input, outputs others can read --------
TINY_TENSILE = dict(resolution=6.0, step_budget=3000, output_interval=0.5, dump_interval=4.0, restart_interval=4.0)


def test_force_replaces_only_lmpgel_run_folders(tmp_path, monkeypatch):
    """Item 1: ``--force`` wiped a folder of the user's own files, and ``--out . --force`` emptied the cwd."""
    s = scene("tensile", **COARSE[2], **QUICK)
    mine = tmp_path / "mydata"
    mine.mkdir()
    (mine / "thesis.tex").write_text("years of work")
    with pytest.raises(runner.RunFolderError, match=r"not made by lmpgel.*thesis\.tex"):
        runner.prepare(s, mine, force=True)
    assert (mine / "thesis.tex").read_text() == "years of work"
    # a folder with a parameters.json that is not lmpgel's is not a run folder either
    (mine / "parameters.json").write_text('{"learning_rate": 0.1}')
    with pytest.raises(runner.RunFolderError, match="not made by lmpgel"):
        runner.prepare(s, mine, force=True)
    # the current directory, a parent of it and the home directory: never, with or without --force
    work = tmp_path / "home" / "work"
    work.mkdir(parents=True)
    (work / "notes.txt").write_text("mine")
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    for target, what in ((".", "the current directory"), ("..", "the home directory"),
                         (str(tmp_path), "a parent of the current directory"), ("~", "the home directory")):
        for force in (False, True):
            with pytest.raises(runner.RunFolderError, match=what):
                runner.prepare(s, Path(target).expanduser() if target == "~" else target, force=force)
    assert (work / "notes.txt").read_text() == "mine"
    empty = tmp_path / "empty"
    empty.mkdir()
    monkeypatch.chdir(empty)
    with pytest.raises(runner.RunFolderError, match="current directory"):
        runner.prepare(s, ".")
    assert empty.is_dir()


def test_bad_output_places_are_refused_before_any_work(tmp_path, monkeypatch):
    """Item 5: --out at a file, under a file, in /proc or /sys, at /dev/null ended in tracebacks."""
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    cases = [(a_file, "not a folder"), (a_file / "run", "is a file"), (Path("/dev/null"), "not a folder"),
             (Path("/dev/null/run"), "is a file"), (Path("/proc/lmpgel-run"), "cannot create"),
             (Path("/sys/lmpgel-run"), "cannot create")]
    built = scene("puncture", resolution=6.0)
    monkeypatch.setattr(type(built), "render", lambda *a, **k: pytest.fail("rendered before the folder was checked"))
    for out, message in cases:
        with pytest.raises(runner.RunFolderError, match=message):
            runner.run(built, out=out, progress=False)


def test_report_of_a_killed_run_leaves_it_resumable(tmp_path, monkeypatch):
    """Items 2 and 12: a report wrote results.json into a killed run, and resume then said "finished (None)";
    after a resume the wall time counted only the last part, and the report did not say it was resumed."""
    folder = tmp_path / "run"
    original = runner._Progress.__call__

    def interrupt_after_a_restart_file(self, *status):
        original(self, *status)
        if runner.restart_points(folder):
            raise KeyboardInterrupt
    monkeypatch.setattr(runner._Progress, "__call__", interrupt_after_a_restart_file)
    with pytest.raises(runner.Interrupted) as interrupted:
        lmpgel.run("tensile", "high", out=folder, progress=False, **TINY_TENSILE)
    assert interrupted.value.folder == folder
    monkeypatch.setattr(runner._Progress, "__call__", original)
    first = json.loads((folder / "runtime.json").read_text())["segments"]
    assert len(first) == 1 and first[0]["wall_time"] > 0
    from lmpgel.report import report
    report(folder)                                             # look at it before resuming
    assert not (folder / "results.json").exists()
    assert json.loads((folder / "results.partial.json").read_text())["partial"] is True
    resumed = lmpgel.resume(folder, progress=False)
    assert resumed.reason in ("fracture", "stroke") and resumed.summary["resumed"] is True
    segments = resumed.summary["wall_time_segments"]
    assert len(segments) == 2 and segments[1]["from_step"] == resumed.summary["resumed_from_steps"][0] > 0
    assert resumed.summary["wall_time"] == pytest.approx(sum(s["wall_time"] for s in segments))
    assert resumed.summary["wall_time"] > segments[1]["wall_time"]
    assert not (folder / "results.partial.json").exists()
    assert "resumed from step" in (folder / "report.html").read_text()


def test_a_run_that_fails_in_lammps_does_not_block_the_corrected_rerun(tmp_path, monkeypatch, capsys):
    """Item 3: a bad template left a half-written folder under the default name (which ignored --templates);
    the rerun with the corrected template was refused, and its hint resumed the broken script."""
    from lmpgel.cli import main
    from lmpgel.render import packaged_templates
    monkeypatch.chdir(tmp_path)
    mine = tmp_path / "my_templates" / "parts"
    mine.mkdir(parents=True)
    good = (packaged_templates() / "parts" / "integrate.j2").read_text()
    (mine / "integrate.j2").write_text(good.replace("nve/sphere", "nve/sphere/nonexistent"))
    command = ["run", "tensile", "--quiet", "--no-report", "--templates", str(mine.parent), "--resolution", "6",
               "--set", "step_budget=2000", "--set", "output_interval=0.5"]
    assert main(command) == 1
    err = capsys.readouterr().err
    failed = [p for p in (tmp_path / "runs").iterdir()]
    assert len(failed) == 1 and (failed[0] / "failed.json").exists() and "rerun replaces it" in err
    assert "nonexistent" in json.loads((failed[0] / "failed.json").read_text())["error"]
    assert main(["resume", str(failed[0])]) == 2
    assert "failed before its first restart file" in capsys.readouterr().err
    assert main(command) == 1, "the same failed run again: it replaces its failed folder, no --force needed"
    assert "exists" not in capsys.readouterr().err
    (mine / "integrate.j2").write_text(good)                       # corrected: another folder (template hash)
    assert main(command) == 0
    folders = sorted((tmp_path / "runs").iterdir())
    assert len(folders) == 2
    done = [f for f in folders if (f / "results.json").exists()]
    assert len(done) == 1 and not (done[0] / "failed.json").exists()
    record = json.loads((done[0] / "parameters.json").read_text())
    assert record["templates"]["sha256"] == runner.templates_digest(mine.parent)


def test_run_outputs_follow_the_umask(tmp_path):
    """Item 4: mkstemp/mkdtemp made every file 0600 and the run folder 0700 whatever the umask."""
    previous = os.umask(0o022)
    try:
        result = lmpgel.run("tensile", "low", out=tmp_path / "run", progress=False, **TINY_TENSILE)
    finally:
        os.umask(previous)
    paths = [result.folder, *result.folder.rglob("*")]
    assert (result.folder / "report.html").exists() and len(paths) > 20
    modes = {str(p.relative_to(tmp_path)): stat.S_IMODE(p.stat().st_mode) for p in paths}
    wrong = {k: oct(m) for k, m in modes.items() if m != (0o755 if (tmp_path / k).is_dir() else 0o644)}
    assert not wrong


def test_np_must_be_positive_and_more_than_the_cores_is_warned(monkeypatch, capsys):
    """Item 6: --np 0 and -1 ran serially (recorded as 0 and -1); --np 64 on 2 cores ran 100 x slower in silence."""
    from lmpgel.parameters import ParameterError
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ParameterError, match="--np"):
            runner.check_nprocs(bad)
    monkeypatch.setattr(runner, "cores", lambda: 2)
    assert runner.check_nprocs(2) == 2 and capsys.readouterr().err == ""
    assert runner.check_nprocs(64) == 64
    assert "--np 64 is more than the 2 core(s)" in capsys.readouterr().err
    with pytest.raises(ParameterError, match="--np"):
        lmpgel.resume("anywhere", nprocs=0)


def test_a_large_run_is_announced_with_its_size_and_cost(tmp_path, monkeypatch, capsys):
    """Item 7: --resolution 0.1 (550,000 particles) gave a minute of silence before anything."""
    assert scene("puncture", resolution=0.1).estimated_particles() == pytest.approx(550_000, rel=0.15)
    built = scene("puncture", resolution=6.0)
    assert built.estimated_particles() == pytest.approx(built.sample.n_particles, rel=0.1)
    from lmpgel.parameters import ParameterError
    with pytest.raises(ParameterError, match="resolution = 0.05 mm: about .* particles.*limit of 2,000,000"):
        scene("puncture", resolution=0.05, width=200.0, height=200.0)
    monkeypatch.setattr(runner, "LARGE_RUN", 100)
    lmpgel.run("tensile", out=tmp_path / "run", progress=False, report=False, **TINY_TENSILE)
    err = capsys.readouterr().err
    assert "a large run: about" in err and "particles" in err and "steps: about" in err


def test_material_names_stay_inside_runs():
    """Item 9: a material named with / or .. made run folders outside runs/."""
    for name in ("../../etc/evil", "a/b", "..", "/abs"):
        built = scene("tensile", material={"name": name}, resolution=6.0)
        folder = runner.default_folder(built)
        assert folder.parent == Path("runs") and "/" not in folder.name and not folder.name.startswith(".")


def test_progress_off_a_terminal_is_a_line_every_few_percent():
    """Item 9: in a batch log the bar wrote ~700 carriage-return updates per run."""
    import io
    log = io.StringIO()
    bar = runner._Progress(True, "run", stream=log)
    for step in range(0, 100001, 150):
        bar(step, 100000, step * 1e-3, 2.0)
    bar(100000, 100000, 100.0, 2.0)
    bar.close()
    lines = log.getvalue().splitlines()
    assert "\r" not in log.getvalue() and 20 <= len(lines) <= 22
    assert lines[-1].startswith("run: 100 %") and "F=2 mN" in lines[-1]


def test_two_runs_of_one_spec_are_bit_identical_and_the_api_returns_results_json(tmp_path):
    """Items 10 and 11: the eigen-solver's random start made runs differ in the 10th digit; run().summary lacked
    fracture_strain, fracture_distance and modulus; run() refused material keywords that --set accepts."""
    a, b = (lmpgel.run("tensile", "low", out=tmp_path / name, progress=False, report=False, kn=5000.0,
                       **TINY_TENSILE) for name in ("a", "b"))
    assert (a.folder / "timeseries.csv").read_bytes() == (b.folder / "timeseries.csv").read_bytes()
    assert a.parameters["timestep"] == b.parameters["timestep"]
    on_disk = json.loads((a.folder / "results.json").read_text())
    assert a.summary == on_disk
    for key in ("fracture_strain", "fracture_distance", "modulus", "peak_force", "reason"):
        assert key in a.summary
    assert a.summary["modulus"] > 0
    assert a.parameters["material"]["kn"]["value"] == 5000.0 and a.parameters["material"]["name"] == "low+kn=5000"
    assert not (a.folder / "report.html").exists(), "report=False"


def test_outputs_other_tools_read(tmp_path):
    """Item 12: dump names in time order, full precision, a Universe with masses and radii, units of the
    time series beside it, named columns in breaks.txt."""
    result = lmpgel.run("tensile", "low", out=tmp_path / "run", progress=False, report=False,
                        **dict(TINY_TENSILE, dump_interval=1.0))
    from lmpgel.analysis import RunFolder, read_dump
    names = sorted(glob.glob(str(result.folder / "dumps" / "particles.*.lammpstrj")))
    steps = [read_dump(name)["step"] for name in names]
    assert len(steps) > 10 and steps == sorted(steps)
    positions = read_dump(names[-1])["columns"]["x"]
    longest = max(Path(names[-1]).read_text().split(), key=len)
    assert len(longest.lstrip("-").replace(".", "").split("e")[0]) >= 15, longest     # %.17g, not 6 digits
    run = RunFolder(result.folder)
    u = run.universe()
    record = result.parameters
    r = run.sample["radius"]
    np.testing.assert_allclose(u.atoms.radii, r)
    expected = record["material"]["density"]["value"] * np.pi * r**2 * record["timestep"]["mass_scale"]
    np.testing.assert_allclose(u.atoms.masses, expected, rtol=1e-12)
    assert positions.size == len(u.atoms)
    units = pd.read_csv(result.folder / "timeseries.units.csv").iloc[0]
    assert list(units.index) == list(result.series.columns) and units["force"] == "mN" and units["stress"] == "kPa"
    assert result.series.attrs["units"]["strain_energy"] == "uJ"
    header = [line for line in (result.folder / "breaks.txt").read_text().splitlines()
              if line.startswith("ITEM: ENTRIES")][0]
    assert header.split()[2:] == ["index", "step", "id_i", "id_j", "mode", "x", "y", "z"]


def test_a_relative_out_folder_runs_to_the_end(tmp_path, monkeypatch):
    """LAMMPS runs in the run folder (the process changes directory): files the runner keeps
    writing meanwhile (runtime.json, here saved at every output row) must not be resolved
    against the run folder again."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(runner._Clock.__init__, "__defaults__", (0.0,))
    result = lmpgel.run("tensile", out="runs/relative", progress=False, **COARSE[2], **QUICK, stroke=3.0)
    assert result.reason == "stroke"
    assert (tmp_path / "runs" / "relative" / "runtime.json").exists()
    assert not (tmp_path / "runs" / "relative" / "runs").exists()
