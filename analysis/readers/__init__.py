"""Readers of particle displacement data: our MD's NPZ, wide CSV, LAMMPS dumps, particle-tracking CSV.

Every reader returns a :class:`~oddgrowth.analysis.displacement_data.DisplacementData` (matched
positions before and after growth, shape ``[n, 2]``). The single entry point is
:func:`read_displacements`, which recognises the format from the file:

===============================  =====================================================================
format                           recognised by
===============================  =====================================================================
NPZ (what ``oddgrowth simulate``  extension ``.npz`` (or a zip archive's magic bytes)
writes)
LAMMPS text dump, two files      first non-empty line starts with ``ITEM:`` (``ITEM: TIMESTEP``); may
(before, ``after=``)             be gzip-compressed (``dump ... .gz``)
wide CSV                         header has ``x0, y0, x1, y1``
tracking CSV (long form,         header has ``frame, particle, x, y``
as trackpy writes)
===============================  =====================================================================

Every problem with the input raises :class:`ValueError` whose message is one line that starts with
the file name ("run.csv: missing column y1 (need x0, y0, x1, y1)"); a missing or unreadable file is
reported the same way (not as :class:`OSError`), so a command line needs to catch one type only.

Text formats are parsed with :func:`numpy.loadtxt` on the selected columns (a C parser); the slow,
line-by-line scan runs only after a parse failure, to name the offending line. A LAMMPS dump is
indexed by its ``ITEM:`` headers first, and only the selected snapshot is parsed, so long dumps
with many snapshots cost little more than one snapshot.
"""

from __future__ import annotations

import csv
import gzip
import numbers
import os
import zipfile

import numpy as np

from .displacement_data import DisplacementData

__all__ = ["read_displacements", "read_npz", "read_wide_csv", "read_lammps_dumps", "read_tracks_csv"]

#: Column names of the wide CSV (positions before: x0, y0; after: x1, y1).
WIDE_COLUMNS = ("x0", "y0", "x1", "y1")
#: Column names of the long (particle-tracking) CSV, as trackpy writes them.
TRACK_COLUMNS = ("frame", "particle", "x", "y")
#: NPZ keys that must be present.
NPZ_REQUIRED = ("positions_before", "positions_after")
#: LAMMPS coordinate column pairs, in order of preference: unwrapped first (a displacement across
#: a periodic boundary is wrong in wrapped coordinates), then wrapped, then scaled.
LAMMPS_COORDINATES = (("xu", "yu", False), ("x", "y", False), ("xsu", "ysu", True), ("xs", "ys", True))

_ZIP_MAGIC = b"PK\x03\x04"
_GZIP_MAGIC = b"\x1f\x8b"


# --------------------------------------------------------------------------------------------------
# entry point


