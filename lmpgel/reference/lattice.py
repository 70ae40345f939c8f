"""A 2D hexagonal lattice and the kernel's cost per bond-step.

Used for performance measurements (the benchmark script lives elsewhere):
:func:`bond_step_ns` times the bond kernel alone on a bonded hexagonal
lattice, the geometry of the performance anchors in DESIGN.md.
"""

from __future__ import annotations

import time

import numpy as np

from .gel_bond import GelBondCoeffs


def hex_lattice_2d(nx: int, ny: int, radius: float = 0.5e-3):
    """Touching discs on a hexagonal lattice and the bonds between neighbours.

    Returns
    -------
    x
        (nx*ny, 3) positions [m], z = 0.
    bonds
        (B, 3) rows ``(a, b, 1)``, each nearest-neighbour pair once.
    """
    d = 2.0 * radius
    jj, ii = np.meshgrid(np.arange(ny), np.arange(nx), indexing="ij")
    xs = d * (ii + 0.5 * (jj % 2))
    ys = d * np.sqrt(3.0) / 2.0 * jj
    x = np.stack((xs.ravel(), ys.ravel(), np.zeros(xs.size)), axis=1)
    idx = (jj * nx + ii)
    pairs = []
    # east neighbour
    pairs.append(np.stack((idx[:, :-1].ravel(), idx[:, 1:].ravel()), axis=1))
    # north neighbours: even rows connect to (i-1, i), odd rows to (i, i+1)
    for row in range(ny - 1):
        a = idx[row]
        b = idx[row + 1]
        if row % 2 == 0:
            pairs.append(np.stack((a, b), axis=1))
            pairs.append(np.stack((a[1:], b[:-1]), axis=1))
        else:
            pairs.append(np.stack((a, b), axis=1))
            pairs.append(np.stack((a[:-1], b[1:]), axis=1))
    p = np.concatenate(pairs)
    bonds = np.column_stack((p, np.ones(len(p), dtype=np.int64)))
    return x, bonds


def bench_bond_step(sample, steps: int = 20, seed: int = 0) -> float:
    """The kernel's wall time per bond-step [ns] on a given sample.

    ``sample`` is anything with ``positions`` (N, 3), ``radii`` (N,),
    ``bonds`` (B, 2) zero-based pairs and ``dim`` (e.g. a
    ``lmpgel.samples.Sample``). The particles get small random velocities
    and spins and are advanced ``steps`` steps, bonds only.
    """
    from .system import from_arrays  # noqa: PLC0415 (avoid a cycle)

    x = np.asarray(sample.positions, dtype=float)
    dim = int(sample.dim)
    rng = np.random.default_rng(seed)
    v = np.zeros_like(x)
    v[:, :dim] = rng.normal(scale=1e-3, size=(len(x), dim))
    w = np.zeros_like(x)
    if dim == 2:
        w[:, 2] = rng.normal(scale=1.0, size=len(x))
    else:
        w[:] = rng.normal(scale=1.0, size=w.shape)
    pairs = np.asarray(sample.bonds, dtype=np.int64).reshape(-1, 2)
    bonds = np.column_stack((pairs, np.ones(len(pairs), dtype=np.int64)))
    coeffs = GelBondCoeffs(9e3, 9e3, 9e3, 9e3, 0.01, 0.01, 30.0, 1.0)
    system = from_arrays(x, np.asarray(sample.radii, dtype=float), v=v, omega=w, density=1e3,
                         dt=1e-7, dim=dim, bonds=bonds, bond_coeffs=coeffs)
    system.setup()
    t0 = time.perf_counter()
    for _ in range(steps):
        system.advance()
    return (time.perf_counter() - t0) / (len(pairs) * steps) * 1e9


def bond_step_ns(nx: int = 100, ny: int = 100, nsteps: int = 50, seed: int = 0,
                 contact: bool = False) -> dict:
    """Measure the reference kernel's cost in ns per bond-step.

    A hexagonal lattice of ``nx * ny`` discs with random small velocities
    and spins is advanced ``nsteps`` steps (bonds only unless ``contact``).

    Returns
    -------
    dict with ``n_particles``, ``n_bonds``, ``nsteps``, ``seconds``,
    ``ns_per_bond_step`` and ``ns_per_atom_step``.
    """
    from .system import from_arrays  # noqa: PLC0415 (avoid a cycle)
    from .granular import GranularContact  # noqa: PLC0415

    r = 0.5e-3
    x, bonds = hex_lattice_2d(nx, ny, r)
    rng = np.random.default_rng(seed)
    v = np.zeros_like(x)
    v[:, :2] = rng.normal(scale=1e-3, size=(len(x), 2))
    w = np.zeros_like(x)
    w[:, 2] = rng.normal(scale=1.0, size=len(x))
    coeffs = GelBondCoeffs(9e3, 9e3, 9e3, 9e3, 0.0, 0.0, 30.0, 1.0)
    system = from_arrays(x, r, v=v, omega=w, density=1e3, dt=1e-7, dim=2, bonds=bonds,
                         bond_coeffs=coeffs,
                         contact=GranularContact(1e4, 0.0, mu=0.5) if contact else None)
    system.setup()
    t0 = time.perf_counter()
    for _ in range(nsteps):
        system.advance()
    sec = time.perf_counter() - t0
    nb = len(bonds)
    return {"n_particles": len(x), "n_bonds": nb, "nsteps": nsteps, "seconds": sec,
            "ns_per_bond_step": sec / (nb * nsteps) * 1e9,
            "ns_per_atom_step": sec / (len(x) * nsteps) * 1e9}
