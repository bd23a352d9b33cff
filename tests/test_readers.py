"""Readers of displacement data: round trips for every format, format detection, and every bad input."""

from __future__ import annotations

import doctest
import gzip
import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis import readers
from oddgrowth.analysis.readers import read_displacements

DATA = Path(__file__).resolve().parent / "data" / "readers"
_spec = importlib.util.spec_from_file_location("make_reader_examples", DATA / "make_examples.py")
examples = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(examples)

#: Digits the text writers print; a value read back is within half a unit in the last place.
DIGITS = 8
#: Relative tolerance of a number printed with DIGITS significant digits (0.5 ulp of the printout, x2 margin).
TEXT_RTOL = 10.0 ** (1 - DIGITS)
BOX = [[-30.0, 50.0], [-45.0, 35.0], [-0.5, 0.5]]


def scene(seed, n=30):
    rng = np.random.default_rng(seed)
    before = rng.uniform(-25.0, 25.0, (n, 2))
    after = before + rng.normal(0.0, 0.3, (n, 2))
    ids = rng.permutation(np.arange(1, 4 * n))[:n]
    return rng, before, after, ids


def expect_error(match, source, call, *args, **kwargs):
    """The call raises ValueError matching ``match``; the message is one line starting with ``source``."""
    with pytest.raises(ValueError, match=match) as info:
        call(*args, **kwargs)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(source)), message
    return message


def by_id(ids, array):
    return array[np.argsort(ids)]


# --------------------------------------------------------------------------------------------------
# NPZ


def test_npz_round_trip_is_exact(tmp_path):
    _, before, after, ids = scene(1)
    radii = np.linspace(0.4, 0.7, before.shape[0])
    path = tmp_path / "run.npz"
    np.savez(path, positions_before=before, positions_after=after, ids=ids, center=np.array([1.5, -2.5]),
             r_out=np.float64(75.0), R=np.float64(450.0), radii_before=radii, radii_after=1.1 * radii,
             seed=np.int64(7), converged_after=np.bool_(True), relax_method=np.str_("newton"),
             compress_phis=np.array([0.5, 0.6]))
    data = read_displacements(path)
    np.testing.assert_array_equal(data.positions_before, before)
    np.testing.assert_array_equal(data.positions_after, after)
    np.testing.assert_array_equal(data.ids, ids)
    np.testing.assert_array_equal(data.center, [1.5, -2.5])
    assert (data.r_out, data.R) == (75.0, 450.0)
    np.testing.assert_array_equal(data.meta["radii_before"], radii)
    np.testing.assert_array_equal(data.meta["radii_after"], 1.1 * radii)
    assert data.meta["seed"] == 7 and type(data.meta["seed"]) is int
    assert data.meta["converged_after"] is True
    assert data.meta["relax_method"] == "newton" and type(data.meta["relax_method"]) is str
    np.testing.assert_array_equal(data.meta["compress_phis"], [0.5, 0.6])
    assert data.meta["format"] == "npz"
    assert data.source == str(path)


def test_npz_with_required_keys_only(tmp_path):
    _, before, after, _ = scene(2)
    path = tmp_path / "minimal.npz"
    np.savez(path, positions_before=before, positions_after=after)
    data = read_displacements(path)
    assert data.ids is None and data.center is None and data.r_out is None and data.R is None
    np.testing.assert_array_equal(data.positions_after, after)


def test_npz_detected_by_content_without_extension(tmp_path):
    _, before, after, _ = scene(3)
    path = tmp_path / "run.data"
    with open(path, "wb") as fh:
        np.savez(fh, positions_before=before, positions_after=after)
    np.testing.assert_array_equal(read_displacements(path).positions_before, before)


