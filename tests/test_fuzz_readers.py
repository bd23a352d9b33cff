"""Fuzzing the readers: whatever the bytes, a read ends in data or in one line naming the file.

Each property writes hypothesis-generated input to a file and calls
:func:`oddgrowth.analysis.data.readers.read_displacements`. It must either return valid data or raise
:class:`ValueError` whose message is one line starting with the file name; any other exception, a
RuntimeWarning (overflow, invalid cast: warnings are errors here) or a read longer than
``READ_TIME_LIMIT`` seconds (SIGALRM; a hang) fails. Inputs: random bytes behind the magic bytes of
every format, the checked-in examples with bytes or number tokens mutated (hostile tokens: ``-9``,
``1e300``, ``2**63``, ``nan``, ...), random NPZ contents, and random valid tables, which must read
back exactly (ids as exact integers, positions bit for bit, unmatched particles counted).

The example counts are fixed and hypothesis runs derandomized (tests/conftest.py), so every run
explores the same inputs; each example takes milliseconds.
"""

from __future__ import annotations

import contextlib
import zipfile
from datetime import timedelta

import numpy as np
import pytest
from _readers_common import DATA, READ_TIME_LIMIT, time_limit
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oddgrowth.analysis.data.readers import MAX_COORDINATE, _text, read_displacements

pytestmark = pytest.mark.filterwarnings("error")

#: Per-example deadline: far above the milliseconds an example costs, so a slow shared machine does
#: not make it flaky; the hard stop for a hang is the SIGALRM limit in :func:`read_or_refuse`.
FUZZ = settings(deadline=timedelta(seconds=5), suppress_health_check=[HealthCheck.too_slow],
                max_examples=80)

EXAMPLES = {name: (DATA / name).read_bytes() for name in
            ("example.npz", "example_wide.csv", "example_tracks.csv", "example_before.dump", "example_after.dump",
             "example.extxyz")}

#: Number tokens a careless or hostile file might hold.
HOSTILE_TOKENS = ["-9", "0", "-0", "1e300", "-1e300", "1e11", "nan", "inf", "-inf", "", "9223372036854775808",
                  "-9223372036854775809", "9007199254740993", "9007199254740993.0", "1.5", "3.0", "1e-320",
                  "abc", "1_000", "0x10", "\x00", "ITEM:", "#", ",", '"', "ITEM: ATOMS id x y", "\n", "1" * 400,
                  "9" * 5000]

#: Magic bytes and headers that steer random bytes into each reader.
PREFIXES = [b"", b"PK\x03\x04", b"PK\x05\x06", b"\x1f\x8b", b"\x93NUMPY", b"ITEM: TIMESTEP\n",
            b"ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n", b"x0,y0,x1,y1\n", b"id,x0,y0,x1,y1\n",
            b"frame,particle,x,y\n", b"\xef\xbb\xbf", b"# x0 y0 x1 y1\n", b"2\nProperties=species:S:1:pos:R:3\n",
            b'3\nLattice="1 0 0 0 1 0 0 0 1" Properties=id:I:1:pos:R:2:radius:R:1\n', bytes.fromhex("df65df65df65df65")]


def read_or_refuse(paths, **kwargs):
    """Read; return the data, or None after checking the refusal is one line naming one of ``paths``."""
    try:
        with time_limit(READ_TIME_LIMIT):
            data = read_displacements(paths[0], **kwargs)
    except ValueError as exc:
        message = str(exc)
        assert "\n" not in message, message
        assert any(message.startswith(f"{path}: ") or message.startswith(f"{path} + ") for path in paths), message
        return None
    check_valid(data)
    return data


def check_valid(data):
    assert data.n >= 1 and data.positions_before.shape == data.positions_after.shape == (data.n, 2)
    for array in (data.positions_before, data.positions_after):
        assert np.all(np.isfinite(array)) and np.max(np.abs(array)) <= MAX_COORDINATE
    if data.ids is not None:
        assert data.ids.dtype == np.int64 and np.unique(data.ids).size == data.n
    assert data.n_unmatched >= 0 and all(isinstance(w, str) and "\n" not in w for w in data.warnings)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


# --------------------------------------------------------------------------------------------------
# random and mutated bytes


@FUZZ
@given(prefix=st.sampled_from(PREFIXES), body=st.binary(max_size=600),
       suffix=st.sampled_from([".csv", ".npz", ".dump", ".txt", ".dump.gz", ".xyz", ".gsd"]))
def test_random_bytes(folder, prefix, body, suffix):
    path = folder / f"random{suffix}"
    path.write_bytes(prefix + body)
    read_or_refuse([path])
    read_or_refuse([path], frames=(0, 1))