def read_displacements(path, *, after=None, frame=None, frames=None) -> DisplacementData:
    """Read matched particle positions before and after growth from a file (or two).

    Parameters
    ----------
    path : str or os.PathLike
        The data file: NPZ, wide CSV, tracking CSV, or the LAMMPS dump of the state before growth.
    after : str or os.PathLike, optional
        LAMMPS only: the dump of the state after growth. Without it, a LAMMPS dump needs
        ``frames=(A, B)`` (both snapshots from the one file).
    frame : int, optional
        LAMMPS only: 0-based index of the snapshot to use in each file (negative counts from the
        end, as in python). Default: the last snapshot.
    frames : pair of int, optional
        Tracking CSV: the two values of the ``frame`` column to compare (required when the file has
        more than two frames; with exactly two, the default is both, in increasing order).
        LAMMPS: snapshot indices ``(A, B)``; with ``after`` A indexes the before file and B the
        after file, without it both index ``path``.

    Returns
    -------
    DisplacementData
        Positions in the file's length unit, shape ``[n, 2]``. ``ids`` are the particle ids when
        the file has them (LAMMPS and tracking output is sorted by id); ``center``, ``r_out``,
        ``R`` when the file says (NPZ keys, the LAMMPS box centre of the before file).
        ``meta["format"]`` is ``"npz"``, ``"csv"``, ``"lammps"`` or ``"tracks"``.

    Raises
    ------
    ValueError
        Any problem with the input (missing file, unknown format, missing columns, unparsable
        numbers, NaN/inf, duplicate or mismatched ids, a frame out of range, options that do not
        apply to the format); the message is one line starting with the file name.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> path = os.path.join(tempfile.mkdtemp(), "run.csv")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("id,x0,y0,x1,y1\\n7,0.0,1.0,0.1,1.2\\n3,2.0,0.0,2.5,0.0\\n")
    >>> data = read_displacements(path)
    >>> data.n, data.ids.tolist()
    (2, [7, 3])
    >>> data.positions_after - data.positions_before
    array([[0.1, 0.2],
           [0.5, 0. ]])
    """
    source = _name(path)
    kind, raw = _sniff(path)
    if kind == "npz":
        _reject_options(source, "an NPZ file", after=after, frame=frame, frames=frames)
        return read_npz(path)
    text = _decode(source, raw)
    if kind == "lammps":
        return read_lammps_dumps(path, after, frame=frame, frames=frames, _text=text)
    header, _ = _csv_header(source, text)
    names = set(header.names)
    if set(WIDE_COLUMNS) <= names or (names & set(WIDE_COLUMNS) and not names & {"frame", "particle"}):
        _reject_options(source, "a wide CSV (x0, y0, x1, y1)", after=after, frame=frame, frames=frames)
        return read_wide_csv(path, _text=text)
    if names & {"frame", "particle"}:
        _reject_options(source, "a tracking CSV (frame, particle, x, y)", after=after, frame=frame)
        return read_tracks_csv(path, frames=frames, _text=text)
    shown = ", ".join(header.names) if header.names else "none"
    _fail(source, f"unrecognised format: the header has columns {shown}; need x0, y0, x1, y1 (wide CSV) "
                  f"or frame, particle, x, y (tracking CSV), or a LAMMPS dump (first line ITEM: TIMESTEP) "
                  f"or an .npz file")


# --------------------------------------------------------------------------------------------------
# NPZ


def read_npz(path) -> DisplacementData:
    """Read the NPZ that ``oddgrowth simulate`` writes.

    Required keys ``positions_before``, ``positions_after`` (``[n, 2]``); optional ``ids``
    (integers, ``[n]``), ``center`` (``[2]``), ``r_out``, ``R`` (numbers > 0), ``radii_before``,
    ``radii_after`` (``[n]``, kept in ``meta``). Every other key goes to ``meta``: 0-d arrays as
    python scalars or strings, larger arrays as numpy arrays. Pickled (object) arrays are refused.
    """
    source = _name(path)
    arrays = {}
    try:
        archive = np.load(path, allow_pickle=False)
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        _fail(source, f"not a readable NPZ archive ({_one_line(exc)})")
    if not isinstance(archive, np.lib.npyio.NpzFile):
        _fail(source, "is a single .npy array, not an NPZ archive of named arrays")
    with archive:
        for key in archive.files:
            try:
                arrays[key] = archive[key]
            except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
                _fail(source, f"cannot read key {key} ({_one_line(exc)})")

    missing = [key for key in NPZ_REQUIRED if key not in arrays]
    if missing:
        _fail(source, f"missing key {', '.join(missing)} (need {', '.join(NPZ_REQUIRED)}; "
                      f"the file has {', '.join(sorted(arrays)) or 'no arrays'})")
    before = _real_array(source, "positions_before", arrays.pop("positions_before"))
    after = _real_array(source, "positions_after", arrays.pop("positions_after"))
    _check_positions(source, "positions_before", before)
    _check_positions(source, "positions_after", after)
    if before.shape != after.shape:
        _fail(source, f"different particle counts: {before.shape[0]} in positions_before, "
                      f"{after.shape[0]} in positions_after")
    n = before.shape[0]

    ids = arrays.pop("ids", None)
    if ids is not None:
        ids = _integer_ids(source, "ids", ids, n)
    center = arrays.pop("center", None)
    if center is not None:
        center = _real_array(source, "center", center)
        if center.shape != (2,):
            _fail(source, f"center has shape {center.shape}, expected [2]")
    scalars = {}
    for key in ("r_out", "R"):
        if key in arrays:
            value = _real_array(source, key, arrays.pop(key))
            if value.size != 1:
                _fail(source, f"{key} has shape {value.shape}, expected a single number")
            scalars[key] = float(value.reshape(-1)[0])

    meta = {"format": "npz"}
    for key in ("radii_before", "radii_after"):
        if key in arrays:
            radii = _real_array(source, key, arrays.pop(key))
            if radii.shape != (n,):
                _fail(source, f"{key} has shape {radii.shape}, expected [{n}]")
            if not np.all(np.isfinite(radii)):
                _fail(source, f"{key} contains NaN or inf")
            meta[key] = radii
    for key, value in arrays.items():
        meta[key] = _plain(value)
    return DisplacementData(source=source, positions_before=before, positions_after=after, ids=ids,
                            center=center, r_out=scalars.get("r_out"), R=scalars.get("R"), meta=meta)