def _npz(tmp_path, **arrays):
    path = tmp_path / "bad.npz"
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize("change, match", [
    ({"positions_after": None}, r"missing key positions_after \(need positions_before, positions_after"),
    ({"positions_before": np.zeros((5, 3))}, r"positions_before has shape \(5, 3\), expected \[n, 2\]"),
    ({"positions_after": np.zeros((2, 5))}, r"positions_after has shape \(2, 5\)"),
    ({"positions_after": np.zeros((4, 2))}, r"different particle counts: 5 in positions_before, 4 in positions_after"),
    ({"positions_before": np.array([[0, 0], [1, np.nan], [2, 2], [3, 3], [4, 4.0]])},
     r"positions_before contains NaN or inf \(first at row 1\)"),
    ({"positions_after": np.full((5, 2), np.inf)}, r"positions_after contains NaN or inf"),
    ({"positions_before": np.zeros((0, 2)), "positions_after": np.zeros((0, 2))}, r"has no particles"),
    ({"positions_before": np.array([["a", "b"]] * 5)}, r"positions_before has dtype <U1, expected real numbers"),
    ({"ids": np.array([1, 2, 3, 3, 4])}, r"duplicate particle id 3 in ids"),
    ({"ids": np.array([1, 2, 3])}, r"ids has shape \(3,\), expected \[5\]"),
    ({"ids": np.array([1.5, 2, 3, 4, 5])}, r"ids must hold integers"),
    ({"radii_before": np.ones(4)}, r"radii_before has shape \(4,\), expected \[5\]"),
    ({"radii_after": np.array([1, 1, np.nan, 1, 1])}, r"radii_after contains NaN or inf"),
    ({"r_out": np.array([1.0, 2.0])}, r"r_out has shape \(2,\), expected a single number"),
    ({"R": np.float64(-3.0)}, r"R=-3.0 must be a finite number > 0"),
    ({"center": np.array([1.0, 2.0, 3.0])}, r"center has shape \(3,\), expected \[2\]"),
    ({"center": np.array([np.nan, 2.0])}, r"center=.* is not two finite numbers"),
])
def test_npz_bad_contents(tmp_path, change, match):
    arrays = {"positions_before": np.arange(10.0).reshape(5, 2), "positions_after": np.arange(10.0).reshape(5, 2)}
    arrays.update(change)
    arrays = {key: value for key, value in arrays.items() if value is not None}
    path = _npz(tmp_path, **arrays)
    expect_error(match, path, read_displacements, path)


def test_npz_pickled_object_array_is_refused(tmp_path):
    path = tmp_path / "pickled.npz"
    np.savez(path, positions_before=np.zeros((2, 2)), positions_after=np.array([{"a": 1}, None], dtype=object))
    expect_error(r"cannot read key positions_after \(.*allow_pickle", path, read_displacements, path)


@pytest.mark.parametrize("content, match", [
    (b"", r"empty file"),
    (b"x0,y0,x1,y1\n1,2,3,4\n", r"not a readable NPZ archive"),
    (b"PK\x03\x04 truncated zip", r"not a readable NPZ archive"),
])
def test_npz_unreadable(tmp_path, content, match):
    path = tmp_path / "broken.npz"
    path.write_bytes(content)
    expect_error(match, path, read_displacements, path)


def test_npy_file_named_npz_is_refused(tmp_path):
    path = tmp_path / "array.npz"
    with open(path, "wb") as fh:
        np.save(fh, np.zeros((3, 2)))
    expect_error(r"single \.npy array, not an NPZ archive", path, read_displacements, path)


@pytest.mark.parametrize("option, match", [
    ({"after": "other.npz"}, r"after= is only for LAMMPS dumps, and this is an NPZ file"),
    ({"frame": 0}, r"frame= is only for LAMMPS dumps"),
    ({"frames": (0, 1)}, r"frames= is only for tracking CSVs and LAMMPS dumps"),
])
def test_npz_rejects_options_it_does_not_take(tmp_path, option, match):
    path = _npz(tmp_path, positions_before=np.zeros((2, 2)), positions_after=np.zeros((2, 2)))
    expect_error(match, path, read_displacements, path, **option)