def _mutate(data, edits):
    out = bytearray(data)
    for kind, where, payload in edits:
        at = int(where * len(out)) if out else 0
        if kind == "flip" and out:
            out[min(at, len(out) - 1)] ^= 1 + payload[0] % 255 if payload else 0xFF
        elif kind == "insert":
            out[at:at] = payload
        elif kind == "delete":
            del out[at:at + 1 + len(payload) * 8]
        elif kind == "truncate":
            del out[at:]
        elif kind == "duplicate":  # repeat a slice (a doubled line or header, in text)
            out[at:at] = out[at:at + 1 + len(payload) * 16]
    return bytes(out)


EDITS = st.lists(st.tuples(st.sampled_from(["flip", "insert", "delete", "truncate", "duplicate"]),
                           st.floats(0.0, 1.0), st.binary(max_size=8)), min_size=1, max_size=4)


@FUZZ
@given(name=st.sampled_from(sorted(EXAMPLES)), edits=EDITS)
def test_mutated_example_bytes(folder, name, edits):
    path = folder / f"mutated_{name}"
    path.write_bytes(_mutate(EXAMPLES[name], edits))
    if name.endswith(".dump"):  # the other dump of the pair stays intact
        other = folder / "intact.dump"
        other.write_bytes(EXAMPLES["example_after.dump" if "before" in name else "example_before.dump"])
        pair = [path, other] if "before" in name else [other, path]
        read_or_refuse(pair, after=pair[1])
        read_or_refuse([path], frames=(0, -1))
    elif name == "example_tracks.csv":
        read_or_refuse([path], frames=(0, 2))
    else:
        read_or_refuse([path])


#: Row to edit: half the time one of the first lines (headers, LAMMPS counts and box), else anywhere.
ROW = st.one_of(st.integers(0, 12), st.integers(0, 10**6))


@FUZZ
@given(name=st.sampled_from(["example_wide.csv", "example_tracks.csv", "example_before.dump", "example.extxyz"]),
       replacements=st.lists(st.tuples(ROW, st.integers(0, 10),
                                       st.one_of(st.sampled_from(HOSTILE_TOKENS), st.text(max_size=6))),
                             min_size=1, max_size=3))
def test_hostile_number_tokens(folder, name, replacements):
    # replace whole fields (a count, an id, a coordinate, a header word) by hostile tokens
    lines = EXAMPLES[name].decode().split("\n")
    separator = "," if name.endswith(".csv") else " "
    for row, column, token in replacements:
        fields = lines[row % len(lines)].split(separator)
        fields[column % len(fields)] = token
        lines[row % len(lines)] = separator.join(fields)
    path = folder / f"tokens_{name}"
    path.write_text("\n".join(lines), encoding="utf-8", errors="surrogatepass")
    if name.endswith(".dump"):
        after = folder / "intact_after.dump"
        after.write_bytes(EXAMPLES["example_after.dump"])
        read_or_refuse([path, after], after=after)
        read_or_refuse([path], frames=(0, 1))
    elif name == "example_tracks.csv":
        read_or_refuse([path], frames=(0, 2))
    else:
        read_or_refuse([path])


@pytest.fixture(scope="module")
def gsd_example(folder):
    """A small HOOMD trajectory of two frames (diameters, images, a tilted box), written with gsd.hoomd."""
    import gsd.hoomd as gsd_hoomd  # in the test extra: a missing one fails, never skips
    rng = np.random.default_rng(5)
    path = folder / "example.gsd"
    with gsd_hoomd.open(path, "w") as trajectory:
        for step in range(2):
            f = gsd_hoomd.Frame()
            f.configuration.step, f.configuration.box = step, [12, 10, 0, 0.1, 0, 0]
            f.particles.N, f.particles.types = 12, ["A", "B"]
            f.particles.position = np.column_stack([rng.uniform(-5, 5, (12, 2)), np.zeros(12)]).astype(np.float32)
            f.particles.diameter = rng.choice([0.8, 1.2], 12).astype(np.float32)
            f.particles.image = rng.integers(-1, 2, (12, 3)).astype(np.int32)
            trajectory.append(f)
    return path.read_bytes()


@FUZZ
@given(edits=EDITS)
def test_mutated_gsd_bytes(folder, gsd_example, edits):
    path = folder / "mutated.gsd"
    path.write_bytes(_mutate(gsd_example, edits))
    read_or_refuse([path])
    read_or_refuse([path], frames=(0, -1))


HEADER_VALUE = st.one_of(st.integers(-(10**20), 10**20), st.integers(-3, 5), st.sampled_from(HOSTILE_TOKENS))
BOUND = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(HOSTILE_TOKENS))


@FUZZ
@given(snapshots=st.lists(st.tuples(HEADER_VALUE, HEADER_VALUE,
                                    st.one_of(st.just([0, 1] * 3), st.lists(BOUND, min_size=6, max_size=6)),
                                    st.integers(0, 4), st.booleans()), min_size=1, max_size=3),
       frames=st.tuples(st.integers(-1, 1), st.integers(-3, 3)))
