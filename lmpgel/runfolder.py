"""Run folders: their layout, the case each holds (its hash), making one, reading one, keeping a finished one.

A run folder is the unit of provenance (signac's habit): it holds what ran
and what came out, and "done" is decided by what is on disk.

::

    <run>/in.lammps           the main script: set-up, then the run loop (runs unchanged with lmp -in in.lammps)
    <run>/in.chunk.lammps     the loop body, one output interval (the main script includes it; so does the runner)
    <run>/in.finish.lammps    what follows the loop: the breaks dump and the final restart file
    <run>/sample.data         the packing (atom_style bpm/sphere)
    <run>/parameters.json     every resolved parameter with its unit, the time-step record, versions
    <run>/log.lammps          the LAMMPS log (resumed runs append to it)
    <run>/series.txt          the time series as LAMMPS prints it (one row per output interval)
    <run>/timeseries.csv      the same rows, complete ones only, written atomically
    <run>/breaks.txt          every bond break event (step, ids, mode, position)
    <run>/dumps/              particle dumps (positions, radius, intact bonds, displacement)
    <run>/restart/            restart files at the restart interval, and final.bin
    <run>/results.json        the runner's record (stop reason, wall time ...) and the analysis' properties

:class:`RunFolder` reads a folder; the file-format readers it calls (pandas,
MDAnalysis) live in :mod:`lmpgel.analysis.readers` and are imported when first
used, so the runner and its MPI ranks never load them.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import os
import re
import shutil
import sys
import tempfile
from contextlib import contextmanager
from functools import cached_property
from importlib import metadata
from pathlib import Path

import numpy as np

try:
    import fcntl
except ImportError:         # not POSIX: run folders are not locked (runfolder.running)
    fcntl = None

from . import __version__
from .files import atomic_write, jsonable, make_staging_folder, write_json

SCRIPT = "in.lammps"
CHUNK_SCRIPT = "in.chunk.lammps"
FINISH_SCRIPT = "in.finish.lammps"
HOLD_SCRIPT = "in.hold.lammps"
SERIES = "series.txt"
RESULTS = "results.json"
PARTIAL_RESULTS = "results.partial.json"
FAILED = "failed.json"
#: What lmpgel writes at the top of a run folder: ``--force`` replaces a folder that holds nothing else.
RUN_FOLDER_ENTRIES = (SCRIPT, CHUNK_SCRIPT, FINISH_SCRIPT, HOLD_SCRIPT, "in.resume.*.lammps", "sample.data",
                      "parameters.json", "log.lammps", "log.cite", SERIES, "timeseries.csv", "timeseries.units.csv",
                      "breaks.txt", RESULTS, PARTIAL_RESULTS, "runtime.json", FAILED, "dumps", "restart", "report.html",
                      "figures", "results.csv", "comparison.json", "findings.json", "ensemble.csv", ".*.tmp")
UNITS = {"length": "mm", "mass": "kg", "time": "s", "force": "mN", "energy": "uJ", "stress": "kPa"}


class RunError(RuntimeError):
    """LAMMPS stopped with an error, or a run folder cannot be used."""


class RunFolderError(RunError):
    """A run folder that cannot be made or used (``--out``, ``--force``, ``resume DIR``): refused before
    anything runs (the CLI's exit code 2)."""


class RunReadError(RuntimeError):
    """A run folder, or one of its files, cannot be read; the message names the file."""


# -- the time series ---------------------------------------------------------
def read_series(path: str | Path) -> tuple[list[str], list[list[str]], bool]:
    """Header and complete rows of a time series, space (``series.txt``) or comma (``timeseries.csv``) separated.

    Rows are kept as printed (the runner copies them unchanged). A half-written
    last line (a record being written when the run stopped) is left out; that
    is the third value.

    Raises
    ------
    RunReadError
        an empty file, or a malformed line that is not the last.
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    if not lines or not lines[0].strip():
        raise RunReadError(f"{path}: empty file, no header line")
    header = lines[0].replace(",", " ").split()
    rows = []
    for number, line in enumerate(lines[1:], 2):
        words = line.replace(",", " ").split()
        if len(words) == len(header) and all(_is_number(w) for w in words):
            rows.append(words)
        elif number == len(lines):
            return header, rows, True
        else:
            raise RunReadError(f"{path}: line {number} is malformed ({len(words)} fields, {len(header)} expected)")
    return header, rows, False


def _is_number(word: str) -> bool:
    try:
        float(word)
    except ValueError:
        return False
    return True


def series_rows(folder: str | Path) -> tuple[list[str], list[list[str]]]:
    """Header and complete rows of a run's ``series.txt`` (none while LAMMPS has not written it)."""
    path = Path(folder) / SERIES
    if not path.exists() or not path.read_text().strip():
        return [], []
    header, rows, _ = read_series(path)
    return header, rows


def write_csv(folder: str | Path) -> int:
    """Copy the complete rows of ``series.txt`` to ``timeseries.csv`` atomically; return their number."""
    header, rows = series_rows(folder)
    if header:
        atomic_write(Path(folder) / "timeseries.csv", "\n".join(",".join(r) for r in [header] + rows) + "\n")
    return len(rows)


def write_units(folder: Path, columns: list[str]) -> Path:
    """``timeseries.units.csv``: the columns of ``timeseries.csv`` and one row of their units.

    ``pd.read_csv("timeseries.units.csv").iloc[0]`` maps each column to its unit.
    """
    units = RunFolder(folder).profile["columns"]          # the scene's profile in parameters.json
    return atomic_write(Path(folder) / "timeseries.units.csv",
                        ",".join(columns) + "\n" + ",".join(units.get(c, "") for c in columns) + "\n")


def restart_points(folder: str | Path) -> list[int]:
    """Steps of the restart files that have their series row (the states a run can resume from)."""
    _, rows = series_rows(folder)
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


# -- the case a folder holds -------------------------------------------------------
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


def spec_of(scene) -> dict:
    """What rebuilds the scene exactly (for resume), as ``parameters.json`` stores it (tuples become lists)."""
    return json.loads(json.dumps({"scene": scene.name, "material": {"name": scene.material.name,
                                                                     **scene.material.as_dict()},
                                  "params": scene.params.as_dict()}, default=jsonable))


def scene_from_spec(spec: dict):
    from .materials import Material  # noqa: PLC0415
    from .scenes import scene  # noqa: PLC0415
    values = dict(spec["material"])
    name = values.pop("name")
    return scene(spec["scene"], material=Material(values, name=name), **spec["params"])


def default_folder(scene, templates=None) -> Path:
    """``runs/<scene>-<material>-<dim>d-<hash of every parameter and of the template folder's content>``."""
    spec = spec_of(scene)
    if templates is not None:
        spec["templates"] = templates_digest(templates)
    digest = hashlib.sha1(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:8]
    return Path("runs") / f"{scene.name}-{safe_name(scene.material.name)}-{scene.dim}d-{digest}"


def with_defaults(scene_name: str, params: dict) -> dict:
    """``params`` with every parameter of the scene they lack at its default.

    A run folder records no parameter that came after it (nor, in its spec, one not given): lmpgel
    ran that one at its default.
    """
    from .scenes import scene_class  # noqa: PLC0415
    return {**{p.name: p.default for p in scene_class(scene_name).all_parameters()}, **params}


def case_differences(there: dict, asked: dict) -> list[str]:
    """What differs between two scene specs ("wall_friction 0.5 there, 0.1 asked").

    A scene parameter the run there does not record ran at its default (:func:`with_defaults`): asked
    at its default, it is no difference.
    """
    if there["scene"] != asked["scene"]:
        return [f"scene {there['scene']} there, {asked['scene']} asked"]
    recorded = {"material": there["material"], "params": with_defaults(asked["scene"], there["params"])}
    return [f"{key} {there[group].get(key)!r} there, {value!r} asked" for group in ("material", "params")
            for key, value in asked[group].items() if recorded[group].get(key) != value]


# -- making a folder ---------------------------------------------------------------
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


@contextmanager
def running(folder: Path):
    """Hold ``folder`` while this process runs it: no other lmpgel may replace or continue it meanwhile.

    An advisory lock on its ``parameters.json`` (``flock``), released when the run ends or its process
    dies: two workflows sharing a run folder replaced each other's running run before.

    Raises
    ------
    RunFolderError
        another process holds it.
    """
    with open(Path(folder) / "parameters.json", "rb") as handle:
        try:
            if fcntl is not None:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise RunFolderError(f"run folder {str(folder)!r} is being run by another lmpgel process right now; "
                                 f"wait for it to end, or give another folder") from None
        yield


def check_not_running(folder: Path) -> None:
    """Refuse a run folder that another process is running (:func:`running`)."""
    if (Path(folder) / "parameters.json").is_file():
        with running(folder):
            pass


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
        check_not_running(folder)
        if any(folder.iterdir()) and not failed_before_restart(folder):
            if not force:
                hint = (f", or 'lmpgel resume {folder}' to continue it" if is_run_folder(folder)
                        and not RunFolder(folder).finished else "")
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


def resume_script(step: int) -> str:
    """The main script of a resume from the restart file of ``step``."""
    return f"in.resume.{step}.lammps"


def scripts(scene, templates=None, resume: dict | None = None, versions_: dict | None = None) -> dict[str, str]:
    """The rendered scripts of a run by file name: the main script, and the loop body and finish it includes
    (and the held relaxation the loop body includes, if the run holds its loader).

    A resume's main script is ``in.resume.<step>.lammps`` (the set-up from the
    restart file, then the same loop); its loop files are rendered again (the
    same text, or the loop of today's templates for a folder made before the
    loop had files of its own).
    """
    versions_ = versions_ or versions()
    main = resume_script(resume["step"]) if resume else SCRIPT
    return {main: scene.render(user_templates=templates, resume=resume, versions=versions_),
            **{name: scene.render(user_templates=templates, versions=versions_, template=part)
               for name, part in ((CHUNK_SCRIPT, "parts/chunk.j2"), (FINISH_SCRIPT, "parts/finish.j2"),
                                  *(((HOLD_SCRIPT, "parts/hold.j2"),) if scene.hold else ()))}}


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
    found = versions()
    rendered = scripts(scene, templates, versions_=found)        # validation, rendering: may fail
    sample = scene.sample
    record = {
        "scene": scene.name, "title": scene.title(), "spec": spec_of(scene),
        "material": scene.material.describe(), "bond_law": scene.bonds.describe(), "parameters": scene.parameters(),
        "timestep": scene.timestep, "steps": scene.steps(), **scene.record(),   # profile and geometry
        "sample": {"particles": sample.n_particles, "bonds": sample.n_bonds,
                   "description": scene.sample_description()},
        "templates": ({"path": str(Path(templates).resolve()), "sha256": templates_digest(templates)}
                      if templates else None),
        "versions": found, "units": UNITS,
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
        for name, text in rendered.items():
            atomic_write(staging / name, text)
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


def finished_run(folder: str | Path, scene) -> "RunFolder | None":
    """The finished run of ``scene``'s case in ``folder`` (to keep instead of running it again), else ``None``.

    ``None`` for a folder that does not exist or holds no finished run (run it).

    Raises
    ------
    RunFolderError
        ``folder`` holds a finished run of another case (the message says what differs).
    """
    folder = Path(folder)
    if not is_run_folder(folder):
        return None
    run = RunFolder(folder)
    if not run.finished:
        return None
    differences = case_differences(run.record["spec"], spec_of(scene))
    # what an auto value resolves to can change with lmpgel (the fidelity presets, the held 3D puncture):
    # compare the resolved ones
    resolved = run.record.get("parameters", {})
    differences += [f"{key} {resolved[key]['value']!r} there, {getattr(scene, key)!r} asked"
                    for key in ("resolution", "step_budget", "hold_tolerance")
                    if key in resolved and resolved[key]["value"] != getattr(scene, key)]
    law = run.record.get("bond_law")        # how a gel maps to bonds can change too (a size table)
    if law is not None and law != json.loads(json.dumps(scene.bonds.describe(), default=jsonable)):
        differences.append("the bond law there is not the one this lmpgel makes of the gel")
    if differences:
        raise RunFolderError(f"{folder} holds a finished run of another case ({'; '.join(differences)}): "
                             f"delete it or choose another folder")
    return run


# -- reading a folder --------------------------------------------------------------
class RunFolder:
    """A run folder, read lazily (:func:`lmpgel.run` returns one). Every property names the file it failed on.

    Parameters
    ----------
    folder
        The run folder (made by :func:`lmpgel.run` / ``lmpgel run``).

    Example
    -------
    >>> run = RunFolder("runs/puncture-high-2d-1234abcd")      # doctest: +SKIP
    >>> run.summary["peak_force"], run.series[["displacement", "force"]].tail()   # doctest: +SKIP
    >>> u = run.universe()                                    # doctest: +SKIP
    >>> u.trajectory.ts.data["c_nbond"]                       # extra dump columns are kept
    """

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise RunReadError(f"{self.folder}: no such run folder")
        if not (self.folder / "parameters.json").exists():
            raise RunReadError(f"{self.folder / 'parameters.json'}: missing; {self.folder} is not an lmpgel run "
                               f"folder")

    def __repr__(self):
        return f"RunFolder({str(self.folder)!r}, reason={self.reason!r})"

    def _json(self, name: str, missing=None):
        path = self.folder / name
        if not path.exists():
            return missing
        try:
            return json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise RunReadError(f"{path}: not valid JSON ({exc})") from None

    @cached_property
    def record(self) -> dict:
        """``parameters.json``: every resolved parameter with its unit, the time step, the sample, versions."""
        return self._json("parameters.json")

    @cached_property
    def summary(self) -> dict:
        """``results.json`` (empty for a run that has not finished): the runner's record (``reason``,
        ``wall_time`` [s] ...) and the analysis' properties (units: ``summary["units"]``)."""
        return self._json(RESULTS, {})

    @property
    def reason(self) -> str | None:
        """Why the run stopped (``fracture``, ``stroke``, ``unloaded``); ``None`` if it has not finished."""
        return self.summary.get("reason")

    @property
    def finished(self) -> bool:
        return bool(self.reason)

    @property
    def stop_reason(self) -> str:
        return self.reason or "partial (no results.json: the run was stopped or is running)"

    def write_results(self, values: dict) -> Path:
        """Merge ``values`` into ``results.json``, atomically: the one writer of that file.

        ``results.json`` with a ``reason`` is what "finished" means, and only the
        runner gives one. Into a run that has not finished (killed, or running)
        the values go to ``results.partial.json`` instead, so that looking at a
        killed run does not keep it from being resumed.
        """
        if "reason" not in values and not self.finished:
            return write_json(self.folder / PARTIAL_RESULTS, values, fsync=False)
        merged = {**self.summary, **values}
        path = write_json(self.folder / RESULTS, merged)
        self.summary = merged
        return path

    def parameter(self, name: str, default=None):
        """The resolved value of a scene parameter (``dim``, ``resolution``, ``punch_width`` ...)."""
        entry = self.record.get("parameters", {}).get(name)
        if isinstance(entry, dict) and "value" in entry:
            return entry["value"]
        return self.record.get("spec", {}).get("params", {}).get(name, default)

    @property
    def scene(self) -> str:
        return self.record["scene"]

    @cached_property
    def profile(self) -> dict:
        """How the run's scene is analysed and drawn (``parameters.json``, ``profile``;
        :class:`lmpgel.scenes.profile.Profile` as a mapping)."""
        if "profile" in self.record:
            return self.record["profile"]
        from .scenes import scene_class  # noqa: PLC0415   (a run folder made before profiles were written)
        return scene_class(self.scene).profile(self.dim).as_dict()

    @cached_property
    def geometry(self) -> dict:
        """The scene's resolved geometry (``parameters.json``, ``geometry``: punch, clamps, platens ...)."""
        if "geometry" in self.record:
            return self.record["geometry"]
        return scene_from_spec(self.record["spec"]).geometry()     # a folder made before geometries were written

    @property
    def material(self) -> str:
        return self.record.get("spec", {}).get("material", {}).get("name", "?")

    @property
    def dim(self) -> int:
        return int(self.parameter("dim", 2))

    @property
    def label(self) -> str:
        """A short label for legends: ``high``, ``low`` (with the folder name if needed)."""
        return self.material

    @cached_property
    def _series(self):
        from .analysis.readers import read_timeseries  # noqa: PLC0415
        return read_timeseries(self.folder)

    @property
    def series(self):
        """The complete rows of the time series as a pandas DataFrame; ``.attrs["units"]`` maps each column to
        its unit (also in ``timeseries.units.csv``; docs/scenes.md)."""
        return self._series[0]

    @property
    def series_info(self) -> dict:
        """Which file the series was read from, its ``rows``, and whether a half-written last row was dropped."""
        return self._series[1]

    @cached_property
    def breaks(self):
        """Bond breaks (``breaks.txt``) as a DataFrame, or ``None`` if the run did not write them."""
        from .analysis.readers import read_breaks  # noqa: PLC0415
        return read_breaks(self.folder)

    @cached_property
    def sample(self) -> dict:
        """Atoms and the initial bonds of ``sample.data``."""
        from .analysis.readers import read_data_file  # noqa: PLC0415
        return read_data_file(self.folder / "sample.data")

    @property
    def dumps(self) -> list[Path]:
        from .analysis.readers import dump_files  # noqa: PLC0415
        return dump_files(self.folder)

    def frame(self, index: int) -> dict:
        """Dump ``index`` (Python indexing over :attr:`dumps`) as a dict (step, origin, columns)."""
        from .analysis.readers import read_dump  # noqa: PLC0415
        files = self.dumps
        if not files:
            raise RunReadError(f"{self.folder / 'dumps'}: no particle dumps")
        return read_dump(files[index])

    def frames(self) -> list[dict]:
        """Every complete dump, in step order (a truncated last dump of a killed run is left out)."""
        from .analysis.readers import read_dump  # noqa: PLC0415
        frames, files = [], self.dumps
        for k, path in enumerate(files):
            try:
                frames.append(read_dump(path))
            except RunReadError:
                if k == len(files) - 1:
                    break
                raise
        return frames

    def universe(self):
        """An MDAnalysis Universe over ``sample.data`` (topology, bonds) and the dumps (trajectory).

        ``u.atoms.radii`` are the particle radii [mm] and ``u.atoms.masses``
        the masses [kg] LAMMPS integrated (with the run's ``mass_scale``;
        divide by ``record["timestep"]["mass_scale"]`` for the gel's own; 2D
        discs stand for the sample ``thickness``). Extra per-atom dump columns
        (``radius``, ``c_nbond``, ``v_ux`` ...) are kept in
        ``u.trajectory.ts.data``. Note that MDAnalysis shifts dump
        coordinates so that the box starts at the origin; :meth:`frame`
        keeps LAMMPS's own coordinates.
        """
        from .analysis.readers import universe  # noqa: PLC0415
        return universe(self.folder, self.dumps, self.sample["radius"], self.masses())

    def masses(self) -> np.ndarray:
        """Mass [kg] of every particle (id order) as LAMMPS integrated it: gel density x area x thickness
        (2D discs) or x volume (3D spheres), times the run's mass scale."""
        r = self.sample["radius"]
        density = self.record["material"]["density"]["value"]
        scale = self.record["timestep"]["mass_scale"]
        if self.dim == 2:
            return density * float(self.parameter("thickness", 1.0)) * np.pi * r**2 * scale
        return density * 4.0 / 3.0 * np.pi * r**3 * scale

    # -- derived quantities ---------------------------------------------------
    def displacement_at_step(self, step: int) -> float:
        """The loading displacement [mm] at ``step`` (linear in time: constant speed)."""
        table = self.series
        return float(np.interp(step, [0, *table["step"]], [0.0, *table["displacement"]]))

    def broken_by(self, step: int) -> np.ndarray:
        """Initial bonds (rows of ``sample['bonds']``) broken at or before ``step``; needs ``breaks.txt``."""
        bonds = self.sample["bonds"]
        broken = np.zeros(len(bonds), dtype=bool)
        if self.breaks is None or bonds.size == 0:
            return broken
        done = self.breaks[self.breaks["step"] <= step]
        key = bonds[:, 0] * (bonds.max() + 1) + bonds[:, 1]
        gone = np.minimum(done["id_i"], done["id_j"]) * (bonds.max() + 1) + np.maximum(done["id_i"], done["id_j"])
        return np.isin(key, gone.to_numpy())
