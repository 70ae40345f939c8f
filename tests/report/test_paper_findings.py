"""The paper's qualitative findings (DESIGN.md "Scenes") at cheap settings (tests/report/conftest.py).

Each finding is one test; the message carries the measured numbers. Findings
that the current model and defaults do not reproduce are marked ``xfail``
(not strict) with the numbers measured when this was written, so that a fix
shows up as XPASS instead of being hidden; see docs/reports.md.
"""

import pytest

from lmpgel.analysis import FractureAnalysis

NEAR_ZERO = 0.1        # "strain energy falls to near zero": below 10 % of its value at fracture


@pytest.fixture(scope="module")
def props(paper_runs):
    return {key: FractureAnalysis(folder).run() for key, folder in paper_runs.items()}


def s(props, scene, material):
    return props[scene, material].summary()


def test_high_is_stiffer(props):
    hi, lo = s(props, "puncture", "high"), s(props, "puncture", "low")
    assert hi["stiffness"] > 1.5 * lo["stiffness"], (hi["stiffness"], lo["stiffness"])
    hi, lo = s(props, "tensile", "high"), s(props, "tensile", "low")
    assert hi["modulus"] > 1.5 * lo["modulus"], (hi["modulus"], lo["modulus"])


def test_high_breaks_at_a_larger_force(props):
    for scene in ("puncture", "tensile"):
        hi, lo = s(props, scene, "high"), s(props, scene, "low")
        assert hi["peak_force"] > 1.5 * lo["peak_force"], (scene, hi["peak_force"], lo["peak_force"])


def test_high_takes_a_longer_distance_to_fracture(props):
    hi, lo = s(props, "puncture", "high"), s(props, "puncture", "low")
    assert hi["fracture_distance"] > lo["fracture_distance"], (hi["fracture_distance"], lo["fracture_distance"])


def test_low_fractures_after_strain_0_3(props):
    """The paper: low cross-link "fractured after strain = 0.3" (and well before the high one's 0.6)."""
    strain = s(props, "tensile", "low")["fracture_strain"]
    assert 0.3 <= strain < 0.6, f"low cross-link fracture strain {strain:.3g}"


def test_high_fractures_beyond_strain_0_6(props):
    strain = s(props, "tensile", "high")["fracture_strain"]
    assert strain > 0.6, f"high cross-link fracture strain {strain:.3g}"


def test_high_fractures_at_a_larger_strain_than_low(props):
    hi, lo = s(props, "tensile", "high"), s(props, "tensile", "low")
    assert hi["fracture_strain"] > lo["fracture_strain"], (hi["fracture_strain"], lo["fracture_strain"])


def test_strain_energy_falls_to_near_zero_after_fracture_in_tension(props):
    for material in ("high", "low"):
        r = s(props, "tensile", material)
        ratio = r["strain_energy_after_fracture"] / r["strain_energy_at_fracture"]
        assert ratio < NEAR_ZERO, (material, ratio)


@pytest.mark.parametrize("material", [
    pytest.param("high", marks=pytest.mark.xfail(strict=False, reason=(
        "measured at resolution 4, stroke 30 mm: the punch keeps loading the cracked sample, strain energy stays "
        "at 0.23 of its value at fracture (0.11 over the full 40 mm stroke; the paper: near zero)"))),
    "low"])
def test_strain_energy_falls_to_near_zero_after_fracture_in_puncture(props, material):
    r = s(props, "puncture", material)
    ratio = r["strain_energy_after_fracture"] / r["strain_energy_at_fracture"]
    assert ratio < NEAR_ZERO, f"{material}: lowest strain energy after fracture / at fracture = {ratio:.3g}"


@pytest.mark.xfail(strict=False, reason="measured at resolution 4: the first peak of the high curve is its highest; "
                                        "no earlier initial-fracture peak with a burst of breaks")
def test_high_puncture_shows_an_initial_fracture_before_the_final_peak(props):
    r = s(props, "puncture", "high")
    assert r["initial_fracture_force"] is not None
    assert r["initial_fracture_distance"] < r["fracture_distance"]
