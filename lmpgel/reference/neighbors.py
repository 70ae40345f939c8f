"""Touching pairs by a cell list, pure numpy.

Rebuilt every step (no skin): cells of side ``2 * max(radius)``, each
particle compared with its own cell and the half of the neighbouring cells
"ahead" of it, so every candidate pair appears once.
"""

from __future__ import annotations

import itertools

import numpy as np


def _half_offsets(dim: int) -> np.ndarray:
    offs = [o for o in itertools.product((-1, 0, 1), repeat=dim) if o > (0,) * dim]
    return np.array(offs, dtype=np.int64)


def touching_pairs(x: np.ndarray, radius: np.ndarray, dim: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs (a, b), a != b, with ``|x_a - x_b| < r_a + r_b``.

    Each unordered pair appears once (orientation arbitrary).
    """
    n = len(radius)
    if n < 2:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    pos = x[:, :dim]
    cell = 2.0 * float(radius.max())
    lo = pos.min(axis=0)
    c = np.floor((pos - lo) / cell).astype(np.int64)
    ncell = c.max(axis=0) + 3            # room for the +-1 offsets
    c += 1
    strides = np.cumprod(np.concatenate(([1], ncell[:-1])))
    key = c @ strides
    order = np.argsort(key, kind="stable")
    skey = key[order]
    nkeys = int(np.prod(ncell))
    start = np.searchsorted(skey, np.arange(nkeys + 1))
    count = start[1:] - start[:-1]

    a_list, b_list = [], []
    # same cell: pairs (p, q) with p before q in the sorted order
    cnt_self = count[key]
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n) - start[skey]
    m = cnt_self - rank[np.arange(n)] - 1             # partners after me in my cell
    a = np.repeat(np.arange(n), m)
    first = start[key] + rank + 1
    offs = np.arange(m.sum()) - np.repeat(np.cumsum(m) - m, m)
    b = order[np.repeat(first, m) + offs]
    a_list.append(a)
    b_list.append(b)
    # half of the neighbouring cells
    for off in _half_offsets(dim):
        nkey = key + off @ strides
        m = count[nkey]
        a = np.repeat(np.arange(n), m)
        offs = np.arange(m.sum()) - np.repeat(np.cumsum(m) - m, m)
        b = order[np.repeat(start[nkey], m) + offs]
        a_list.append(a)
        b_list.append(b)
    a = np.concatenate(a_list)
    b = np.concatenate(b_list)
    d = x[a] - x[b]
    rsq = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2]
    rs = radius[a] + radius[b]
    hit = rsq < rs * rs
    return a[hit], b[hit]
