"""The tracking-CSV reader (oddgrowth.analysis.data.readers.tracks_csv): matching by particle, frames, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from _readers_common import DIGITS, TEXT_RTOL, by_id, examples, expect_error, scene

from oddgrowth.analysis.data.readers import read_displacements

# a reader that leaks a RuntimeWarning (overflow, invalid cast) fails here
pytestmark = pytest.mark.filterwarnings("error")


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
    frames, ids, before, after, both, _rng = tracks(11)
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
    frames, ids, _before, after, both, _ = tracks(12)
    path = tmp_path / "tracks.csv"
    path.write_text(examples.tracks_csv_text(frames, digits=DIGITS, pandas_index=False))
    data = read_displacements(path, frames=(2, 0))
    np.testing.assert_allclose(data.positions_before, by_id(ids[both], after[both]), rtol=TEXT_RTOL)


def test_tracks_two_frames_default_in_increasing_order(tmp_path):
    frames, ids, before, after, both, _rng = tracks(13)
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
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n", {"after": "x.csv"},
     r"after= is only for LAMMPS dumps, XYZ and GSD files, and this is a tracking"),
    (TRACK_HEAD + "0,1,0,0\n1,1,1,1\n", {"frame": 0},
     r"frame= is only for LAMMPS dumps, XYZ and GSD files \(use frames=\(A, B\)"),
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


def test_particles_missing_from_the_second_frame_are_counted_and_warned(tmp_path):
    # the case: 1000 of 3000 particles missing from frame 1 used to be reported as "2000 particles"
    rng = np.random.default_rng(21)
    first = rng.uniform(-10, 10, (3000, 2))
    kept = np.sort(rng.choice(3000, 2000, replace=False))
    late = np.arange(3000, 3010)  # ten particles appear only in frame 1
    frames = [(0, np.arange(3000), first),
              (1, np.concatenate([kept, late]), np.concatenate([first[kept] + 0.1, rng.uniform(-10, 10, (10, 2))]))]
    path = tmp_path / "lost.csv"
    path.write_text(examples.tracks_csv_text(frames, digits=17))
    data = read_displacements(path)
    assert data.n == 2000 and data.ids.tolist() == kept.tolist()
    assert data.n_unmatched == 1010 == data.meta["dropped_unmatched"]
    assert (data.meta["dropped_before"], data.meta["dropped_after"]) == (1000, 10)
    assert len(data.warnings) == 1
    warning = data.warnings[0]
    assert warning.startswith(f"{path}: 1010 unmatched particles left out: 1000 of the 3000 in frame 0 are missing "
                              f"from frame 1, 10 of the 2010 in frame 1 are missing from frame 0; 2000 matched")
    assert "\n" not in warning


def test_no_warning_when_every_particle_is_matched(tmp_path):
    path = tmp_path / "full.csv"
    path.write_text(TRACK_HEAD + "0,1,0,0\n0,2,1,1\n1,2,1.5,1\n1,1,0.5,0\n")
    data = read_displacements(path)
    assert data.n_unmatched == 0 and data.warnings == () and data.meta["dropped_unmatched"] == 0


def test_ids_and_frames_are_exact_integers(tmp_path):
    big = 2**53
    path = tmp_path / "ids.csv"
    path.write_text(TRACK_HEAD + f"{big},{big + 1},0,0\n{big},{big},1,1\n{big + 1},{big + 1},0.5,0\n"
                                 f"{big + 1},{big},1.5,1\n")
    data = read_displacements(path)
    assert data.meta["frames"] == (big, big + 1)
    assert data.ids.tolist() == [big, big + 1]
    np.testing.assert_array_equal(data.positions_after - data.positions_before, [[0.5, 0], [0.5, 0]])


@pytest.mark.parametrize("text, kwargs, match", [
    (TRACK_HEAD + "0,1,1e300,0\n1,1,0,0\n", {}, r"line 2: x, y = 1e\+300, 0 is beyond the limit 1e\+100"),
    (TRACK_HEAD + "0,1,0,0\n1e300,1,0,0\n", {}, r"line 3: frame 1e300 is written as a float beyond 2\*\*53"),
    (TRACK_HEAD + f"0,{2**64},0,0\n1,1,0,0\n", {}, r"line 2: particle 18446744073709551616 is outside the 64-bit"),
    (TRACK_HEAD + "0,1,0,0\n1,1,0,0\n", {"frames": (0, 2**70)}, r"frame 1180591620717411303424 is not in the file"),
])
def test_absurd_values(tmp_path, text, kwargs, match):
    path = tmp_path / "tracks.csv"
    path.write_text(text)
    expect_error(match, path, read_displacements, path, **kwargs)


def test_unused_frames_may_hold_anything_numeric(tmp_path):
    # as with NaN positions, only the two frames compared must be clean
    path = tmp_path / "tracks.csv"
    path.write_text(TRACK_HEAD + "0,1,0,0\n1,1.5,1e300,nan\n2,1,2,2\n")
    data = read_displacements(path, frames=(0, 2))
    np.testing.assert_array_equal(data.positions_after, [[2, 2]])
