"""Executing a prepared run folder: serially in this process or under MPI, chunk by chunk, with progress.

The scripts of a run folder (:mod:`lmpgel.prepare`) make the contract:
the main script (``in.lammps``, or ``in.resume.<step>.lammps``) sets the
system up and then loops over ``in.chunk.lammps`` (one output interval)
until the variable ``stopped`` is no longer ``running``, then includes
``in.finish.lammps``. Its first command of the loop section,
``variable driver index lammps``, lets the runner define ``driver`` as
``python`` first: the script then stops after its set-up, and the runner
includes the chunk file itself, one chunk at a time, so that a progress bar
can follow it. The stop rule is the script's own (LAMMPS variables), so
``lmp -in in.lammps`` runs and stops the same way.

MPI runs start ``mpiexec -n N python -m lmpgel.execution <run> <script>``,
which runs the same code on every rank and reports progress to this process
on its standard output; rank 0 leaves its result in the run folder.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from . import units
from .files import write_json
from .layout import CHUNK_SCRIPT, FINISH_SCRIPT, SCRIPT, RunError
from .series import series_rows, write_csv

PROGRESS_TAG = "@@lmpgel-progress"
#: Rank 0's result, in the run folder: not a last line on stdout, which mpiexec has lost from a finished run on a
#: loaded machine (exit 0, no line), so that the run was marked failed.
DONE_FILE = ".lmpgel-done.json"
#: Variables every scene block defines (templates/base.lammps.j2), besides one per time-series column:
#: the loop prints and tests them, and the runner reports the first two.
SCENE_VARIABLES = ("displacement", "force", "stress", "power")
#: Variables of the run loop (templates/parts/run.j2) the runner reads.
LOOP_VARIABLES = ("max_steps", "stopped")
#: Seconds between two copies of series.txt to timeseries.csv during a run: each copy rewrites the whole
#: file, so one per chunk grew quadratically (about 10 % of the default job); series.txt, which LAMMPS appends
#: every chunk, stays the complete record (readers take whichever holds more rows).
CSV_EVERY = 5.0


@contextmanager
def inside(folder: Path):
    """Work in ``folder`` (LAMMPS reads and writes the run's files relative to it)."""
    previous = os.getcwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(previous)


def set_up(lmp, script: str = SCRIPT) -> None:
    """Run the set-up of a main script in the current folder: everything before its loop.

    Missing contract variables (:data:`SCENE_VARIABLES`, one per series column,
    :data:`LOOP_VARIABLES`) are refused here, naming them, before any step runs.
    """
    lmp.command("variable driver index python")
    lmp.file(script)
    header, _ = series_rows(".")
    needed = (*SCENE_VARIABLES, *(c for c in header if c != "step"), *LOOP_VARIABLES)
    defined = set(lmp.available_ids("variable"))
    missing = [name for name in dict.fromkeys(needed) if name not in defined]
    if missing:
        raise RunError(f"{script}: the set-up defines no variable {', '.join(missing)}; every scene block defines "
                       f"{', '.join(SCENE_VARIABLES)} and one variable per time-series column, the run loop "
                       f"(parts/run.j2) {', '.join(LOOP_VARIABLES)} (templates/base.lammps.j2)")


def run_script(folder: Path, script: str, report=None) -> dict:
    """Run ``script`` of ``folder`` in this process (on every rank under MPI).

    ``report(step, loaded, max_steps, displacement, force)`` is called after every
    chunk on rank 0 (``loaded``: the steps the loader moved, ``step`` less the
    steps it was held; the stroke takes ``max_steps`` of them). Returns the stop
    reason and LAMMPS version.
    """
    from .lammps import start  # noqa: PLC0415
    folder = Path(folder).resolve()
    lmp = start()
    rank = lmp.extract_setting("world_rank")
    with inside(folder):
        try:
            lmp.command("log log.lammps append")
            set_up(lmp, script)
            max_steps = int(lmp.extract_variable("max_steps"))
            holds = "held_steps" in lmp.available_ids("variable")
            copied = time.monotonic()
            while True:
                lmp.file(CHUNK_SCRIPT)
                stopped = lmp.extract_variable("stopped")
                # on every rank: a variable may be collective (tensile's force is fcm(), an MPI_Allreduce
                # on every evaluation), and rank 0 alone would wait in it for ever
                step = int(lmp.get_thermo("step"))
                loaded = step - int(lmp.extract_variable("held_steps")) if holds else step
                status = (step, loaded, max_steps, lmp.extract_variable("displacement"), lmp.extract_variable("force"))
                if rank == 0:
                    if time.monotonic() - copied >= CSV_EVERY:
                        write_csv(folder)
                        copied = time.monotonic()
                    if report:
                        report(*status)
                if stopped != "running":
                    break
            lmp.file(FINISH_SCRIPT)
        except RunError:
            raise
        except Exception as exc:
            raise RunError(f"LAMMPS stopped in {folder}: {exc}\n{last_error(folder)}") from None
        finally:
            version = lmp.version()
            lmp.close()
    if rank == 0:
        write_csv(folder)
    return {"reason": stopped, "lammps_version": str(version), "rank": rank}


def last_error(folder: Path) -> str:
    """The last ``ERROR`` line of the run's log (else its last lines)."""
    log = Path(folder) / "log.lammps"
    if not log.exists():
        return ""
    lines = log.read_text().splitlines()
    errors = [line for line in lines if line.startswith("ERROR")]
    return errors[-1] if errors else "\n".join(lines[-5:])


def is_terminal(stream) -> bool:
    """Whether ``stream`` is a terminal (a progress bar there; elsewhere, a batch log or CI, lines)."""
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


class Progress:
    """Progress of a run: a tqdm bar on a terminal; elsewhere (a batch log, CI) a line every few percent."""

    def __init__(self, enabled: bool, label: str, stream=None, every: float = 5.0):
        self.bar, self.enabled, self.label = None, enabled, label
        self.stream = stream
        self.every, self.next_percent = every, every

    def __call__(self, step, max_steps, displacement, force):
        if not self.enabled:
            return
        stream = self.stream or sys.stderr
        if not is_terminal(stream):
            percent = 100.0 * step / max(max_steps, 1)
            if percent + 1e-9 >= self.next_percent or step >= max_steps:
                print(f"{self.label}: {percent:3.0f} % (step {step} of {max_steps}) "
                      f"u={units.quantity(displacement, 'mm')} F={units.quantity(force, 'mN')}",
                      file=stream, flush=True)
                while self.next_percent <= percent + 1e-9:
                    self.next_percent += self.every
            return
        if self.bar is None:
            from tqdm import tqdm  # noqa: PLC0415
            self.bar = tqdm(total=max_steps, unit="step", desc=self.label, dynamic_ncols=True, file=stream)
        self.bar.update(step - self.bar.n)
        self.bar.set_postfix_str(f"u={units.quantity(displacement, 'mm')} F={units.quantity(force, 'mN')}",
                                 refresh=False)

    def close(self):
        if self.bar is not None:
            self.bar.close()


class Clock:
    """Wall time of a run folder over all its starts and resumes (``runtime.json``, saved every few seconds).

    A segment (one start or resume) records when it started (``started``, the
    epoch), so the wall time it had spent at any of its restart files is the
    file's own time less that. A resume from step ``S`` keeps what came before
    ``S``: the segment that wrote restart ``S`` counts to it, the steps after
    it (lost with the process, run again) are counted by the new segment, and
    segments that started at ``S`` or later go. So a run killed with SIGKILL,
    whose last save may be seconds old, and then resumed has the wall time of
    the steps it consists of.
    """

    def __init__(self, folder: Path, from_step: int, nprocs: int, every: float = 2.0):
        # absolute: LAMMPS runs in the run folder (the process changes directory)
        self.path, self.every = Path(folder).resolve() / "runtime.json", every
        try:
            earlier = list(json.loads(self.path.read_text())["segments"])
        except (OSError, ValueError, KeyError, TypeError):
            earlier = []
        self.segments = _before(earlier, from_step, self.path.parent / "restart" / f"restart.{from_step}.bin")
        self.segment = {"from_step": from_step, "to_step": from_step, "wall_time": 0.0, "nprocs": nprocs,
                        "started": time.time()}
        self.segments.append(self.segment)
        self.started, self.saved = time.perf_counter(), 0.0
        self.save()

    def tick(self, step: int) -> None:
        self.segment["to_step"] = int(step)
        self.segment["wall_time"] = time.perf_counter() - self.started
        if self.segment["wall_time"] - self.saved >= self.every:
            self.save()

    def save(self) -> None:
        self.segment["wall_time"] = time.perf_counter() - self.started
        self.saved = self.segment["wall_time"]
        write_json(self.path, {"segments": self.segments}, fsync=False)


def _before(segments: list[dict], step: int, restart: Path) -> list[dict]:
    """The segments of a run before ``step``, the last one cut at ``step`` by the time its ``restart`` file was
    written (a segment recorded before segments had a ``started`` time is kept as it was saved)."""
    kept = [dict(s) for s in segments if s.get("from_step", 0) < step]
    if kept and "started" in kept[-1] and restart.exists():
        kept[-1].update(to_step=step, wall_time=max(0.0, restart.stat().st_mtime - kept[-1]["started"]))
    return kept


def execute(folder: str | Path, script: str = SCRIPT, nprocs: int = 1, progress: bool = True,
            clock: Clock | None = None) -> dict:
    """Run a prepared folder's script, serially in this process or under ``mpiexec -n nprocs``."""
    folder = Path(folder)
    bar = Progress(progress, folder.name)

    def report(step, loaded, max_steps, displacement, force):
        if clock is not None:
            clock.tick(step)
        bar(loaded, max_steps, displacement, force)
    try:
        if nprocs <= 1:
            return run_script(folder, script, report)
        return _run_mpi(folder, script, nprocs, report)
    finally:
        bar.close()
        if clock is not None:
            clock.save()


def _run_mpi(folder: Path, script: str, nprocs: int, report) -> dict:
    from .lammps import mpiexec  # noqa: PLC0415
    try:
        command, environment = mpiexec([sys.executable, "-m", "lmpgel.execution", str(folder.resolve()), script],
                                       nprocs)
    except RuntimeError as exc:
        raise RunError(str(exc)) from None
    done = folder / DONE_FILE
    done.unlink(missing_ok=True)                 # not an earlier run's
    process = subprocess.Popen(command, env=environment, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in process.stdout:
        words = line.split()
        if words[:1] == [PROGRESS_TAG]:
            report(int(words[1]), int(words[2]), int(words[3]), float(words[4]), float(words[5]))
    stderr = process.stderr.read()
    result = json.loads(done.read_text()) if process.wait() == 0 and done.exists() else None
    done.unlink(missing_ok=True)
    if result is None:
        raise RunError(f"{' '.join(command)} failed ({process.returncode}):\n{stderr[-3000:]}\n{last_error(folder)}")
    return result


def _child(argv: list[str]) -> int:
    """Entry of the MPI ranks: ``python -m lmpgel.execution FOLDER SCRIPT``."""
    folder, script = Path(argv[0]), argv[1]
    def report(step, loaded, max_steps, displacement, force):
        print(PROGRESS_TAG, step, loaded, max_steps, repr(float(displacement)), repr(float(force)), flush=True)
    result = run_script(folder, script, report)
    if result["rank"] == 0:
        (folder / DONE_FILE).write_text(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(_child(sys.argv[1:]))
