"""The HOOMD GSD reader (analysis/data/readers/hoomd_gsd.py): one trajectory or two files, order, images, radii.

Issue 32: HOOMD GSD was refused.  The files are written with ``gsd.hoomd`` (the test extra installs ``gsd``; this
module is about the reader and needs it; without the package the refusal is tested in tests/test_readers.py).
"""

from __future__ import annotations

import gsd.hoomd as gsd_hoomd
import numpy as np
import pytest
from _readers_common import expect_error

from oddgrowth.analysis.data.readers import read_displacements, read_gsd
from oddgrowth.cli import main

BOX = [20.0, 16.0, 0.0, 0.0, 0.0, 0.0]


def _frame(positions, *, diameter=None, image=None, box=BOX, n=None):
    f = gsd_hoomd.Frame()
    f.particles.N = len(positions) if n is None else n
    f.particles.types = ["A"]
    f.particles.position = np.column_stack([positions, np.zeros(len(positions))]).astype(np.float32)
    if diameter is not None:
        f.particles.diameter = np.asarray(diameter, dtype=np.float32)
    if image is not None:
        f.particles.image = np.column_stack([image, np.zeros(len(image))]).astype(np.int32)
    f.configuration.box = box
    f.configuration.dimensions = 2
    return f


def _write(path, frames):
    """The frames as a trajectory; each at its own step, as HOOMD writes them (gsd.hoomd writes only what differs
    from frame 0, and a frame of nothing new would not be a frame)."""
    with gsd_hoomd.open(path, "w") as trajectory:
        for step, f in enumerate(frames):
            f.configuration.step = 1000 * step
            trajectory.append(f)
    return path


def _scene(n=25, seed=0):
    rng = np.random.default_rng(seed)
    before = rng.uniform(-7, 7, (n, 2)).astype(np.float32).astype(float)
    after = (before + rng.normal(0, 0.1, (n, 2))).astype(np.float32).astype(float)
    diameter = rng.choice([0.8, 1.0, 1.2], n).astype(np.float32)
    return before, after, diameter


def test_two_frames_of_one_trajectory_matched_by_order_with_radii_and_the_box_centre(tmp_path):
    before, after, diameter = _scene()
    path = _write(tmp_path / "run.gsd", [_frame(before, diameter=diameter), _frame(after, diameter=diameter * 1.1)])
    data = read_displacements(path)
    assert data.meta["format"] == "gsd" and data.meta["matched_by"] == "order" and data.ids is None
    np.testing.assert_array_equal(data.positions_before, before)
    np.testing.assert_array_equal(data.positions_after, after)
    np.testing.assert_array_equal(data.meta["radii_before"], 0.5 * diameter.astype(float))
    np.testing.assert_array_equal(data.meta["radii_after"], 0.5 * (diameter * 1.1).astype(float))
    np.testing.assert_array_equal(data.center, [0.0, 0.0])  # a HOOMD box spans [-L/2, L/2)
    assert data.meta["box_before"] == BOX and data.meta["coordinates_before"] == "position"


def test_a_reference_file_and_a_deformed_one_take_the_last_frame_of_each(tmp_path):
    before, after, diameter = _scene(seed=1)
    first = _write(tmp_path / "ref.gsd", [_frame(before + 1.0, diameter=diameter), _frame(before, diameter=diameter)])
    second = _write(tmp_path / "def.gsd", [_frame(after, diameter=diameter)])
    data = read_displacements(first, after=second)
    assert data.source == f"{first} + {second}" and (data.meta["frame_before"], data.meta["frame_after"]) == (1, 0)
    np.testing.assert_array_equal(data.positions_before, before)
    np.testing.assert_array_equal(read_displacements(first, after=second, frame=0).positions_before,
                                  (before + 1.0).astype(np.float32))
    np.testing.assert_array_equal(read_displacements(first, after=second, frames=(0, 0)).positions_after, after)


def test_images_unwrap_a_displacement_across_the_periodic_boundary(tmp_path):
    before = np.array([[9.5, 0.0], [0.0, 7.5]])
    after = np.array([[-9.5, 0.0], [0.0, -7.5]])  # wrapped: each moved by +1 across the box edge
    path = _write(tmp_path / "run.gsd", [_frame(before), _frame(after, image=[[1, 0], [0, 1]])])
    data = read_displacements(path)
    np.testing.assert_allclose(data.positions_after - data.positions_before, [[1.0, 0.0], [0.0, 1.0]], atol=1e-6)
    assert data.meta["coordinates_after"] == "position + image (unwrapped)"