# --------------------------------------------------------------------------------------------------
# wide CSV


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
    ("id,x0,y0,x1,y1\n1.5,0,0,0,0\n2,1,1,1,1\n", r"column id must hold integers"),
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
    ({"after": "b.csv"}, r"after= is only for LAMMPS dumps, and this is a wide CSV"),
    ({"frame": 1}, r"frame= is only for LAMMPS dumps"),
    ({"frames": (0, 1)}, r"frames= is only for tracking CSVs and LAMMPS dumps"),
])
def test_wide_csv_rejects_options(tmp_path, option, match):
    path = tmp_path / "run.csv"
    path.write_text("x0,y0,x1,y1\n1,2,3,4\n")
    expect_error(match, path, read_displacements, path, **option)


def test_binary_garbage_is_refused(tmp_path):
    path = tmp_path / "image.png"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00")
    expect_error(r"not UTF-8 text, and not an NPZ archive", path, read_displacements, path)


@pytest.mark.parametrize("make", ["missing", "directory"])
def test_unreadable_path(tmp_path, make):
    path = tmp_path / "nothing.csv"
    if make == "directory":
        path.mkdir()
    expect_error(r"cannot read \((No such file or directory|Is a directory)\)", path, read_displacements, path)


# --------------------------------------------------------------------------------------------------
# LAMMPS dumps


def write_dump(path, snapshots, **kwargs):
    path.write_text(examples.lammps_dump_text(snapshots, digits=DIGITS, **kwargs))
    return path


@pytest.mark.parametrize("columns", [
    ("id", "type", "x", "y", "z"),
    ("type", "y", "vx", "z", "x", "id"),
    ("xu", "id", "yu"),
    ("id", "xs", "ys", "z"),
    ("ys", "type", "id", "xs"),
])
def test_lammps_round_trip(tmp_path, columns):
    rng, before, after, ids = scene(6)
    box_after = [[-31.0, 52.0], [-44.0, 36.0], [-0.5, 0.5]]
    b = write_dump(tmp_path / "before.dump", [(100, ids, before, BOX)], columns=columns, rng=rng)
    a = write_dump(tmp_path / "after.dump", [(200, ids, after, box_after)], columns=columns, rng=rng)
    data = read_displacements(b, after=a)
    np.testing.assert_array_equal(data.ids, np.sort(ids))
    # scaled coordinates: the printed xs carries DIGITS digits of a number of order 1, times the box length
    atol = 0.0 if "x" in columns or "xu" in columns else TEXT_RTOL * 83.0
    np.testing.assert_allclose(data.positions_before, by_id(ids, before), rtol=TEXT_RTOL, atol=atol)
    np.testing.assert_allclose(data.positions_after, by_id(ids, after), rtol=TEXT_RTOL, atol=atol)
    np.testing.assert_array_equal(data.center, [10.0, -5.0])  # box centre of the BEFORE file
    assert data.meta["timestep_before"] == 100 and data.meta["timestep_after"] == 200
    assert data.meta["format"] == "lammps"
    assert data.source == f"{b} + {a}"


def test_lammps_shuffled_atom_order_is_matched_by_id(tmp_path):
    rng, before, after, ids = scene(7)
    b = write_dump(tmp_path / "b.dump", [(0, ids, before, BOX)])                # written in one order
    a = write_dump(tmp_path / "a.dump", [(1, ids, after, BOX)], rng=rng)        # written shuffled
    lines_b = (tmp_path / "b.dump").read_text().splitlines()[9:]
    lines_a = (tmp_path / "a.dump").read_text().splitlines()[9:]
    assert [line.split()[0] for line in lines_b] != [line.split()[0] for line in lines_a]  # really shuffled
    data = read_displacements(b, after=a)
    np.testing.assert_allclose(data.positions_after - data.positions_before, by_id(ids, after - before),
                               rtol=0, atol=2 * TEXT_RTOL * 25.0)


def test_lammps_prefers_unwrapped_coordinates(tmp_path):
    path = tmp_path / "both.dump"
    path.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 1\n"
                    "ITEM: ATOMS id x y xu yu\n1 1 1 11 1\n2 2 2 2 -8\n")
    data = read_displacements(path, frames=(0, 0))
    np.testing.assert_array_equal(data.positions_before, [[11, 1], [2, -8]])
    assert data.meta["coordinates_before"] == "xu yu"