def test_random_lammps_headers(folder, snapshots, frames):
    # counts that are negative, absurd or larger than the file (honest: the count of lines that follow);
    # box bounds of any float or token
    text = ""
    for timestep, count, bounds, n_lines, honest in snapshots:
        count = n_lines if honest else count
        box = "\n".join(f"{bounds[2 * k]} {bounds[2 * k + 1]}" for k in range(3))
        text += (f"ITEM: TIMESTEP\n{timestep}\nITEM: NUMBER OF ATOMS\n{count}\nITEM: BOX BOUNDS pp pp pp\n{box}\n"
                 f"ITEM: ATOMS id x y\n" + "".join(f"{k + 1} 0.5 0.5\n" for k in range(n_lines)))
    path = folder / "headers.dump"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    read_or_refuse([path], frames=frames)


@FUZZ
@given(n=st.integers(1, 4), changes=st.dictionaries(
    st.sampled_from(["positions_before", "positions_after", "ids", "center", "r_out", "R", "radii_before", "meta"]),
    st.tuples(st.sampled_from(["<f8", "<f4", "<i8", "<u8", "<i2", "|b1", "<c16", "<U3"]),
              st.one_of(st.none(), st.lists(st.integers(0, 4), max_size=3)),
              st.sampled_from([0.0, 1.0, -1.0, 1e300, np.nan, np.inf, 2.0**53, 2.0**64, 3.5])),
    max_size=3), compressed=st.booleans())
def test_random_npz_contents(folder, n, changes, compressed):
    # a valid archive (ids 1..n, a centre, r_out, R) with up to three keys replaced by arrays of any
    # dtype, shape (None: the key's valid shape) and value
    contents = {"positions_before": np.zeros((n, 2)), "positions_after": np.ones((n, 2)),
                "ids": np.arange(1, n + 1), "center": np.zeros(2), "r_out": np.float64(2.0), "R": np.float64(9.0)}
    for key, (dtype, shape, value) in changes.items():
        shape = contents[key].shape if shape is None and key in contents else shape or ()
        if np.dtype(dtype).kind == "U":
            contents[key] = np.full(shape, str(value))
        else:
            with np.errstate(all="ignore"):  # casting 1e300 to int16 etc. is the point, not a test failure
                contents[key] = np.full(shape, value).astype(dtype)
    path = folder / "random.npz"
    (np.savez_compressed if compressed else np.savez)(path, **contents)
    data = read_or_refuse([path])
    if not changes:
        assert data is not None and data.ids.tolist() == list(range(1, n + 1))


# --------------------------------------------------------------------------------------------------
# random valid tables read back exactly

IDS = st.integers(-(2**63), 2**63 - 1)
COORDINATE = st.floats(-MAX_COORDINATE, MAX_COORDINATE, allow_nan=False, allow_infinity=False)


@FUZZ
@given(rows=st.lists(st.tuples(IDS, COORDINATE, COORDINATE, COORDINATE, COORDINATE), min_size=1, max_size=20,
                     unique_by=lambda row: row[0]),
       order=st.permutations(["id", "x0", "y0", "x1", "y1"]), delimiter=st.sampled_from([",", "\t", ";", " "]))