# --------------------------------------------------------------------------------------------------
# wide CSV


def read_wide_csv(path, *, _text=None) -> DisplacementData:
    """Read a CSV with a header and columns ``x0, y0, x1, y1`` (any order), optional ``id``.

    Header names are matched case-insensitively after stripping whitespace and quotes; a leading
    ``#`` on the header line (as :func:`numpy.savetxt` writes it) is ignored; other columns are
    ignored. The delimiter is a comma, else a tab or semicolon if the header has one, else
    whitespace. Later lines starting with ``#`` are comments.
    """
    source = _name(path)
    text = _read_text(path) if _text is None else _text
    header, data_lines = _csv_header(source, text)
    wanted = list(WIDE_COLUMNS) + (["id"] if "id" in header.names else [])
    table = _csv_columns(source, header, data_lines, wanted, need=WIDE_COLUMNS)
    before = np.column_stack([table["x0"], table["y0"]])
    after = np.column_stack([table["x1"], table["y1"]])
    ids = None
    if "id" in table:
        ids = _integer_ids(source, "column id", table["id"], before.shape[0])
    return DisplacementData(source=source, positions_before=before, positions_after=after, ids=ids,
                            meta={"format": "csv"})


# --------------------------------------------------------------------------------------------------
# particle-tracking CSV (long form)


def read_tracks_csv(path, *, frames=None, _text=None) -> DisplacementData:
    """Read a long-form tracking CSV (``frame, particle, x, y``; trackpy's ``to_csv`` output).

    ``frames=(A, B)`` are values of the ``frame`` column; required when the file has more than two
    frames. Particles present in both frames are matched by ``particle`` (the output ``ids``,
    sorted); ``meta["dropped_unmatched"]`` counts the rows of the two frames left without a partner
    (``meta["dropped_before"]``, ``meta["dropped_after"]`` split it by frame). An unnamed first
    column (pandas' index) and any extra columns are ignored.
    """
    source = _name(path)
    text = _read_text(path) if _text is None else _text
    header, data_lines = _csv_header(source, text)
    table = _csv_columns(source, header, data_lines, list(TRACK_COLUMNS), need=TRACK_COLUMNS, check_finite=False)
    frame_col = table["frame"]
    if not np.all(np.isfinite(frame_col)) or np.any(frame_col != np.round(frame_col)):
        bad = int(np.flatnonzero(~np.isfinite(frame_col) | (frame_col != np.round(frame_col)))[0])
        _fail(source, f"line {table.line_numbers[bad]}: frame {float(frame_col[bad])!r} is not an integer")
    present = np.unique(frame_col).astype(np.int64)
    if frames is None:
        listed = _list_values(present)
        if present.size > 2:
            _fail(source, f"the file has {present.size} frames ({listed}); pass frames=(A, B) to choose two")
        if present.size < 2:
            _fail(source, f"the file has only one frame ({listed}); need two")
        first, second = int(present[0]), int(present[1])
    else:
        first, second = _pair(source, "frames", frames)
        if first == second:
            _fail(source, f"frames=({first}, {second}) picks the same frame twice")
        for value in (first, second):
            if value not in present:
                _fail(source, f"frame {value} is not in the file (it has {present.size} frames: "
                              f"{_list_values(present)})")

    def one_frame(value):
        rows = np.flatnonzero(frame_col == value)
        particle = table["particle"][rows]
        integral = np.isfinite(particle) & (particle == np.round(particle))
        if not np.all(integral):
            bad = rows[np.flatnonzero(~integral)[0]]
            _fail(source, f"line {table.line_numbers[bad]}: particle {float(table['particle'][bad])!r} is not an integer")
        particle = particle.astype(np.int64)
        order = np.argsort(particle, kind="stable")
        particle, rows = particle[order], rows[order]
        repeated = np.flatnonzero(particle[1:] == particle[:-1])
        if repeated.size:
            _fail(source, f"particle {particle[repeated[0]]} appears more than once in frame {value} "
                          f"({repeated.size} duplicate row{'s' if repeated.size != 1 else ''})")
        return particle, rows

    ids_a, rows_a = one_frame(first)
    ids_b, rows_b = one_frame(second)
    common, in_a, in_b = np.intersect1d(ids_a, ids_b, assume_unique=True, return_indices=True)
    if common.size == 0:
        _fail(source, f"no particle is present in both frame {first} and frame {second}")
    rows_a, rows_b = rows_a[in_a], rows_b[in_b]
    xy = np.column_stack([table["x"], table["y"]])
    for rows in (rows_a, rows_b):
        finite = np.all(np.isfinite(xy[rows]), axis=1)
        if not np.all(finite):
            bad = rows[np.flatnonzero(~finite)[0]]
            _fail(source, f"line {table.line_numbers[bad]}: x, y = {float(xy[bad, 0])!r}, {float(xy[bad, 1])!r} is NaN or inf")
    dropped_before, dropped_after = ids_a.size - common.size, ids_b.size - common.size
    meta = {"format": "tracks", "frames": (first, second), "dropped_unmatched": int(dropped_before + dropped_after),
            "dropped_before": int(dropped_before), "dropped_after": int(dropped_after)}
    return DisplacementData(source=source, positions_before=xy[rows_a], positions_after=xy[rows_b], ids=common,
                            meta=meta)


