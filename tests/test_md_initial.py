"""Reading an initial packing (numerics/md/initial.py): every damaged or foreign file is one error naming it."""

import zipfile

import numpy as np
import pytest

from oddgrowth.numerics.md import initial


@pytest.fixture
def good(tmp_path):
    path = tmp_path / "pack.npz"
    np.savez(path, positions=np.array([[0.0, 0.0], [1.0, 0.0]]), radii=np.array([0.5, 0.5]),
             container_radius=2.0, center=np.array([0.5, -0.5]))
    return path


def test_reads_both_layouts(good, tmp_path):
    positions, radii, rc, center = initial.load_initial(good)
    assert positions.shape == (2, 2) and radii.tolist() == [0.5, 0.5] and rc == 2.0
    assert center.tolist() == [0.5, -0.5]
    other = tmp_path / "out.npz"
    np.savez(other, positions_before=positions, radii_before=radii, r_out=3.0)
    assert initial.load_initial(other)[2] == 3.0


def test_garbage_truncated_empty_and_pickled_files(good, tmp_path):
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not an npz at all\n" * 10)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[: len(good.read_bytes()) // 2])
    empty = tmp_path / "empty.npz"
    empty.write_bytes(b"")
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, positions=np.array([object(), object()]), radii=np.ones(2), container_radius=2.0)
    for path in (garbage, truncated, empty, pickled):
        with pytest.raises(ValueError, match=rf"initial='{path}'") as info:
            initial.load_initial(path)
        assert "allow_pickle" not in str(info.value)


def test_wrong_keys_shapes_and_values(tmp_path):
    cases = {
        "keys": dict(x=np.ones(3)),
        "shape": dict(positions=np.ones((3, 3)), radii=np.ones(3), container_radius=2.0),
        "radii": dict(positions=np.ones((3, 2)), radii=np.ones(2), container_radius=2.0),
        "nan": dict(positions=np.full((2, 2), np.nan), radii=np.ones(2), container_radius=2.0),
        "center": dict(positions=np.ones((2, 2)), radii=np.ones(2), container_radius=2.0, center=np.ones(3)),
    }
    expected = {"keys": "lacks the keys", "shape": "must be", "radii": "must be", "nan": "non-finite",
                "center": "center has shape"}
    for name, arrays in cases.items():
        path = tmp_path / f"{name}.npz"
        np.savez(path, **arrays)
        with pytest.raises(ValueError, match=expected[name]):
            initial.load_initial(path)


def test_size_from_the_header_is_checked_before_allocation(tmp_path):
    # A header that claims 10^11 rows: refused from the header, without allocating 1.6 TB.
    path = tmp_path / "huge.npz"
    header = {"descr": "<f8", "fortran_order": False, "shape": (10**11, 2)}
    with zipfile.ZipFile(path, "w") as archive:
        with archive.open("positions.npy", "w") as member:
            np.lib.format.write_array_header_2_0(member, header)
        with archive.open("radii.npy", "w") as member:
            np.lib.format.write_array_header_2_0(member, {**header, "shape": (10**11,)})
        with archive.open("container_radius.npy", "w") as member:
            np.lib.format.write_array(member, np.array(2.0))
    with pytest.raises(ValueError, match="holds 100000000000 disks; at most N=2000000"):
        initial.load_initial(path)


def test_content_hash_changes_with_the_content(good, tmp_path):
    copy = tmp_path / "copy.npz"
    copy.write_bytes(good.read_bytes())
    assert initial.file_sha256(copy) == initial.file_sha256(good)
    np.savez(copy, positions=np.array([[0.0, 0.0], [1.1, 0.0]]), radii=np.array([0.5, 0.5]), container_radius=2.0)
    assert initial.file_sha256(copy) != initial.file_sha256(good)
