"""The ``lmpgel`` command line: a thin layer over :func:`lmpgel.run` and :func:`lmpgel.resume`.

::

    lmpgel run [SCENE] [--material high|low|FILE] [--dim 2|3] [--resolution MM] [--fidelity draft|default|fine]
               [--np N [--np-exact]] [--out DIR] [--set key=value ...] [--templates DIR] [--force] [--quiet] [--no-report]
    lmpgel resume DIR [--np N [--np-exact]] [--quiet] [--no-report] [--force]
    lmpgel parameters [SCENE]      every key --set accepts, with unit, default and range

SCENE is one of the registered scenes (lmpgel.scenes.scene_names(); default
puncture); ``lmpgel run --help`` lists them.
    lmpgel report RUN_DIR [RUN_DIR ...] [--experiment FILE.csv] [--out DIR]
    lmpgel calibrate --modulus 40kPa --fracture-strain 0.5 [...] --out gel.toml   (lmpgel/calibrate.py)
    lmpgel --version

Exit codes: 0 done; 2 an input refused before anything ran (one line on
stderr naming the parameter, file or folder); 1 LAMMPS stopped with an
error (the run folder is kept, marked failed); 130 interrupted (resumable).
"""

from __future__ import annotations

import argparse
import sys

from .version import __version__
from .fidelity import LEVELS, POST_PEAK, error_text, post_peak_lines
from .parameters import ParameterError
from .guard import lmpgel_command
from . import calibrate
from .report import cli as report_cli

#: The scene ``lmpgel run`` and ``lmpgel parameters`` take without one.
DEFAULT_SCENE = "puncture"
#: A run estimated to take longer than this [s] states its steps and wall time before it starts.
LONG_RUN = 300.0


class _Once(argparse.Action):
    """Store an option's value and refuse a second one (argparse would keep the last one silently)."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = namespace.__dict__.setdefault("_given_once", {})
        if self.dest in given:
            raise ParameterError(f"{option_string} given twice ({given[self.dest]!r} and {values!r}); give it once")
        given[self.dest] = values
        setattr(namespace, self.dest, values)


def _scene_argument(parser: argparse.ArgumentParser, scenes: tuple[str, ...], what: str) -> None:
    parser.add_argument("scene", nargs="?", default=DEFAULT_SCENE, choices=scenes, metavar="SCENE",
                        help=f"{what}: {', '.join(scenes)} (default: {DEFAULT_SCENE})")


def _parser() -> argparse.ArgumentParser:
    from .scenes import scene_names  # noqa: PLC0415
    scenes = scene_names()
    parser = argparse.ArgumentParser(prog="lmpgel", description="Hydrogel fracture tests (bonded DEM on LAMMPS).")
    parser.add_argument("--version", action="version", version=f"lmpgel {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="render and run a scene in a new run folder")
    _scene_argument(run, scenes, "the test to run")
    run.add_argument("--material", default="high", action=_Once,
                     help="high, low (the paper's presets) or a TOML/JSON file")
    run.add_argument("--dim", type=int, choices=(2, 3), action=_Once, help="2 (default) or 3")
    run.add_argument("--resolution", action=_Once, help="mean particle diameter [mm] (default: the fidelity's for a "
                     "gel by measured properties, else 2 in 2D, 6 in 3D)")
    run.add_argument("--fidelity", choices=LEVELS, action=_Once, help="numerical preset (default: default): the "
                     "step budget and, for a gel by measured properties, the resolution (docs/studies/fidelity.md); an "
                     "explicit --resolution or --set step_budget=N wins over it")
    run.add_argument("--np", type=int, default=1, dest="nprocs", action=_Once,
                     help="MPI ranks (default 1: in-process); at most as many as cores are idle")
    run.add_argument("--np-exact", action="store_true", help="start --np ranks even on busy cores")
    run.add_argument("--out", action=_Once, metavar="DIR",
                     help="run folder (default runs/<scene>-<material>-<dim>d-<hash>)")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                     help="any scene or material parameter (see 'lmpgel parameters'), a number in its unit or "
                          "with its own (youngs_modulus=40 or =0.04MPa, docs/units.md); repeatable")
    run.add_argument("--templates", action=_Once, metavar="DIR",
                     help="a folder of templates that take precedence over the packaged ones")
    run.add_argument("--force", action="store_true",
                     help="replace an existing run folder (only one lmpgel made, holding nothing else)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.add_argument("--no-report", action="store_true",
                     help="no report.html and figures (results.json still gets the fracture properties)")
    resume = commands.add_parser("resume", help="continue an interrupted run from its last restart file")
    resume.add_argument("folder")
    resume.add_argument("--np", type=int, default=1, dest="nprocs", action=_Once,
                        help="MPI ranks (default 1); at most as many as cores are idle")
    resume.add_argument("--np-exact", action="store_true", help="start --np ranks even on busy cores")
    resume.add_argument("--quiet", action="store_true")
    resume.add_argument("--no-report", action="store_true")
    resume.add_argument("--force", action="store_true",
                        help="with no restart file, start again from step 0 even where that replaces what the run "
                             "computed")
    params = commands.add_parser("parameters", help="list the parameters of a scene and of materials")
    _scene_argument(params, scenes, "the scene whose parameters to list")
    report_cli.add_parser(commands)
    calibrate.add_parser(commands)
    return parser


def _until(quasi_static: dict) -> str:
    """What the quasi-static check was judged before: the peak force, or the profile's point (a first failure)."""
    until = quasi_static.get("judged_until", "peak")
    return "peak" if until == "peak" else f"{until.replace('_', ' ')} point"