def three_snapshots(tmp_path, name="multi.dump"):
    rng, before, _, ids = scene(8)
    positions = [before + k for k in range(3)]
    return write_dump(tmp_path / name, [(10 * k, ids, positions[k], BOX) for k in range(3)], rng=rng), ids, positions


@pytest.mark.parametrize("frame, expected", [(None, 2), (0, 0), (1, 1), (-1, 2), (-3, 0)])
def test_lammps_frame_selection(tmp_path, frame, expected):
    path, ids, positions = three_snapshots(tmp_path)
    after = write_dump(tmp_path / "after.dump", [(k, ids, positions[k] + 0.5, BOX) for k in range(3)])
    data = read_displacements(path, after=after, frame=frame)
    np.testing.assert_allclose(data.positions_before, by_id(ids, positions[expected]), rtol=TEXT_RTOL)
    np.testing.assert_allclose(data.positions_after, by_id(ids, positions[expected] + 0.5), rtol=TEXT_RTOL)
    assert data.meta["timestep_before"] == 10 * expected and data.meta["snapshot_before"] == expected
    assert data.meta["snapshots_before"] == 3


def test_lammps_two_snapshots_of_one_file(tmp_path):
    path, ids, positions = three_snapshots(tmp_path)
    data = read_displacements(path, frames=(0, -1))
    np.testing.assert_allclose(data.positions_after - data.positions_before, np.full((ids.size, 2), 2.0),
                               rtol=0, atol=4 * TEXT_RTOL * 27.0)
    assert (data.meta["timestep_before"], data.meta["timestep_after"]) == (0, 20)


def test_lammps_per_file_frames_and_last_snapshot_default(tmp_path):
    path, ids, positions = three_snapshots(tmp_path)
    single = write_dump(tmp_path / "one.dump", [(99, ids, positions[0] - 1.0, BOX)])
    data = read_displacements(path, after=single, frames=(1, 0))
    np.testing.assert_allclose(data.positions_before, by_id(ids, positions[1]), rtol=TEXT_RTOL)
    assert data.meta["timestep_after"] == 99


def test_lammps_gzip_and_extra_items(tmp_path):
    _, before, after, ids = scene(9)
    text = examples.lammps_dump_text([(0, ids, before, BOX)], digits=17)
    text = "\nITEM: UNITS\nlj\nITEM: TIME\n0.0\n" + text  # dump_modify units/time yes; leading blank line
    path = tmp_path / "before.dump.gz"
    path.write_bytes(gzip.compress(text.encode()))
    a = write_dump(tmp_path / "after.dump", [(5, ids, after, BOX)])
    data = read_displacements(path, after=a)
    np.testing.assert_array_equal(data.positions_before, by_id(ids, before))


def test_lammps_large_multi_snapshot_file(tmp_path):
    """15000 atoms x 4 snapshots (the paper's N): the selected snapshot is read correctly."""
    rng = np.random.default_rng(10)
    n = 15000
    ids = rng.permutation(n) + 1
    positions = [rng.uniform(-75, 75, (n, 2)) for _ in range(4)]
    box = [[-80.0, 80.0], [-80.0, 80.0], [-0.5, 0.5]]
    path = write_dump(tmp_path / "big.dump", [(k, ids, positions[k], box) for k in range(4)],
                      columns=("id", "type", "xs", "ys", "z"))
    data = read_displacements(path, frames=(1, 3))
    assert data.n == n
    np.testing.assert_allclose(data.positions_before, by_id(ids, positions[1]), rtol=0, atol=TEXT_RTOL * 160)
    np.testing.assert_allclose(data.positions_after, by_id(ids, positions[3]), rtol=0, atol=TEXT_RTOL * 160)


