"""The LAMMPS dump reader (oddgrowth.analysis.data.readers.lammps): columns, snapshots, gzip, every bad dump."""

from __future__ import annotations

import gzip

import numpy as np
import pytest
from _readers_common import BOX, DIGITS, TEXT_RTOL, by_id, examples, expect_error, scene, time_limit

from oddgrowth.analysis.data.readers import lammps, read_displacements

# a reader that leaks a RuntimeWarning (overflow, invalid cast) fails here
pytestmark = pytest.mark.filterwarnings("error")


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
    path, ids, _positions = three_snapshots(tmp_path)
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
    return (f"ITEM: TIMESTEP\n{timestep}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff pp\n{box}\n"
            f"ITEM: ATOMS {columns}\n")


GOOD = header(3) + "1 1 1.0 1.0 0\n2 1 2.0 2.0 0\n3 1 3.0 3.0 0\n"


@pytest.mark.parametrize("before_text, after_text, match", [
    (GOOD, header(3) + "1 1 1 1 0\n2 1 2 2 0\n4 1 3 3 0\n",
     r"atom ids do not match: 2 unmatched \(1 only before, 1 only after\)"),
    (GOOD, header(2) + "1 1 1 1 0\n2 1 2 2 0\n",
     r"different particle counts \(3 atoms before, 2 after\); .*1 unmatched"),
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
    (header(3, columns="type x y z") + "1 1 1 0\n1 2 2 0\n1 3 3 0\n", GOOD,
     r"ITEM: ATOMS has no id column \(it has type x y z\)"),
    (header(3, columns="id type vx vy") + "1 1 1 0\n2 1 2 0\n3 1 3 0\n", GOOD,
     r"ITEM: ATOMS needs x y, xu yu, xs ys or xsu ysu \(it has id type vx vy\)"),
    (GOOD.replace("ITEM: NUMBER OF ATOMS\n3", "ITEM: NUMBER OF ATOMS\nthree"), GOOD,
     r"line 4: number of atoms 'three' is not an integer"),
    (GOOD.replace("0 10\n0 10", "0 10\n0 x"), GOOD, r"line 7: box bounds '0 x' are not two numbers"),
    (GOOD.replace("0 10\n0 10", "0 10\n5 5"), GOOD, r"line 7: box bounds 5.0 5.0 must be finite with lo < hi"),
    (GOOD.replace("BOX BOUNDS ff ff pp", "BOX BOUNDS xy xz yz pp pp pp"), GOOD, r"triclinic boxes are not supported"),
    ("ITEM: TIMESTEP\n0\nITEM: ATOMS id x y\n1 1 1\n", GOOD,
     r"line 3: ITEM: ATOMS without a preceding ITEM: NUMBER OF ATOMS"),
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
    path, _ids, _positions = three_snapshots(tmp_path)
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
# hostile counts, huge numbers, exact ids


@pytest.mark.parametrize("count, match", [
    ("-9", r"line 4: number of atoms -9 is outside 0 \.\.\. 100000000"),
    ("1" + "0" * 30, r"line 4: number of atoms 10{30} is outside 0 \.\.\. 100000000"),
    ("100000001", r"line 4: number of atoms 100000001 is outside"),
    ("10000000", r"snapshot 0 \(timestep 0\) is truncated: 10000000 atoms announced, 15 lines present"),
])
def test_atom_count_negative_absurd_or_beyond_the_file(tmp_path, count, match):
    # NUMBER OF ATOMS -9 used to walk backwards through the file forever, growing in memory
    path = tmp_path / "count.dump"
    path.write_text(GOOD.replace("NUMBER OF ATOMS\n3", f"NUMBER OF ATOMS\n{count}") + GOOD)
    with time_limit():
        expect_error(match, path, read_displacements, path, frames=(0, 0))


def test_atom_count_limit_is_the_particle_limit(tmp_path, monkeypatch):
    monkeypatch.setattr(lammps, "MAX_PARTICLES", 2)
    path = tmp_path / "three.dump"
    path.write_text(GOOD)
    expect_error(r"line 4: number of atoms 3 is outside 0 \.\.\. 2", path, read_displacements, path, frames=(0, 0))


def test_ids_are_exact_integers(tmp_path):
    big = 2**53
    path = tmp_path / "ids.dump"
    path.write_text(header(3) + f"{big + 1} 1 1 1 0\n{big} 1 2 2 0\n{2**63 - 1} 1 3 3 0\n")
    data = read_displacements(path, frames=(0, 0))
    assert data.ids.tolist() == [big, big + 1, 2**63 - 1]
    np.testing.assert_array_equal(data.positions_before, [[2, 2], [1, 1], [3, 3]])


@pytest.mark.parametrize("atom, match", [
    (f"{2**63} 1 1 1 0", r"line 10: atom id 9223372036854775808 is outside the 64-bit integer range"),
    ("9007199254740993.0 1 1 1 0", r"line 10: atom id 9007199254740993.0 is written as a float beyond 2\*\*53"),
    ("nan 1 1 1 0", r"line 10: atom id nan is not an integer"),
    ("1 1 1e300 1 0", r"line 10: x y = 1e\+300 1 is beyond the limit 1e\+100 in magnitude"),
    ("1 1 1 -1e101 0", r"line 10: x y = 1 -1e\+101 is beyond the limit"),
])
def test_bad_ids_and_absurd_coordinates(tmp_path, atom, match):
    path = tmp_path / "bad.dump"
    path.write_text(header(1) + atom + "\n")
    expect_error(match, path, read_displacements, path, frames=(0, 0))


def test_scaled_coordinates_beyond_the_limit_after_scaling(tmp_path):
    path = tmp_path / "scaled.dump"
    path.write_text(header(1, columns="id xs ys", box="0 1e60\n0 1\n0 1") + "1 1e50 0.5\n")
    expect_error(r"line 10: xs ys scaled with the box to x y = 1e\+110 0.5 is beyond the limit", path,
                 read_displacements, path, frames=(0, 0))
    path.write_text(header(1, box="0 1e300\n0 1\n0 1") + "1 1 1 1 0\n")
    expect_error(r"line 6: box bounds 0 1e\+300 are beyond the limit 1e\+100 in magnitude", path,
                 read_displacements, path, frames=(0, 0))
