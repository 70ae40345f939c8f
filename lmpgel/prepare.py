"""Making a run folder: its rendered scripts, its record, its files; and keeping a finished run of the same case.

:func:`prepare` renders the scene and writes the whole folder in a staging folder that replaces the
target in one step (nothing is created if anything fails); :func:`finished_run` is the finished run of
the same case that a new run may keep instead.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path

from .case import case_differences, default_folder, spec_of, templates_digest, versions
from .fidelity import expected_error
from .files import atomic_write, jsonable, make_staging_folder, write_json
from .guard import check_out, is_run_folder, record_written
from .layout import CHUNK_SCRIPT, FINISH_SCRIPT, HOLD_SCRIPT, SCRIPT, RunFolderError, resume_script
from .runfolder import RunFolder
from .units import MODEL


def write_units(folder: Path, columns: list[str]) -> Path:
    """``timeseries.units.csv``: the columns of ``timeseries.csv`` and one row of their units.

    ``pd.read_csv("timeseries.units.csv").iloc[0]`` maps each column to its unit.
    """
    units = RunFolder(folder).profile["columns"]          # the scene's profile in parameters.json
    return atomic_write(Path(folder) / "timeseries.units.csv",
                        ",".join(columns) + "\n" + ",".join(units.get(c, "") for c in columns) + "\n")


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
    every file under it is lmpgel's (:func:`check_out`); a folder of a run
    that failed before its first restart file (``failed.json``) is replaced
    without it.

    Raises
    ------
    FileExistsError
        if ``out`` holds a run, unless ``force``.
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
        "versions": found, "units": MODEL,
        # what the fidelity study measured for this case: known now (results.json copies it)
        "expected_error": expected_error(scene),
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
        record_written(staging, ())                 # none yet beyond the layout: a report adds its files
        if folder.exists():
            if any(folder.iterdir()):
                check_out(folder, force)            # again, just before: nothing of a user's is lost
            shutil.rmtree(folder)
        try:
            os.replace(staging, folder)
        except OSError as exc:        # made meanwhile by another process: ENOTEMPTY, EEXIST
            raise RunFolderError(f"run folder {str(folder)!r} was made by another process while this run was "
                                 f"prepared ({exc.strerror}); give another folder with --out") from None
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return folder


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
    differences = case_differences(run.record["spec"], spec_of(scene), skip=scene.follows_gel)
    # what an auto value resolves to can change with lmpgel (the fidelity presets, the held 3D puncture, the
    # tensile clamps of a gel with the volumetric term, rigid before auto): compare the resolved ones
    resolved = run.record.get("parameters", {})
    differences += [f"{key} {resolved[key]['value']!r} there, {getattr(scene, key)!r} asked"
                    for key in ("resolution", "step_budget", "hold_tolerance", *scene.follows_gel)
                    if key in resolved and resolved[key]["value"] != getattr(scene, key)]
    law = run.record.get("bond_law")        # how a gel maps to bonds can change too (a size table)
    if law is not None and law != json.loads(json.dumps(scene.bonds.describe(), default=jsonable)):
        differences.append("the bond law there is not the one this lmpgel makes of the gel")
    if differences:
        raise RunFolderError(f"{folder} holds a finished run of another case ({'; '.join(differences)}): "
                             f"delete it or choose another folder")
    return run
