"""Run folders, serial and MPI execution, progress, stop after fracture, resume.

A run folder is the unit of provenance (signac's habit): it holds what ran
and what came out, and "done" is decided by what is on disk.

::

    <run>/in.lammps           the rendered script (runs unchanged with lmp -in in.lammps)
    <run>/sample.data         the packing (atom_style bpm/sphere)
    <run>/parameters.json     every resolved parameter with its unit, the time-step record, versions
    <run>/log.lammps          the LAMMPS log (resumed runs append to it)
    <run>/series.txt          the time series as LAMMPS prints it (one row per output interval)
    <run>/timeseries.csv      the same rows, complete ones only, written atomically
    <run>/breaks.txt          every bond break event (step, ids, mode, position)
    <run>/dumps/              particle dumps (positions, radius, intact bonds, displacement)
    <run>/restart/            restart files at the restart interval, and final.bin
    <run>/results.json        summary: stop reason, peak, quasi-static check, wall time (written last)

Serial runs execute in this process through the ``lammps`` module; MPI runs
start ``mpiexec -n N python -m lmpgel.runner <run> <script>``, which runs the
same code on every rank. The script's run loop (``label chunk`` ...
``jump SELF chunk``) is executed chunk by chunk from Python, so a progress
bar can follow it; the loop's own LAMMPS variables decide when to stop, so
the rendered script behaves the same under ``lmp -in in.lammps``.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

from . import __version__
from .files import atomic_write, make_staging_folder

SCRIPT = "in.lammps"
PROGRESS_TAG = "@@lmpgel-progress"


class RunError(RuntimeError):
    """LAMMPS stopped with an error, or a run folder cannot be used."""


# -- files ----------------------------------------------------------------
def write_json(path, data) -> Path:
    return atomic_write(path, json.dumps(data, indent=2, default=_jsonable) + "\n")


def _jsonable(value):
    try:
        return float(value)
    except (TypeError, ValueError):
        return str(value)


def read_series_rows(folder: Path) -> tuple[list[str], list[list[str]]]:
    """Header and complete rows of ``series.txt`` (a half-written last line is left out)."""
    path = Path(folder) / "series.txt"
    if not path.exists():
        return [], []
    lines = path.read_text().splitlines()
    if not lines:
        return [], []
    header = lines[0].split()
    rows = []
    for line in lines[1:]:
        words = line.split()
        if len(words) != len(header):
            break
        try:
            [float(w) for w in words]
        except ValueError:
            break
        rows.append(words)
    return header, rows


def write_units(folder: Path, columns: list[str]) -> Path:
    """``timeseries.units.csv``: the columns of ``timeseries.csv`` and one row of their units.

    ``pd.read_csv("timeseries.units.csv").iloc[0]`` maps each column to its unit.
    """
    from .analysis.readers import column_units  # noqa: PLC0415
    units = column_units(folder)          # the scene's profile in parameters.json
    return atomic_write(Path(folder) / "timeseries.units.csv",
                        ",".join(columns) + "\n" + ",".join(units.get(c, "") for c in columns) + "\n")


def write_csv(folder: Path) -> int:
    """Copy the complete rows of ``series.txt`` to ``timeseries.csv`` atomically; return their number."""
    header, rows = read_series_rows(folder)
    if header:
        atomic_write(Path(folder) / "timeseries.csv", "\n".join(",".join(r) for r in [header] + rows) + "\n")
    return len(rows)


# -- versions ---------------------------------------------------------------
def plugin_file() -> Path | None:
    try:
        from .plugin_path import PLUGIN_FILE, plugin_path  # noqa: PLC0415
    except ImportError:
        return None
    path = Path(plugin_path()) / PLUGIN_FILE
    return path if path.exists() else None


def versions() -> dict:
    """lmpgel, lammps wheel and plugin versions (the LAMMPS build date is added when it runs)."""
    info = {"lmpgel": __version__, "python": sys.version.split()[0]}
    for package in ("lammps", "mpich", "numpy"):
        try:
            info[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            info[package] = None
    plugin = plugin_file()
    if plugin is not None:
        digest = hashlib.sha256(plugin.read_bytes()).hexdigest()[:16]
        info["plugin"] = {"file": str(plugin), "sha256": digest, "built_with": f"lmpgel {__version__}"}
    return info


# -- folders -----------------------------------------------------------------
class RunFolderError(RunError):
    """A run folder that cannot be made or used (``--out``, ``--force``, ``resume DIR``): refused before
    anything runs (the CLI's exit code 2)."""


FAILED = "failed.json"
#: What lmpgel writes at the top of a run folder: ``--force`` replaces a folder that holds nothing else.
RUN_FOLDER_ENTRIES = ("in.lammps", "in.resume.*.lammps", "sample.data", "parameters.json", "log.lammps", "log.cite",
                      "series.txt", "timeseries.csv", "timeseries.units.csv", "breaks.txt", "results.json",
                      "results.partial.json", "runtime.json", FAILED, "dumps", "restart", "report.html", "figures",
                      "results.csv", "comparison.json", "findings.json", "ensemble.csv", ".*.tmp")


def safe_name(text: str) -> str:
    """``text`` as one file-name component: no ``/``, no leading dots, nothing a shell must quote."""
    name = re.sub(r"[^A-Za-z0-9._+=-]+", "_", str(text)).strip("._")
    return name or "custom"


def templates_digest(templates) -> str | None:
    """SHA-256 (16 hex digits) of a template folder's content: every file's relative path and bytes."""
    if templates is None:
        return None
    root = Path(templates)
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def default_folder(scene, templates=None) -> Path:
    """``runs/<scene>-<material>-<dim>d-<hash of every parameter and of the template folder's content>``."""
    spec = spec_of(scene)
    if templates is not None:
        spec["templates"] = templates_digest(templates)
    digest = hashlib.sha1(json.dumps(spec, sort_keys=True, default=_jsonable).encode()).hexdigest()[:8]
    return Path("runs") / f"{scene.name}-{safe_name(scene.material.name)}-{scene.dim}d-{digest}"


def spec_of(scene) -> dict:
    """What rebuilds the scene exactly (for resume)."""
    return {"scene": scene.name, "material": {"name": scene.material.name, **scene.material.as_dict()},
            "params": scene.params.as_dict()}


def scene_from_spec(spec: dict):
    from .materials import Material  # noqa: PLC0415
    from .scenes import scene  # noqa: PLC0415
    values = dict(spec["material"])
    name = values.pop("name")
    return scene(spec["scene"], material=Material(values, name=name), **spec["params"])


def is_run_folder(folder: Path) -> bool:
    """Whether ``folder`` was made by lmpgel: its ``parameters.json`` carries lmpgel's spec and version."""
    try:
        record = json.loads((Path(folder) / "parameters.json").read_text())
    except (OSError, ValueError):
        return False
    return isinstance(record, dict) and isinstance(record.get("spec"), dict) and \
        isinstance(record.get("versions"), dict) and "lmpgel" in record["versions"]


def foreign_entries(folder: Path) -> list[str]:
    """Entries at the top of ``folder`` that lmpgel does not write (a user's own files)."""
    return sorted(p.name + ("/" if p.is_dir() else "") for p in Path(folder).iterdir()
                  if not any(fnmatch.fnmatchcase(p.name, pattern) for pattern in RUN_FOLDER_ENTRIES))


def failed_before_restart(folder: Path) -> bool:
    """A run folder marked failed that has no restart file to resume from (a rerun may replace it)."""
    return (Path(folder) / FAILED).exists() and is_run_folder(folder) and not restart_points(folder) \
        and not foreign_entries(folder)


def _listing(folder: Path, limit: int = 5) -> str:
    names = sorted(p.name + ("/" if p.is_dir() else "") for p in folder.iterdir())
    return ", ".join(names[:limit]) + (f" and {len(names) - limit} more" if len(names) > limit else "")


def check_out(folder: Path, force: bool = False) -> None:
    """Refuse a run folder that cannot be made, or whose replacement could lose a user's files.

    Called before anything is rendered or computed. ``force`` replaces only a
    folder that lmpgel made (:func:`is_run_folder`) and that holds nothing but
    what lmpgel writes (:data:`RUN_FOLDER_ENTRIES`); never the current
    directory, a parent of it, the home directory or ``/``.

    Raises
    ------
    FileExistsError
        the folder exists and is not empty, and ``force`` is not given.
    RunFolderError
        anything else (a file, under a file, not writable, not lmpgel's).
    """
    where = f"run folder {str(folder)!r}"
    resolved = folder.expanduser().resolve()
    cwd = Path.cwd().resolve()
    if resolved == cwd or cwd.is_relative_to(resolved) or resolved == Path.home().resolve():
        what = ("the current directory" if resolved == cwd else
                "the home directory" if resolved == Path.home().resolve() else "a parent of the current directory")
        raise RunFolderError(f"{where} is {what}; lmpgel never makes or replaces a run folder there "
                             f"(give a new folder, e.g. --out runs/mine)")
    if folder.exists() or folder.is_symlink():
        if not folder.is_dir():
            raise RunFolderError(f"{where} exists and is not a folder; give a new folder with --out")
        if any(folder.iterdir()) and not failed_before_restart(folder):
            if not force:
                hint = (f", or 'lmpgel resume {folder}' to continue it" if is_run_folder(folder)
                        and not RunResult.load(folder).reason else "")
                raise FileExistsError(f"{where} exists; use --force (force=True) to replace it{hint}")
            if not is_run_folder(folder):
                raise RunFolderError(f"--force: {where} was not made by lmpgel (no lmpgel parameters.json); it holds "
                                     f"{_listing(folder)}; lmpgel replaces only its own run folders")
            foreign = foreign_entries(folder)
            if foreign:
                raise RunFolderError(f"--force: {where} holds files lmpgel did not write ({', '.join(foreign[:5])}"
                                     f"{' ...' if len(foreign) > 5 else ''}); move them away first")
    ancestor = resolved.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise RunFolderError(f"{where}: {str(ancestor)!r} is a file; a folder cannot be made under it")
    try:                                   # as root os.access says yes to /proc and /sys: try it
        os.rmdir(tempfile.mkdtemp(dir=ancestor, prefix=".lmpgel-probe."))
    except OSError as exc:
        raise RunFolderError(f"{where}: cannot create a folder in {str(ancestor)!r} ({exc.strerror})") from None


def prepare(scene, out: str | Path | None = None, force: bool = False, templates=None) -> Path:
    """Render the scene and create its run folder (nothing is created if anything fails).

    An existing folder is replaced with ``force`` only if lmpgel made it and
    it holds nothing else (:func:`check_out`); a folder of a run that failed
    before its first restart file (``failed.json``) is replaced without it.

    Raises
    ------
    FileExistsError
        if ``out`` exists and is not empty, unless ``force``.
    RunFolderError
        if ``out`` cannot be made or must not be replaced.
    """
    folder = Path(out).expanduser() if out is not None else default_folder(scene, templates)
    check_out(folder, force)
    script = scene.render(user_templates=templates, versions=versions())   # validation, rendering: may fail
    sample = scene.sample
    record = {
        "scene": scene.name, "title": scene.title(), "spec": spec_of(scene),
        "material": scene.material.describe(), "parameters": scene.parameters(),
        "timestep": scene.timestep, "steps": scene.steps(), **scene.record(),   # profile and geometry
        "sample": {"particles": sample.n_particles, "bonds": sample.n_bonds,
                   "description": scene.sample_description()},
        "templates": ({"path": str(Path(templates).resolve()), "sha256": templates_digest(templates)}
                      if templates else None),
        "versions": versions(),
        "units": {"length": "mm", "mass": "kg", "time": "s", "force": "mN", "energy": "uJ", "stress": "kPa"},
    }
    try:
        folder.parent.mkdir(parents=True, exist_ok=True)
        staging = make_staging_folder(folder.parent, folder.name)
    except OSError as exc:
        raise RunFolderError(f"run folder {str(folder)!r}: {exc.strerror or exc}") from None
    try:
        (staging / "dumps").mkdir()
        (staging / "restart").mkdir()
        sample.write_lammps_data(staging / "sample.data", density=scene.material.density)
        atomic_write(staging / SCRIPT, script)
        write_json(staging / "parameters.json", record)
        write_units(staging, scene.columns())
        if folder.exists():
            if any(folder.iterdir()):
                check_out(folder, force)            # again, just before: nothing of a user's is lost
            shutil.rmtree(folder)
        os.replace(staging, folder)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return folder


def template_folder(record: dict):
    """The template folder a run was rendered with (``parameters.json``; older folders kept a plain path)."""
    entry = record.get("templates")
    return entry.get("path") if isinstance(entry, dict) else entry


# -- results -----------------------------------------------------------------
@dataclass
class RunResult:
    """What a run left in its folder.

    Attributes
    ----------
    folder
        The run folder.
    summary
        Contents of ``results.json``: stop ``reason``, ``peak_force`` [mN],
        ``displacement_at_peak`` [mm], the ``quasi_static`` check, counts,
        ``wall_time`` [s] ...
    """

    folder: Path
    summary: dict = field(default_factory=dict)

    @property
    def reason(self) -> str:
        return self.summary.get("reason")

    @property
    def series(self):
        """The time series as a pandas DataFrame; ``.attrs["units"]`` maps each column to its unit
        (also in ``timeseries.units.csv``; docs/scenes.md)."""
        import pandas as pd  # noqa: PLC0415
        from .analysis.readers import column_units  # noqa: PLC0415
        table, units = pd.read_csv(self.folder / "timeseries.csv"), column_units(self.folder)
        table.attrs["units"] = {c: units.get(c, "") for c in table.columns}
        return table

    @property
    def parameters(self) -> dict:
        return json.loads((self.folder / "parameters.json").read_text())

    @classmethod
    def load(cls, folder) -> "RunResult":
        folder = Path(folder)
        path = folder / "results.json"
        return cls(folder, json.loads(path.read_text()) if path.exists() else {})

    def __repr__(self):
        return f"RunResult({str(self.folder)!r}, reason={self.reason!r})"


def summarise(folder: Path, reason: str, wall_time: float, nprocs: int, lammps_version: str | None,
              resumed_from: list | None = None, segments: list | None = None) -> dict:
    """The runner's ``results.json`` (its presence, with a ``reason``, is what "finished" means).

    ``wall_time`` [s] is the whole run's: with ``segments`` (the runner's
    ``runtime.json``: one entry per start or resume) their sum.
    """
    record = json.loads((folder / "parameters.json").read_text())
    header, rows = read_series_rows(folder)
    table = {name: [float(r[k]) for r in rows] for k, name in enumerate(header)}
    if segments:
        wall_time = sum(s["wall_time"] for s in segments)
        resumed_from = [s["from_step"] for s in segments[1:]]
    summary = {"reason": reason, "wall_time": wall_time, "nprocs": nprocs, "rows": len(rows),
               "resumed": bool(resumed_from), "wall_time_segments": segments or [],
               "particles": record["sample"]["particles"], "bonds": record["sample"]["bonds"],
               "lammps_version": lammps_version, "resumed_from_steps": resumed_from or [],
               "timestep": record["timestep"]["dt"], "mass_scale": record["timestep"]["mass_scale"],
               "remedy": record["timestep"]["remedy"]}
    if rows:
        force = table["force"]
        peak = max(range(len(force)), key=force.__getitem__)
        strain = table["strain_energy"]
        top = max(strain) or 1.0
        # rows once the strain energy has reached 10 % of its peak (the punch or clamps start at
        # full speed: the start-up transient is not part of the check)
        def worst_ratio(rows: slice):
            ratios = [k / s for k, s in zip(table["kinetic_energy"][rows], strain[rows]) if s >= 0.1 * top]
            return max(ratios) if ratios else None
        worst = worst_ratio(slice(None, peak + 1))
        limit = record["parameters"]["quasi_static_limit"]["value"]
        summary.update({
            "steps": int(table["step"][-1]), "displacement": table["displacement"][-1],
            "peak_force": force[peak], "displacement_at_peak": table["displacement"][peak],
            "peak_stress": table["stress"][peak], "peak_strain_energy": top,
            "final_strain_energy": strain[-1], "bonds_intact": int(table["bonds_intact"][-1]),
            "broken_tension": int(table["broken_tension"][-1]), "broken_shear": int(table["broken_shear"][-1]),
            # after the peak the check is reported, not judged: a scaled mass rings there where the
            # real gel is overdamped (docs/scenes.md, "Time step and the dashpot remedy")
            "quasi_static": {"max_kinetic_over_strain_energy_before_peak": worst, "limit": limit,
                             "ok": worst is not None and worst <= limit,
                             "max_kinetic_over_strain_energy_after_peak": worst_ratio(slice(peak + 1, None))},
        })
        if "strain" in table:
            summary["strain_at_peak"] = table["strain"][peak]
    write_json(folder / "results.json", summary)
    return summary


# -- running LAMMPS --------------------------------------------------------------
@contextmanager
def _inside(folder: Path):
    previous = os.getcwd()
    os.chdir(folder)
    try:
        yield
    finally:
        os.chdir(previous)


def split_script(text: str) -> tuple[list[str], list[str], list[str]]:
    """Set-up lines, run-loop body (without its jumps) and finishing lines of a rendered script."""
    lines = text.splitlines()
    def find(words):
        for k, line in enumerate(lines):
            if line.split()[:len(words)] == words:
                return k
        raise RunError(f"the script has no '{' '.join(words)}' line (a template must keep the run loop of "
                       f"parts/run.j2)")
    start, end, finish = find(["label", "chunk"]), find(["jump", "SELF", "chunk"]), find(["label", "finish"])
    body = [line for line in lines[start + 1:end] if "jump SELF" not in line]
    return lines[:start], body, lines[finish + 1:]


def run_script(folder: Path, script: str, report=None) -> dict:
    """Run ``script`` of ``folder`` in this process (on every rank under MPI).

    ``report(step, max_steps, displacement, force)`` is called after every
    chunk on rank 0. Returns the stop reason and LAMMPS version.
    """
    from .lammps import start  # noqa: PLC0415
    folder = Path(folder).resolve()
    setup, body, finish = split_script((folder / script).read_text())
    lmp = start()
    rank = lmp.extract_setting("world_rank")
    with _inside(folder):
        try:
            lmp.command("log log.lammps append")
            lmp.commands_string("\n".join(setup))
            max_steps = int(lmp.extract_variable("max_steps"))
            while True:
                for line in body:
                    if line.strip() and not line.lstrip().startswith("#"):
                        lmp.command(line)
                stopped = lmp.extract_variable("stopped")
                # on every rank: a variable may be collective (tensile's force is fcm(), an MPI_Allreduce
                # on every evaluation), and rank 0 alone would wait in it for ever
                status = (int(lmp.get_thermo("step")), max_steps, lmp.extract_variable("displacement"),
                          lmp.extract_variable("force"))
                if rank == 0:
                    write_csv(folder)
                    if report:
                        report(*status)
                if stopped != "running":
                    break
            lmp.commands_string("\n".join(finish))
        except Exception as exc:
            raise RunError(f"LAMMPS stopped in {folder}: {exc}\n{_last_error(folder)}") from None
        finally:
            version = lmp.version()
            lmp.close()
    if rank == 0:
        write_csv(folder)
    return {"reason": stopped, "lammps_version": str(version), "rank": rank}


def _last_error(folder: Path) -> str:
    log = Path(folder) / "log.lammps"
    if not log.exists():
        return ""
    lines = log.read_text().splitlines()
    errors = [line for line in lines if line.startswith("ERROR")]
    return errors[-1] if errors else "\n".join(lines[-5:])


class _Progress:
    """Progress of a run: a tqdm bar on a terminal; elsewhere (a batch log, CI) a line every few percent."""

    def __init__(self, enabled: bool, label: str, stream=None, every: float = 5.0):
        self.bar, self.enabled, self.label = None, enabled, label
        self.stream = stream
        self.every, self.next_percent = every, every

    def _tty(self, stream) -> bool:
        try:
            return stream.isatty()
        except (AttributeError, ValueError):
            return False

    def __call__(self, step, max_steps, displacement, force):
        if not self.enabled:
            return
        stream = self.stream or sys.stderr
        if not self._tty(stream):
            percent = 100.0 * step / max(max_steps, 1)
            if percent + 1e-9 >= self.next_percent or step >= max_steps:
                print(f"{self.label}: {percent:3.0f} % (step {step} of {max_steps}) u={displacement:.3f} mm "
                      f"F={force:.4g} mN", file=stream, flush=True)
                while self.next_percent <= percent + 1e-9:
                    self.next_percent += self.every
            return
        if self.bar is None:
            from tqdm import tqdm  # noqa: PLC0415
            self.bar = tqdm(total=max_steps, unit="step", desc=self.label, dynamic_ncols=True, file=stream)
        self.bar.update(step - self.bar.n)
        self.bar.set_postfix_str(f"u={displacement:.3f} mm F={force:.4g} mN", refresh=False)

    def close(self):
        if self.bar is not None:
            self.bar.close()


class _Clock:
    """Wall time of a run folder over all its starts and resumes (``runtime.json``, saved every few seconds).

    A killed run keeps the wall time it had spent (to within ``every`` seconds),
    so that a resumed run's ``results.json`` counts the whole run.
    """

    def __init__(self, folder: Path, from_step: int, nprocs: int, every: float = 2.0):
        # absolute: LAMMPS runs in the run folder (the process changes directory)
        self.path, self.every = Path(folder).resolve() / "runtime.json", every
        try:
            self.segments = list(json.loads(self.path.read_text())["segments"])
        except (OSError, ValueError, KeyError, TypeError):
            self.segments = []
        self.segment = {"from_step": from_step, "to_step": from_step, "wall_time": 0.0, "nprocs": nprocs}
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
        atomic_write(self.path, json.dumps({"segments": self.segments}, indent=2) + "\n", fsync=False)


def execute(folder: str | Path, script: str = SCRIPT, nprocs: int = 1, progress: bool = True,
            clock: _Clock | None = None) -> dict:
    """Run a prepared folder's script, serially in this process or under ``mpiexec -n nprocs``."""
    folder = Path(folder)
    bar = _Progress(progress, folder.name)

    def report(step, max_steps, displacement, force):
        if clock is not None:
            clock.tick(step)
        bar(step, max_steps, displacement, force)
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
        command, environment = mpiexec([sys.executable, "-m", "lmpgel.runner", str(folder.resolve()), script], nprocs)
    except RuntimeError as exc:
        raise RunError(str(exc)) from None
    process = subprocess.Popen(command, env=environment, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    result = None
    for line in process.stdout:
        words = line.split()
        if words[:1] == [PROGRESS_TAG]:
            report(int(words[1]), int(words[2]), float(words[3]), float(words[4]))
        elif words[:1] == ["@@lmpgel-done"]:
            result = json.loads(line.split(None, 1)[1])
    stderr = process.stderr.read()
    if process.wait() != 0 or result is None:
        raise RunError(f"{' '.join(command)} failed ({process.returncode}):\n{stderr[-3000:]}\n{_last_error(folder)}")
    return result


def _child(argv: list[str]) -> int:
    """Entry of the MPI ranks: ``python -m lmpgel.runner FOLDER SCRIPT``."""
    folder, script = Path(argv[0]), argv[1]
    def report(step, max_steps, displacement, force):
        print(PROGRESS_TAG, step, max_steps, repr(float(displacement)), repr(float(force)), flush=True)
    result = run_script(folder, script, report)
    if result["rank"] == 0:
        print("@@lmpgel-done", json.dumps(result), flush=True)
    return 0


# -- the API ---------------------------------------------------------------------
class Interrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGINT) during a run; ``folder`` is the run folder to resume (``None``: none was made)."""

    def __init__(self, folder: Path | None):
        super().__init__(str(folder) if folder else "")
        self.folder = folder


#: A run whose packing is estimated above this many particles is announced, with a cost estimate.
LARGE_RUN = 20000
#: Wall time per particle-step on one core [s]: 2D measured on the default job (1193 particles, 98,512 steps,
#: 47 s in LAMMPS, docs/scenes.md); 3D estimated at three times that (three times the bonds per particle).
SECONDS_PER_PARTICLE_STEP = {2: 4.0e-7, 3: 1.2e-6}


def cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def check_nprocs(nprocs) -> int:
    """``nprocs`` as an int >= 1 (else :class:`~lmpgel.parameters.ParameterError`); a warning above the cores."""
    from .parameters import ParameterError  # noqa: PLC0415
    if isinstance(nprocs, bool) or not isinstance(nprocs, int) or nprocs < 1:
        raise ParameterError(f"--np = {nprocs!r}: the number of MPI ranks must be an integer >= 1 "
                             f"(1: in this process)")
    available = cores()
    if nprocs > available:
        print(f"lmpgel: warning: --np {nprocs} is more than the {available} core(s) this process may use: the ranks "
              f"will share cores and the run will be slower than with --np {available}", file=sys.stderr)
    return nprocs


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def _announce_size(built) -> bool:
    """Before a large packing is built (which takes a while): say how large it is. True if announced."""
    estimate = built.estimated_particles()
    if estimate < LARGE_RUN:
        return False
    print(f"lmpgel: a large run: about {estimate:,} particles at resolution {built.resolution:g} mm; building "
          f"the packing and its time step first ...", file=sys.stderr, flush=True)
    return True


def _announce_cost(folder: Path, nprocs: int) -> None:
    record = json.loads((folder / "parameters.json").read_text())
    n, steps = record["sample"]["particles"], record["steps"]["max_steps"]
    dim = record["spec"]["params"].get("dim", 2)
    seconds = SECONDS_PER_PARTICLE_STEP.get(dim, 6e-7) * n * steps / max(1, min(nprocs, cores()))
    print(f"lmpgel: {n:,} particles, {record['sample']['bonds']:,} bonds, up to {steps:,} steps: about "
          f"{_duration(seconds)} on {nprocs} core(s) (estimate; the run stops earlier after fracture)",
          file=sys.stderr, flush=True)


def _build(scene, material, params):
    """A Scene from a name, material and keywords: material keywords (``kn=...``) go to the material."""
    from .materials import PARAMETERS as MATERIAL  # noqa: PLC0415
    from .materials import material as make_material, with_overrides  # noqa: PLC0415
    from .scenes import Scene, scene as make_scene  # noqa: PLC0415
    if isinstance(scene, Scene):
        if params:
            raise TypeError(f"run(): a built Scene takes no further parameters (got {', '.join(params)})")
        return scene
    material_keys = {p.name for p in MATERIAL}
    overrides = {k: v for k, v in params.items() if k in material_keys}
    scene_values = {k: v for k, v in params.items() if k not in material_keys}
    mat = make_material(material)
    if overrides:
        mat = with_overrides(mat, overrides)
    return make_scene(scene, mat, **scene_values)


def _mark_failed(folder: Path, error: str) -> None:
    write_json(folder / FAILED, {"error": error, "restart_points": restart_points(folder),
                                 "note": "the run failed; with no restart point a rerun replaces this folder"})


def _failed(folder: Path, exc: RunError) -> RunError:
    _mark_failed(folder, str(exc))
    if restart_points(folder):
        what = f"the run folder is kept and marked failed ({FAILED}); 'lmpgel resume {folder}' continues it"
    else:
        what = (f"the run folder is kept for its log and marked failed ({FAILED}); nothing was computed worth "
                f"keeping, so a rerun replaces it without --force")
    return RunError(f"{exc}\n{what}")


def run(scene: str = "puncture", material="high", *, out=None, nprocs: int = 1, force: bool = False,
        templates=None, progress: bool = True, report: bool = True, **params) -> RunResult:
    """Build, render and run a scene; return its :class:`RunResult`.

    Parameters
    ----------
    scene
        ``"puncture"`` or ``"tensile"`` (or a :class:`lmpgel.scenes.Scene`).
    material
        ``"high"``, ``"low"``, a material file, mapping or Material.
    out
        Run folder (default ``runs/<scene>-<material>-<dim>d-<hash>``).
    nprocs
        MPI ranks (1: in this process).
    force
        Replace an existing run folder (only one that lmpgel made and that holds nothing else).
    templates
        A folder of templates that take precedence over the packaged ones.
    progress
        A progress bar (a line every 5 % when stderr is not a terminal).
    report
        Write report.html and its figures (the fracture properties go to results.json either way).
    params
        Scene parameters (``dim``, ``resolution``, ``speed``, ...; see docs/scenes.md) and material
        parameters (``kn``, ``n_bond``, ...: as ``--set``; the material is then named e.g. ``high+kn=5000``).

    Example
    -------
    >>> result = lmpgel.run("tensile", "low", resolution=4.0)     # doctest: +SKIP
    >>> result.summary["strain_at_peak"]                          # doctest: +SKIP
    """
    nprocs = check_nprocs(nprocs)
    built = _build(scene, material, params)
    # before the packing and the time step are computed (minutes for a large run)
    check_out(Path(out).expanduser() if out is not None else default_folder(built, templates), force)
    large = _announce_size(built)
    folder = None
    try:
        folder = prepare(built, out, force=force, templates=templates)
        if large:
            _announce_cost(folder, nprocs)
    except KeyboardInterrupt:
        raise Interrupted(folder) from None
    return finished(folder, _execute_timed(folder, SCRIPT, 0, nprocs, progress), report)


def _execute_timed(folder: Path, script: str, from_step: int, nprocs: int, progress: bool) -> dict:
    """Run (or continue) a prepared folder's script with its wall-time clock; the summary of the run.

    A LAMMPS failure marks the folder failed (and raises), Ctrl-C names the folder to resume; a run that
    finishes is no longer failed.
    """
    try:
        clock = _Clock(folder, from_step, nprocs)
        try:
            outcome = execute(folder, script, nprocs, progress, clock)
        except RunError as exc:
            raise _failed(folder, exc) from None
    except KeyboardInterrupt:
        raise Interrupted(folder) from None
    (folder / FAILED).unlink(missing_ok=True)
    return summarise(folder, outcome["reason"], clock.segment["wall_time"], nprocs, outcome["lammps_version"],
                     segments=clock.segments)


def finished(folder: Path, summary: dict, report: bool) -> RunResult:
    """The result of a finished run: ``results.json`` with the fracture properties merged in.

    With ``report``, its report.html and figures are written too. A report that
    fails does not fail the run: everything the run computed is on disk
    already, and ``lmpgel report DIR`` can be run again. The returned
    summary is the mapping of ``results.json`` on disk.
    """
    try:
        if report:
            from .report import report as write_report  # noqa: PLC0415
            write_report(folder)
        else:
            from .report.build import merge_fracture_properties  # noqa: PLC0415
            merge_fracture_properties(folder)
    except Exception as exc:  # noqa: BLE001 - the run itself succeeded
        print(f"lmpgel: the run finished but its {'report' if report else 'analysis'} failed ({exc}); "
              f"retry with: lmpgel report {folder}", file=sys.stderr)
    return RunResult.load(folder)


def restart_points(folder: Path) -> list[int]:
    """Steps of the restart files that have their series row (the states a run can resume from)."""
    header, rows = read_series_rows(folder)
    logged = {int(float(r[0])) for r in rows}
    steps = []
    for path in (Path(folder) / "restart").glob("restart.*.bin"):
        try:
            step = int(path.name.split(".")[1])
        except ValueError:
            continue
        if step in logged:
            steps.append(step)
    return sorted(steps)


def loop_state(folder: Path, step: int, fraction: float) -> dict:
    """The run loop's variables (peak, since, work) at ``step``, replayed from the series."""
    header, rows = read_series_rows(folder)
    k_step, k_force, k_disp, k_work = (header.index(c) for c in ("step", "force", "displacement", "work"))
    peak, since, work = 0.0, -1.0, 0.0
    for row in rows:
        if int(float(row[k_step])) > step:
            break
        force, displacement, work = float(row[k_force]), float(row[k_disp]), float(row[k_work])
        peak = max(peak, force)
        since = (since if since >= 0 else displacement) if force < fraction * peak else -1.0
    return {"peak": peak, "since": since, "work": work}


def resume(folder: str | Path, nprocs: int = 1, progress: bool = True, templates=None,
           report: bool = True) -> RunResult:
    """Continue an interrupted run from its last restart file (``lmpgel resume DIR``).

    A run is finished when its ``results.json`` has the runner's ``reason``;
    a report of a partial run never writes that file (it writes
    ``results.partial.json``), so looking at a killed run does not stop it
    from being resumed.
    """
    nprocs = check_nprocs(nprocs)
    folder = Path(folder)
    if not folder.is_dir():
        raise RunFolderError(f"{str(folder)!r} is not a folder; 'lmpgel resume' takes a run folder")
    if not is_run_folder(folder):
        raise RunFolderError(f"{str(folder)!r} is not an lmpgel run folder (no lmpgel parameters.json)")
    done = RunResult.load(folder)
    if done.reason:
        raise RunFolderError(f"run {str(folder)!r} is finished ({done.reason}); nothing to resume")
    points = restart_points(folder)
    if (folder / FAILED).exists() and not points:
        raise RunFolderError(f"run {str(folder)!r} failed before its first restart file ({FAILED}): nothing to "
                             f"resume; fix the cause and run it again ('lmpgel run' replaces this folder)")
    record = json.loads((folder / "parameters.json").read_text())
    scene = scene_from_spec(record["spec"])
    (folder / "results.partial.json").unlink(missing_ok=True)
    if not points:                                   # killed before the first restart: start again
        script = SCRIPT
        (folder / "series.txt").unlink(missing_ok=True)
        step = 0
    else:
        step = points[-1]
        state = loop_state(folder, step, scene.params.stop_fraction)
        header, rows = read_series_rows(folder)
        kept = [r for r in rows if int(float(r[0])) <= step]
        atomic_write(folder / "series.txt", "\n".join(" ".join(r) for r in [header] + kept) + "\n")
        script = f"in.resume.{step}.lammps"
        resume_info = {"restart_file": f"restart/restart.{step}.bin", "state": state, "step": step}
        atomic_write(folder / script, scene.render(user_templates=templates or template_folder(record),
                                                   resume=resume_info, versions=versions()))
    return finished(folder, _execute_timed(folder, script, step, nprocs, progress), report)


if __name__ == "__main__":
    sys.exit(_child(sys.argv[1:]))
