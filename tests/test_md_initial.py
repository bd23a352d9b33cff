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


def test_centres_outside_the_container_are_refused_naming_count_and_distance(tmp_path):
    path = tmp_path / "outside.npz"
    positions = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 102.0], [-101.0, 0.0]])
    np.savez(path, positions=positions + np.array([3.0, 4.0]), radii=np.full(4, 0.5), container_radius=2.0,
             center=np.array([3.0, 4.0]))
    with pytest.raises(ValueError, match=rf"initial='{path}': 2 of 4 disk centres lie outside the container of radius "
                                         r"2: the farthest, disk 2, is 102 from its centre, 100 beyond the wall "
                                         r"\(every centre must lie within the container radius, relative tolerance "
                                         r"1e-09"):
        initial.load_initial(path)
    # at the wall (round-off allowed) is inside; beyond the tolerance is not
    inside = np.array([[0.0, 0.0], [2.0 * (1 + 1e-12), 0.0]])
    initial.check_packing(inside, [0.5, 0.5], 2.0)
    with pytest.raises(ValueError, match="1 of 2 disk centres lie outside"):
        initial.check_packing(inside * [1 + 1e-8, 1.0], [0.5, 0.5], 2.0)


def test_coincident_centres_are_refused(tmp_path):
    rng = np.random.default_rng(3)
    positions = rng.uniform(-20.0, 20.0, size=(2000, 2))
    radii = rng.choice([0.4, 0.5, 0.6, 0.7], size=2000)
    initial.check_packing(positions, radii, 40.0)  # random centres: none closer than 1e-6 of a contact
    for gap, refused in ((0.0, True), (0.5e-6, True), (2e-6, False)):
        moved = positions.copy()
        moved[1500] = moved[20] + [gap * (radii[20] + radii[1500]), 0.0]
        if refused:
            with pytest.raises(ValueError, match=r"1 pairs of disks have coincident centres \(first: disks 20 and "
                                                 r"1500 at .*closer than 1e-06 of their contact distance"):
                initial.check_packing(moved, radii, 40.0)
        else:
            initial.check_packing(moved, radii, 40.0)
    path = tmp_path / "same.npz"
    np.savez(path, positions=[[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]], radii=np.full(3, 0.5), container_radius=2.0)
    with pytest.raises(ValueError, match=rf"initial='{path}': 1 pairs of disks have coincident centres"):
        initial.load_initial(path)


def test_a_named_pipe_is_refused_without_reading_it(tmp_path):
    import os

    from _md_systems import call_unless_blocked_on

    fifo = tmp_path / "pipe.npz"
    os.mkfifo(fifo)  # opening it for reading would block until a writer comes
    with pytest.raises(ValueError, match=rf"initial='{fifo}': is not a regular file"):
        call_unless_blocked_on(fifo, lambda: initial.load_initial(fifo))
    with pytest.raises(FileNotFoundError, match="no such file"):
        initial.load_initial(tmp_path / "missing.npz")
