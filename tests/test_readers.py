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

from oddgrowth.analysis.data import readers
from oddgrowth.analysis.data.readers import _source, read_displacements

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


def test_missing_path(tmp_path):
    path = tmp_path / "nothing.csv"
    expect_error(r"cannot read \(No such file or directory\)", path, read_displacements, path)


def _not_regular(tmp_path, kind):
    """A path that is not a regular file: a directory, a named pipe, a socket (bound, kept open) or a device."""
    import os
    import socket

    if kind == "/dev/null":
        return Path("/dev/null"), None
    path = tmp_path / f"data.{kind}"
    if kind == "directory":
        path.mkdir()
    elif kind == "fifo":
        os.mkfifo(path)
    else:
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(path))
        return path, sock
    return path, None


@pytest.mark.parametrize("kind, word", [("directory", "a directory"), ("fifo", r"a named pipe \(FIFO\)"),
                                        ("socket", "a socket"), ("/dev/null", "a character device")])
@pytest.mark.parametrize("reader", ["read_displacements", "read_npz", "read_wide_csv", "after="])
def test_non_regular_files_are_refused_without_blocking(tmp_path, kind, word, reader):
    """``fit some.fifo`` used to wait forever for a writer: a FIFO, device, directory or socket is refused from its
    mode, never opened for a blocking read (the time limit only turns a regression into a failure, not a hang)."""
    from _readers_common import time_limit

    from oddgrowth.analysis.data.readers import read_npz, read_wide_csv

    path, keep_open = _not_regular(tmp_path, kind)
    try:
        with time_limit():
            if reader == "after=":
                before = DATA / "example_before.dump"
                expect_error(rf"is {word}, not a regular file; oddgrowth reads data only from regular files", path,
                             read_displacements, before, after=path)
            else:
                call = {"read_displacements": read_displacements, "read_npz": read_npz,
                        "read_wide_csv": read_wide_csv}[reader]
                expect_error(rf"is {word}, not a regular file; oddgrowth reads data only from regular files", path,
                             call, path)
    finally:
        if keep_open is not None:
            keep_open.close()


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


def test_formats_page_names_every_format():
    text = (Path(__file__).resolve().parents[1] / "docs" / "formats.md").read_text()  # the README links it
    for needle in ("positions_before", "x0, y0, x1, y1", "ITEM: TIMESTEP", "xs ys", "frame, particle, x, y",
                   "dropped_unmatched", "example_tracks.csv", "example_before.dump", "example.npz", "example_wide.csv"):
        assert needle in text, needle


@pytest.mark.parametrize("module", ["", ".npz", ".wide_csv", ".lammps", ".tracks_csv", ".xyz", ".hoomd_gsd"])
def test_docstring_examples(module):
    module = importlib.import_module(f"oddgrowth.analysis.data.readers{module}")
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0
    assert result.failed == 0


def test_every_error_message_in_the_package_starts_with_the_source():
    # _fail is the only place that raises; every raise goes through it (checked textually)
    raises = {}
    for path in sorted(Path(readers.__file__).parent.glob("*.py")):
        for line in re.findall(r"^\s*raise .*$", path.read_text(), flags=re.M):
            raises[path.name] = [*raises.get(path.name, []), line]
    assert raises == {"_errors.py": ["    raise _InputError(str(source), str(message))"]}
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
    assert readers.MAX_ARRAY_BYTES == 16 * readers.MAX_PARTICLES and readers.MAX_TEXT_VALUES == 2**26


