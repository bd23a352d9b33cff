"""The NPZ reader (oddgrowth.analysis.readers.npz): exact round trip, every bad content."""

from __future__ import annotations

import numpy as np
import pytest
from _readers_common import expect_error, scene

from oddgrowth.analysis.readers import read_displacements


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
