"""Numbers of the report's tables (issue 11, item 9): human-scale units, 4 significant digits."""

from __future__ import annotations

import doctest

import pytest

from lmpgel.report import html
from lmpgel.report.html import human


@pytest.mark.parametrize("value, unit, shown", [
    (1.538e5, "mN", "153.8 N"), (1.538e4, "kPa", "15.38 MPa"), (0.5, "mN", "0.5 mN"), (0.02, "kPa", "20 Pa"),
    (123456.0, "uJ", "123.5 mJ"), (9000.0, "mN/mm", "9 kN/m"), (-2500.0, "mN", "-2.5 N"), (0.0, "kPa", "0 kPa"),
    (12.3456, "mm", "12.35"), (0.61234, "-", "0.6123"), (None, "mN", "–"), (True, "-", "yes"),
])
def test_quantities_are_shown_in_a_unit_that_suits_their_size(value, unit, shown):
    assert human(value, unit) == shown


def test_docstring_example():
    assert doctest.testmod(html).failed == 0