def _traced_peak(call, *args, **kwargs):
    """(result or the ValueError, peak bytes tracemalloc saw during the call)."""
    import tracemalloc

    tracemalloc.start()
    try:
        try:
            result = call(*args, **kwargs)
        except ValueError as exc:
            result = exc
        return result, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_a_gzip_bomb_is_refused_holding_one_small_piece(tmp_path, monkeypatch):
    """A 5 MB gzip bomb was refused only after 2.2 GB: the decompressed pieces were kept up to the limit and then
    joined (twice the limit). Now it is decompressed 64 KiB at a time and only counted: a bomb of 16 times the
    limit is refused holding 0.3 MiB (measured), whatever the limit; the old reader held 8 MiB here."""
    import zlib

    monkeypatch.setattr(_source, "MAX_TEXT_BYTES", 4 * 2**20)
    packer = zlib.compressobj(9, zlib.DEFLATED, 31)  # gzip container
    bomb = tmp_path / "bomb.dump.gz"
    bomb.write_bytes(packer.compress(b"ITEM: TIMESTEP\n") + b"".join(packer.compress(b" " * 2**20) for _ in range(64))
                     + packer.flush())
    assert bomb.stat().st_size < 2**17
    refused, peak = _traced_peak(read_displacements, bomb, frames=(0, 0))
    assert isinstance(refused, ValueError) and "is larger than 4194304 bytes after decompression" in str(refused)
    assert peak < 2**20, peak


#: The memory a text read may take (docs/formats.md, "Memory"; readers/_checks.py): the text's bytes, held once,
#: plus at most this many bytes per number parsed (3.5 float64: the parsed table, the id and frame columns as
#: int64, the sorted copies the matching needs; measured at most 3.05 float64, a tracking CSV), plus the working
#: memory of one block of lines (here 64 KiB blocks: under 1 MiB).
BYTES_PER_NUMBER = 28
BLOCK_WORKING_MEMORY = 2**20