def header(n, columns="id type x y z", box="0 10\n0 10\n-0.5 0.5", timestep=0):
    return f"ITEM: TIMESTEP\n{timestep}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff pp\n{box}\nITEM: ATOMS {columns}\n"


GOOD = header(3) + "1 1 1.0 1.0 0\n2 1 2.0 2.0 0\n3 1 3.0 3.0 0\n"


@pytest.mark.parametrize("before_text, after_text, match", [
    (GOOD, header(3) + "1 1 1 1 0\n2 1 2 2 0\n4 1 3 3 0\n", r"atom ids do not match: 2 unmatched \(1 only before, 1 only after\)"),
    (GOOD, header(2) + "1 1 1 1 0\n2 1 2 2 0\n", r"different particle counts \(3 atoms before, 2 after\); .*1 unmatched"),
    (header(3) + "1 1 1 1 0\n2 1 2 2 0\n2 1 3 3 0\n", GOOD, r"snapshot 0 \(timestep 0\): duplicate atom id 2"),
    (header(3) + "1 1 1 1 0\n2 1 2 nan 0\n3 1 3 3 0\n", GOOD, r"line 11: x y = 2.0 nan is NaN or inf"),
    (header(3) + "1 1 1 1 0\n2 1 2 2.x 0\n3 1 3 3 0\n", GOOD, r"line 11: column y value '2.x' is not a number"),
    (header(3) + "1 1 1 1 0\n2 1 2\n3 1 3 3 0\n", GOOD, r"line 11: 3 fields, expected 5"),
    (header(3) + "1 1 1 1 0\n\n3 1 3 3 0\n", GOOD, r"line 11: blank line inside the data"),
    (header(3) + "1 1 1 1 0\n2.5 1 2 2 0\n3 1 3 3 0\n", GOOD, r"line 11: atom id 2.5 is not an integer"),
    (header(0), GOOD, r"snapshot 0 \(timestep 0\) has no atoms"),
    (header(3) + "1 1 1 1 0\n", GOOD, r"snapshot 0 \(timestep 0\) is truncated: 3 atoms announced, 1 lines present"),
    (GOOD + header(3, timestep=7) + "1 1 1 1 0\n", GOOD,
     r"snapshot 1 \(timestep 7\) is truncated: .*frame=0 selects the previous snapshot"),
    (header(3, columns="type x y z") + "1 1 1 0\n1 2 2 0\n1 3 3 0\n", GOOD, r"ITEM: ATOMS has no id column \(it has type x y z\)"),
    (header(3, columns="id type vx vy") + "1 1 1 0\n2 1 2 0\n3 1 3 0\n", GOOD,
     r"ITEM: ATOMS needs x y, xu yu, xs ys or xsu ysu \(it has id type vx vy\)"),
    (GOOD.replace("ITEM: NUMBER OF ATOMS\n3", "ITEM: NUMBER OF ATOMS\nthree"), GOOD, r"line 4: number of atoms 'three' is not an integer"),
    (GOOD.replace("0 10\n0 10", "0 10\n0 x"), GOOD, r"line 7: box bounds '0 x' are not two numbers"),
    (GOOD.replace("0 10\n0 10", "0 10\n5 5"), GOOD, r"line 7: box bounds 5.0 5.0 must be finite with lo < hi"),
    (GOOD.replace("BOX BOUNDS ff ff pp", "BOX BOUNDS xy xz yz pp pp pp"), GOOD, r"triclinic boxes are not supported"),
    ("ITEM: TIMESTEP\n0\nITEM: ATOMS id x y\n1 1 1\n", GOOD, r"line 3: ITEM: ATOMS without a preceding ITEM: NUMBER OF ATOMS"),
    ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n", GOOD, r"file ends after ITEM: NUMBER OF ATOMS"),
    ("ITEM: TIMESTEP\n0\n", GOOD, r"no snapshot \(no ITEM: ATOMS section\)"),
    (GOOD + "garbage\n", GOOD, r"line 13: expected an ITEM: header, found 'garbage'"),
])
def test_lammps_bad_before_file(tmp_path, before_text, after_text, match):
    b, a = tmp_path / "before.dump", tmp_path / "after.dump"
    b.write_text(before_text)
    a.write_text(after_text)
    expect_error(match, b, read_displacements, b, after=a)