def test_without_diameters_the_grains_have_hoomds_default_and_the_data_say_so(tmp_path):
    """gsd.hoomd writes no particles/diameter when every diameter is HOOMD's default 1: that is the schema's
    value, taken with a warning (a simulation may have left the default whatever its grains' size)."""
    before, after, diameter = _scene(seed=2)
    plain = read_displacements(_write(tmp_path / "plain.gsd", [_frame(before), _frame(after)]))
    np.testing.assert_array_equal(plain.meta["radii_before"], np.full(len(before), 0.5))
    assert plain.meta["diameter_source"].startswith("the schema's default 1")
    assert plain.warnings == (f"{tmp_path / 'plain.gsd'}: the file holds no particles/diameter, so the grains have "
                              "HOOMD's default diameter 1 (the grain size of the fit's units); if that is not their "
                              "size, the screening length in grain diameters is not either",)
    once = read_displacements(_write(tmp_path / "once.gsd", [_frame(before, diameter=diameter), _frame(after)]))
    np.testing.assert_array_equal(once.meta["radii_after"], 0.5 * diameter.astype(float))  # frame 0's, as HOOMD's
    assert once.warnings == () and once.meta["diameter_source"] == "particles/diameter"


def test_fit_reads_it_and_states_grain_diameters(tmp_path, capsys):
    from oddgrowth.analysis.data.synthetic import synthetic_particles

    data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, n=2000, rng=np.random.default_rng(3))
    shift = data.center  # HOOMD's box is centred on the origin: the packing is moved there
    side = 2.5 * data.r_out
    diameter = np.full(data.n, 0.5)  # grains of radius 0.25
    path = _write(tmp_path / "run.gsd", [_frame(data.positions_before - shift, diameter=diameter, box=[side, side, 0,
                                                                                                      0, 0, 0]),
                                         _frame(data.positions_after - shift, diameter=diameter)])
    assert main(["fit", str(path), "--R", str(data.R), "--r-out", str(data.r_out), "--bootstrap", "0",
                 "--null-replicates", "0", "--refits", "0"]) == 0
    out = capsys.readouterr().out
    assert "(d = grain diameters, from the file's grain radii)" in out and "particles/diameter" not in out


@pytest.mark.parametrize("frames, kwargs, match", [
    ([_frame(np.zeros((2, 2)))], {}, r"the file has 1 frame: give frames=\(A, B\)"),
    ([_frame(np.zeros((2, 2))) for _ in range(3)], {}, r"the file has 3 frames: give frames=\(A, B\)"),
    ([_frame(np.zeros((2, 2))) for _ in range(2)], {"frames": (0, 2)},
     r"frames\[1\]=2 is out of range: the file has 2 frames"),
    ([_frame(np.zeros((2, 2))) for _ in range(2)], {"frame": 1}, r"frame= picks the frame of each of two files"),
    ([_frame(np.zeros((2, 2))), _frame(np.zeros((3, 2)))], {},
     r"different particle counts \(2 before, 3 after\); a GSD file's particles are matched by their order"),
    ([_frame(np.array([[np.nan, 0.0], [1.0, 1.0]])), _frame(np.zeros((2, 2)))], {},
     r"frame 0: particle 0 has the position \[nan, 0\.0\] \(NaN or inf\)"),
    ([_frame(np.zeros((2, 2)), box=[0, 10, 0, 0, 0, 0]), _frame(np.zeros((2, 2)))], {},
     r"frame 0: configuration/box = \[0\.0, 10\.0, .* with Lx, Ly > 0"),
    ([_frame(np.zeros((2, 2)), diameter=[1.0, 0.0]), _frame(np.zeros((2, 2)))], {},
     r"frame 0: particles/diameter .* holds 0\.0 \(first at row 1\); grain sizes must be finite, > 0"),
])
def test_bad_files_fail_with_one_line_naming_the_file(tmp_path, frames, kwargs, match):
    path = _write(tmp_path / "bad.gsd", frames)
    expect_error(match, path, read_gsd, path, **kwargs)
    expect_error(match, path, read_displacements, path, **kwargs)


def test_a_file_that_is_not_gsd_or_not_hoomds_is_refused(tmp_path):
    import gsd.fl

    junk = tmp_path / "junk.gsd"
    junk.write_bytes(bytes.fromhex("df65df65df65df65") + bytes(range(200)))
    expect_error(r"not a readable GSD file \(RuntimeError", junk, read_displacements, junk)
    other = tmp_path / "other.gsd"
    with gsd.fl.open(name=str(other), mode="w", application="test", schema="other", schema_version=[1, 0]) as f:
        f.write_chunk(name="particles/N", data=np.array([1], dtype=np.uint32))
        f.end_frame()
    expect_error(r"a GSD file of the schema 'other', not HOOMD's \('hoomd'\)", other, read_displacements, other)


def test_the_command_line_words_the_frames_as_flags(tmp_path, capsys):
    path = _write(tmp_path / "run.gsd", [_frame(np.zeros((2, 2))) for _ in range(3)])
    assert main(["profile", str(path), "--r-out", "5"]) == 2
    assert capsys.readouterr().err == (f"oddgrowth: error: {path}: the file has 3 frames: give --frames A,B (the "
                                       "frames before and after growth), or the after-growth file too (--after FILE)\n")
