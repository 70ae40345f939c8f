"""The stability bound of velocity Verlet with explicit dashpots, and density scaling.

Analytic cases: for one mode of stiffness k, damping c, mass m the scheme
is stable for omega^2 dt^2 + 2 (c/m) dt < 4 (undamped: dt < 2/omega;
overdamped: dt < 2 m / c). Two equal discs joined by one bond (no
contacts, no walls) have the relative normal mode omega^2 = 2 K_n / m, so
the packing bound must be at least that.
"""

from __future__ import annotations

import numpy as np
import pytest

from lmpgel.materials import material
from lmpgel.samples import Sample
from lmpgel.timestep import Stability, masses, stability


def pair(dim=2):
    positions = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    return Sample(positions, np.array([1.0, 1.0]), np.array([[0, 1]]), dim=dim)


def test_limits_of_a_single_mode():
    undamped = Stability(lambda_k=4.0, lambda_c=0.0)
    assert undamped.limit() == pytest.approx(1.0)                       # 2 / omega, omega = 2
    overdamped = Stability(lambda_k=1.0, lambda_c=1e4)
    assert overdamped.limit() == pytest.approx(2.0 / 1e4, rel=1e-4)     # 2 m / c
    # density scaling: x f in mass -> limit x f (overdamped), x sqrt(f) (undamped)
    assert overdamped.limit(100.0) == pytest.approx(100 * overdamped.limit(), rel=1e-3)
    assert undamped.limit(100.0) == pytest.approx(10 * undamped.limit())
    f = overdamped.mass_scale_for(0.05)
    assert overdamped.limit(f) == pytest.approx(0.05) and overdamped.mass_scale_for(1e-9) == 1.0


@pytest.mark.parametrize("dim", [2, 3])
def test_bond_pair_bound_contains_the_normal_mode(dim):
    m = material("high", contact_kn_ratio=1e-9, contact_damping_time=0.0)
    st = stability(pair(dim), m, walls=False)
    mass = masses(pair(dim), m.density)[0][0]
    normal = 2 * m.kn / mass
    assert st.lambda_k >= normal * (1 - 1e-9)
    assert st.lambda_c == pytest.approx(m.eta_n * st.lambda_k, rel=0.05)  # stiffness-proportional dashpots
    assert st.lambda_k < 10 * normal


def test_the_papers_gel_is_overdamped_at_millimetre_scale():
    st = stability(pair(), material("high"))
    assert st.damping_ratio() > 100
    assert st.limit() < 1e-2 * st.undamped_limit()


def test_the_bound_is_deterministic():
    """Issue 11 item 10: ARPACK started from a random vector, so two runs of one spec differed (10th digit)."""
    from lmpgel.scenes import scene
    first, second = (scene("puncture", resolution=4.0).timestep for _ in range(2))   # > 400 DOFs: eigsh
    assert first["lambda_k"] > 0 and first == second          # bit for bit, every entry


def test_damping_factor_scales_the_bond_dashpots_only():
    """Per-bond factors on the bond dashpots (the damping another dashpot treatment leaves): ones change
    nothing; with contacts and walls undamped, lambda_c and the lowest mode's damping ratio are linear in
    a uniform factor (both are linear in C) and the stiffness is untouched."""
    from lmpgel.timestep import lowest_mode
    m = material("high", contact_damping_time=0.0, wall_damping_time=0.0)
    s = pair()
    ones, twos = (np.ones(1), np.ones(1)), (np.full(1, 2.0), np.full(1, 2.0))
    assert stability(s, m, walls=False, damping_factor=ones) == stability(s, m, walls=False)
    base, doubled = stability(s, m, walls=False), stability(s, m, walls=False, damping_factor=twos)
    assert doubled.lambda_k == base.lambda_k and doubled.lambda_c == pytest.approx(2 * base.lambda_c, rel=1e-12)
    on_wall = np.array([True, True])
    mode, twice = lowest_mode(s, m, supported=on_wall), lowest_mode(s, m, supported=on_wall, damping_factor=twos)
    assert twice.omega == mode.omega and twice.damping_ratio == pytest.approx(2 * mode.damping_ratio, rel=1e-9)