def test_lammps_bad_after_file_is_named(tmp_path):
    b, a = tmp_path / "before.dump", tmp_path / "after.dump"
    b.write_text(GOOD)
    a.write_text(header(3) + "1 1 1 1 0\n2 1 2 2 0\n3 1 3 oops 0\n")
    expect_error(r"after.dump: line 12: column y value 'oops' is not a number", a, read_displacements, b, after=a)


@pytest.mark.parametrize("kwargs, match", [
    ({"frame": 3}, r"frame=3 is out of range: the file has 3 snapshots \(valid -3 \.\.\. 2\)"),
    ({"frame": -4}, r"frame=-4 is out of range: the file has 3 snapshots"),
    ({"frame": 1.0}, r"frame=1.0 is not an integer"),
    ({"frame": True}, r"frame=True is not an integer"),
    ({"frames": (5, 0)}, r"frames\[0\]=5 is out of range: the file has 3 snapshots"),
    ({"frames": 2}, r"frames=2 must be a pair of integers"),
    ({"frame": 0, "frames": (0, 1)}, r"give frame= or frames=, not both"),
])
def test_lammps_bad_frames(tmp_path, kwargs, match):
    path, ids, positions = three_snapshots(tmp_path)
    after = three_snapshots(tmp_path, "after.dump")[0]
    expect_error(match, path, read_displacements, path, after=after, **kwargs)


def test_lammps_after_snapshot_out_of_range_names_after_file(tmp_path):
    path = three_snapshots(tmp_path)[0]
    single = tmp_path / "single.dump"
    single.write_text(GOOD)
    expect_error(r"frame=2 is out of range: the file has 1 snapshot ", single, read_displacements, path, after=single,
                 frame=2)
    expect_error(r"frames\[1\]=1 is out of range: the file has 1 snapshot ", single, read_displacements, path,
                 after=single, frames=(0, 1))


def test_lammps_without_after(tmp_path):
    path = three_snapshots(tmp_path)[0]
    expect_error(r"a LAMMPS dump needs the after-growth dump too \(after=FILE\), or frames=\(A, B\)", path,
                 read_displacements, path)
    expect_error(r"frames\[0\]=7 is out of range", path, read_displacements, path, frames=(7, 0))


@pytest.mark.parametrize("content, match", [
    ("x0,y0,x1,y1\n1,2,3,4\n", r"is not a LAMMPS text dump"),
    ("", r"empty file"),
])
def test_lammps_after_is_not_a_dump(tmp_path, content, match):
    b, a = tmp_path / "before.dump", tmp_path / "after.csv"
    b.write_text(GOOD)
    a.write_text(content)
    expect_error(match, a, read_displacements, b, after=a)


def test_lammps_missing_after_file(tmp_path):
    b = tmp_path / "before.dump"
    b.write_text(GOOD)
    missing = tmp_path / "gone.dump"
    expect_error(r"cannot read \(No such file or directory\)", missing, read_displacements, b, after=missing)


# --------------------------------------------------------------------------------------------------
# tracking CSV (long form)


def tracks(seed, n=25):
    rng, before, after, ids = scene(seed, n)
    middle = 0.5 * (before + after)
    gone = ids[:3]    # lost after frame 0
    late = ids[3:5]   # appear only from frame 1
    first = ~np.isin(ids, late)
    last = ~np.isin(ids, gone)
    frames = [(0, ids[first], before[first]), (1, ids, middle), (2, ids[last], after[last])]
    return frames, ids, before, after, first & last, rng


