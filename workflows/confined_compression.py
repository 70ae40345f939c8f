"""The confined compression of a gel (docs/poisson.md, "Confined compression"): the compression scene with its
side walls (``confined``) and without, the P-wave modulus against Young's.

    python workflows/confined_compression.py [--nu 0.45] [--resolution 2] [--dim 2] [--shape block]
        [--packing hexagonal] [--steps N] [--wall-kn-ratio 10] [--out DIR]

The gel E = 40 kPa, tensile strength 20 kPa, bonds unbreakable (as ``lmpgel calibrate``'s elastic pull makes them),
compressed between lubricated platens to platen strain 0.02 in ``--steps`` steps (default 40,000 x max(1, 2 mm / d)^2
in 2D, 20,000 in 3D: kinetic / strain energy below 0.03). Prints per run the scene's compressive modulus (its
linear fit: platen stress over platen strain) and the core's (platen stress over the axial strain of the middle
third of the sample, an affine fit to its particles' displacements in the dumps at platen strain 0.002-0.02), with
the core's lateral over axial strain, against the P-wave modulus M (confined: E / (1 - nu^2) in 2D plane stress,
E (1 - nu) / ((1 + nu) (1 - 2 nu)) in 3D) or E (unconfined). ``--wall-kn-ratio``: the platens' and side walls'
stiffness as a multiple of a bond's K_n (the material's, 10).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

import lmpgel
from lmpgel.analysis import FractureAnalysis
from lmpgel.analysis.readers import dump_files, read_dump, read_timeseries
from lmpgel.materials import material
from lmpgel.scenes import scene

#: Platen strain of the runs, and the range the core modulus is read over.
STRAIN, CORE_RANGE = 0.02, (0.002, 0.02)


def p_wave(nu: float, dim: int) -> float:
    """The P-wave modulus over E: 2D plane stress (a sheet free out of its plane) and 3D."""
    return 1 / (1 - nu**2) if dim == 2 else (1 - nu) / ((1 + nu) * (1 - 2 * nu))


def core(folder: Path) -> dict:
    """The core's modulus and lateral over axial strain: platen stress against the axial strain of the particles
    whose initial centres lie in the middle third of the platen gap and 80 % of the width (and depth)."""
    record = json.loads((folder / "parameters.json").read_text())
    gap, dim = record["geometry"]["platen_gap"], record["parameters"]["dim"]["value"]
    width = record["parameters"]["width"]["value"]
    series = read_timeseries(folder)[0]
    rows, mask = [], None
    for path in dump_files(folder):
        dump = read_dump(path)
        frame, n = dump["columns"], dim
        u = np.column_stack([frame[f"v_u{a}"] for a in "xyz"])
        x0 = np.column_stack([frame[a] for a in "xyz"]) - u
        if mask is None:
            middle = np.abs(x0[:, [0, 2]] - width / 2) < 0.4 * width
            mask = (np.abs(x0[:, 1] - gap / 2) < gap / 6) & middle[:, 0] & (middle[:, 1] if dim == 3 else True)
        gradient = np.linalg.lstsq(np.column_stack([x0[mask, :n], np.ones(mask.sum())]), u[mask, :n], rcond=None)[0]
        row = int(np.argmin(np.abs(series["step"].to_numpy() - dump["step"])))
        lateral = gradient[0, 0] if dim == 2 else (gradient[0, 0] + gradient[2, 2]) / 2
        rows.append((gradient[1, 1], lateral, series["stress"].iloc[row], series["strain"].iloc[row]))
    axial, lateral, stress, strain = np.array(rows).T
    used = (strain >= CORE_RANGE[0]) & (strain <= CORE_RANGE[1])
    return {"core_modulus": -float(np.polyfit(axial[used], stress[used], 1)[0]),
            "lateral_over_axial": float(np.polyfit(axial[used], lateral[used], 1)[0])}


def measure(nu: float, resolution: float, dim: int, confined: bool, out: Path, steps: int,
            wall_kn_ratio: float | None = None, **params) -> dict:
    """One elastic compression run: its folder, the scene's modulus and the core's (:func:`core`)."""
    gel = material({"youngs_modulus": 40.0, "tensile_strength": 20.0, "poisson_ratio": nu})
    params.update(dim=dim, resolution=resolution, confined=confined)
    built = scene("compression", gel, **params)
    bonds = built.bonds.bonds
    walls = {} if wall_kn_ratio is None else {"wall_kn_ratio": wall_kn_ratio}
    unbreakable = material({**bonds.as_dict(), "n_bond": 100 * bonds.kn, "s_bond": 100 * bonds.kn, "g_bond": 0.0,
                            **walls})
    stroke = STRAIN * built.params.height
    run = lmpgel.run("compression", unbreakable, out=out, progress=False, report=False, force=True, stroke=stroke,
                     step_budget=steps, output_interval=stroke / 100, dump_interval=stroke / 20,
                     stop_displacement=0.5 * stroke, restart_interval=0.0, **params)
    return {"folder": run.folder, "particles": built.sample.n_particles,
            "modulus": FractureAnalysis(run.folder).run().summary()["modulus"],
            "quasi_static": run.summary["quasi_static"]["max_kinetic_over_strain_energy_before_peak"], **core(run.folder)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--nu", type=float, default=0.45)
    parser.add_argument("--resolution", type=float, default=2.0)
    parser.add_argument("--dim", type=int, default=2, choices=(2, 3))
    parser.add_argument("--shape", default=None, choices=("cylinder", "block"), help="3D (the fcc lattice: block)")
    parser.add_argument("--packing", default="hexagonal", choices=("hexagonal", "random"))
    parser.add_argument("--steps", type=int, default=None)
    parser.add_argument("--wall-kn-ratio", type=float, default=None)
    parser.add_argument("--out", default="runs/confined-compression")
    args = parser.parse_args(argv)
    d, dim = args.resolution, args.dim
    steps = args.steps or (int(40000 * max(1.0, 2.0 / d) ** 2) if dim == 2 else 20000)
    params = {"packing": args.packing, **({"shape": args.shape} if args.shape else {})}
    name = f"nu{args.nu:g}-d{d:g}-{dim}d-{args.packing}" + (f"-{args.shape}" if args.shape else "") + (
        f"-walls{args.wall_kn_ratio:g}" if args.wall_kn_ratio else "")
    print(f"nu {args.nu:g}, {dim}D {args.packing}, {d:g} mm, {steps} steps; M = {p_wave(args.nu, dim):.4g} E")
    for confined in (True, False):
        r = measure(args.nu, d, dim, confined, Path(args.out) / name / ("confined" if confined else "free"), steps,
                    args.wall_kn_ratio, **params)
        expected = 40.0 * (p_wave(args.nu, dim) if confined else 1.0)
        print(f"  {'confined' if confined else 'unconfined'} ({r['particles']} particles, kinetic/strain "
              f"{r['quasi_static']:.3f}): modulus {r['modulus']:.4g} kPa ({100 * (r['modulus'] / expected - 1):+.2f} %"
              f" of {'M' if confined else 'E'}), core {r['core_modulus']:.4g} kPa "
              f"({100 * (r['core_modulus'] / expected - 1):+.2f} %), lateral / axial {r['lateral_over_axial']:+.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
