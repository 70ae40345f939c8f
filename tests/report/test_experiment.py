"""The measured-curve reader (issue 11, item 8): what spreadsheets write is read right or refused by name.

Each case misread silently, or was refused confusingly, by the hand-written CSV splitter it replaces.
"""

from __future__ import annotations

import numpy as np
import pytest

from lmpgel.report import ExperimentError, read_experiment


def write(tmp_path, text: str, name: str = "measured.csv", encoding: str = "utf-8"):
    path = tmp_path / name
    path.write_bytes(text.encode(encoding))
    return path


def test_semicolons_with_decimal_commas(tmp_path):
    """Was read as a vertical line at strain 0 (0,5 split into 0 and 5)."""
    path = write(tmp_path, "strain [%];stress [kPa]\n0;0\n2,5;1,25\n5,0;3,5\n7,5;2,0\n")
    curve = read_experiment(path)
    np.testing.assert_allclose(curve.x, [0.0, 0.025, 0.05, 0.075])
    np.testing.assert_allclose(curve.y, [0.0, 1.25, 3.5, 2.0])
    assert curve.peak == pytest.approx((0.05, 3.5))


def test_tabs_and_a_byte_order_mark(tmp_path):
    """A spreadsheet's UTF-8 BOM made the first column's name '\\ufeffdisplacement' and was refused."""
    path = write(tmp_path, "# exported\ndisplacement [mm]\tforce [N]\n0\t0\n1\t0.5\n2\t0.25\n", encoding="utf-8-sig")
    curve = read_experiment(path)
    assert curve.x_kind == "displacement" and curve.y_kind == "force"
    np.testing.assert_allclose(curve.y, [0.0, 500.0, 250.0])          # N -> mN


def test_unit_symbols_are_case_sensitive(tmp_path):
    """'force [MN]' (meganewton) was read as mN (units were lower-cased): off by 1e9."""
    mega = read_experiment(write(tmp_path, "displacement [mm], force [MN]\n0, 0\n1, 2\n", "mega.csv"))
    milli = read_experiment(write(tmp_path, "displacement [mm], force [mN]\n0, 0\n1, 2\n", "milli.csv"))
    assert mega.y[1] == pytest.approx(2e9) and milli.y[1] == pytest.approx(2.0)
    with pytest.raises(ExperimentError, match=r"lower\.csv.*'n'.*case-sensitive.*N"):
        read_experiment(write(tmp_path, "displacement [mm], force [n]\n0, 0\n1, 2\n", "lower.csv"))


@pytest.mark.parametrize("row", ["NaN", "", "nan", "abc", "inf"])
def test_a_missing_or_non_numeric_value_is_refused_naming_file_and_column(tmp_path, row):
    """A NaN row was accepted (measured peak NaN)."""
    path = write(tmp_path, f"strain [-], stress [kPa]\n0, 0\n0.1, {row}\n0.2, 3\n")
    with pytest.raises(ExperimentError) as error:
        read_experiment(path)
    message = str(error.value)
    assert "measured.csv" in message and "stress [kPa]" in message and "row 2" in message


def test_other_refusals_name_the_file(tmp_path):
    with pytest.raises(ExperimentError, match="one.csv.*two rows"):
        read_experiment(write(tmp_path, "strain [-], stress [kPa]\n0, 0\n", "one.csv"))
    with pytest.raises(ExperimentError, match="time.csv.*'time \\[s\\]'"):
        read_experiment(write(tmp_path, "time [s], force [N]\n0, 0\n1, 1\n", "time.csv"))
    with pytest.raises(ExperimentError, match="bin.csv.*not a UTF-8"):
        path = tmp_path / "bin.csv"
        path.write_bytes(b"\xff\xfe\x00\x81\x9f" * 20)
        read_experiment(path)
    with pytest.raises(ExperimentError, match="not a file"):
        read_experiment(tmp_path)