def _run(args) -> int:
    from . import runner  # noqa: PLC0415
    from .materials import material  # noqa: PLC0415
    from .scenes import scene  # noqa: PLC0415
    from .materials import with_overrides  # noqa: PLC0415
    from .scenes.settings import split_settings  # noqa: PLC0415
    scene_values, material_values = split_settings(args.scene, args.set)
    for key in ("dim", "resolution", "fidelity"):
        option = getattr(args, key)
        if option is not None:
            if key in scene_values:
                raise ParameterError(f"{key} given twice (--{key} {option} and --set {key}={scene_values[key]}); "
                                     f"give it once")
            scene_values[key] = option
    mat = material(args.material)
    if material_values:
        mat = with_overrides(mat, material_values)
    built = scene(args.scene, material=mat, **scene_values)
    nprocs = runner.ranks_to_use(args.nprocs, args.np_exact)
    _announce_long(built, nprocs)
    result = runner.run(built, out=args.out, nprocs=nprocs, force=args.force, templates=args.templates,
                        progress=not args.quiet, report=not args.no_report)
    _summary(result)
    return 0


def _announce_long(built, nprocs: int) -> None:
    """State a very long run's steps and wall time before it starts: its progress lines come every 5 % only.

    The estimate is the runner's measured wall time per particle-step (docs/studies/performance.md). A large
    packing is left to the runner, which announces it before building it.
    """
    from . import runner  # noqa: PLC0415
    from .units import factor  # noqa: PLC0415
    if built.estimated_particles() >= runner.LARGE_RUN:
        return
    steps = built.steps()["max_steps"]         # the packing and the time step, kept for the run
    particles = built.sample.n_particles
    seconds = runner.estimated_seconds(particles, steps, built.dim, bool(built.hold), nprocs)
    if seconds < LONG_RUN:
        return
    per_step = runner.SECONDS_PER_PARTICLE_STEP[built.dim]
    holds = f" x {runner.HELD_STEPS_FACTOR} for the held loader's relaxations" if built.hold else ""
    print(f"lmpgel: a long run: {particles:,} particles, up to {steps:,} steps{holds}: about "
          f"{runner.duration(seconds)} on {nprocs} core(s) (estimate at {per_step * factor('s', 'us'):.2g} us "
          f"per particle-step, docs/studies/performance.md; the run stops earlier after fracture; Ctrl-C stops it resumably)",
          file=sys.stderr, flush=True)


def _summary(result) -> None:
    """The lines a finished run prints: every number through :mod:`lmpgel.units`, as the report shows it."""
    from .report.html import peak_at_end, where_highest  # noqa: PLC0415
    from .units import number, quantity  # noqa: PLC0415
    s = result.summary
    resumed = f" (resumed from step {', '.join(map(str, s['resumed_from_steps']))})" if s.get("resumed") else ""
    print(f"lmpgel: {result.folder}: stopped ({s.get('reason')}) after {s.get('steps', 0)} steps, "
          f"{quantity(s.get('wall_time'), 's', 3)}{resumed}; {s.get('particles')} particles, {s.get('bonds')} bonds")
    if "peak_force" in s:
        qs = s["quasi_static"]
        notes = [] if s.get("fractured") else [f"{where_highest(s)}: no fracture"]
        if s.get("strain_at_peak") is not None:
            notes.append(f"stress {quantity(s['peak_stress'], 'kPa')} at strain {number(s['strain_at_peak'])}")
        highest = "peak force" if s.get("fractured") else "highest force"
        print(f"  {highest} {quantity(s['peak_force'], 'mN')} at {quantity(s['displacement_at_peak'], 'mm')}"
              f"{' (' + '; '.join(notes) + ')' if notes else ''}; "
              f"bonds intact {s['bonds_intact']} (broken: {s['broken_tension']} tension, {s['broken_shear']} shear)")
        for line in _measured_lines(s):
            print(f"  {line}")
        work = result.profile.get("work_to_depth") if hasattr(result, "profile") else None
        if work and s.get(work["name"]) is not None:      # what to quote of a serrated plateau (docs/reports.md)
            print(f"  {work['text']} ({quantity(s[work['name'] + '_depth'], 'mm')}): "
                  f"{quantity(s[work['name']], s['units'][work['name']])}")
        ratio = qs.get("max_kinetic_over_strain_energy_before_peak")
        verdict = ("ok" if qs["ok"] else "NOT quasi-static") if ratio is not None else \
            "no row with strain energy to judge"
        print(f"  time step {quantity(s['timestep'], 's')}, mass x {number(s['mass_scale'])}, remedy: {s['remedy']}; "
              f"quasi-static check: kinetic/strain energy <= {number(ratio, 3)} "
              f"before the {_until(qs)} ({verdict}, limit {number(qs['limit'])})")
        expected = s.get("expected_error")
        if expected:
            lines = [f"{name.replace('_', ' ')} {error_text(terms, name)}" for name, terms in expected.items()
                     if isinstance(terms, dict) and name not in ("measured_with", *POST_PEAK)]
            print(f"  expected error (fidelity {expected['fidelity']}, docs/studies/fidelity.md): {'; '.join(lines)}")
        after = [] if peak_at_end(s) and not s.get("fractured") else post_peak_lines(s)   # nothing came after it
        if after:
            print(f"  after the {_until(qs)}, with the spread the fidelity study measured (docs/reports.md, "
                  f"\"After the peak\"): {'; '.join(after)}")
        if s["reason"] == "unloaded":
            print("  the force fell with next to no bond broken: the sample slid, tipped over or buckled away "
                  "from the punch; no fracture (report.html shows the morphology)")
        if qs.get("max_kinetic_over_strain_energy_after_peak") is not None:
            after = number(qs["max_kinetic_over_strain_energy_after_peak"], 3)
            print(f"  after the {_until(qs)}: kinetic/strain energy <= {after} (reported, not judged: docs/scenes.md)")


