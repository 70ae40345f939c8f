"""The run API (lmpgel.run, lmpgel.resume): a complete folder and results.json, stop after fracture,
kill-then-resume, failures and Ctrl-C, bad arguments refused before any work, outputs others can read."""

from __future__ import annotations

import glob
import json
import os
import re
import shutil
import stat
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import lmpgel
from lmpgel import case, execution, guard, layout, prepare, runner
from lmpgel.scenes import INITIAL_STATE, scene
from lmpgel.series import printed_state, restart_points, series_rows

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
    if name == "puncture" and dim == 3:     # held by default: the 10 mm punch spans fewer than 2 of the 8 mm spheres
        expected.append("dissipated_hold")
    assert list(series.columns) == expected
    assert result.reason in ("fracture", "stroke")
    assert (series.bonds_intact + series.broken_tension + series.broken_shear == result.summary["bonds"]).all()
    assert series.force.max() > 0 and series.strain_energy.max() > 0
    record = result.record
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


def test_stop_after_fracture_is_recorded(tmp_path):
    result = lmpgel.run("tensile", "low", out=tmp_path / "run", progress=False, **COARSE[2], **QUICK)
    series = result.series
    assert result.reason == "fracture"
    peak = series.force.max()
    after = series[series.displacement > series.displacement[series.force.idxmax()]]
    low = after[after.force < 0.2 * peak]
    assert not low.empty and series.displacement.iloc[-1] - low.displacement.iloc[0] >= 2.0 - 1e-9
    assert series.displacement.iloc[-1] < result.record["parameters"]["stroke"]["value"]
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
    first, last = (result.frame(k)["columns"]["x"] for k in (0, -1))
    assert abs(last.mean() - first.mean()) > 2.0 and np.abs(last - first).max() > 5.0


@pytest.mark.parametrize("hold, made_before_state", [(0.0, False), (1e-7, False), (0.0, True)],
                         ids=["moving", "held", "moving-folder-without-state.txt"])
@pytest.mark.slow
def test_kill_then_resume_equals_uninterrupted(tmp_path, hold, made_before_state):
    # "held": the loader is held after breaks (hold_tolerance): restart files at loading steps, the held
    # steps and the drag's energy in state.txt; "without state.txt": a run folder made before the loop printed
    # its state, whose resume replays it from the series (runner.loop_state)
    settings = dict(step_budget=30000, output_interval=0.5, dump_interval=8.0, restart_interval=8.0, stroke=30.0,
                    hold_tolerance=hold)
    straight = lmpgel.run("puncture", out=tmp_path / "straight", progress=False, **COARSE[2], **settings)
    folder = tmp_path / "killed"
    command = [sys.executable, "-m", "lmpgel.cli", "run", "--out", str(folder), "--quiet", "--resolution", "6"]
    for key, value in settings.items():
        command += ["--set", f"{key}={value}"]
    process = subprocess.Popen(command)
    deadline = time.time() + 120
    # kill once a restart file is complete, i.e. its step's row is in the series (a fixed sleep after the
    # file appears is not enough on a loaded machine: the resume would start from scratch)
    # (held: the second restart file, at 16 mm, after the first holds)
    while not (folder / "parameters.json").exists() or len(restart_points(folder)) < (2 if hold else 1):
        assert process.poll() is None and time.time() < deadline, "the run ended before its first restart file"
        time.sleep(0.02)
    process.kill()
    process.wait()
    assert not (folder / "results.json").exists(), "killed before it finished"
    # the replay of the packaged rule agrees with the state the loop printed (to the series' 12 digits)
    step = restart_points(folder)[-1]
    printed = printed_state(folder, step, INITIAL_STATE)
    assert runner.loop_state(folder, step, scene("puncture", **COARSE[2], **settings)) == pytest.approx(printed,
                                                                                                       rel=1e-10)
    if made_before_state:
        (folder / "state.txt").unlink()
    resumed = lmpgel.resume(folder, progress=False)
    assert printed_state(folder, step, INITIAL_STATE) == pytest.approx(printed, rel=1e-10), "state.txt started"
    assert resumed.summary["resumed_from_steps"][0] > 0
    # issue 27, item 12: after SIGKILL runtime.json held the first segment as last saved (every 2 s: to step
    # 16,740 of 25,110); it counts to the restart point the resume starts from, by that restart file's time
    first, second = resumed.summary["wall_time_segments"]
    assert first["to_step"] == second["from_step"] == resumed.summary["resumed_from_steps"][0]
    restart = folder / "restart" / f"restart.{second['from_step']}.bin"
    assert first["wall_time"] == pytest.approx(restart.stat().st_mtime - first["started"]) and first["wall_time"] > 0
    assert resumed.summary["wall_time"] == pytest.approx(first["wall_time"] + second["wall_time"])
    if hold:   # the resume starts after holds: 10,665 held steps at the restart of 16 mm (measured)
        assert printed["held_steps"] > 0 and printed["dissipated_hold"] > 0
    # the contact cutoff after read_restart is the one of the run (LAMMPS leaves pair granular's global
    # cutoff uninitialised in read_restart; the resume script sets it again with pair_style granular)
    cutoffs = set(re.findall(r"master list distance cutoff = (\S+)", (folder / "log.lammps").read_text()))
    assert cutoffs == set(re.findall(r"master list distance cutoff = (\S+)",
                                     (tmp_path / "straight" / "log.lammps").read_text()))
    a, b = straight.series, resumed.series
    assert len(a) == len(b) and resumed.reason == straight.reason
    # the same run: from state.txt (the loop's variables with 17 digits) bit for bit; replayed from the series
    # (printed with 12 digits, from which the replay takes work and peak) to ~1e-10 relative (measured), 1e-7
    # leaves margin
    np.testing.assert_allclose(b.to_numpy(), a.to_numpy(), rtol=1e-7, atol=1e-7)
    if not made_before_state:
        assert a.equals(b), "resumed from state.txt: bit for bit"


