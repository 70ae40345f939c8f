"""Execution: the set-up and chunk loop of a run folder's scripts (the template-runner contract, per scene),
serial against MPI, the punch force, progress, the clock."""

from __future__ import annotations

import numpy as np
import pytest

import lmpgel
from lmpgel import execution
from lmpgel.lammps import start
from lmpgel.render import packaged_templates
from lmpgel.layout import RunError
from lmpgel.prepare import prepare
from lmpgel.scenes import scene, scene_names

COARSE = {2: dict(resolution=6.0), 3: dict(resolution=8.0, width=40.0, height=50.0)}
#: Scenes whose sample cannot be that coarse: the pure-shear strip's 10 mm clamp gap holds two particles from 5 mm.
COARSEST = {"pure_shear": dict(resolution=4.0)}
QUICK = dict(step_budget=3000, output_interval=0.5, dump_interval=4.0, restart_interval=4.0)


@pytest.mark.parametrize("name", scene_names())
def test_every_scene_defines_the_variables_of_the_contract(tmp_path, name):
    """Item 5 of issue 12 (templates/base.lammps.j2): displacement, force, stress, power (and strain where it
    is a column) and one variable per column, checked by the runner's set-up. power = (the sum of the force
    columns) x speed and
    displacement = speed x time exactly (the same products: 1e-12)."""
    s = scene(name, **{**COARSE[2], **COARSEST.get(name, {})}, **QUICK)
    folder = prepare(s, tmp_path / "run")
    lmp = start()
    with execution.inside(folder):
        execution.set_up(lmp)
        defined = set(lmp.available_ids("variable"))
        assert {*execution.SCENE_VARIABLES, *s.columns()} - {"step"} <= defined
        assert ("strain" in defined) == ("strain" in s.columns())
        lmp.command(f"run {s.steps()['output_every']} post no")
        # power is the loaders' work rate on every sample they pull (pure shear: the notched strip and its
        # unnotched twin, each a force column), force the reported load
        loads = [c for c in s.columns() if c == "force" or c.startswith("force_")]
        values = {v: lmp.extract_variable(v) for v in ("displacement", "stress", "power", "time", *loads)}
    lmp.close()
    speed = s.params.speed
    assert values["power"] == pytest.approx(sum(values[f] for f in loads) * speed, rel=1e-12)
    assert values["displacement"] == pytest.approx(speed * values["time"], rel=1e-12) and values["displacement"] > 0
    assert values["force"] != 0 and values["stress"] / values["force"] > 0


def test_a_scene_block_without_a_contract_variable_is_named_before_any_step(tmp_path):
    mine = tmp_path / "templates"
    mine.mkdir()
    scene_template = (packaged_templates() / "puncture.lammps.j2").read_text()
    kept = [line for line in scene_template.splitlines() if not line.startswith("variable        stress ")]
    (mine / "puncture.lammps.j2").write_text("\n".join(kept) + "\n")
    folder = prepare(scene("puncture", **COARSE[2], **QUICK), tmp_path / "run", templates=mine)
    lmp = start()
    with execution.inside(folder), pytest.raises(RunError, match="defines no variable stress;.*base.lammps.j2"):
        execution.set_up(lmp)
    lmp.close()


def test_punch_force_is_the_sum_of_the_wall_forces_on_the_particles(tmp_path):
    s = scene("puncture", **COARSE[2], step_budget=2000, output_interval=0.5, restart_interval=0.0)
    folder = prepare(s, tmp_path / "run")
    lmp = start()
    with execution.inside(folder):
        execution.set_up(lmp)
        for _ in range(6):
            lmp.command(f"run {s.steps()['output_every']} pre no post no")
            per_atom = lmp.numpy.extract_fix("punch", 1, 2)          # per-atom array: flag, fx, fy, fz, ...
            reported = lmp.extract_variable("force")
            assert reported == pytest.approx(-per_atom[:, 2].sum(), rel=1e-12, abs=1e-9)
        assert reported > 0, "the punch pushes into the sample"
    lmp.close()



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



def test_progress_off_a_terminal_is_a_line_every_few_percent():
    """Item 9: in a batch log the bar wrote ~700 carriage-return updates per run."""
    import io
    log = io.StringIO()
    bar = execution.Progress(True, "run", stream=log)
    for step in range(0, 100001, 150):
        bar(step, 100000, step * 1e-3, 2.0)
    bar(100000, 100000, 100.0, 2.0)
    bar.close()
    lines = log.getvalue().splitlines()
    assert "\r" not in log.getvalue() and 20 <= len(lines) <= 22
    assert lines[-1].startswith("run: 100 %") and "F=2 mN" in lines[-1]



def test_a_relative_out_folder_runs_to_the_end(tmp_path, monkeypatch):
    """LAMMPS runs in the run folder (the process changes directory): files the runner keeps
    writing meanwhile (runtime.json, here saved at every output row) must not be resolved
    against the run folder again."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(execution.Clock.__init__, "__defaults__", (0.0,))
    result = lmpgel.run("tensile", out="runs/relative", progress=False, **COARSE[2],
                        **{**QUICK, "output_interval": 0.3}, stroke=3.0)       # 10 rows, the fewest a stroke has
    assert result.reason == "stroke"
    assert (tmp_path / "runs" / "relative" / "runtime.json").exists()
    assert not (tmp_path / "runs" / "relative" / "runs").exists()


@pytest.mark.parametrize("writes_file, prints_line", [(True, False), (True, True), (False, False), (False, True)])
def test_a_finished_mpi_run_whose_last_stdout_line_was_lost_is_not_failed(tmp_path, monkeypatch, writes_file,
                                                                          prints_line):
    """Seen on a loaded machine: mpiexec exited 0 but rank 0's last stdout line (its result, as it was then) never
    reached this process, and the finished run was marked failed. Rank 0 writes its result to DONE_FILE instead:
    read whatever stdout carried, removed before (an earlier run's) and after; without it the run has failed,
    whatever stdout said."""
    import json  # noqa: PLC0415
    import sys  # noqa: PLC0415
    from lmpgel import lammps  # noqa: PLC0415
    result = {"reason": "stroke", "lammps_version": "x", "rank": 0}
    body = (f"open({str(tmp_path / execution.DONE_FILE)!r}, 'w').write({json.dumps(result)!r})\n" if writes_file
            else "") + (f"print('@@lmpgel-done', {json.dumps(result)!r})\n" if prints_line else "")
    child = tmp_path / "child.py"
    child.write_text(body or "pass\n")
    (tmp_path / execution.DONE_FILE).write_text('{"reason": "an earlier run"}')     # removed before the start
    monkeypatch.setattr(lammps, "mpiexec", lambda argv, nprocs: ([sys.executable, str(child)], None))
    if writes_file:
        assert execution._run_mpi(tmp_path, "in.lammps", 2, lambda *a: None) == result
    else:
        with pytest.raises(RunError, match="failed"):
            execution._run_mpi(tmp_path, "in.lammps", 2, lambda *a: None)
    assert not (tmp_path / execution.DONE_FILE).exists()
