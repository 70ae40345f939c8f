"""``bond_style gel scale radii``: each bond's coefficients from its own geometry (docs/plugin.md).

With ``scale radii`` the ``bond_coeff`` K_n, K_s are moduli k and n_bond,
s_bond strengths sigma of the bond material; a bond between radii r_i, r_j
gets K = k A / L and strength sigma A with A = pi min(r)^2 (2D: 2 min(r)
per unit thickness) and L = r_i + r_j. So the break strain n_bond / (K_n L)
= sigma / k is the same for every bond, whatever its size. Prescribed
motion, closed forms, round-off tolerance (1e-9, as test_single_bond.py).
"""

from __future__ import annotations

import math

import pytest
from conftest import coeff_line

RTOL = 1e-9


def unequal_pair(pair_factory, dim, coeffs):
    """Radii 0.5 and 0.3, touching (L = 0.8), bonded with scale radii."""
    p = pair_factory(coeffs, dim=dim, separation=0.8, criterion="total scale radii", dt=0.01)
    p.cmd("set atom 2 diameter 0.6")
    return p


@pytest.mark.parametrize("dim, area", [(3, math.pi * 0.3**2), (2, 2 * 0.3)])
def test_stiffness_and_strength_follow_the_bond_geometry(pair_factory, dim, area):
    """Pulled at v = 0.009: F_n = (k A / L) v dt k_steps; breaks in tension when F_n >= sigma A
    (after 133.3 steps, whatever A: the strain at break is sigma / k)."""
    k, sigma, v, dt = 200.0, 3.0, 0.009, 0.01
    p = unequal_pair(pair_factory, dim, coeff_line(kn=k, ks=k, nbond=sigma, sbond=1e9))
    kn = k * area / 0.8
    per_step = kn * v * dt
    steps_to_break = math.ceil(sigma * area / per_step)
    assert sigma * area / per_step % 1 > 0.1, "break threshold not on a step"
    p.cmd("fix hold one move linear 0 0 0", f"fix pull two move linear {v!r} 0 0")
    p.run(steps_to_break - 1)
    fn = per_step * (steps_to_break - 1)
    _, force, engpot, b1, _, _ = p.bond_local()
    assert b1 == pytest.approx(fn, rel=RTOL)
    assert engpot == pytest.approx(fn**2 / (2 * kn), rel=RTOL)
    assert p.ebond() == pytest.approx(fn**2 / (2 * kn), rel=RTOL)
    p.run(1)
    assert (p.gel(3), p.gel(4), p.gel(5)) == (1.0, 0.0, 0.0)


def test_the_break_strain_is_the_same_for_small_and_large_bonds(pair_factory):
    """Two pairs of different sizes, the same coefficients: they break at the same strain sigma / k."""
    k, sigma, v, dt = 200.0, 3.0, 0.01, 0.01
    strains = []
    for radius in (0.5, 0.25):
        p = pair_factory(coeff_line(kn=k, ks=k, nbond=sigma, sbond=1e9), dim=3, radius=radius,
                         separation=2 * radius, criterion="total scale radii", dt=dt)
        p.cmd("fix hold one move linear 0 0 0", f"fix pull two move linear {v!r} 0 0")
        for step in range(1, 10000):
            p.run(1)
            if p.gel(3) == 1.0:
                break
        strains.append(v * dt * step / (2 * radius))
    assert strains[0] == pytest.approx(sigma / k, abs=v * dt / 0.5)
    assert strains[1] == pytest.approx(sigma / k, abs=v * dt / 0.25)


def test_scale_survives_a_restart(pair_factory, tmp_path):
    import lmpgel.lammps

    p = unequal_pair(pair_factory, 3, coeff_line(kn=200.0, ks=200.0))
    p.cmd("fix hold one move linear 0 0 0", "fix pull two move linear 0.01 0 0")
    p.run(10)
    p.cmd("unfix hold", "unfix pull", f"write_restart {tmp_path / 'r.bin'}")
    p.run(0)
    energy = p.ebond()
    lmp = lmpgel.lammps.start()
    try:
        for line in (f"read_restart {tmp_path / 'r.bin'}", "comm_modify vel yes", "thermo_style custom step ebond",
                     "thermo_modify norm no", "run 0"):
            lmp.command(line)
        assert lmp.get_thermo("ebond") == pytest.approx(energy, rel=1e-12)
    finally:
        lmp.close()


def test_an_unknown_scale_is_refused(pair_factory):
    with pytest.raises(Exception, match=r"scale must be 'none' or 'radii', got 'area'"):
        pair_factory(criterion="total scale area")