@pytest.mark.slow
def test_a_users_stop_rule_resumes_with_its_own_state(tmp_path):
    """Issue 28, item 5: a resume replayed the packaged stop rule in Python (runner.loop_state), so a user's loop
    body that stops at another fraction of the peak resumed with the packaged rule's low-force stretch and ran
    on otherwise. The loop body prints its state (state.txt); the resume reads it. The kill: the folder as a
    SIGKILL after the restart file and the row of a step leaves it (a restart file chosen where the two rules
    disagree; the later rows, dumps and restart files are a kill's leftovers), made from the uninterrupted run."""
    from lmpgel.render import packaged_templates  # noqa: PLC0415
    mine = tmp_path / "my_templates" / "parts"
    mine.mkdir(parents=True)
    chunk = (packaged_templates() / "parts" / "chunk.j2").read_text()
    assert chunk.count("{{ stop.fraction | num }}*v_peak") == 1
    (mine / "chunk.j2").write_text(chunk.replace("{{ stop.fraction | num }}*v_peak", "0.9*v_peak"))
    settings = dict(**COARSE[2], step_budget=30000, output_interval=0.5, dump_interval=8.0, restart_interval=0.5,
                    stroke=30.0)
    straight = lmpgel.run("puncture", out=tmp_path / "straight", templates=mine.parent, progress=False,
                          report=False, **settings)
    folder = tmp_path / "killed"
    shutil.copytree(straight.folder, folder)
    built = scene("puncture", **settings)
    printed = {s: runner.resume_state(folder, s, built) for s in restart_points(folder)}
    step = next(s for s, state in printed.items() if state["since"] >= 0 > runner.loop_state(folder, s, built)["since"])
    for path in [folder / "results.json", folder / "breaks.txt", folder / "restart" / "final.bin"] + [
            folder / "restart" / f"restart.{s}.bin" for s in printed if s > step]:
        path.unlink()
    resumed = lmpgel.resume(folder, progress=False, report=False)
    assert resumed.summary["resumed_from_steps"] == [step] and resumed.reason == straight.reason == "fracture"
    assert (folder / "series.txt").read_bytes() == (straight.folder / "series.txt").read_bytes()
    assert (folder / "state.txt").read_bytes() == (straight.folder / "state.txt").read_bytes()


def test_resume_refuses_a_finished_run_and_keep_returns_it(tmp_path, capsys):
    result = lmpgel.run("tensile", out=tmp_path / "run", progress=False, **COARSE[2], **QUICK)
    with pytest.raises(layout.RunError, match="finished"):
        lmpgel.resume(result.folder)
    assert json.loads((result.folder / "results.json").read_text())["reason"] == result.reason
    # keep=True (the workflows): the finished run of the same case is returned, not run again
    written = (result.folder / "results.json").stat().st_mtime_ns
    kept = lmpgel.run("tensile", out=tmp_path / "run", keep=True, progress=False, **COARSE[2], **QUICK)
    assert kept.summary == result.summary and (result.folder / "results.json").stat().st_mtime_ns == written
    assert "kept" in capsys.readouterr().err