# --------------------------------------------------------------------------------------------------
# LAMMPS text dumps


def read_lammps_dumps(before, after=None, *, frame=None, frames=None, _text=None) -> DisplacementData:
    """Read two LAMMPS text dumps (``dump ... atom`` or ``custom``), or two snapshots of one.

    Each snapshot is ``ITEM: TIMESTEP``, ``ITEM: NUMBER OF ATOMS``, ``ITEM: BOX BOUNDS ...`` (three
    ``lo hi`` lines; orthogonal boxes only), ``ITEM: ATOMS <columns>`` and one line per atom. The
    columns must include ``id`` and one coordinate pair, used in this order of preference:
    ``xu yu``, ``x y``, ``xsu ysu``, ``xs ys`` (scaled: ``x = xlo + xs (xhi - xlo)``). Atoms are
    matched by id and sorted by id. ``center`` is the box centre of the before snapshot.

    Parameters
    ----------
    before, after : path
        Dumps of the states before and after growth (``after=None``: both from ``before``, which
        then needs ``frames``). gzip-compressed dumps are read too.
    frame : int, optional
        Snapshot index (0-based, negative from the end) used in each file; default the last.
    frames : pair of int, optional
        Snapshot indices ``(A, B)`` for before and after (instead of ``frame``).
    """
    source_before = _name(before)
    text_before = _read_text(before) if _text is None else _text
    if frame is not None and frames is not None:
        _fail(source_before, "give frame= or frames=, not both")
    if after is None:
        if frames is None:
            _fail(source_before, "a LAMMPS dump needs the after-growth dump too (after=FILE), "
                                 "or frames=(A, B) to take both snapshots from this file")
        index_before, index_after = _pair(source_before, "frames", frames)
        snapshots = _index_lammps(source_before, text_before)
        snap_before = _pick_snapshot(source_before, snapshots, index_before, "frames[0]")
        snap_after = _pick_snapshot(source_before, snapshots, index_after, "frames[1]")
        source_after, source = source_before, source_before
    else:
        source_after = _name(after)
        kind, raw = _sniff(after)
        text_after = _decode(source_after, raw) if kind != "npz" else None
        if kind != "lammps":
            _fail(source_after, "is not a LAMMPS text dump (the first non-empty line must be ITEM: TIMESTEP)")
        if frames is not None:
            index_before, index_after = _pair(source_before, "frames", frames)
            label_before, label_after = "frames[0]", "frames[1]"
        else:
            index_before = index_after = -1 if frame is None else _integer(source_before, "frame", frame)
            label_before = label_after = "frame"
        snap_before = _pick_snapshot(source_before, _index_lammps(source_before, text_before), index_before,
                                     label_before)
        snap_after = _pick_snapshot(source_after, _index_lammps(source_after, text_after), index_after, label_after)
        source = f"{source_before} + {source_after}"

    ids_b, xy_b = _parse_atoms(source_before, snap_before)
    ids_a, xy_a = _parse_atoms(source_after, snap_after)
    if ids_b.size != ids_a.size or np.any(ids_b != ids_a):
        only_b = np.setdiff1d(ids_b, ids_a, assume_unique=True).size
        only_a = np.setdiff1d(ids_a, ids_b, assume_unique=True).size
        counts = (f"different particle counts ({ids_b.size} atoms before, {ids_a.size} after); "
                  if ids_b.size != ids_a.size else "")
        _fail(source, f"{counts}atom ids do not match: {only_b + only_a} unmatched ({only_b} only before, "
                      f"{only_a} only after)")
    box = snap_before.box
    center = np.array([0.5 * (box[0, 0] + box[0, 1]), 0.5 * (box[1, 0] + box[1, 1])])
    meta = {"format": "lammps",
            "snapshot_before": snap_before.index, "snapshot_after": snap_after.index,
            "snapshots_before": snap_before.count, "snapshots_after": snap_after.count,
            "timestep_before": snap_before.timestep, "timestep_after": snap_after.timestep,
            "coordinates_before": snap_before.coordinates, "coordinates_after": snap_after.coordinates,
            "box_before": box.tolist(), "box_after": snap_after.box.tolist()}
    return DisplacementData(source=source, positions_before=xy_b, positions_after=xy_a, ids=ids_b, center=center,
                            meta=meta)


