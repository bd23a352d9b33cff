"""The wide-CSV reader (oddgrowth.analysis.data.readers.wide_csv): round trips, dialects, every bad input."""

from __future__ import annotations

import numpy as np
import pytest
from _readers_common import DIGITS, TEXT_RTOL, examples, expect_error, scene

from oddgrowth.analysis.data.readers import read_displacements

# a reader that leaks a RuntimeWarning (overflow, invalid cast) fails here
pytestmark = pytest.mark.filterwarnings("error")


@pytest.mark.parametrize("columns", [("id", "x0", "y0", "x1", "y1"), ("y1", " X0 ", "Id", "x1", "Y0")])
def test_wide_csv_round_trip(tmp_path, columns):
    rng, before, after, ids = scene(4)
    path = tmp_path / "run.csv"
    path.write_text(examples.wide_csv_text(before, after, ids, columns=columns, digits=DIGITS,
                                           extra={"radius": rng.uniform(0.4, 0.7, ids.size), "note": ids * 0}))
    data = read_displacements(path)
    np.testing.assert_allclose(data.positions_before, before, rtol=TEXT_RTOL, atol=0)
    np.testing.assert_allclose(data.positions_after, after, rtol=TEXT_RTOL, atol=0)
    np.testing.assert_array_equal(data.ids, ids)
    assert data.center is None and data.meta["format"] == "csv"


def test_wide_csv_full_precision_is_exact_and_id_optional(tmp_path):
    _, before, after, _ = scene(5)
    path = tmp_path / "exact.csv"
    path.write_text(examples.wide_csv_text(before, after, columns=("x0", "y0", "x1", "y1"), digits=17))
    data = read_displacements(path)
    np.testing.assert_array_equal(data.positions_before, before)
    np.testing.assert_array_equal(data.positions_after, after)
    assert data.ids is None


@pytest.mark.parametrize("text", [
    "# x0 y0 x1 y1\n0 1 2 3\n4 5 6 7\n",                # np.savetxt(header=...) with whitespace
    '"x0"\t"y0"\t"x1"\t"y1"\n0\t1\t2\t3\n4\t5\t6\t7\n',  # tab-separated, quoted names
    "\ufeffx0;y0;x1;y1\n0;1;2;3\n\n# a comment\n4;5;6;7\n",  # BOM, semicolons, blank line, comment
    "# written by our tracker v2\n#\nx0,y0,x1,y1\n0,1,2,3\n4,5,6,7\n",  # comment lines before the header
])
def test_wide_csv_dialects(tmp_path, text):
    path = tmp_path / "dialect.txt"
    path.write_text(text, encoding="utf-8")
    data = read_displacements(path)
    np.testing.assert_array_equal(data.positions_before, [[0, 1], [4, 5]])
    np.testing.assert_array_equal(data.positions_after, [[2, 3], [6, 7]])


@pytest.mark.parametrize("text, match", [
    ("x0,y0,x1\n1,2,3\n", r"missing column y1 \(need x0, y0, x1, y1\)"),
    ("X0,x1\n1,2\n", r"missing columns y0, y1 \(need x0, y0, x1, y1\)"),
    ("x0,y0,x1,y1\n1,2,3,4\n1,2,abc,4\n", r"line 3: column x1 value 'abc' is not a number"),
    ("x0,y0,x1,y1\n1,2,3,4\n1,2,,4\n", r"line 3: column x1 value '' is not a number"),
    ("x0,y0,x1,y1\n1,2,3,4\n1,2\n", r"line 3: 2 fields, expected 4"),
    ("x0,y0,x1,y1\n1,2,3,4\n1,nan,3,4\n", r"line 3: column y0 is nan \(NaN or inf\)"),
    ("x0,y0,x1,y1\n1,2,3,inf\n", r"line 2: column y1 is inf \(NaN or inf\)"),
    ("x0,y0,x1,y1\n", r"no data rows after the header"),
    ("x0,y0,x1,y1,x0\n1,2,3,4,5\n", r"column x0 appears 2 times in the header"),
    ("id,x0,y0,x1,y1\n1,0,0,0,0\n1,1,1,1,1\n", r"duplicate particle id 1 in column id"),
    ("id,x0,y0,x1,y1\n1.5,0,0,0,0\n2,1,1,1,1\n", r"line 2: id 1.5 is not an integer"),
    ("a,b,c\n1,2,3\n", r"unrecognised format: the header has columns a, b, c; need x0, y0, x1, y1 \(wide CSV\) "
                       r"or frame, particle, x, y \(tracking CSV\)"),
    ("\n\n   \n", r"empty file"),
    ("", r"empty file"),
    ("# just a comment\n", r"no header line \(only comments\)"),
])
def test_wide_csv_bad_input(tmp_path, text, match):
    path = tmp_path / "run.csv"
    path.write_text(text)
    expect_error(match, path, read_displacements, path)


@pytest.mark.parametrize("option, match", [
    ({"after": "b.csv"}, r"after= is only for LAMMPS dumps, XYZ and GSD files, and this is a wide CSV"),
    ({"frame": 1}, r"frame= is only for LAMMPS dumps"),
    ({"frames": (0, 1)}, r"frames= is only for tracking CSVs, LAMMPS dumps, XYZ and GSD files"),
])
def test_wide_csv_rejects_options(tmp_path, option, match):
    path = tmp_path / "run.csv"
    path.write_text("x0,y0,x1,y1\n1,2,3,4\n")
    expect_error(match, path, read_displacements, path, **option)


def test_ids_are_exact_integers(tmp_path):
    big = 2**53
    path = tmp_path / "ids.csv"
    path.write_text(f"id,x0,y0,x1,y1\n{big},0,0,1,1\n{big + 1},1,1,2,2\n3.0,2,2,3,3\n{-(2**63)},3,3,4,4\n")
    data = read_displacements(path)
    assert data.ids.tolist() == [big, big + 1, 3, -(2**63)] and data.ids.dtype == np.int64


@pytest.mark.parametrize("row, match", [
    (f"{2**63},0,0,1,1", r"line 2: id 9223372036854775808 is outside the 64-bit integer range"),
    ("9007199254740993.0,0,0,1,1", r"line 2: id 9007199254740993.0 is written as a float beyond 2\*\*53, where floats "
                                   r"cannot hold every integer; write it as an integer"),
    ("1e300,0,0,1,1", r"line 2: id 1e300 is written as a float beyond 2\*\*53"),
    ("inf,0,0,1,1", r"line 2: id inf is not an integer"),
    ("9" * 5000 + ",0,0,1,1", r"line 2: id 9{40}\.\.\. is outside the 64-bit integer range"),
    ("1,1e300,0,1,1", r"line 2: column x0 is 1e\+300, beyond the limit 1e\+100 in magnitude"),
    ("1,0,0,1,-3e150", r"line 2: column y1 is -3e\+150, beyond the limit"),
])
def test_bad_ids_and_absurd_coordinates(tmp_path, row, match):
    path = tmp_path / "bad.csv"
    path.write_text("id,x0,y0,x1,y1\n" + row + "\n")
    expect_error(match, path, read_displacements, path)
