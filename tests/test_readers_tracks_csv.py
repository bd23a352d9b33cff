"""The tracking-CSV reader (oddgrowth.analysis.readers.tracks_csv): matching by particle, frames, bad input."""

from __future__ import annotations

import numpy as np
import pytest
from _readers_common import DIGITS, TEXT_RTOL, by_id, examples, expect_error, scene

from oddgrowth.analysis.readers import read_displacements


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