class _Snapshot:
    """Header of one LAMMPS snapshot: where its atom lines are and how to read them."""

    __slots__ = ("index", "count", "timestep", "n_atoms", "box", "columns", "first_line", "lines", "coordinates",
                 "truncated", "available")

    def __init__(self, **values):
        for key in self.__slots__:
            setattr(self, key, values.get(key))


def _index_lammps(source, text):
    """Walk the ``ITEM:`` headers (the atom blocks are skipped, not parsed)."""
    lines = text.splitlines()
    start = 0
    while start < len(lines) and not lines[start].strip():
        start += 1
    end = len(lines)
    while end > start and not lines[end - 1].strip():
        end -= 1
    snapshots = []
    i = start
    current = {}

    def value_line(j, what):
        if j >= end:
            _fail(source, f"line {j}: file ends after ITEM: {what}")
        return lines[j].strip()

    while i < end:
        line = lines[i].strip()
        if not line.startswith("ITEM:"):
            _fail(source, f"line {i + 1}: expected an ITEM: header, found {_clip(line)!r}")
        item = line[len("ITEM:"):].strip()
        upper = item.upper()
        if upper.startswith("TIMESTEP"):
            current = {"timestep": _int_token(source, i + 2, value_line(i + 1, "TIMESTEP"), "timestep")}
            i += 2
        elif upper.startswith("NUMBER OF ATOMS"):
            current["n_atoms"] = _int_token(source, i + 2, value_line(i + 1, "NUMBER OF ATOMS"), "number of atoms")
            i += 2
        elif upper.startswith("BOX BOUNDS"):
            flags = item.split()[2:]
            if any(flag.lower() in ("xy", "xz", "yz") for flag in flags):
                _fail(source, f"line {i + 1}: triclinic boxes are not supported ({line})")
            box = []
            for j in range(i + 1, i + 4):
                fields = value_line(j, "BOX BOUNDS").split()
                try:
                    lo, hi = float(fields[0]), float(fields[1])
                except (ValueError, IndexError):
                    _fail(source, f"line {j + 1}: box bounds {_clip(lines[j].strip())!r} are not two numbers")
                if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
                    _fail(source, f"line {j + 1}: box bounds {lo!r} {hi!r} must be finite with lo < hi")
                box.append((lo, hi))
            current["box"] = np.array(box)
            i += 4
        elif upper.startswith("ATOMS"):
            for key, what in (("timestep", "ITEM: TIMESTEP"), ("n_atoms", "ITEM: NUMBER OF ATOMS"),
                              ("box", "ITEM: BOX BOUNDS")):
                if key not in current:
                    _fail(source, f"line {i + 1}: ITEM: ATOMS without a preceding {what}")
            n_atoms = current["n_atoms"]
            available = min(n_atoms, end - (i + 1))
            snapshots.append(_Snapshot(index=len(snapshots), timestep=current["timestep"], n_atoms=n_atoms,
                                       box=current["box"], columns=item.split()[1:], first_line=i + 1,
                                       lines=lines[i + 1:i + 1 + available], truncated=available < n_atoms,
                                       available=available))
            current = {}
            i += 1 + n_atoms
        else:  # ITEM: UNITS, ITEM: TIME (dump_modify units/time yes): one value line
            i += 2
    if not snapshots:
        _fail(source, "no snapshot (no ITEM: ATOMS section)")
    for snap in snapshots:
        snap.count = len(snapshots)
    return snapshots


