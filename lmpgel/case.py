"""The case a run folder holds and where it came from: its spec, its name, the versions and templates it was made with.

A case is what rebuilds a scene exactly (:func:`spec_of`, :func:`scene_from_spec`); its hash names the
default run folder (:func:`default_folder`), and two cases are compared parameter by parameter
(:func:`case_differences`) before a finished run is kept in place of a new one.
"""

from __future__ import annotations

import hashlib
import json
import re
import sys
from importlib import metadata
from pathlib import Path

from .files import jsonable
from .parameters import at_defaults
from .version import __version__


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
    return at_defaults(params, scene_class(scene_name).all_parameters())


def case_differences(there: dict, asked: dict, skip: tuple = ()) -> list[str]:
    """What differs between two scene specs ("wall_friction 0.5 there, 0.1 asked"), but for the scene
    parameters of ``skip`` (compared as resolved by the caller).

    A scene or material parameter the run there does not record ran at its default (:func:`with_defaults`;
    a material key added later, such as ``g_bond``): asked at its default, it is no difference.
    """
    from .materials import PARAMETERS as MATERIAL  # noqa: PLC0415
    if there["scene"] != asked["scene"]:
        return [f"scene {there['scene']} there, {asked['scene']} asked"]
    recorded = {"material": at_defaults(there["material"], MATERIAL),
                "params": with_defaults(asked["scene"], there["params"])}
    return [f"{key} {there[group].get(key)!r} there, {value!r} asked" for group in ("material", "params")
            for key, value in asked[group].items()
            if recorded[group].get(key) != value and not (group == "params" and key in skip)]


def template_folder(record: dict):
    """The template folder a run was rendered with (``parameters.json``; older folders kept a plain path)."""
    entry = record.get("templates")
    return entry.get("path") if isinstance(entry, dict) else entry