def test_a_kept_run_s_clamps_are_compared_as_resolved(tmp_path):
    """The tensile clamps' default became auto (rigid, but sliding for a gel with the volumetric term): a run made
    with rigid clamps is the case of a pair-bond gel asked at auto (kept), not of a gel with the term (its auto is
    sliding: refused, naming the clamps)."""
    pair = lmpgel.run("tensile", out=tmp_path / "pair", progress=False, report=False, clamps="rigid", **COARSE[2],
                      **QUICK)
    assert lmpgel.run("tensile", out=tmp_path / "pair", keep=True, progress=False, **COARSE[2],
                      **QUICK).summary == pair.summary
    bulk = {"youngs_modulus": 40.0, "tensile_strength": 20.0, "poisson_ratio": 0.45}
    lmpgel.run("tensile", bulk, out=tmp_path / "bulk", progress=False, report=False, clamps="rigid", **COARSE[2],
               **QUICK)
    with pytest.raises(prepare.RunFolderError, match="clamps 'rigid' there, 'sliding' asked"):
        lmpgel.run("tensile", bulk, out=tmp_path / "bulk", keep=True, progress=False, **COARSE[2], **QUICK)


def test_resume_without_a_restart_file_starts_again_and_says_so(tmp_path, capsys):
    """Issue 27, item 12: a resume of a run with no restart file silently ran it again from step 0 over the rows it
    had computed ("resumed from step 0"); now it says so, and asks for force where rows would be replaced."""
    folder = lmpgel.run("tensile", out=tmp_path / "my run", progress=False, report=False,
                        **dict(TINY_TENSILE, restart_interval=0.0)).folder
    assert restart_points(folder) == []
    (folder / "results.json").unlink()                       # as if killed at its end, before it was recorded
    rows = len(series_rows(folder)[1])
    with pytest.raises(layout.RunFolderError, match=f"no restart file.*replaces the {rows} output interval.*"
                                                    f"lmpgel resume --force '{folder}'"):
        lmpgel.resume(folder, progress=False, report=False)
    assert len(series_rows(folder)[1]) == rows, "nothing replaced"
    capsys.readouterr()
    again = lmpgel.resume(folder, progress=False, report=False, force=True)
    assert "no restart file to continue from: the run starts again from step 0" in capsys.readouterr().err
    assert again.finished and len(again.series) == rows
    assert [s["from_step"] for s in again.summary["wall_time_segments"]] == [0] and not again.summary["resumed"]
    # killed before its first output: nothing to replace, no force needed
    (folder / "results.json").unlink()
    header = (folder / "series.txt").read_text().splitlines()[0]
    (folder / "series.txt").write_text(header + "\n")
    assert lmpgel.resume(folder, progress=False, report=False).finished


def test_force_refuses_a_real_run_folder_with_a_users_file_in_any_subfolder(tmp_path):
    """Issue 27, item 1, on a real run and its report: a file of the user's in dumps/, figures/, restart/ or a
    hidden one at the top was deleted by --force."""
    folder = lmpgel.run("tensile", out=tmp_path / "run", progress=False, **TINY_TENSILE).folder
    assert list((folder / "figures").glob("*.png")) and guard.foreign_files(folder) == []
    for name in ("dumps/mine.txt", "figures/mine.png", "restart/mine.bin", ".my.tmp"):
        (folder / name).write_text("the user's")
        with pytest.raises(layout.RunFolderError, match=f"holds {re.escape(name)}, which lmpgel did not write"):
            lmpgel.run("tensile", out=folder, force=True, progress=False, **TINY_TENSILE)
        assert (folder / name).read_text() == "the user's"
        (folder / name).unlink()
    assert lmpgel.run("tensile", out=folder, force=True, progress=False, report=False, **TINY_TENSILE).finished
    assert not (folder / "figures").exists(), "the report's files were lmpgel's (its manifest): replaced"


def test_a_running_run_is_neither_replaced_nor_resumed_by_another(tmp_path):
    # two workflows sharing a run folder: the second one's keep=True replaced the first one's running run
    # (an unfinished folder) and that run died on its missing series.txt; a folder held by a running
    # process (guard.running: a lock on its parameters.json) is now refused, and free again after
    folder = prepare.prepare(scene("tensile", **COARSE[2], **QUICK), out=tmp_path / "run")
    with guard.running(folder):
        for attempt in (lambda: lmpgel.run("tensile", out=folder, keep=True, progress=False, **COARSE[2], **QUICK),
                        lambda: lmpgel.run("tensile", out=folder, force=True, progress=False, **COARSE[2], **QUICK),
                        lambda: lmpgel.resume(folder)):
            with pytest.raises(layout.RunFolderError, match="being run by another lmpgel process"):
                attempt()
        assert (folder / "parameters.json").exists() and not (folder / "series.txt").exists()
    assert lmpgel.run("tensile", out=folder, keep=True, progress=False, **COARSE[2], **QUICK).finished


# -- issue 11: never lose a user's files, a clear error for every bad input, outputs others can read --------
TINY_TENSILE = dict(resolution=6.0, step_budget=3000, output_interval=0.5, dump_interval=4.0, restart_interval=4.0)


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
        with pytest.raises(layout.RunFolderError, match=message):
            runner.run(built, out=out, progress=False)


