"""The volumetric many-body term of the gel bond (docs/physics.md, "Volumetric term (option)").

Per particle ``i``, over its intact bonds of types with ``K_v > 0`` (``D`` the dimension, ``R_b`` a
bond's reference vector from ``i`` to its partner, ``x_j - x_i`` at the first evaluation that saw it,
``r_b`` the current one, ``r0_b = |R_b|``)::

    A_i = sum R_b R_b^T,  B_i = sum r_b R_b^T,  theta_i = J_i - 1,  J_i = det B_i / det A_i
    E_i = K_i V_i theta_i^2 / 2,  K_i = sum K_v r0^D / sum r0^D     (V_i: pi r_i^2 in 2D, 4/3 pi r_i^3 in 3D)

``J_i`` is the exact volume ratio of the star's affine fit ``F_i = B_i A_i^-1``; a star with
``det A_i <= DEGENERATE (tr A_i / D)^D`` has no term. Each bond carries ``(G_i + G_j) R_b`` on ``i`` (its
opposite on ``j``), ``G_i = K_i V_i theta_i cof(B_i) / det A_i``: the exact derivative of ``sum_i E_i``,
not central, rotation invariant. A bond broken in this step leaves its particles' sums; the energy they
lose is released.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# a star below this fraction of the det A of an isotropic star with its tr A is degenerate (no term):
# its stiffness K V tr(A^-1) stays within about 1 / DEGENERATE of the isotropic star's
DEGENERATE = 0.1


@dataclass
class VolumetricResult:
    """One evaluation: force on i of every bond ((B, 3), zero if not volumetric), energies."""

    force_i: np.ndarray
    energy: float        # sum_i E_i with the bonds intact after this step
    released: float      # the energy the bonds broken in this step took with them


def particle_volume(radius, dim: int) -> np.ndarray:
    """V_i of the term: the disc's area per unit thickness (2D) or the sphere's volume."""
    r = np.asarray(radius, dtype=float)
    return np.pi * r * r if dim == 2 else 4.0 / 3.0 * np.pi * r * r * r


def set_reference_vectors(state, k_v, x):
    """Bonds of volumetric types intact now and without a reference vector take their current one."""
    new = (state.btype > 0) & (k_v[np.maximum(state.btype, 0)] > 0.0) & ~state.R.any(axis=1)
    if new.any():
        state.R[new] = x[state.j[new]] - x[state.i[new]]


def star_sums(i, j, ref, cur, kv, n, dim):
    """Per particle (A, U = B - A, sum r0^D, sum K_v r0^D) over the bonds given (ref, cur: (B, 3) from i to j).

    Seen from j a bond is ``-cur`` with reference ``-ref``: the products are the same. ``U`` (of the
    displacements ``cur - ref``) rather than ``B`` keeps theta's relative precision at small strains.
    """
    both = np.concatenate((i, j))
    r0d = np.sqrt(np.einsum("ij,ij->i", ref, ref)) ** dim

    def per_particle(values):
        values = np.concatenate((values, values))
        if values.ndim == 1:
            return np.bincount(both, weights=values, minlength=n)
        cols = [np.bincount(both, weights=values[:, k], minlength=n) for k in range(values.shape[1])]
        return np.stack(cols, axis=1).reshape(n, dim, dim)

    def outer(u, v):
        return np.einsum("bp,bq->bpq", u[:, :dim], v[:, :dim]).reshape(len(u), dim * dim)

    return per_particle(outer(ref, ref)), per_particle(outer(cur - ref, ref)), per_particle(r0d), per_particle(kv * r0d)


def cofactor(b):
    """The cofactor matrices of (n, D, D) ``b``: d det / d b, also for a singular one."""
    if b.shape[1] == 2:
        return np.stack([np.stack([b[:, 1, 1], -b[:, 1, 0]], axis=1),
                         np.stack([-b[:, 0, 1], b[:, 0, 0]], axis=1)], axis=1)
    rows = [b[:, 0], b[:, 1], b[:, 2]]
    return np.stack([np.cross(rows[1], rows[2]), np.cross(rows[2], rows[0]), np.cross(rows[0], rows[1])], axis=1)


def regular(a) -> np.ndarray:
    """The stars that carry the term: det A above DEGENERATE times the isotropic star's of the same tr A."""
    dim = a.shape[1]
    return np.linalg.det(a) > DEGENERATE * (np.trace(a, axis1=1, axis2=2) / dim) ** dim


def volume_change(a, u):
    """``det(A + U) / det A - 1`` expanded in U (2D: cof A : U + det U; 3D: also cof U : A) over det A."""
    change = np.linalg.det(u) + np.einsum("npq,npq->n", cofactor(a), u)
    if a.shape[1] == 3:
        change = change + np.einsum("npq,npq->n", cofactor(u), a)
    return change / np.linalg.det(a)


def energies(sums, volume):
    """Per-particle E_i and G_i ((n, D, D)) from the sums (A, U, S0, Q); zero for a degenerate star."""
    a, u, s0, q = sums
    ok = regular(a)
    safe = np.where(ok[:, None, None], a, np.eye(a.shape[1]))
    theta = np.where(ok, volume_change(safe, u), 0.0)
    kvol = np.where(ok, q / np.where(ok, s0, 1.0), 0.0) * volume
    g = (kvol * theta / np.linalg.det(safe))[:, None, None] * cofactor(a + u)
    return 0.5 * kvol * theta * theta, g


def volumetric(state, k_v, x, radius, dim: int, types_before) -> VolumetricResult:
    """Forces and energies of the term; ``types_before``: the bond types before this step's breaks."""
    nb, n = len(state), len(x)
    force = np.zeros((nb, 3))
    kv = np.where(types_before > 0, k_v[np.maximum(types_before, 0)], 0.0)
    vol = kv > 0.0
    if not vol.any():
        return VolumetricResult(force, 0.0, 0.0)
    kept = vol & (state.btype > 0)
    gone = vol & ~kept
    d = x[state.j] - x[state.i]
    volume = particle_volume(radius, dim)

    def sums(mask):
        return star_sums(state.i[mask], state.j[mask], state.R[mask], d[mask], kv[mask], n, dim)

    keep_sums = sums(kept)
    e_after, g = energies(keep_sums, volume)
    released = 0.0
    if gone.any():
        gone_sums = sums(gone)
        touched = gone_sums[2] > 0.0
        e_before, _ = energies([k + s for k, s in zip(keep_sums, gone_sums)], volume)
        released = float(np.sum(e_before[touched] - e_after[touched]))
    pair = g[state.i[kept]] + g[state.j[kept]]
    force[kept, :dim] = np.einsum("bpq,bq->bp", pair, state.R[kept, :dim])
    return VolumetricResult(force, float(np.sum(e_after)), released)