def _measured_lines(s: dict) -> list[str]:
    """What a run measures besides its peak, where its scene measures it: the pure-shear fracture energy (or
    why it has none), the tensile Poisson ratio, and what a gel by toughness kept at this resolution."""
    from .report.html import POISSON_ROW  # noqa: PLC0415
    from .units import number, quantity  # noqa: PLC0415
    lines = []
    if s.get("fracture_energy") is not None:
        lines.append(f"fracture energy Gamma = W(lambda_c) h0 = {quantity(s['fracture_energy'], 'J/m^2')} "
                     f"(lambda_c {number(s['critical_stretch'])}, h0 {quantity(s['clamp_gap'], 'mm')})")
        if s.get("fracture_energy_note"):
            lines.append(s["fracture_energy_note"])
    elif s.get("unnotched_broke_first"):
        lines.append("fracture energy: none (the unnotched strip broke first: W at lambda_c is not the uncracked "
                     "strip's)")
    if s.get("poisson_ratio") is not None:
        lines.append(f"{POISSON_ROW[1]} {number(s['poisson_ratio'])}")
    if s.get("toughness_note"):
        lines.append(s["toughness_note"])
    return lines


def _resume(args) -> int:
    from . import runner  # noqa: PLC0415
    nprocs = runner.ranks_to_use(args.nprocs, args.np_exact)
    _summary(runner.resume(args.folder, nprocs=nprocs, progress=not args.quiet, report=not args.no_report,
                           force=args.force))
    return 0


def _parameters(args) -> int:
    from .materials import PARAMETERS as MATERIAL  # noqa: PLC0415
    from .parameters import parameter_table  # noqa: PLC0415
    from .scenes import scene_class  # noqa: PLC0415
    print(f"## {args.scene}\n\n{parameter_table(scene_class(args.scene).all_parameters())}\n")
    print(f"## material (presets: high, low)\n\n{parameter_table(MATERIAL)}")
    return 0


def main(argv: list[str] | None = None) -> int:
    from .render import TemplateError  # noqa: PLC0415
    from .layout import RunError, RunFolderError  # noqa: PLC0415
    from .runner import Interrupted  # noqa: PLC0415
    try:
        args = _parser().parse_args(argv)          # an option given twice is a ParameterError
        commands = {"run": _run, "resume": _resume, "parameters": _parameters, "report": report_cli.main,
                    "calibrate": calibrate.main}
        return commands[args.command](args)
    except (ParameterError, FileExistsError, TemplateError, RunFolderError) as exc:
        print(f"lmpgel: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:                     # a file or folder that cannot be read or written
        where = f" {exc.filename}" if exc.filename else ""
        print(f"lmpgel: error:{where} {exc.strerror or exc}", file=sys.stderr)
        return 2
    except RunError as exc:
        print(f"lmpgel: run failed: {exc}", file=sys.stderr)
        return 1
    except Interrupted as exc:
        if exc.folder is not None:
            print(f"lmpgel: interrupted; continue with: {lmpgel_command('resume', exc.folder)}", file=sys.stderr)
        else:
            print("lmpgel: interrupted before the run folder was made; nothing to resume", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("lmpgel: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