def _pick_snapshot(source, snapshots, index, what):
    count = len(snapshots)
    if not -count <= index < count:
        _fail(source, f"{what}={index} is out of range: the file has {count} snapshot{'s' if count != 1 else ''} "
                      f"(valid {-count} ... {count - 1})")
    snap = snapshots[index]
    if snap.truncated:
        hint = f"; frame={snap.index - 1} selects the previous snapshot" if snap.index > 0 else ""
        _fail(source, f"snapshot {snap.index} (timestep {snap.timestep}) is truncated: {snap.n_atoms} atoms "
                      f"announced, {snap.available} lines present{hint}")
    if snap.n_atoms == 0:
        _fail(source, f"snapshot {snap.index} (timestep {snap.timestep}) has no atoms")
    return snap


def _parse_atoms(source, snap):
    """Parse the selected snapshot: ids (sorted) and positions ``[n, 2]``."""
    where = f"snapshot {snap.index} (timestep {snap.timestep})"
    columns = [name.lower() for name in snap.columns]
    if "id" not in columns:
        _fail(source, f"{where}: ITEM: ATOMS has no id column (it has {' '.join(snap.columns) or 'none'})")
    for cx, cy, scaled in LAMMPS_COORDINATES:
        if cx in columns and cy in columns:
            break
    else:
        _fail(source, f"{where}: ITEM: ATOMS needs x y, xu yu, xs ys or xsu ysu (it has {' '.join(snap.columns)})")
    use = [columns.index("id"), columns.index(cx), columns.index(cy)]
    values = _loadtxt(source, snap.lines, use, delimiter=None, first_line=snap.first_line + 1, names=["id", cx, cy],
                      n_columns=len(columns))
    ids_float, x, y = values[:, 0], values[:, 1], values[:, 2]
    integral = ids_float == np.round(ids_float)
    if not np.all(integral):
        bad = int(np.flatnonzero(~integral)[0])
        _fail(source, f"line {snap.first_line + 1 + bad}: atom id {float(ids_float[bad])!r} is not an integer")
    finite = np.isfinite(x) & np.isfinite(y)
    if not np.all(finite):
        bad = int(np.flatnonzero(~finite)[0])
        _fail(source, f"line {snap.first_line + 1 + bad}: {cx} {cy} = {float(x[bad])!r} {float(y[bad])!r} is NaN or inf")
    if scaled:
        (xlo, xhi), (ylo, yhi) = snap.box[0], snap.box[1]
        x = xlo + x * (xhi - xlo)
        y = ylo + y * (yhi - ylo)
    ids = ids_float.astype(np.int64)
    order = np.argsort(ids, kind="stable")
    ids = ids[order]
    repeated = np.flatnonzero(ids[1:] == ids[:-1])
    if repeated.size:
        _fail(source, f"{where}: duplicate atom id {ids[repeated[0]]} ({repeated.size} duplicate "
                      f"line{'s' if repeated.size != 1 else ''})")
    snap.coordinates = f"{cx} {cy}"
    return ids, np.column_stack([x[order], y[order]])


# --------------------------------------------------------------------------------------------------
# text helpers


class _Header:
    __slots__ = ("names", "delimiter", "line_number")

    def __init__(self, names, delimiter, line_number):
        self.names, self.delimiter, self.line_number = names, delimiter, line_number


