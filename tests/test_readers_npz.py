"""The NPZ reader (analysis/data/readers/npz.py): exact round trip, every bad content, sizes before allocation."""

from __future__ import annotations

import io
import tracemalloc
import zipfile

import numpy as np
import pytest
from _readers_common import expect_error, scene

from oddgrowth.analysis.data.readers import npz, read_displacements

# a reader that leaks a RuntimeWarning (overflow, invalid cast) fails here
pytestmark = pytest.mark.filterwarnings("error")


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
    ({"after": "other.npz"}, r"after= is only for LAMMPS dumps, XYZ and GSD files, and this is an NPZ file"),
    ({"frame": 0}, r"frame= is only for LAMMPS dumps"),
    ({"frames": (0, 1)}, r"frames= is only for tracking CSVs, LAMMPS dumps, XYZ and GSD files"),
])
def test_npz_rejects_options_it_does_not_take(tmp_path, option, match):
    path = _npz(tmp_path, positions_before=np.zeros((2, 2)), positions_after=np.zeros((2, 2)))
    expect_error(match, path, read_displacements, path, **option)


# --------------------------------------------------------------------------------------------------
# sizes are checked from the headers, before numpy allocates


def _npy_header(shape, descr="<f8"):
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(buffer, {"descr": descr, "fortran_order": False, "shape": shape})
    return buffer.getvalue()


def _forged_npz(path, shape, data=b"\0" * 64, name="positions_before.npy"):
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr(name, _npy_header(shape) + data)
        archive.writestr("positions_after.npy", _npy_header((1, 2)) + b"\0" * 16)
    return path


