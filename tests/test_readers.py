"""Format detection and the package as a whole: sniffing, unreadable paths, the checked-in examples, messages.

Each format has its own file: tests/test_readers_npz.py, _wide_csv.py, _lammps.py, _tracks_csv.py.
"""

from __future__ import annotations

import doctest
import gzip
import importlib
import re
from pathlib import Path

import numpy as np
import pytest
from _readers_common import DATA, TEXT_RTOL, examples, expect_error, scene

from oddgrowth.analysis import readers
from oddgrowth.analysis.readers import _source, read_displacements

# a reader that leaks a RuntimeWarning (overflow, invalid cast) fails here
pytestmark = pytest.mark.filterwarnings("error")


def test_npz_detected_by_content_without_extension(tmp_path):
    _, before, after, _ = scene(3)
    path = tmp_path / "run.data"
    with open(path, "wb") as fh:
        np.savez(fh, positions_before=before, positions_after=after)
    np.testing.assert_array_equal(read_displacements(path).positions_before, before)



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


@pytest.mark.parametrize("module", ["", ".npz", ".wide_csv", ".lammps", ".tracks_csv"])
def test_docstring_examples(module):
    module = importlib.import_module(f"oddgrowth.analysis.readers{module}")
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0


def test_every_error_message_in_the_package_starts_with_the_source():
    # _fail is the only place that raises; every raise goes through it (checked textually)
    raises = {}
    for path in sorted(Path(readers.__file__).parent.glob("*.py")):
        for line in re.findall(r"^\s*raise .*$", path.read_text(), flags=re.M):
            raises[path.name] = [*raises.get(path.name, []), line]
    assert raises == {"_errors.py": ["    raise _InputError(_one_line(f\"{source}: {message}\"))"]}
    assert issubclass(readers._errors._InputError, ValueError)


def test_text_size_limit_before_and_after_gunzip(tmp_path, monkeypatch):
    monkeypatch.setattr(_source, "MAX_TEXT_BYTES", 5000)
    plain = tmp_path / "big.csv"
    plain.write_text("x0,y0,x1,y1\n" + "1,2,3,4\n" * 1000)
    expect_error(r"is larger than 5000 bytes, the limit of the text readers \(write large data sets as NPZ\)",
                 plain, read_displacements, plain)
    bomb = tmp_path / "bomb.dump.gz"  # 1 kB that inflates to 1 MB
    bomb.write_bytes(gzip.compress(b"ITEM: TIMESTEP\n" + b" " * 2**20))
    expect_error(r"is larger than 5000 bytes after decompression", bomb, read_displacements, bomb, frames=(0, 0))
    fine = tmp_path / "small.csv"
    fine.write_text("x0,y0,x1,y1\n1,2,3,4\n")
    assert read_displacements(fine).n == 1


def test_limits_are_exported():
    assert readers.MAX_PARTICLES == 10**8 and readers.MAX_TEXT_BYTES == 2**30 and readers.MAX_COORDINATE == 1e100
    assert readers.MAX_ARRAY_BYTES == 16 * readers.MAX_PARTICLES


def test_a_small_text_file_does_not_reserve_the_size_limit():
    import tracemalloc

    from oddgrowth.analysis.readers import _source

    path = DATA / "example_wide.csv"
    tracemalloc.start()
    try:
        kind, raw = _source._sniff(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert kind == "text" and raw == path.read_bytes()
    assert peak < 8 * 2**20, peak  # a few MiB at most, not MAX_TEXT_BYTES (1 GiB)


def test_limited_read_stops_one_byte_past_the_limit():
    import io

    from oddgrowth.analysis.readers._source import _read_limited

    assert _read_limited(io.BytesIO(b"x" * 10), 4) == b"xxxxx"
    assert _read_limited(io.BytesIO(b"x" * 3), 4) == b"xxx"
