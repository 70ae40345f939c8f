"""Rigid motions create no force, whatever the gap (DESIGN.md conventions, decision 2).

These invariants do not share the kernels' assumptions: a rigid motion of a
bonded pair, touching, gapped (bonded at 1.05 d) or stretched (bonded
touching, pulled to 1.05 d), must leave every stored force unchanged in
magnitude and carry it with the pair, and a free pair must conserve its
angular momentum. Lever arms equal to the radii (the old formula) fail
each of them by 1e-2 to 1 (ebond 3.08 instead of 0 for the gapped pair).

Motion is prescribed with ``fix move rotate``, which sets positions,
velocities and spins of an exact rigid rotation every step; the only error
left is the round-off of the projection of step 2, 1e-9 relative (as in
test_single_bond.py).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import coeff_line

RTOL = 1e-9
KN, KS = 1000.0, 1000.0


def rotate_all(p, centre, axis, angle, nsteps, fix_id="turn"):
    """Turn the whole pair rigidly by ``angle`` about ``axis`` through ``centre`` in nsteps."""
    period = 2.0 * math.pi * nsteps * p.dt / angle
    c = " ".join(repr(float(v)) for v in centre)
    a = " ".join(repr(float(v)) for v in axis)
    p.cmd(f"fix {fix_id} all move rotate {c} {a} {period!r}")
    p.run(nsteps)
    p.cmd(f"unfix {fix_id}")


def stretch(p, to, nsteps=50):
    """Pull atom 2 along x from the current separation to ``to`` (atom 1 held)."""
    x2 = p.atom("x", 2)[0]
    v = float((to - x2) / (nsteps * p.dt))
    p.cmd("fix hold one move linear 0 0 0", f"fix pull two move linear {v!r} 0 0")
    p.run(nsteps)
    p.cmd("unfix hold", "unfix pull")


@pytest.mark.parametrize("dim", [2, 3])
def test_gapped_pair_turned_rigidly_stays_unloaded(pair_factory, dim):
    """Bonded at 1.05 d, turned by 90 degrees about its midpoint: no force, no energy.

    With the radii as arms a shear force K_s gap pi/2 = 78.5 appears
    (ebond 3.08); with the arms to the middle of the gap it stays round-off.
    """
    p = pair_factory(coeff_line(kn=KN, ks=KS), dim=dim, separation=1.05, dt=1e-3)
    rotate_all(p, (0.525, 0.0, 0.0), (0, 0, 1), math.pi / 2, 1000)
    assert p.atom("x", 2)[:2] == pytest.approx([0.525, 0.525], abs=1e-9)
    assert abs(p.ebond()) < 1e-20
    assert np.abs(p.atom("f", 1)).max() < 1e-9 * KN


@pytest.mark.parametrize("dim", [2, 3])
def test_stretched_pair_turned_rigidly_keeps_its_energy(pair_factory, dim):
    """Bonded touching, stretched to 1.05 d (F_n = K_n 0.05), turned by 90 degrees:
    the energy stays F_n^2 / (2 K_n) = 1.25 (the radii as arms gave 4.33) and the
    force turns with the pair (from +x to +y on atom 1)."""
    p = pair_factory(coeff_line(kn=KN, ks=KS), dim=dim, dt=1e-3)
    stretch(p, 1.05)
    fn = KN * 0.05
    assert p.ebond() == pytest.approx(fn**2 / (2 * KN), rel=RTOL)
    rotate_all(p, (0.525, 0.0, 0.0), (0, 0, 1), math.pi / 2, 1000)
    assert p.ebond() == pytest.approx(fn**2 / (2 * KN), rel=RTOL)
    assert p.atom("f", 1) == pytest.approx([0.0, fn, 0.0], rel=RTOL, abs=1e-9 * fn)


def test_3d_twist_carries_the_stored_shear(pair_factory):
    """A bond sheared along y, turned rigidly by 90 degrees about its own axis (x):
    the stored shear turns with it, to z (DESIGN.md decision 2); without the
    twist rotation it stayed along y."""
    w, dt = 0.1, 1e-3
    p = pair_factory(coeff_line(kn=KN, ks=KS), dim=3, separation=1.05, dt=dt)
    # equal spins about z, both about their own centres: pure shear along -y on atom 2
    period = 2 * math.pi / w
    p.cmd(f"fix s1 one move rotate 0 0 0 0 0 1 {period!r}",
          f"fix s2 two move rotate 1.05 0 0 0 0 1 {period!r}")
    p.run(100)
    p.cmd("unfix s1", "unfix s2")
    f1 = p.atom("f", 1)
    fs = KS * 1.05 * w * dt * 100
    assert f1 == pytest.approx([0.0, -fs, 0.0], rel=RTOL, abs=1e-12)
    energy = p.ebond()
    rotate_all(p, (0.525, 0.0, 0.0), (1, 0, 0), math.pi / 2, 2000)
    assert p.ebond() == pytest.approx(energy, rel=RTOL)
    # y turned by +90 degrees about x is z
    assert p.atom("f", 1) == pytest.approx([0.0, 0.0, -fs], rel=1e-6, abs=1e-6 * fs)


def angular_momentum(p) -> np.ndarray:
    """Total angular momentum about the origin: sum m x x v + I w (disc or sphere inertia)."""
    lmp = p.lmp
    n = lmp.extract_global("nlocal")
    x = np.array(lmp.numpy.extract_atom("x")[:n])
    v = np.array(lmp.numpy.extract_atom("v")[:n])
    w = np.array(lmp.numpy.extract_atom("omega")[:n])
    m = np.array(lmp.numpy.extract_atom("rmass")[:n])
    r = np.array(lmp.numpy.extract_atom("radius")[:n])
    factor = 0.5 if lmp.extract_setting("dimension") == 2 else 0.4
    return (m[:, None] * np.cross(x, v) + (factor * m * r * r)[:, None] * w).sum(axis=0)


@pytest.mark.parametrize("dim", [2, 3])
def test_free_spinning_stretched_pair_conserves_angular_momentum(pair_factory, dim):
    """A stretched, sheared, spinning pair left free under nve/sphere for 20,000 steps.

    Velocity Verlet conserves the total angular momentum exactly when the
    bond's forces and torques balance (t_i + t_j = r n x S with arms summing
    to r): the drift must be round-off, 1e-10 of |L|. With the radii as arms
    it drifted by 5e-3 (2D) and 8e-4 (3D)."""
    p = pair_factory(coeff_line(kn=KN, ks=KS, etan=1e-3, etas=1e-3), dim=dim, dt=2e-4)
    stretch(p, 1.05)
    wz = 2.0
    cx = 0.525
    p.cmd(f"velocity one set 0 {-wz * cx!r} 0", f"velocity two set 0 {wz * cx!r} 0",
          f"set atom 1 omega 0 0 {wz!r}", f"set atom 2 omega 0 0 {1.3 * wz!r}")
    if dim == 3:
        p.cmd("set atom 1 omega 0.7 -0.4 2.0", "velocity two set 0.01 1.05 0.3")
    p.cmd(f"fix integrate all nve/sphere{' disc' if dim == 2 else ''}")
    L0 = angular_momentum(p)
    p.run(20000)
    L1 = angular_momentum(p)
    assert p.gel(5) == 1.0
    assert np.linalg.norm(L1 - L0) < 1e-10 * np.linalg.norm(L0)