def test_report_of_a_killed_run_leaves_it_resumable(tmp_path, monkeypatch):
    """Items 2 and 12: a report wrote results.json into a killed run, and resume then said "finished (None)";
    after a resume the wall time counted only the last part, and the report did not say it was resumed."""
    folder = tmp_path / "run"
    original = execution.Progress.__call__

    def interrupt_after_a_restart_file(self, *status):
        original(self, *status)
        if restart_points(folder):
            raise KeyboardInterrupt
    monkeypatch.setattr(execution.Progress, "__call__", interrupt_after_a_restart_file)
    with pytest.raises(runner.Interrupted) as interrupted:
        lmpgel.run("tensile", "high", out=folder, progress=False, **TINY_TENSILE)
    assert interrupted.value.folder == folder
    monkeypatch.setattr(execution.Progress, "__call__", original)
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


def test_a_run_whose_analysis_fails_still_records_its_steps(tmp_path, monkeypatch, capsys):
    """The summary said "after 0 steps" when the analysis (which also counts the steps) failed."""
    def broken(run):
        raise ValueError("too few points for a linear fit (1)")
    monkeypatch.setattr("lmpgel.analysis.properties", broken)
    result = lmpgel.run("tensile", "high", out=tmp_path / "run", progress=False, report=False, **TINY_TENSILE)
    assert "its analysis failed (too few points" in capsys.readouterr().err
    steps = json.loads((tmp_path / "run" / "runtime.json").read_text())["segments"][-1]["to_step"]
    assert result.summary["steps"] == steps > 0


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
    assert record["templates"]["sha256"] == case.templates_digest(mine.parent)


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
    # a held run's estimate counts its relaxations (about 9 x the loading steps in the held 3D punctures)
    folder = prepare.prepare(scene("puncture", resolution=6.0, hold_tolerance=1e-5), out=tmp_path / "held")
    runner._announce_cost(folder, 1)
    unheld = prepare.prepare(scene("puncture", resolution=6.0), out=tmp_path / "unheld")
    runner._announce_cost(unheld, 1)
    held_line, unheld_line = capsys.readouterr().err.splitlines()
    assert f"relaxations taken as {runner.HELD_STEPS_FACTOR} x" in held_line and "held" not in unheld_line


def test_two_runs_of_one_spec_are_bit_identical_and_the_api_returns_results_json(tmp_path):
    """Items 10 and 11: the eigen-solver's random start made runs differ in the 10th digit; run().summary lacked
    fracture_strain, fracture_distance and modulus; run() refused material keywords that --set accepts."""
    a, b = (lmpgel.run("tensile", "low", out=tmp_path / name, progress=False, report=False, kn=5000.0,
                       **TINY_TENSILE) for name in ("a", "b"))
    assert (a.folder / "timeseries.csv").read_bytes() == (b.folder / "timeseries.csv").read_bytes()
    assert a.record["timestep"] == b.record["timestep"]
    on_disk = json.loads((a.folder / "results.json").read_text())
    assert a.summary == on_disk
    for key in ("fracture_strain", "fracture_distance", "modulus", "peak_force", "reason"):
        assert key in a.summary
    assert a.summary["modulus"] > 0
    assert a.record["material"]["kn"]["value"] == 5000.0 and a.record["material"]["name"] == "low+kn=5000"
    assert not (a.folder / "report.html").exists(), "report=False"
    # issue 28, item 5: the expected error is recorded when the run is prepared, and results.json copies it; a
    # folder prepared before parameters.json had it gets it from the scene of its spec
    assert a.summary["expected_error"] == a.record["expected_error"] and "time step" in json.dumps(a.summary)
    record = dict(a.record)
    del record["expected_error"]
    (a.folder / "parameters.json").write_text(json.dumps(record))
    older = runner.run_record(runner.RunFolder(a.folder), {"reason": "stroke", "lammps_version": "x"}, 1,
                              a.summary["wall_time_segments"])
    assert older["expected_error"] == a.summary["expected_error"]


def test_outputs_other_tools_read(tmp_path):
    """Item 12: dump names in time order, full precision, a Universe with masses and radii, units of the
    time series beside it, named columns in breaks.txt."""
    result = lmpgel.run("tensile", "low", out=tmp_path / "run", progress=False, report=False,
                        **dict(TINY_TENSILE, dump_interval=1.0))
    from lmpgel.analysis import read_dump
    names = sorted(glob.glob(str(result.folder / "dumps" / "particles.*.lammpstrj")))
    steps = [read_dump(name)["step"] for name in names]
    assert len(steps) > 10 and steps == sorted(steps)
    positions = read_dump(names[-1])["columns"]["x"]
    longest = max(Path(names[-1]).read_text().split(), key=len)
    assert len(longest.lstrip("-").replace(".", "").split("e")[0]) >= 15, longest     # %.17g, not 6 digits
    run = result
    u = run.universe()
    record = result.record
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


