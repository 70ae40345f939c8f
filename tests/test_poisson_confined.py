"""Confined tension of the lattices with the volumetric term: the P-wave modulus (issue 30 item 4, 2D and fcc 3D).

The lattice patch of tests/engine/test_lattice.py pulled by its end columns with its top and bottom rows held in y
and free in x (lubricated sides held): uniaxial strain, so the core's virial stress over the strain is the P-wave
modulus of the 2D (plane stress) material, M = K + mu = E / (1 - nu^2) -- not the 3D E (1 - nu) / ((1 + nu)
(1 - 2 nu)), which a thin sheet does not have. k_s = k_n = 1 and K_v from lmpgel.gels.hexagonal_volumetric.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from lmpgel.gels import hexagonal_volumetric

sys.path[:0] = [str(Path(__file__).resolve().parent / "engine"), str(Path(__file__).resolve().parent / "plugin")]
from test_lattice import pulled_lattice  # noqa: E402
from test_volumetric_lattice import fcc_coefficients  # noqa: E402


@pytest.mark.parametrize("nu", [0.3, 0.45, 0.49])
def test_the_confined_lattice_has_the_p_wave_modulus(tmp_path, nu):
    """Measured: M +0.49, +0.88, +0.99 % of E / (1 - nu^2) for nu 0.3, 0.45, 0.49 (1.10, 1.25, 1.32 E), the lateral
    strain -0.009, -0.013, -0.014 of the axial; within 5 % (the issue's bound) and 0.02."""
    kn_over_e, kv_over_e = hexagonal_volumetric(nu, 1.0)
    youngs = float(1.0 / kn_over_e)
    coeffs = f"1.0 1.0 1e9 1e9 0.5 0.5 30 0.8 volumetric {float(kv_over_e * youngs)!r}"
    _, core, lateral = pulled_lattice(tmp_path, coeffs, confined=True)
    assert abs(lateral) < 0.02                                  # uniaxial strain (measured 0.013)
    assert core == pytest.approx(youngs / (1 - nu ** 2), rel=0.05)


@pytest.mark.parametrize("nu", [0.45, 0.49])
def test_the_confined_fcc_lattice_has_the_3d_p_wave_modulus(tmp_path, nu):
    """The fcc patch of tests/engine/test_lattice.py (14 diameters across) pulled along a cube axis with its four side
    faces held normal to themselves: the clamp stress over the strain is the 3D P-wave modulus E (1 - nu) / ((1 + nu)
    (1 - 2 nu)) (3.79 E and 17.1 E at 0.45, 0.49), measured -3.77 and -4.11 %: the patch's soft free faces, as its
    unconfined clamp modulus (-4.9 %; with the former theta = sum r^D / sum r0^D - 1 the faces' stiff skin gave +2.2
    and +2.8 %); within 5 % (the issue's bound). The interior's lateral strain -0.024, -0.026 of the axial; within
    0.05."""
    youngs, coeffs = fcc_coefficients(nu, 1.0)
    clamp, _, lateral = pulled_lattice(tmp_path, coeffs, confined=True, dim=3)
    assert abs(lateral) < 0.05
    assert clamp == pytest.approx(youngs * (1 - nu) / ((1 + nu) * (1 - 2 * nu)), rel=0.05)