def _table_file(tmp_path, kind, rows=300_000):
    """(path, read options, numbers the read parses) of a text file of a few MB of one of the shapes below."""
    path = tmp_path / f"{kind}.{'dump' if 'lammps' in kind else 'csv'}"
    if kind == "wide, 17 digits":
        rng = np.random.default_rng(0)
        xy = rng.uniform(-75.0, 75.0, (rows // 8, 4)).tolist()
        path.write_text("id,x0,y0,x1,y1\n" + "".join(f"{k},{a!r},{b!r},{c!r},{d!r}\n" for k, (a, b, c, d) in
                                                      enumerate(xy)))
        return path, {}, rows // 8 * 5
    if kind == "wide, one-digit numbers":
        path.write_text("x0,y0,x1,y1\n" + "1,2,3,4\n" * rows)
        return path, {}, rows * 4
    if kind == "wide with ids, one-digit numbers":
        path.write_text("id,x0,y0,x1,y1\n" + "".join(f"{k},2,3,4,5\n" for k in range(rows)))
        return path, {}, rows * 5
    if kind == "tracks, one-digit numbers":
        path.write_text("frame,particle,x,y\n" + "".join(f"{k % 2},{k // 2},3,4\n" for k in range(rows)))
        return path, {"frames": (0, 1)}, rows * 4
    atoms, snapshots = (rows // 2, 2) if kind == "lammps, one-digit numbers" else (2000, 60)
    line = "{} 2 3\n" if kind == "lammps, one-digit numbers" else "{} 12.345678901234 45.678901234567\n"
    path.write_text("".join(f"ITEM: TIMESTEP\n{t}\nITEM: NUMBER OF ATOMS\n{atoms}\nITEM: BOX BOUNDS pp pp pp\n0 90\n"
                            f"0 90\n0 1\nITEM: ATOMS id x y\n" + "".join(line.format(k + 1) for k in range(atoms))
                            for t in range(snapshots)))
    return path, {"frames": (0, -1)}, 2 * atoms * 3


@pytest.mark.parametrize("kind", ["wide, 17 digits", "wide, one-digit numbers", "wide with ids, one-digit numbers",
                                  "tracks, one-digit numbers", "lammps, one-digit numbers", "lammps, 60 snapshots"])
def test_a_text_read_holds_its_bytes_and_its_numbers_only(tmp_path, monkeypatch, kind):
    """The old readers held the bytes, the decoded text, a list of every line and lists of kept lines and line
    numbers: 9 times a realistic CSV, 42 times one of one-digit numbers (measured, 60 MB files), 5 times a LAMMPS
    dump of many snapshots. Now text is parsed a block at a time into arrays counted first."""
    from oddgrowth.analysis.data.readers import _text

    monkeypatch.setattr(_text, "_BLOCK", 2**16)
    path, options, numbers = _table_file(tmp_path, kind)
    data, peak = _traced_peak(read_displacements, path, **options)
    assert not isinstance(data, ValueError), data
    size = path.stat().st_size
    assert size > 2 * BLOCK_WORKING_MEMORY  # the bytes and numbers, not the working memory, decide
    assert peak <= size + BYTES_PER_NUMBER * numbers + BLOCK_WORKING_MEMORY, (peak / size, peak / (8 * numbers))


def test_too_many_numbers_are_refused_before_they_are_allocated(tmp_path, monkeypatch):
    """MAX_TEXT_VALUES bounds the parsed arrays (the bytes alone do not: "1,2,3,4" is 4 float64 per byte)."""
    from oddgrowth.analysis.data.readers import _checks

    monkeypatch.setattr(_checks, "MAX_TEXT_VALUES", 1000)
    wide = tmp_path / "wide.csv"
    wide.write_text("x0,y0,x1,y1\n" + "1,2,3,4\n" * 251)
    expect_error(r"the table \(x0, y0, x1, y1\) holds 1004 numbers \(251 rows of 4\), beyond the limit of 1000 "
                 r"numbers the text readers parse per read \(write large data sets as NPZ\)", wide, read_displacements,
                 wide)
    wide.write_text("x0,y0,x1,y1\n" + "1,2,3,4\n" * 250)
    assert read_displacements(wide).n == 250
    dump = tmp_path / "run.dump"
    dump.write_text(examples.lammps_dump_text([(0, np.arange(1, 168), np.zeros((167, 2)), BOX_),
                                               (1, np.arange(1, 168), np.ones((167, 2)), BOX_)]))
    expect_error(r"snapshots 0 and 1 holds 1002 numbers \(334 rows of 3\), beyond the limit", dump,
                 read_displacements, dump, frames=(0, 1))


BOX_ = [[-30.0, 50.0], [-45.0, 35.0], [-0.5, 0.5]]


def test_a_small_text_file_does_not_reserve_the_size_limit():
    import tracemalloc

    from oddgrowth.analysis.data.readers import _source

    path = DATA / "example_wide.csv"
    tracemalloc.start()
    try:
        kind, raw = _source._sniff(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert kind == "text" and raw == path.read_bytes()
    assert peak < 8 * 2**20, peak  # a few MiB at most, not MAX_TEXT_BYTES (1 GiB)


def test_a_gsd_file_without_the_gsd_package_is_one_line_naming_the_extra(tmp_path, monkeypatch, capsys):
    """Issue 32: GSD is read with the optional ``gsd`` package; without it a GSD input is one line saying how to get
    it (library: ValueError naming the file; command line: exit 2), never an ImportError."""
    import sys

    from oddgrowth.analysis.data.readers.hoomd_gsd import MISSING_EXTRA
    from oddgrowth.cli import main

    path = tmp_path / "run.gsd"
    path.write_bytes(bytes.fromhex("df65df65df65df65") + bytes(248))
    monkeypatch.setitem(sys.modules, "gsd", None)  # import gsd raises ImportError
    monkeypatch.setitem(sys.modules, "gsd.fl", None)
    with pytest.raises(ValueError, match=r"oddgrowth\[gsd\]") as info:
        read_displacements(path)
    assert str(info.value) == f"{path}: {MISSING_EXTRA}"
    assert main(["fit", str(path)]) == 2
    assert capsys.readouterr().err == f"oddgrowth: error: {path}: {MISSING_EXTRA}\n"
