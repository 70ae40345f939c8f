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

import hashlib
import json
import os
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

SCRIPT = "in.lammps"
PROGRESS_TAG = "@@lmpgel-progress"


class RunError(RuntimeError):
    """LAMMPS stopped with an error, or a run folder cannot be used."""


# -- files ----------------------------------------------------------------
def atomic_write(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` so that readers see the old file or the new one, never half of it."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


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
def default_folder(scene) -> Path:
    """``runs/<scene>-<material>-<dim>d-<hash of every parameter>``."""
    spec = json.dumps(spec_of(scene), sort_keys=True, default=_jsonable)
    digest = hashlib.sha1(spec.encode()).hexdigest()[:8]
    return Path("runs") / f"{scene.name}-{scene.material.name}-{scene.dim}d-{digest}"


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


def prepare(scene, out: str | Path | None = None, force: bool = False, templates=None) -> Path:
    """Render the scene and create its run folder (nothing is created if anything fails).

    Raises
    ------
    FileExistsError
        if ``out`` exists and is not empty, unless ``force``.
    """
    folder = Path(out) if out is not None else default_folder(scene)
    if folder.exists() and any(folder.iterdir()) and not force:
        raise FileExistsError(f"run folder {str(folder)!r} exists; use --force (force=True) to overwrite it, "
                              f"or 'lmpgel resume {folder}' to continue it")
    script = scene.render(user_templates=templates, versions=versions())   # validation, rendering: may fail
    sample = scene.sample
    record = {
        "scene": scene.name, "title": scene.title(), "spec": spec_of(scene),
        "material": scene.material.describe(), "parameters": scene.parameters(),
        "timestep": scene.timestep, "steps": scene.steps(),
        "sample": {"particles": sample.n_particles, "bonds": sample.n_bonds,
                   "description": scene.sample_description()},
        "templates": str(templates) if templates else None, "versions": versions(),
        "units": {"length": "mm", "mass": "kg", "time": "s", "force": "mN", "energy": "uJ", "stress": "kPa"},
    }
    folder.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=folder.parent, prefix=f".{folder.name}."))
    try:
        (staging / "dumps").mkdir()
        (staging / "restart").mkdir()
        sample.write_lammps_data(staging / "sample.data", density=scene.material.density)
        atomic_write(staging / SCRIPT, script)
        write_json(staging / "parameters.json", record)
        if folder.exists():
            shutil.rmtree(folder)
        os.replace(staging, folder)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return folder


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
        """The time series as a pandas DataFrame (units in ``parameters.json`` / docs/scenes.md)."""
        import pandas as pd  # noqa: PLC0415
        return pd.read_csv(self.folder / "timeseries.csv")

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
              resumed_from: list | None = None) -> dict:
    record = json.loads((folder / "parameters.json").read_text())
    header, rows = read_series_rows(folder)
    table = {name: [float(r[k]) for r in rows] for k, name in enumerate(header)}
    summary = {"reason": reason, "wall_time": wall_time, "nprocs": nprocs, "rows": len(rows),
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
    """tqdm bar over steps, with displacement and force."""

    def __init__(self, enabled: bool, label: str):
        self.bar, self.enabled, self.label = None, enabled, label

    def __call__(self, step, max_steps, displacement, force):
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm  # noqa: PLC0415
            self.bar = tqdm(total=max_steps, unit="step", desc=self.label, dynamic_ncols=True)
        self.bar.update(step - self.bar.n)
        self.bar.set_postfix_str(f"u={displacement:.3f} mm F={force:.4g} mN", refresh=False)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def execute(folder: str | Path, script: str = SCRIPT, nprocs: int = 1, progress: bool = True) -> dict:
    """Run a prepared folder's script, serially in this process or under ``mpiexec -n nprocs``."""
    folder = Path(folder)
    bar = _Progress(progress, folder.name)
    try:
        if nprocs <= 1:
            return run_script(folder, script, bar)
        return _run_mpi(folder, script, nprocs, bar)
    finally:
        bar.close()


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
        Overwrite an existing run folder.
    templates
        A folder of templates that take precedence over the packaged ones.
    params
        Scene parameters (``dim``, ``resolution``, ``speed``, ...; see docs/scenes.md).

    Example
    -------
    >>> result = lmpgel.run("tensile", "low", resolution=4.0)     # doctest: +SKIP
    >>> result.summary["strain_at_peak"]                          # doctest: +SKIP
    """
    from .scenes import Scene, scene as make_scene  # noqa: PLC0415
    built = scene if isinstance(scene, Scene) else make_scene(scene, material, **params)
    folder = prepare(built, out, force=force, templates=templates)
    started = time.perf_counter()
    outcome = execute(folder, SCRIPT, nprocs, progress)
    summary = summarise(folder, outcome["reason"], time.perf_counter() - started, nprocs, outcome["lammps_version"])
    return finished(folder, summary, report)


def finished(folder: Path, summary: dict, report: bool) -> RunResult:
    """The result of a finished run; with ``report``, its report.html and figures are written too.

    A report that fails does not fail the run: everything the run computed is
    on disk already, and ``lmpgel report DIR`` can be run again.
    """
    if report:
        from .report import report as write_report  # noqa: PLC0415
        try:
            write_report(folder)
        except Exception as exc:  # noqa: BLE001 - the run itself succeeded
            print(f"lmpgel: the run finished but its report failed ({exc}); "
                  f"retry with: lmpgel report {folder}", file=sys.stderr)
    return RunResult(folder, summary)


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
    """Continue an interrupted run from its last restart file (``lmpgel resume DIR``)."""
    folder = Path(folder)
    if not (folder / "parameters.json").exists():
        raise RunError(f"{str(folder)!r} is not an lmpgel run folder (no parameters.json)")
    done = RunResult.load(folder)
    if done.summary:
        raise RunError(f"run {str(folder)!r} is finished ({done.reason}); nothing to resume")
    points = restart_points(folder)
    record = json.loads((folder / "parameters.json").read_text())
    scene = scene_from_spec(record["spec"])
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
        atomic_write(folder / script, scene.render(user_templates=templates or record.get("templates"),
                                                   resume=resume_info, versions=versions()))
    started = time.perf_counter()
    outcome = execute(folder, script, nprocs, progress)
    summary = summarise(folder, outcome["reason"], time.perf_counter() - started, nprocs,
                        outcome["lammps_version"], resumed_from=[step])
    return finished(folder, summary, report)


if __name__ == "__main__":
    sys.exit(_child(sys.argv[1:]))
