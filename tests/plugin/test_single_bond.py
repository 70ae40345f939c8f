"""One gel bond against closed-form results (docs/physics.md; plugin: docs/plugin.md).

Motion is prescribed with ``fix move`` wherever possible, so the bond sees
exactly known kinematics and the incremental laws integrate exactly:
after k steps of constant rates, F_n = K_n v_n k dt, M = k_b w_b k dt,
F_s = K_s v_s k dt, up to the round-off of k additions. Those cases use a
relative tolerance of 1e-9 (round-off is ~1e-14; 1e-9 leaves room for the
sqrt-rescaling of step 2 applied every step). Break thresholds are chosen
half a step increment away from an integer number of steps, so the break
step is unambiguous.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import coeff_line, spin
from lammps import LMP_STYLE_LOCAL, LMP_TYPE_VECTOR

RTOL = 1e-9


@pytest.mark.parametrize(
    "dim, atom_style, mover",
    [
        (3, "bpm/sphere", 2),
        (3, "hybrid sphere bond", 1),
        (2, "bpm/sphere", 1),
        (2, "hybrid sphere bond", 2),
    ],
)
def test_constant_velocity_pull(pair_factory, dim, atom_style, mover):
    """Pull at constant speed v: F_n = K_n * elongation, dashpot eta_n K_n v on top.

    One atom held, the other moved along the bond axis (either atom, to check
    the atom-ID orientation): v_n = v exactly, so after k steps F_n = K_n v dt k
    and the force on the held atom is (F_n + eta_n K_n v) towards the other.
    n_bond = 5.05 with dF = 0.1 per step: F_n = 5.0 after step 50 (intact),
    5.1 at step 51 -> breaks in step 51 in tension (eq 4; the dashpot does not
    count), releases E = F_n^2 / (2 K_n) with F_n = 5.1, and exerts no force
    afterwards. Dissipation: eta_n K_n v^2 dt per step over steps 1..50.
    """
    kn, v, dt, etan = 100.0, 0.1, 0.01, 0.5
    p = pair_factory(coeff_line(kn=kn, nbond=5.05, etan=etan), dim=dim, dt=dt, atom_style=atom_style)
    held = 3 - mover
    sign = 1.0 if mover == 2 else -1.0  # the mover goes away from the held atom
    p.cmd(f"fix hold {'one' if held == 1 else 'two'} move linear 0 0 0")
    p.cmd(f"fix pull {'two' if mover == 2 else 'one'} move linear {sign * v!r} 0 0")

    p.run(50)
    elongation = p.atom("x", 2)[0] - p.atom("x", 1)[0] - 1.0
    assert elongation == pytest.approx(50 * v * dt, rel=1e-12)
    fn = kn * elongation
    total = fn + etan * kn * v
    # force on atom 1 points to atom 2 (+x) in tension
    assert p.atom("f", 1) == pytest.approx([total, 0.0, 0.0], rel=RTOL, abs=1e-12)
    assert p.atom("f", 2) == pytest.approx([-total, 0.0, 0.0], rel=RTOL, abs=1e-12)
    assert p.ebond() == pytest.approx(fn**2 / (2 * kn), rel=RTOL)
    dist, force, engpot, b1, b2, b3 = p.bond_local()
    assert dist == pytest.approx(1.0 + elongation, rel=1e-12)
    assert force == pytest.approx(-fn, rel=RTOL)  # LAMMPS sign: negative in tension
    assert engpot == pytest.approx(fn**2 / (2 * kn), rel=RTOL)
    assert (b1, b2, b3) == pytest.approx((fn, 0.0, 0.0), rel=RTOL, abs=1e-12)
    assert p.gel(1) == pytest.approx(50 * etan * kn * v**2 * dt, rel=RTOL)
    assert (p.gel(2), p.gel(3), p.gel(4), p.gel(5)) == (0.0, 0.0, 0.0, 1.0)
    assert len(p.events()) == 0

    p.run(1)
    assert np.all(p.atom("f", 1) == 0.0) and np.all(p.atom("f", 2) == 0.0)
    assert p.ebond() == 0.0
    fn_break = kn * 51 * v * dt
    assert p.gel(2) == pytest.approx(fn_break**2 / (2 * kn), rel=RTOL)
    assert (p.gel(3), p.gel(4), p.gel(5)) == (1.0, 0.0, 0.0)
    assert p.gel(1) == pytest.approx(50 * etan * kn * v**2 * dt, rel=RTOL)  # none in the break step
    (event,) = p.events()
    x1, x2 = p.atom("x", 1), p.atom("x", 2)
    assert event[:4].tolist() == [51.0, 1.0, 2.0, 1.0]
    assert event[4:] == pytest.approx((x1 + x2) / 2, rel=1e-12)

    p.run(20)  # gone for good, also over neighbor-list rebuilds
    assert np.all(p.atom("f", 1) == 0.0) and p.ebond() == 0.0
    assert len(p.events()) == 1 and len(p.bond_local()) == 0


def test_pure_relative_rotation(pair_factory):
    """Atom 2 spins about its own centre at w (z), atom 1 at rest: theta = w dt k.

    Bending (eq 1): M = k_b theta, k_b = K_n l_k^2 / 4, l_k = 2 lambda r.
    The contact point of atom 2 slides: v_s = -r w (y), so F_s = -K_s r theta (y).
    E = K_n l_k^2 theta^2 / 8 + K_s r^2 theta^2 / 2; force on 1 = F_s; torque on 1
    = r n x F_s + M = (K_n l_k^2 / 4 - K_s r^2) theta (z). Twist has no stiffness.
    """
    kn, ks, lam, r, w, dt, k = 100.0, 10.0, 0.8, 0.5, 0.1, 0.01, 40
    p = pair_factory(coeff_line(kn=kn, ks=ks, lam=lam), radius=r, dt=dt)
    p.cmd("fix hold one move linear 0 0 0")
    spin(p, "two", w, centre=(1.0, 0.0, 0.0))
    p.run(k)
    theta = w * dt * k
    lk = 2 * lam * r
    m = kn * lk**2 * theta / 4
    fs = ks * r * theta
    energy = kn * lk**2 * theta**2 / 8 + ks * r**2 * theta**2 / 2
    assert p.ebond() == pytest.approx(energy, rel=RTOL)
    assert p.atom("f", 1) == pytest.approx([0.0, -fs, 0.0], rel=RTOL, abs=1e-12)
    assert p.atom("torque", 1) == pytest.approx([0.0, 0.0, m - r * fs], rel=RTOL, abs=1e-12)
    _, force, engpot, b1, b2, b3 = p.bond_local()
    assert (force, b1) == (pytest.approx(0.0, abs=1e-12), pytest.approx(0.0, abs=1e-12))
    assert (engpot, b2, b3) == pytest.approx((energy, fs, m), rel=RTOL)

    # twisting (rotation about the bond axis) adds nothing
    p.cmd("unfix spin_two")
    p.cmd(f"fix twist two move rotate 1.0 0 0 1 0 0 {2 * math.pi / w!r}")
    p.run(10)
    assert p.ebond() == pytest.approx(energy, rel=RTOL)


@pytest.mark.parametrize("pre_normal, k_break", [(-2.0, 22), (0.5, 8)])
def test_shear_break_mohr_coulomb(pair_factory, pre_normal, k_break):
    """Shear under a normal pre-load: breaks when |F_s| >= s_bond - F_n tan(phi) (eq 5).

    First atom 2 is moved along the axis for 20 steps: F_n = pre_normal
    (compression -2.0, or tension 0.5 < n_bond). Then both atoms spin about
    their own centres at the same w: no bending (w_rel = 0), no normal rate,
    pure shear v_s = -(a_1 + a_2) w = -r w (y; the lever arms reach the middle
    of the gap, a_1 + a_2 = r, the pre-loaded separation 0.98 or 1.005):
    |F_s| = K_s r w dt k = 0.1 r k. s_bond = 1, phi = 30 deg: strength
    1 + 2 tan 30 = 2.155 -> k = 22 under compression (0.098 per step),
    1 - 0.5 tan 30 = 0.711 -> k = 8 under tension (0.1005). Mode: shear.
    """
    kn, ks, dt, w, nsteps_pre = 100.0, 100.0, 0.01, 0.1, 20
    p = pair_factory(coeff_line(kn=kn, ks=ks, nbond=1.0e3, sbond=1.0, phi=30.0), dt=dt)
    v = pre_normal / (kn * dt * nsteps_pre)
    p.cmd("fix hold one move linear 0 0 0", f"fix pre two move linear {v!r} 0 0")
    p.run(nsteps_pre)
    assert p.bond_local()[3] == pytest.approx(pre_normal, rel=RTOL)
    x2 = p.atom("x", 2)[0]
    p.cmd("unfix hold", "unfix pre")
    spin(p, "one", w, centre=(0.0, 0.0, 0.0))
    spin(p, "two", w, centre=(x2, 0.0, 0.0))
    p.run(k_break - 1)
    assert p.gel(5) == 1.0
    _, _, _, b1, b2, b3 = p.bond_local()
    assert (b1, b2, b3) == pytest.approx((pre_normal, 0.1 * x2 * (k_break - 1), 0.0), rel=RTOL,
                                         abs=1e-12)
    p.run(1)
    assert (p.gel(3), p.gel(4), p.gel(5)) == (0.0, 1.0, 0.0)
    (event,) = p.events()
    assert event[:4].tolist() == [nsteps_pre + k_break, 1.0, 2.0, 2.0]
    fs = 0.1 * x2 * k_break
    assert p.gel(2) == pytest.approx(pre_normal**2 / (2 * kn) + fs**2 / (2 * ks), rel=RTOL)


def test_rigid_rotation_keeps_energy(pair_factory):
    """Objectivity (eq 2 note): a pre-sheared pair turned rigidly by 90 degrees keeps E.

    Touching spheres (separation = r_1 + r_2) are sheared by equal spins
    (F_s = -3 y, E = F_s^2 / (2 K_s)), then turned about their midpoint by
    90 degrees in 1000 steps (fix move rotate: positions, velocities and
    spins of a rigid rotation, so v_rel = 0 and w_rel = 0). The stored
    shear force must turn with the pair: E unchanged, force on atom 1 turned
    from -3 y to +3 x (in the plane the tangent is unique, so the projection
    of step 2 turns it exactly, to round-off: 1e-9).
    """
    ks, dt, w = 100.0, 0.01, 0.1
    p = pair_factory(coeff_line(ks=ks), dt=dt)
    spin(p, "one", w, centre=(0.0, 0.0, 0.0))
    spin(p, "two", w, centre=(1.0, 0.0, 0.0))
    p.run(30)
    fs = ks * 1.0 * w * dt * 30
    energy = fs**2 / (2 * ks)
    assert p.ebond() == pytest.approx(energy, rel=RTOL)
    assert p.atom("f", 1) == pytest.approx([0.0, -fs, 0.0], rel=RTOL, abs=1e-12)
    p.cmd("unfix spin_one", "unfix spin_two")
    nsteps = 1000
    spin(p, "all", (math.pi / 2) / (nsteps * dt), centre=(0.5, 0.0, 0.0))
    p.run(nsteps)
    assert p.atom("x", 2) == pytest.approx([0.5, 0.5, 0.0], abs=1e-9)
    assert p.ebond() == pytest.approx(energy, rel=RTOL)
    assert p.atom("f", 1) == pytest.approx([fs, 0.0, 0.0], rel=RTOL, abs=1e-9)
    assert p.gel(5) == 1.0


def test_damped_oscillation_kelvin_voigt(pair_factory, tmp_path):
    """Free pair, pulled apart at t = 0, with a normal dashpot (eq 3).

    Relative coordinate u: mu u'' = -K_n u - eta_n K_n u', mu = m/2, so the
    peaks of u decay as exp(-sigma t), sigma = eta_n K_n / (2 mu) (here
    zeta = 0.05, underdamped). Measured: slope of ln(peak) over 5 periods,
    peaks refined by a parabola through the 3 samples around each maximum.
    dt = T/2000: velocity-Verlet error O((w0 dt)^2) ~ 1e-5 and the dashpot's
    half-step lag dt/2 shift sigma by far less than the 2e-3 tolerance, which
    still catches any factor error in the dashpot law (2, 1/2, eta_s for eta_n).
    """
    kn, r, etan = 100.0, 0.5, 0.005
    mass = 4.0 / 3.0 * math.pi * r**3  # density 1
    mu = mass / 2
    w0 = math.sqrt(kn / mu)
    dt = 2 * math.pi / w0 / 2000
    p = pair_factory(coeff_line(kn=kn, etan=etan), radius=r, dt=dt)
    p.cmd(
        "velocity one set -0.05 0 0",
        "velocity two set 0.05 0 0",
        "fix nve all nve/sphere",
        "variable u equal x[2]-x[1]-1.0",
        f"fix out all print 1 \"$(step) ${{u}}\" file {tmp_path / 'u.txt'} screen no",
    )
    p.run(5 * 2000 + 200)
    p.cmd("unfix out")
    step, u = np.loadtxt(tmp_path / "u.txt", comments="#", unpack=True)
    t = step * dt
    k = np.nonzero((u[1:-1] > u[:-2]) & (u[1:-1] >= u[2:]))[0] + 1
    a, b, c = u[k - 1], u[k], u[k + 1]
    shift = 0.5 * (a - c) / (a - 2 * b + c)
    peak = b - 0.25 * (a - c) * shift
    slope = np.polyfit(t[k] + shift * dt, np.log(peak), 1)[0]
    sigma = etan * kn / (2 * mu)
    assert len(k) >= 5
    assert -slope == pytest.approx(sigma, rel=2e-3)


def test_spring_criterion_breaks_by_bending(pair_factory):
    """criterion spring: max(F_1, F_2) = F_n/2 + |M|/l_k >= n_bond/2 breaks a bent bond.

    Pure rotation as above (F_n = 0): M = k_b w dt k with k_b = K_n l_k^2/4 = 16,
    so |M|/l_k = 0.02 k >= n_bond/2 = 0.505 first at k = 26 (tension mode).
    criterion total (eq 4, F_n >= n_bond) never breaks it: F_n stays 0.
    """
    kn, ks, lam, r, w, dt = 100.0, 10.0, 0.8, 0.5, 0.1, 0.01
    coeffs = coeff_line(kn=kn, ks=ks, nbond=1.01, lam=lam)
    for criterion in ("spring", "total"):
        p = pair_factory(coeffs, radius=r, dt=dt, criterion=criterion)
        p.cmd("fix hold one move linear 0 0 0")
        spin(p, "two", w, centre=(1.0, 0.0, 0.0))
        p.run(25)
        assert p.gel(5) == 1.0
        p.run(15)
        if criterion == "spring":
            assert (p.gel(3), p.gel(4), p.gel(5)) == (1.0, 0.0, 0.0)
            assert p.events()[0, :4].tolist() == [26.0, 1.0, 2.0, 1.0]
        else:
            assert (p.gel(3), p.gel(4), p.gel(5)) == (0.0, 0.0, 1.0)
            assert len(p.events()) == 0


@pytest.mark.parametrize("dim", [2, 3])
def test_breaking_suspended_keeps_the_bond_and_judges_it_when_resumed(pair_factory, dim):
    """``fix_modify GEL_BONDS breaking no`` (the held relaxation, docs/scenes.md) suspends eqs 4-5 only.

    The pull of test_constant_velocity_pull (dF = 0.1 per step, n_bond = 5.05) runs 60 steps with
    breaking suspended: the bond is intact at F_n = 6.0, past its strength, with exactly the force and
    energy of an unbreakable bond. With breaking back on, the next step's F_n = 6.1 breaks it in tension
    and releases 6.1^2 / (2 K_n).
    """
    kn, v, dt = 100.0, 0.1, 0.01
    p = pair_factory(coeff_line(kn=kn, nbond=5.05), dim=dim, dt=dt)
    p.cmd("fix hold one move linear 0 0 0", f"fix pull two move linear {v!r} 0 0",
          "fix_modify GEL_BONDS breaking no")
    p.run(60)
    fn = kn * (p.atom("x", 2)[0] - p.atom("x", 1)[0] - 1.0)
    assert fn == pytest.approx(6.0, rel=1e-12)
    assert p.gel(5) == 1 and p.gel(3) == 0
    assert p.atom("f", 1) == pytest.approx([fn, 0.0, 0.0], rel=RTOL, abs=1e-12)
    assert p.ebond() == pytest.approx(fn**2 / (2 * kn), rel=RTOL)
    p.cmd("fix_modify GEL_BONDS breaking yes")
    p.run(1)
    assert p.gel(5) == 0 and p.gel(3) == 1
    assert p.gel(2) == pytest.approx(6.1**2 / (2 * kn), rel=RTOL)
    assert p.atom("f", 1) == pytest.approx([0.0, 0.0, 0.0], abs=1e-12)


@pytest.mark.parametrize("criterion", ["total", "spring"])
def test_load_ratio_is_load_over_strength(pair_factory, criterion):
    """compute bond/local b4 is eqs 4-5 as load over strength (the held relaxation breaks a bond at 1).

    Tension: a pull to F_n = 3.0 (n_bond = 5.05: ratio 3 / 5.05; no moment, so both tension criteria
    agree); 21 steps more with breaking suspended take it past 1 (F_n = 5.1: 5.1 / 5.05). Shear: a
    sideways slide to |F_s| = 2.0 under a small normal force, s_bond = 4.05, phi = 30 deg.
    """
    kn, v, dt = 100.0, 0.1, 0.01
    p = pair_factory(coeff_line(kn=kn, nbond=5.05, sbond=4.05), dim=2, dt=dt, criterion=criterion)
    p.cmd("fix hold one move linear 0 0 0", f"fix pull two move linear {v!r} 0 0")
    p.run(30)
    assert p.bond_local()[3] == pytest.approx(3.0, rel=1e-9)
    assert ratio(p) == pytest.approx(3.0 / 5.05, rel=1e-9)
    p.cmd("fix_modify GEL_BONDS breaking no")
    p.run(21)
    assert ratio(p) == pytest.approx(5.1 / 5.05, rel=1e-9)
    s = pair_factory(coeff_line(kn=kn, ks=kn, nbond=5.05, sbond=4.05), dim=2, dt=dt, criterion=criterion)
    s.cmd("fix hold one move linear 0 0 0", f"fix slide two move linear 0 {v!r} 0")
    s.run(20)
    fs = s.bond_local()[4]
    assert fs == pytest.approx(2.0, rel=1e-3)     # 2.0 less the turn of the bond axis (0.01 rad)
    assert ratio(s) == pytest.approx(max(fs / (4.05 - s.bond_local()[3] * math.tan(math.radians(30))),
                                         ratio_tension(s, criterion)), rel=1e-9)


def ratio(p) -> float:
    """The bond's load ratio, compute bond/local b4."""
    p.cmd("compute ratio all bond/local b4", "run 0 post no")
    value = float(p.lmp.numpy.extract_compute("ratio", LMP_STYLE_LOCAL, LMP_TYPE_VECTOR)[0])
    p.cmd("uncompute ratio")
    return value


def ratio_tension(p, criterion: str) -> float:
    fn, moment = p.bond_local()[3], p.bond_local()[5]
    return (fn if criterion == "total" else fn + moment / 0.5) / 5.05    # lambda r_min = 1 x 0.5


def test_breaking_takes_yes_or_no(pair_factory):
    p = pair_factory(coeff_line())
    with pytest.raises(Exception, match="breaking: expected yes or no"):
        p.cmd("fix_modify GEL_BONDS breaking")
    with pytest.raises(Exception, match="[Ee]xpected boolean"):
        p.cmd("fix_modify GEL_BONDS breaking maybe")