def test_header_claiming_1e11_rows_is_refused_before_allocation(tmp_path):
    path = _forged_npz(tmp_path / "forged.npz", (10**11, 2))
    tracemalloc.start()  # numpy reports its allocations to tracemalloc
    try:
        expect_error(r"key positions_before: the header announces shape \(100000000000, 2\) of float64 "
                     r"\(1.6e\+12 bytes\), beyond the limit of 1.6e\+09 bytes \(100000000 particles\)",
                     path, read_displacements, path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 10 * 2**20, peak  # far below the 1.6 TB announced (and the 1.6 GB limit)


def test_member_shorter_than_its_header_is_truncated(tmp_path):
    path = _forged_npz(tmp_path / "short.npz", (1000, 2))
    expect_error(r"key positions_before is truncated: the header announces shape \(1000, 2\) of float64 "
                 r"\(16000 bytes\), the member holds 64", path, read_displacements, path)


def test_limits_apply_to_every_member_and_the_total(tmp_path, monkeypatch):
    path = _npz(tmp_path, positions_before=np.zeros((50, 2)), positions_after=np.zeros((50, 2)), extra=np.zeros(10))
    monkeypatch.setattr(npz, "MAX_ARRAY_BYTES", 500)
    expect_error(r"key positions_before holds 928 bytes, beyond the limit of 500", path, read_displacements, path)
    monkeypatch.setattr(npz, "MAX_ARRAY_BYTES", 10**6)
    monkeypatch.setattr(npz, "MAX_NPZ_BYTES", 1000)
    expect_error(r"the archive holds \d+ bytes uncompressed, beyond the limit of 1000", path, read_displacements, path)


def test_corrupt_and_truncated_archives_and_another_npz(tmp_path):
    rng = np.random.default_rng(20)
    good = tmp_path / "good.npz"
    np.savez_compressed(good, positions_before=rng.uniform(size=(500, 2)), positions_after=rng.uniform(size=(500, 2)))
    raw = good.read_bytes()
    flipped = bytearray(raw)
    flipped[300:302] = bytes(255 - b for b in flipped[300:302])  # inside the first member's deflate stream
    cases = {"flipped.npz": (bytes(flipped), r"cannot read key positions_before \("),
             "half.npz": (raw[: len(raw) // 2], r"not a readable NPZ archive \(File is not a zip file\)"),
             "head.npz": (raw[:40], r"not a readable NPZ archive")}
    for name, (content, match) in cases.items():
        path = tmp_path / name
        path.write_bytes(content)
        expect_error(match, path, read_displacements, path)
    other = _npz(tmp_path, checkpoint_phase=np.int64(2), state=np.zeros((3, 4)))  # e.g. an MD checkpoint
    expect_error(r"missing key positions_before, positions_after \(need positions_before, positions_after; the file "
                 r"has checkpoint_phase, state\)", other, read_displacements, other)


def test_ids_are_exact_integers(tmp_path):
    big = 2**53
    path = _npz(tmp_path, positions_before=np.zeros((3, 2)), positions_after=np.ones((3, 2)),
                ids=np.array([big, big + 1, -big - 1], dtype=np.int64))
    data = read_displacements(path)
    assert data.ids.tolist() == [big, big + 1, -big - 1] and data.ids.dtype == np.int64
    unsigned = _npz(tmp_path, positions_before=np.zeros((2, 2)), positions_after=np.ones((2, 2)),
                    ids=np.array([1, 2**63], dtype=np.uint64))
    expect_error(r"ids holds 9223372036854775808, beyond the 64-bit signed integer range", unsigned,
                 read_displacements, unsigned)
    floats = _npz(tmp_path, positions_before=np.zeros((2, 2)), positions_after=np.ones((2, 2)),
                  ids=np.array([1.0, 2.0**53]))
    expect_error(r"ids holds the float 9007199254740992.0, beyond 2\*\*53 where floats cannot hold every integer",
                 floats, read_displacements, floats)
    small_floats = _npz(tmp_path, positions_before=np.zeros((2, 2)), positions_after=np.ones((2, 2)),
                        ids=np.array([3.0, -7.0]))
    assert read_displacements(small_floats).ids.tolist() == [3, -7]


@pytest.mark.parametrize("change, match", [
    ({"positions_after": np.full((2, 2), 1e300)},
     r"positions_after has a coordinate of magnitude 1e\+300 \(first at row 0\), beyond the limit 1e\+100"),
    ({"positions_before": np.array([[0.0, 0.0], [0.0, -2e100]])}, r"positions_before .* \(first at row 1\)"),
    ({"center": np.array([1e300, 0.0])}, r"center=.* is beyond the limit 1e\+100"),
    ({"r_out": np.float64(1e300)}, r"r_out=1e\+300 is beyond the limit 1e\+100"),
])
def test_absurd_magnitudes_are_refused(tmp_path, change, match):
    arrays = {"positions_before": np.zeros((2, 2)), "positions_after": np.ones((2, 2)), **change}
    path = _npz(tmp_path, **arrays)
    expect_error(match, path, read_displacements, path)


# --- the growth field (issue 28) --------------------------------------------------------------------------------

@pytest.mark.parametrize("field", ["gaussian", "inclusion", "sphere"])
def test_the_growth_field_is_read_back(tmp_path, field):
    """What simulate writes for a field (``growth``, ``growth_json``; ``R`` NaN for a field without one) reads back
    into ``DisplacementData.growth`` without its disk, ``R`` set exactly for the sphere."""
    from oddgrowth.theory.growth import GaussianBump, Inclusion, Sphere

    made = {"gaussian": GaussianBump(0.01, 15.0), "inclusion": Inclusion(2.7, 0.027, inner="sliding"),
            "sphere": Sphere(161.7, amplitude=0.25)}[field]
    _, before, after, _ = scene(3)
    path = tmp_path / "run.npz"
    R = getattr(made, "R", np.nan)
    np.savez(path, positions_before=before, positions_after=after, r_out=np.float64(26.9), R=np.float64(R),
             growth=np.str_(made.name), growth_json=np.str_(made.to_json()))
    data = read_displacements(path)
    assert data.growth == made and data.growth.r_out is None
    radius = 161.7 if field == "sphere" else None
    assert radius == data.R
    assert data.meta["growth"] == made.name and data.meta["growth_json"] == made.to_json()


def test_a_file_without_the_growth_keys_is_the_paper_sphere(tmp_path):
    from oddgrowth.theory.growth import Sphere

    _, before, after, _ = scene(3)
    path = tmp_path / "old.npz"
    np.savez(path, positions_before=before, positions_after=after, r_out=np.float64(75.0), R=np.float64(450.0))
    data = read_displacements(path)
    assert data.growth == Sphere(450.0) and data.R == 450.0
    path = tmp_path / "bare.npz"
    np.savez(path, positions_before=before, positions_after=after)
    assert read_displacements(path).growth is None


@pytest.mark.parametrize("change, match", [
    ({"growth": np.str_("gaussian")}, r"growth='gaussian' without growth_json: the field's parameters are not"),
    ({"growth_json": np.str_("{not json")}, r"growth_json is not a growth field \(growth field .* is not JSON"),
    ({"growth_json": np.str_('{"name": "bump"}')}, r"growth_json is not a growth field \(growth='bump' is not one"),
    ({"growth_json": np.str_('{"name": "gaussian", "amplitude": 0.1}')}, r"growth_json is not a growth field"),
    ({"growth_json": np.float64(3.0)}, r"growth_json is not a string"),
    ({"growth": np.str_("sphere"), "growth_json": np.str_('{"name": "gaussian", "amplitude": 0.1, "width": 2}')},
     r"growth='sphere' differs from the field of growth_json \('gaussian'\)"),
    ({"R": np.float64(400.0), "growth_json": np.str_('{"name": "sphere", "R": 450.0, "amplitude": 1.0}')},
     r"R=400.0 differs from the R=450.0 of growth="),
    ({"R": np.float64(400.0), "growth_json": np.str_('{"name": "gaussian", "amplitude": 0.1, "width": 2}')},
     r"R=400.0 is given but growth=.* has no sphere radius"),
    ({"R": np.float64(np.nan)}, r"R=nan must be a finite number > 0"),
])
def test_bad_growth_keys_are_refused_naming_them(tmp_path, change, match):
    arrays = {"positions_before": np.arange(10.0).reshape(5, 2), "positions_after": np.arange(10.0).reshape(5, 2)}
    arrays.update(change)
    path = _npz(tmp_path, **arrays)
    expect_error(match, path, read_displacements, path)