def test_tracks_round_trip_with_unmatched_particles(tmp_path):
    frames, ids, before, after, both, rng = tracks(11)
    path = tmp_path / "tracks.csv"
    path.write_text(examples.tracks_csv_text(frames, digits=DIGITS))
    data = read_displacements(path, frames=(0, 2))
    np.testing.assert_array_equal(data.ids, np.sort(ids[both]))
    np.testing.assert_allclose(data.positions_before, by_id(ids[both], before[both]), rtol=TEXT_RTOL)
    np.testing.assert_allclose(data.positions_after, by_id(ids[both], after[both]), rtol=TEXT_RTOL)
    assert data.meta["dropped_unmatched"] == 5
    assert (data.meta["dropped_before"], data.meta["dropped_after"]) == (3, 2)
    assert data.meta["frames"] == (0, 2) and data.meta["format"] == "tracks"
    assert data.center is None


def test_tracks_reversed_frames_swap_before_and_after(tmp_path):
    frames, ids, before, after, both, _ = tracks(12)
    path = tmp_path / "tracks.csv"
    path.write_text(examples.tracks_csv_text(frames, digits=DIGITS, pandas_index=False))
    data = read_displacements(path, frames=(2, 0))
    np.testing.assert_allclose(data.positions_before, by_id(ids[both], after[both]), rtol=TEXT_RTOL)


def test_tracks_two_frames_default_in_increasing_order(tmp_path):
    frames, ids, before, after, both, rng = tracks(13)
    text = examples.tracks_csv_text([frames[2], frames[0]], digits=DIGITS)  # frame 2 rows written first
    path = tmp_path / "two.csv"
    path.write_text(text)
    data = read_displacements(path)
    assert data.meta["frames"] == (0, 2)
    np.testing.assert_allclose(data.positions_before, by_id(ids[both], before[both]), rtol=TEXT_RTOL)
    np.testing.assert_allclose(data.positions_after, by_id(ids[both], after[both]), rtol=TEXT_RTOL)


def test_tracks_integral_floats_and_shuffled_rows(tmp_path):
    # pandas writes an integer column that held NaN as floats ("3.0"); rows need not be grouped by frame
    text = "particle,frame,x,y,extra\n3.0,1,1.5,2.5,a\n3.0,0,1.0,2.0,b\n4.0,0,5.0,6.0,c\n4.0,1,5.5,6.5,d\n"
    path = tmp_path / "floats.csv"
    path.write_text(text)
    data = read_displacements(path)
    np.testing.assert_array_equal(data.ids, [3, 4])
    np.testing.assert_array_equal(data.positions_after - data.positions_before, np.full((2, 2), 0.5))


TRACK_HEAD = "frame,particle,x,y\n"


