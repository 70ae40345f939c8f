"""The hexagonal 2D and fcc 3D lattices with the volumetric term reach the Poisson ratio asked (issue 30 item 3).

lmpgel.gels.hexagonal_volumetric maps a Poisson ratio nu (at k_s / k_n = 1) to k_n / E and K_v / E by
lattice theory with the term (affine deformation stays an equilibrium of the perfect lattice; each disc's
six bonds measure the trace of the strain). A 40 x 24 patch is pulled slowly by its end columns as in
tests/engine/test_lattice.py (moduli from increments between two times, so the Kelvin-Voigt stress and
the start-up cancel): the interior's Poisson ratio and the virial modulus of the central quarter are the
asked ones; the clamp modulus, which includes the free edges (their discs' volumetric strain comes from
half a star of bonds), is lower.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from lmpgel.gels import (FCC_BOND, FCC_FRACTION, fcc_theory, fcc_volumetric, hexagonal_theory,
                         hexagonal_volumetric)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "engine"))
from test_lattice import pulled_lattice  # noqa: E402


@pytest.mark.parametrize("nu", [0.25, 0.45, 0.49])
def test_the_lattice_has_the_poisson_ratio_and_modulus_asked(tmp_path, nu):
    """k_s = k_n = 1, K_v from the mapping: the interior's nu within 0.01 of the asked one (measured 0.2490,
    0.4550, 0.4864), the core's virial modulus within 1 % of E = k_n / (k_n / E) (+0.26, -0.01, +0.60 %),
    the clamp modulus within 2.5 % (-1.38, -1.92, -1.55 %: the soft free edges; with the former theta = sum
    r^D / sum r0^D - 1, whose edge half stars overweighted the strain, -0.1, +0.5, +1.05 %)."""
    kn_over_e, kv_over_e = hexagonal_volumetric(nu, 1.0)
    youngs = float(1.0 / kn_over_e)
    coeffs = f"1.0 1.0 1e9 1e9 0.5 0.5 30 0.8 volumetric {float(kv_over_e * youngs)!r}"
    clamp, core, poisson = pulled_lattice(tmp_path, coeffs)
    assert poisson == pytest.approx(nu, abs=0.01)
    assert core == pytest.approx(youngs, rel=0.01)
    assert clamp == pytest.approx(youngs, rel=0.025)


def test_refuses_a_poisson_ratio_below_the_pair_bonds():
    with pytest.raises(Exception, match="poisson_ratio must be in"):
        hexagonal_volumetric(-0.1, 1.0)


def test_without_the_term_the_mapping_is_lattice_theory():
    """At the pair bonds' own Poisson ratio (1 - alpha) / (3 + alpha) the mapping needs no K_v and gives
    lattice theory's E / k_n (lmpgel.gels.hexagonal_theory)."""
    for alpha in (0.2, 0.5, 1.0):
        modulus, nu = hexagonal_theory(alpha)
        kn_over_e, kv_over_e = hexagonal_volumetric(nu, alpha)
        assert kv_over_e == pytest.approx(0.0, abs=1e-15) and kn_over_e == pytest.approx(1 / modulus, rel=1e-14)


FCC_CASES = [(0.25, 0.2), (0.45, 1.0), (0.49, 1.0)]     # (nu, k_s / k_n): 0.25 is the pair bonds' own (no term)


def fcc_coefficients(nu, alpha):
    """(E, bond_coeff) of the fcc mapping for per-bond K_n = 1 on unit spheres (k_n = K_n L / A = 4 / pi)."""
    kn_over_e, kv_over_e = (float(x) for x in fcc_volumetric(nu, alpha))
    youngs = 4 / np.pi / kn_over_e
    term = f" volumetric {kv_over_e * youngs!r}" if kv_over_e > 1e-12 else ""
    return youngs, f"1.0 {alpha!r} 1e9 1e9 0.5 0.5 30 0.8{term}"


@pytest.mark.parametrize("nu, alpha", FCC_CASES)
def test_the_fcc_lattice_has_the_poisson_ratio_and_modulus_asked(tmp_path, nu, alpha):
    """The 12 x 10 x 10 cell fcc patch (4800 spheres, 14 diameters across) pulled along a cube axis: the
    section's Poisson ratio (the mean of y's and z's) within 0.01 of the asked one (measured 0.2510, 0.4485,
    0.4955), the clamp modulus (force over the section) within 6 % of E (-4.88, -4.93, -5.03 %): the pair bonds'
    soft free faces, with or without the term. The term's theta = det F - 1 sees a free face's half star
    strain as the bulk's; the former sum r^D / sum r0^D - 1 overweighted it, a stiff skin that contracted the
    section (nu 0.4607, 0.5084) and offset the soft one (clamp -2.0, -1.4 %)."""
    youngs, coeffs = fcc_coefficients(nu, alpha)
    clamp, _, poisson = pulled_lattice(tmp_path, coeffs, dim=3)
    assert poisson == pytest.approx(nu, abs=0.01)
    assert clamp == pytest.approx(youngs, rel=0.06)


def test_without_the_term_the_fcc_mapping_is_lattice_theory():
    """At the pair bonds' (1 - alpha) / (3 + alpha) the fcc mapping needs no K_v and gives fcc_theory's E / k_n; at
    k_s = k_n it is the isotropic material's Lame constants (mu = c k_n, lambda = K_v phi)."""
    for alpha in (0.2, 0.5, 1.0):
        modulus, nu = fcc_theory(alpha)
        kn_over_e, kv_over_e = fcc_volumetric(nu, alpha)
        assert kv_over_e == pytest.approx(0.0, abs=1e-15) and kn_over_e == pytest.approx(1 / modulus, rel=1e-14)
    nu = 0.45
    kn_over_e, kv_over_e = fcc_volumetric(nu, 1.0)
    assert FCC_BOND * kn_over_e == pytest.approx(1 / (2 * (1 + nu)), rel=1e-14)
    assert FCC_FRACTION * kv_over_e == pytest.approx(nu / ((1 + nu) * (1 - 2 * nu)), rel=1e-14)
    with pytest.raises(Exception, match="poisson_ratio must be in .* fcc 3D"):
        fcc_volumetric(0.5, 1.0)
