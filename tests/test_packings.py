"""Packings: reproducible, overlap free, inside their shape, bonded between touching neighbours."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from lmpgel.packings import coordination, inside, lattice_packing, packing, random_packing

CASES = [
    dict(dim=2, width=20.0, height=30.0, diameter=2.0),
    dict(dim=3, width=24.0, height=30.0, diameter=6.0, shape="cylinder"),
    dict(dim=3, width=24.0, height=30.0, diameter=6.0, shape="block", depth=24.0),
]


def min_gap_ratio(sample):
    pairs = cKDTree(sample.positions).query_pairs(2 * sample.radii.max(), output_type="ndarray")
    i, j = pairs.T
    return (np.linalg.norm(sample.positions[j] - sample.positions[i], axis=1) / (sample.radii[i] + sample.radii[j])).min()


@pytest.mark.parametrize("case", CASES, ids=["2d", "3d-cylinder", "3d-block"])
def test_random_packing_is_dense_overlap_free_and_reproducible(case):
    a = random_packing(**case, seed=3)
    b = random_packing(**case, seed=3)
    c = random_packing(**case, seed=4)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.bonds, b.bonds)
    assert not np.array_equal(a.positions[: len(c.radii)], c.positions[: len(a.radii)])
    assert min_gap_ratio(a) >= 1 - 1e-12, "no two particles overlap"
    shape = case.get("shape", "rectangle")
    r_tol = a.radii + 1e-3 * a.radii.min()          # relaxation tolerance at the walls
    assert inside(a.positions, r_tol - 2e-3 * a.radii.min(), shape, case["width"], case["height"], case.get("depth")).all()
    ratio = a.radii.max() / a.radii.min()
    assert 1.5 < ratio <= 2.0 + 1e-9
    assert 2 * a.radii.mean() == pytest.approx(case["diameter"], rel=0.05)
    # bonds join near-touching pairs only, and the packing is well connected
    i, j = a.bonds.T
    gap = np.linalg.norm(a.positions[j] - a.positions[i], axis=1) / (a.radii[i] + a.radii[j]) - 1
    assert gap.max() <= 0.05 + 1e-12
    assert coordination(a) > (3.8 if case["dim"] == 2 else 4.0)


def test_radius_ratio_one_gives_equal_discs():
    s = random_packing(2, 16.0, 16.0, 2.0, radius_ratio=1.0, seed=0)
    assert np.allclose(s.radii, s.radii[0])


@pytest.mark.parametrize("dim, shape, bonds_per_particle", [(2, None, 6), (3, "block", 12), (3, "cylinder", 12)])
def test_lattice_packings_touch_exactly(dim, shape, bonds_per_particle):
    s = lattice_packing(dim, 20.0, 24.0, 2.0, shape=shape)
    assert inside(s.positions, s.radii, shape or ("rectangle" if dim == 2 else "block"), 20.0, 24.0, 20.0).all()
    counts = np.bincount(s.bonds.ravel(), minlength=s.n_particles)
    assert counts.max() == bonds_per_particle
    i, j = s.bonds.T
    assert np.allclose(np.linalg.norm(s.positions[j] - s.positions[i], axis=1), 2.0)


def test_hexagonal_fills_the_papers_rectangle():
    s = packing("hexagonal", 2, 60.0, 80.0, 2.0)
    assert s.positions[:, 0].min() == pytest.approx(1.0) and s.positions[:, 1].min() == pytest.approx(1.0)
    assert s.positions[:, 0].max() <= 59.0 + 1e-9 and s.positions[:, 1].max() <= 79.0 + 1e-9
    assert s.n_particles > 0.85 * 60 * 80 / (np.sqrt(3) / 2 * 4)


@pytest.mark.parametrize("kwargs, message", [
    (dict(dim=2, width=60.0, height=80.0, diameter=50.0), "do not fit"),
    (dict(dim=2, width=-1.0, height=80.0, diameter=2.0), "width"),
    (dict(dim=2, width=60.0, height=80.0, diameter=0.0), "diameter"),
    (dict(dim=2, width=60.0, height=80.0, diameter=2.0, radius_ratio=3.0), "radius_ratio"),
    (dict(dim=2, width=60.0, height=80.0, diameter=2.0, shape="cylinder"), "shape"),
])
def test_impossible_geometry_is_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        random_packing(**kwargs)
