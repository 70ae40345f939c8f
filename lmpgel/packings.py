"""Packings of the scenes' samples: rectangles (2D), blocks and cylinders (3D).

Two kinds, each in 2D and 3D:

- ``random``: a dense, random, polydisperse packing (radii uniform between
  ``r_min`` and ``radius_ratio * r_min``, reproducible by ``seed``), made by
  placing the particles at random in the container at three quarters of
  their size, then inflating them in steps, each time removing the overlaps
  by minimising the harmonic overlap energy (FIRE) until no overlap exceeds
  1e-3 of the smallest radius; radii are finally shrunk by the residual so
  that no two particles overlap. In a container only a few particles wide
  the packing may jam before full size; the particles then stay a little
  smaller (the mean diameter is what the sample reports).
- ``hexagonal``: the regular packing of equal particles (2D triangular
  lattice with rows along x; 3D face-centred cubic), cut to the shape.

Coordinates: x across, y along the sample's long (loading) axis, z the
depth in 3D; the sample's lower face lies on y = 0 and its lower-left
corner at the origin. A 3D cylinder has its axis along y, centred at
x = z = radius.

Bonds are made between touching neighbours: pairs whose gap is at most
``bond_gap`` times their contact distance (0 for lattices, which touch
exactly; a small tolerance for random packings, where neighbours left a
tiny gap by the relaxation are touching for any practical purpose). A bond
is stress free in its initial configuration (the bond law is incremental),
so a gap costs nothing.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .samples import Sample, face_centred_cubic, hexagonal, touching_pairs

#: Packing fraction the random relaxation aims at, below random close packing
#: (about 0.84 for 2D polydisperse discs, 0.64 for spheres, less in small
#: containers) so that it converges.
RANDOM_FRACTION = {2: 0.81, 3: 0.58}
#: Default relative gap tolerance for bonding in random packings.
RANDOM_BOND_GAP = 0.05

SHAPES = {2: ("rectangle",), 3: ("block", "cylinder")}


def _check_size(width, height, depth, diameter, dim, radius_ratio=1.0):
    sizes = {"width": width, "height": height} | ({"depth": depth} if dim == 3 else {})
    for name, value in sizes.items():
        if not value > 0:
            raise ValueError(f"sample {name} = {value!r} mm must be > 0")
    if not diameter > 0:
        raise ValueError(f"particle diameter (resolution) = {diameter!r} mm must be > 0")
    largest = diameter * 2 * radius_ratio / (1 + radius_ratio)
    smallest = min(sizes.values())
    if largest * 2 > smallest:
        raise ValueError(f"particles of diameter up to {largest:g} mm do not fit twice across the sample's "
                         f"smallest size {smallest:g} mm: use a finer resolution")


def inside(positions, radii, shape, width, height, depth=None):
    """Mask of particles lying wholly inside the shape (2D rectangle, 3D block or cylinder)."""
    x, y, z = positions.T
    ok = (y - radii >= -1e-12) & (y + radii <= height + 1e-12)
    if shape == "cylinder":
        radius = width / 2
        ok &= np.hypot(x - radius, z - radius) + radii <= radius + 1e-12
    else:
        ok &= (x - radii >= -1e-12) & (x + radii <= width + 1e-12)
        if shape == "block":
            ok &= (z - radii >= -1e-12) & (z + radii <= depth + 1e-12)
    return ok


def lattice_packing(dim: int, width: float, height: float, diameter: float,
                    shape: str | None = None, depth: float | None = None) -> Sample:
    """Equal particles on the hexagonal (2D) or fcc (3D) lattice, cut to the shape."""
    shape = shape or SHAPES[dim][0]
    depth = width if (dim == 3 and depth is None) else depth
    _check_size(width, height, depth, diameter, dim)
    if dim == 2:
        nx = int(np.floor(width / diameter + 1e-9)) + 1
        ny = int(np.floor((height - diameter) / (diameter * np.sqrt(3) / 2) + 1e-9)) + 1
        lattice = hexagonal(nx, ny, diameter)
    else:
        a = diameter * np.sqrt(2)
        lattice = face_centred_cubic(*(int(np.ceil(s / a)) + 1 for s in (width, height, depth)), diameter)
    positions = lattice.positions + diameter / 2
    if dim == 2:
        positions[:, 2] = 0.0
    keep = inside(positions, lattice.radii, shape, width, height, depth)
    return _sample(positions[keep], lattice.radii[keep], dim, bond_gap=1e-6)


def random_packing(dim: int, width: float, height: float, diameter: float,
                   shape: str | None = None, depth: float | None = None,
                   radius_ratio: float = 2.0, seed: int = 0,
                   fraction: float | None = None, bond_gap: float = RANDOM_BOND_GAP,
                   max_iterations: int = 20000) -> Sample:
    """Dense random polydisperse packing of mean diameter ``diameter`` [mm].

    Parameters
    ----------
    radius_ratio
        Largest to smallest radius, in [1, 2]; radii are uniform between.
    seed
        Random seed: the same arguments give the same packing.
    fraction
        Packing fraction aimed at (default :data:`RANDOM_FRACTION`).
    bond_gap
        Pairs closer than ``(1 + bond_gap)`` times their contact distance are bonded.
    """
    shape = shape or SHAPES[dim][0]
    if shape not in SHAPES[dim]:
        raise ValueError(f"shape {shape!r} is not available in {dim}D; choose from {', '.join(SHAPES[dim])}")
    if not 1.0 <= radius_ratio <= 2.0:
        raise ValueError(f"radius_ratio = {radius_ratio!r}: must be in [1, 2]")
    depth = width if (dim == 3 and depth is None) else depth
    _check_size(width, height, depth, diameter, dim, radius_ratio)
    rng = np.random.default_rng(seed)
    fraction = RANDOM_FRACTION[dim] if fraction is None else fraction
    r_min = diameter / (1 + radius_ratio)        # mean radius = diameter / 2
    if dim == 2:
        volume, particle = width * height, lambda r: np.pi * r**2
    elif shape == "cylinder":
        volume, particle = np.pi * (width / 2) ** 2 * height, lambda r: 4 / 3 * np.pi * r**3
    else:
        volume, particle = width * height * depth, lambda r: 4 / 3 * np.pi * r**3
    mean_size = np.mean(particle(r_min * (1 + (radius_ratio - 1) * rng.random(100000))))
    n = max(1, int(round(fraction * volume / mean_size)))
    radii = np.sort(r_min * (1 + (radius_ratio - 1) * rng.random(n)))[::-1]
    positions = _random_points(rng, n, dim, shape, width, height, depth)
    positions, scale = _grow(positions, radii, dim, shape, width, height, depth, max_iterations)
    radii = radii * scale
    # remove the last residual overlaps by shrinking every radius a little
    pairs = cKDTree(positions).query_pairs(2 * radii.max(), output_type="ndarray")
    if len(pairs):
        i, j = pairs.T
        ratio = np.linalg.norm(positions[j] - positions[i], axis=1) / (radii[i] + radii[j])
        radii = radii * min(1.0, ratio.min())
    return _sample(positions, radii, dim, bond_gap)


def _sample(positions, radii, dim, bond_gap):
    bonds = touching_pairs(positions, radii, tolerance=bond_gap)
    return Sample(positions, radii, bonds, dim=dim)


def _random_points(rng, n, dim, shape, width, height, depth):
    points = np.zeros((n, 3))
    if shape == "cylinder":
        radius = width / 2
        rho = radius * np.sqrt(rng.random(n))
        angle = 2 * np.pi * rng.random(n)
        points[:, 0] = radius + rho * np.cos(angle)
        points[:, 2] = radius + rho * np.sin(angle)
    else:
        points[:, 0] = width * rng.random(n)
        if dim == 3:
            points[:, 2] = depth * rng.random(n)
    points[:, 1] = height * rng.random(n)
    return points


def _wall_forces(positions, radii, dim, shape, width, height, depth):
    """Overlap of each particle with the container walls, as a restoring force (unit stiffness)."""
    force = np.zeros_like(positions)
    y = positions[:, 1]
    below, above = np.maximum(radii - y, 0.0), np.maximum(y + radii - height, 0.0)
    force[:, 1] += below - above
    overlap = below + above
    if shape == "cylinder":
        radius = width / 2
        dx, dz = positions[:, 0] - radius, positions[:, 2] - radius
        rho = np.maximum(np.hypot(dx, dz), 1e-300)
        out = np.maximum(rho + radii - radius, 0.0)
        force[:, 0] -= out * dx / rho
        force[:, 2] -= out * dz / rho
        overlap = np.maximum(overlap, out)
    else:
        axes = [(0, width)] + ([(2, depth)] if dim == 3 else [])
        for axis, size in axes:
            c = positions[:, axis]
            lo, hi = np.maximum(radii - c, 0.0), np.maximum(c + radii - size, 0.0)
            force[:, axis] += lo - hi
            overlap = np.maximum(overlap, np.maximum(lo, hi))
    return force, overlap


def _grow(positions, radii, dim, shape, width, height, depth, max_iterations):
    """Inflate the particles from a loose state to full size, relaxing overlaps at each stage.

    Returns positions and the radius scale reached: 1, unless the packing
    jammed first (a container only a few particles wide), in which case the
    particles keep the largest size at which their overlaps could be removed.
    """
    scale, step = 0.75, 0.05
    positions, converged = _relax(positions, radii * scale, dim, shape, width, height, depth, max_iterations)
    while scale < 1.0 and step > 1e-3:
        trial = min(1.0, scale * (1 + step))
        moved, converged = _relax(positions, radii * trial, dim, shape, width, height, depth, 800)
        if converged:
            positions, scale = moved, trial
        else:
            step /= 2
    return positions, scale


def _squares(d, dim):
    """Row sums of squares of ``d``, as einsum forms them (2D: z = 0, so two products suffice)."""
    if dim == 2:
        return d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
    return np.einsum("ij,ij->i", d, d)


def _relax(positions, radii, dim, shape, width, height, depth, max_iterations):
    """Remove overlaps: FIRE minimisation of the harmonic overlap energy (pairs and container walls).

    Returns the positions and whether no overlap exceeds 1e-3 of the smallest
    radius (within ``max_iterations``); the caller removes what is left by
    shrinking the radii.
    """
    x = positions.copy()
    n = len(radii)
    v = np.zeros_like(x)
    skin = 0.3 * radii.min()
    tolerance = 1e-3 * radii.min()
    dt, dt_max, alpha, n_positive = 0.05, 0.3, 0.1, 0
    reference = first = second = contact = None      # the pair list, rebuilt when a particle moved skin / 2
    for _ in range(max_iterations):
        if reference is None or np.abs(x - reference).max() > skin / 2:
            reference = x.copy()
            pairs = cKDTree(x).query_pairs(2 * radii.max() + skin, output_type="ndarray")
            gap = x[pairs[:, 1]] - x[pairs[:, 0]]       # keep the pairs within their own reach: the
            reach = radii[pairs[:, 0]] + radii[pairs[:, 1]] + skin     # same touching pairs, in the same order
            pairs = pairs[np.einsum("ij,ij->i", gap, gap) < reach * reach]
            first, second = pairs[:, 0].copy(), pairs[:, 1].copy()
            contact = radii[first] + radii[second]
        force, worst = _wall_forces(x, radii, dim, shape, width, height, depth)
        worst = worst.max(initial=0.0)
        if len(first):
            d = np.take(x, second, axis=0) - np.take(x, first, axis=0)     # take: 3 x faster than x[second]
            distance = np.sqrt(_squares(d, dim))
            overlap = contact - distance
            touching = np.flatnonzero(overlap > 0)
            if len(touching):
                overlap = overlap[touching]
                worst = max(worst, overlap.max())
                i, j, d = first[touching], second[touching], np.take(d, touching, axis=0)
                scale = overlap / np.maximum(distance[touching], 1e-300)
                for axis in range(dim):
                    push = scale * d[:, axis]
                    force[:, axis] -= np.bincount(i, weights=push, minlength=n)
                    force[:, axis] += np.bincount(j, weights=push, minlength=n)
        if worst < tolerance:
            return x, True
        # FIRE (Bitzek et al. 2006): steer the velocity along the force, stop on uphill
        power = np.einsum("ij,ij->", force, v)
        if power > 0:
            f_norm = np.sqrt(np.einsum("ij,ij->", force, force))
            v_norm = np.sqrt(np.einsum("ij,ij->", v, v))
            v = (1 - alpha) * v + alpha * v_norm * force / max(f_norm, 1e-300)
            n_positive += 1
            if n_positive > 5:
                dt, alpha = min(dt * 1.1, dt_max), alpha * 0.99
        else:
            v[:] = 0.0
            dt, alpha, n_positive = dt * 0.5, 0.1, 0
        v += dt * force
        x += dt * v
    return x, False


def packing(kind: str, dim: int, width: float, height: float, diameter: float,
            shape: str | None = None, depth: float | None = None, **options) -> Sample:
    """The sample of a scene: ``kind`` is ``random`` or ``hexagonal`` (fcc in 3D)."""
    if kind == "random":
        return random_packing(dim, width, height, diameter, shape=shape, depth=depth, **options)
    if kind in ("hexagonal", "lattice"):
        return lattice_packing(dim, width, height, diameter, shape=shape, depth=depth)
    raise ValueError(f"packing {kind!r} unknown; choose random or hexagonal")


def coordination(sample: Sample) -> float:
    """Mean number of bonds per particle."""
    return 2 * sample.n_bonds / max(sample.n_particles, 1)