def test_random_wide_tables_read_back_exactly(folder, rows, order, delimiter):
    path = folder / "valid.csv"
    columns = {"id": 0, "x0": 1, "y0": 2, "x1": 3, "y1": 4}
    lines = [delimiter.join(order)] + [delimiter.join(repr(row[columns[name]]) for name in order) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    data = read_or_refuse([path])
    assert data is not None
    table = np.array([row[1:] for row in rows])
    assert data.ids.tolist() == [row[0] for row in rows]
    np.testing.assert_array_equal(data.positions_before, table[:, :2])
    np.testing.assert_array_equal(data.positions_after, table[:, 2:])


@FUZZ
@given(particles=st.lists(st.tuples(IDS, st.booleans(), st.booleans(), COORDINATE, COORDINATE), min_size=1,
                          max_size=25, unique_by=lambda p: p[0]),
       frames=st.lists(IDS, min_size=2, max_size=2, unique=True))
def test_random_tracks_count_every_unmatched_particle(folder, particles, frames):
    rows = ["frame,particle,x,y"]
    for frame, slot in ((frames[0], 1), (frames[1], 2)):
        rows += [f"{frame},{p[0]},{p[3]!r},{p[4]!r}" for p in particles if p[slot]]
    path = folder / "tracks.csv"
    path.write_text("\n".join(rows) + "\n")
    both = sorted(p[0] for p in particles if p[1] and p[2])
    lonely = sum(p[1] != p[2] for p in particles)
    data = read_or_refuse([path], frames=tuple(frames))
    if not both:
        assert data is None  # refused: nothing to match (or a frame absent)
        return
    assert data.ids.tolist() == both
    assert data.n_unmatched == lonely == data.meta["dropped_unmatched"]
    assert (len(data.warnings) == 1) == (lonely > 0)


@FUZZ
@given(atoms=st.lists(st.tuples(st.integers(1, 2**63 - 1), COORDINATE, COORDINATE), min_size=1, max_size=20,
                      unique_by=lambda atom: atom[0]),
       shift=COORDINATE)
def test_random_lammps_pairs_read_back_exactly(folder, atoms, shift):
    def dump(timestep, rows):
        head = (f"ITEM: TIMESTEP\n{timestep}\nITEM: NUMBER OF ATOMS\n{len(rows)}\nITEM: BOX BOUNDS pp pp pp\n"
                f"-1 1\n-1 1\n-1 1\nITEM: ATOMS id x y\n")
        return head + "".join(f"{i} {x!r} {y!r}\n" for i, x, y in rows)

    before, after = folder / "before.dump", folder / "after.dump"
    before.write_text(dump(0, atoms))
    after.write_text(dump(1, [(i, y, shift) for i, x, y in reversed(atoms)]))
    data = read_or_refuse([before, after], after=after)
    assert data is not None
    ordered = sorted(atoms)
    assert data.ids.tolist() == [a[0] for a in ordered]
    np.testing.assert_array_equal(data.positions_before, [[a[1], a[2]] for a in ordered])
    np.testing.assert_array_equal(data.positions_after, [[a[2], shift] for a in ordered])


# --------------------------------------------------------------------------------------------------
# text is parsed a block at a time: where the blocks end changes nothing


def _outcome(paths, **kwargs):
    """What a read gives: ``("data", arrays and fields)`` or ``("error", message)``."""
    try:
        with time_limit(READ_TIME_LIMIT):
            data = read_displacements(paths[0], **kwargs)
    except ValueError as exc:
        return "error", str(exc)
    return "data", (data.positions_before.tobytes(), data.positions_after.tobytes(),
                    None if data.ids is None else data.ids.tolist(), data.n_unmatched, data.warnings,
                    None if data.center is None else data.center.tolist())


@contextlib.contextmanager
def _blocks_of(size):
    """Parse text ``size`` bytes at a time (a block ends at the first line end after ``size`` bytes)."""
    saved = _text._BLOCK
    _text._BLOCK = size
    try:
        yield
    finally:
        _text._BLOCK = saved


@FUZZ
@given(name=st.sampled_from(sorted(n for n in EXAMPLES if not n.endswith(".npz"))), edits=EDITS,
       block=st.integers(1, 300), line_end=st.sampled_from(["\n", "\r\n", "\r", "\x0c", "\u2028"]))
def test_block_size_changes_no_result(folder, name, edits, block, line_end):
    """Lines split across blocks, any line end: the same data or the same message as one block for the file."""
    text = EXAMPLES[name].decode().replace("\n", line_end)
    path = folder / f"blocks_{name}"
    path.write_bytes(_mutate(text.encode(), edits))
    kwargs = {"frames": (0, 2)} if "tracks" in name else {"frames": (0, -1)} if name.endswith(".dump") else {}
    whole = _outcome([path], **kwargs)
    with _blocks_of(block):
        assert _outcome([path], **kwargs) == whole


@pytest.mark.parametrize("line_end", ["\n", "\r\n", "\r", "\x0c", "\u2028"])
def test_the_examples_read_alike_in_blocks_of_any_size(folder, line_end):
    """The property above with its edits left out: every example reads, into the same data, whatever the blocks."""
    for name in sorted(n for n in EXAMPLES if not n.endswith(".npz")):
        path = folder / f"whole_{name}"
        path.write_bytes(EXAMPLES[name].decode().replace("\n", line_end).encode())
        kwargs = {"frames": (0, 2)} if "tracks" in name else {"frames": (0, -1)} if name.endswith(".dump") else {}
        whole = _outcome([path], **kwargs)
        assert whole[0] == "data", whole
        for block in (1, 2, 3, 5, 17, 64, 1000):
            with _blocks_of(block):
                assert _outcome([path], **kwargs) == whole, (name, block)


def test_the_examples_are_valid_inputs():
    # the mutations start from files that read cleanly (else the properties above prove little)
    assert read_or_refuse([DATA / "example.npz"]) is not None
    assert read_or_refuse([DATA / "example_tracks.csv"], frames=(0, 2)) is not None
    pair = [DATA / "example_before.dump", DATA / "example_after.dump"]
    assert read_or_refuse(pair, after=pair[1]) is not None
    with zipfile.ZipFile(DATA / "example.npz") as archive:
        assert "positions_before.npy" in archive.namelist()