class _Table(dict):
    """Named float columns plus the file line number of every row."""

    line_numbers: np.ndarray


def _csv_header(source, text):
    """Find the header line: the first non-blank line, skipping leading ``#`` comment lines unless
    they name known columns (``np.savetxt(header=...)`` writes ``# x0 y0 x1 y1``)."""
    lines = text.splitlines()
    known = set(WIDE_COLUMNS) | set(TRACK_COLUMNS) | {"id"}
    for k, line in enumerate(lines):
        raw = line.strip()
        if not raw:
            continue
        comment = raw.startswith("#")
        raw = raw.lstrip("#").strip()
        delimiter = next((d for d in (",", "\t", ";") if d in raw), None)
        fields = raw.split() if delimiter is None else next(csv.reader([raw], delimiter=delimiter), [])
        names = [field.strip().strip('"').strip("'").strip().lower() for field in fields]
        if comment and not known & set(names):
            continue
        return _Header(names, delimiter, k + 1), lines[k + 1:]
    _fail(source, "empty file" if not text.strip() else "no header line (only comments)")


def _csv_columns(source, header, data_lines, wanted, need, check_finite=True):
    """Parse the ``wanted`` columns of a CSV body into a :class:`_Table` of float arrays."""
    missing = [name for name in wanted if name not in header.names]
    if missing:
        _fail(source, f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                      f"(need {', '.join(need)})")
    for name in wanted:
        if header.names.count(name) > 1:
            _fail(source, f"column {name} appears {header.names.count(name)} times in the header")
    use = [header.names.index(name) for name in wanted]
    # line numbers of data rows (blank and comment lines are skipped, as np.loadtxt does)
    keep = [j for j, line in enumerate(data_lines) if line.strip() and not line.lstrip().startswith("#")]
    if not keep:
        _fail(source, "no data rows after the header")
    rows = [data_lines[j] for j in keep]
    values = _loadtxt(source, rows, use, delimiter=header.delimiter,
                      first_line=None, names=wanted, n_columns=len(header.names),
                      line_numbers=[header.line_number + 1 + j for j in keep])
    table = _Table()
    table.line_numbers = np.array([header.line_number + 1 + j for j in keep])
    for k, name in enumerate(wanted):
        table[name] = values[:, k]
    if check_finite:
        finite = np.all(np.isfinite(values), axis=1)
        if not np.all(finite):
            bad = int(np.flatnonzero(~finite)[0])
            column = wanted[int(np.flatnonzero(~np.isfinite(values[bad]))[0])]
            _fail(source, f"line {table.line_numbers[bad]}: column {column} is {float(values[bad, wanted.index(column)])!r} "
                          f"(NaN or inf)")
    return table


def _loadtxt(source, lines, use, *, delimiter, first_line, names, n_columns, line_numbers=None):
    """``np.loadtxt`` of the ``use`` columns; on failure, find and name the offending line."""
    try:
        values = np.loadtxt(lines, delimiter=delimiter, usecols=use, comments=None, dtype=float, ndmin=2,
                            quotechar='"' if delimiter is not None else None)
    except ValueError as exc:
        values = None
        numpy_message = _one_line(exc)
    if values is not None and values.shape[0] == len(lines):
        return values
    # slow path: locate the problem
    for k, line in enumerate(lines):
        number = line_numbers[k] if line_numbers is not None else first_line + k
        if delimiter is None:
            fields = line.split()
        else:
            fields = next(csv.reader([line], delimiter=delimiter), [])
        if not line.strip():
            _fail(source, f"line {number}: blank line inside the data")
        if len(fields) <= max(use):
            _fail(source, f"line {number}: {len(fields)} fields, expected {n_columns}")
        for name, col in zip(names, use):
            try:
                float(fields[col])
            except ValueError:
                _fail(source, f"line {number}: column {name} value {_clip(fields[col].strip())!r} is not a number")
    _fail(source, f"could not parse the data ({numpy_message if values is None else 'row count mismatch'})")