@pytest.mark.parametrize("text, kwargs, match", [
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n2,1,2,2\n", {}, r"the file has 3 frames \(0, 1, 2\); pass frames=\(A, B\)"),
    (TRACK_HEAD + "5,1,0,0\n5,2,1,1\n", {}, r"the file has only one frame \(5\); need two"),
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n", {"frames": (0, 4)}, r"frame 4 is not in the file \(it has 2 frames: 0, 1\)"),
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n", {"frames": (1, 1)}, r"frames=\(1, 1\) picks the same frame twice"),
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n", {"frames": (0, 1.5)}, r"frames\[1\]=1.5 is not an integer"),
    (TRACK_HEAD + "0,1,0,0\n0,1,3,3\n1,1,1,1\n", {}, r"particle 1 appears more than once in frame 0"),
    (TRACK_HEAD + "0,1,0,0\n1,2,1,1\n", {}, r"no particle is present in both frame 0 and frame 1"),
    (TRACK_HEAD + "0,1,0,0\n1,1,nan,1\n", {}, r"line 3: x, y = nan, 1.0 is NaN or inf"),
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n1,2,x,1\n", {}, r"line 4: column x value 'x' is not a number"),
    (TRACK_HEAD + "0,1,0,0\n0.5,1,1,1\n", {}, r"line 3: frame 0.5 is not an integer"),
    (TRACK_HEAD + "0,1,0,0\n1,1.5,1,1\n", {}, r"line 3: particle 1.5 is not an integer"),
    ("frame,x,y\n0,1,1\n", {}, r"missing column particle \(need frame, particle, x, y\)"),
    ("frame,particle\n0,1\n", {}, r"missing columns x, y \(need frame, particle, x, y\)"),
    (TRACK_HEAD, {}, r"no data rows after the header"),
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n", {"after": "x.csv"}, r"after= is only for LAMMPS dumps, and this is a tracking"),
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n", {"frame": 0}, r"frame= is only for LAMMPS dumps \(use frames=\(A, B\)"),
])
def test_tracks_bad_input(tmp_path, text, kwargs, match):
    path = tmp_path / "tracks.csv"
    path.write_text(text)
    expect_error(match, path, read_displacements, path, **kwargs)


def test_tracks_nan_in_an_unused_frame_is_ignored(tmp_path):
    path = tmp_path / "tracks.csv"
    path.write_text(TRACK_HEAD + "0,1,0,0\n1,1,nan,nan\n2,1,2,2\n")
    data = read_displacements(path, frames=(0, 2))
    np.testing.assert_array_equal(data.positions_after, [[2, 2]])


# --------------------------------------------------------------------------------------------------
# the checked-in examples


def test_examples_read_as_documented():
    npz = read_displacements(DATA / "example.npz")
    assert npz.n == examples.N_PARTICLES
    np.testing.assert_array_equal(npz.center, examples.CENTER)
    assert (npz.r_out, npz.R) == (examples.R_OUT, examples.R_SPHERE)
    order = np.argsort(npz.ids)

    wide = read_displacements(DATA / "example_wide.csv")
    np.testing.assert_array_equal(wide.ids, npz.ids)
    np.testing.assert_allclose(wide.positions_after, npz.positions_after, rtol=TEXT_RTOL)

    dumps = read_displacements(DATA / "example_before.dump", after=DATA / "example_after.dump")
    np.testing.assert_array_equal(dumps.ids, npz.ids[order])
    np.testing.assert_allclose(dumps.positions_before, npz.positions_before[order], rtol=TEXT_RTOL)
    np.testing.assert_allclose(dumps.positions_after, npz.positions_after[order], rtol=0, atol=TEXT_RTOL * 25)
    np.testing.assert_array_equal(dumps.center, examples.CENTER)
    assert dumps.meta["timestep_before"] == 1000 and dumps.meta["coordinates_after"] == "xs ys"

    tracked = read_displacements(DATA / "example_tracks.csv", frames=(0, 2))
    assert tracked.n == examples.N_PARTICLES - 5 and tracked.meta["dropped_unmatched"] == 5
    rows = np.searchsorted(npz.ids[order], tracked.ids)
    np.testing.assert_allclose(tracked.positions_after, npz.positions_after[order][rows], rtol=TEXT_RTOL)


def test_examples_are_regenerated_identically(tmp_path):
    written = examples.write_examples(tmp_path)
    for path in written.values():
        checked_in = DATA / path.name
        if path.suffix == ".npz":  # zip members carry a time stamp: compare the arrays
            with np.load(path) as new, np.load(checked_in) as old:
                assert sorted(new.files) == sorted(old.files)
                for key in new.files:
                    np.testing.assert_array_equal(new[key], old[key])
        else:
            assert path.read_bytes() == checked_in.read_bytes(), f"{checked_in.name} is stale: rerun make_examples.py"


def test_readme_section_names_every_format():
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    for needle in ("positions_before", "x0, y0, x1, y1", "ITEM: TIMESTEP", "xs ys", "frame, particle, x, y",
                   "dropped_unmatched", "example_tracks.csv", "example_before.dump", "example.npz", "example_wide.csv"):
        assert needle in text, needle


def test_docstring_examples():
    result = doctest.testmod(readers, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0


def test_every_error_message_in_the_module_starts_with_the_source():
    # _fail is the only place that raises; every raise goes through it (checked textually)
    source = Path(readers.__file__).read_text()
    raises = re.findall(r"^\s*raise .*$", source, flags=re.M)
    assert raises == ["    raise ValueError(_one_line(f\"{source}: {message}\"))"]