def _sniff(path):
    """Return (kind, raw bytes or None): kind is 'npz', 'lammps' or 'text'."""
    source = _name(path)
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(_ZIP_MAGIC))
            if source.lower().endswith(".npz") or head == _ZIP_MAGIC:
                if not head:
                    _fail(source, "empty file")
                return "npz", None
            raw = head + fh.read()
    except OSError as exc:
        _fail(source, f"cannot read ({exc.strerror or _one_line(exc)})")
    if raw.startswith(_GZIP_MAGIC):
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError) as exc:
            _fail(source, f"corrupt gzip file ({_one_line(exc)})")
    head = raw.lstrip()[:64]
    if head.startswith(b"ITEM:"):
        return "lammps", raw
    return "text", raw


def _decode(source, raw):
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        _fail(source, "not UTF-8 text, and not an NPZ archive")
    if not text.strip():
        _fail(source, "empty file")
    return text


def _read_text(path):
    source = _name(path)
    kind, raw = _sniff(path)
    if kind == "npz":
        _fail(source, "is an NPZ archive, not a text file")
    return _decode(source, raw)


# --------------------------------------------------------------------------------------------------
# small helpers


def _name(path) -> str:
    return os.fsdecode(path) if isinstance(path, (str, bytes, os.PathLike)) else str(path)


def _one_line(message) -> str:
    return " ".join(str(message).split())


def _clip(text, width=40):
    return text if len(text) <= width else text[:width] + "..."


def _fail(source, message):
    raise ValueError(_one_line(f"{source}: {message}"))


def _reject_options(source, what, **options):
    given = [name for name, value in options.items() if value is not None]
    if given:
        hint = {"after": "after= is only for LAMMPS dumps",
                "frame": "frame= is only for LAMMPS dumps (use frames=(A, B) for a tracking CSV)",
                "frames": "frames= is only for tracking CSVs and LAMMPS dumps"}
        _fail(source, f"{hint[given[0]]}, and this is {what}")


def _integer(source, name, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        _fail(source, f"{name}={value!r} is not an integer")
    return int(value)


def _pair(source, name, value):
    try:
        first, second = value
    except (TypeError, ValueError):
        _fail(source, f"{name}={value!r} must be a pair of integers (A, B)")
    return _integer(source, f"{name}[0]", first), _integer(source, f"{name}[1]", second)


def _int_token(source, line_number, text, what):
    try:
        return int(text)
    except ValueError:
        _fail(source, f"line {line_number}: {what} {_clip(text)!r} is not an integer")


def _real_array(source, key, value):
    array = np.asarray(value)
    if array.dtype.kind not in "iuf":
        _fail(source, f"{key} has dtype {array.dtype}, expected real numbers")
    return array.astype(float)


def _check_positions(source, key, array):
    if array.ndim != 2 or array.shape[1] != 2:
        _fail(source, f"{key} has shape {array.shape}, expected [n, 2]")
    if array.shape[0] == 0:
        _fail(source, f"{key} has no particles")
    if not np.all(np.isfinite(array)):
        row = int(np.flatnonzero(~np.all(np.isfinite(array), axis=1))[0])
        _fail(source, f"{key} contains NaN or inf (first at row {row})")


def _integer_ids(source, what, value, n):
    ids = np.asarray(value)
    if ids.shape != (n,):
        _fail(source, f"{what} has shape {ids.shape}, expected [{n}]")
    if ids.dtype.kind in "iu":
        ids = ids.astype(np.int64)
    elif ids.dtype.kind == "f" and np.all(np.isfinite(ids)) and np.all(ids == np.round(ids)):
        ids = ids.astype(np.int64)
    else:
        _fail(source, f"{what} must hold integers")
    ordered = np.sort(ids)
    repeated = np.flatnonzero(ordered[1:] == ordered[:-1])
    if repeated.size:
        _fail(source, f"duplicate particle id {ordered[repeated[0]]} in {what} ({repeated.size} "
                      f"duplicate{'s' if repeated.size != 1 else ''})")
    return ids


def _plain(value):
    """0-d arrays become python scalars/strings; larger arrays stay numpy arrays."""
    array = np.asarray(value)
    if array.ndim == 0:
        item = array.item()
        return item.decode("utf-8", "replace") if isinstance(item, bytes) else item
    return array


def _list_values(values, shown=6):
    values = [int(v) for v in values]
    if len(values) <= shown:
        return ", ".join(map(str, values))
    return ", ".join(map(str, values[:3])) + ", ..., " + ", ".join(map(str, values[-2:]))
