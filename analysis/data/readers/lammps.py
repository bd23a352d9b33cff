"""The LAMMPS text-dump reader: two dumps (before, after growth) or two snapshots of one, atoms matched by id.

A dump is indexed by its ``ITEM:`` headers first (atom blocks are skipped, not parsed), and only
the selected snapshot is parsed, a block of lines at a time into arrays of its announced size, so a
long dump with many snapshots costs its bytes plus the arrays of two snapshots.
"""

from __future__ import annotations

import numpy as np

from ..displacement import DisplacementData
from ._checks import (
    MAX_COORDINATE,
    MAX_PARTICLES,
    _check_radii,
    _check_same_ids,
    _check_values,
    _grain_size_column,
    _radii_meta,
)
from ._errors import _clip, _fail, _int_token, _integer, _name, _pair
from ._source import _decode, _read_text, _sniff
from ._text import _integer_column, _loadtxt

__all__ = ["LAMMPS_COORDINATES", "read_lammps_dumps"]

#: LAMMPS coordinate column pairs, in order of preference: unwrapped first (a displacement across
#: a periodic boundary is wrong in wrapped coordinates), then wrapped, then scaled.
LAMMPS_COORDINATES = (("xu", "yu", False), ("x", "y", False), ("xsu", "ysu", True), ("xs", "ys", True))


def read_lammps_dumps(before, after=None, *, frame=None, frames=None, _text=None) -> DisplacementData:
    """Read two LAMMPS text dumps (``dump ... atom`` or ``custom``), or two snapshots of one.

    Each snapshot is ``ITEM: TIMESTEP``, ``ITEM: NUMBER OF ATOMS``, ``ITEM: BOX BOUNDS ...`` (three
    ``lo hi`` lines; orthogonal boxes only), ``ITEM: ATOMS <columns>`` and one line per atom. The
    columns must include ``id`` and one coordinate pair, used in this order of preference:
    ``xu yu``, ``x y``, ``xsu ysu``, ``xs ys`` (scaled: ``x = xlo + xs (xhi - xlo)``). Atoms are
    matched by id (read as exact integers) and sorted by id. ``center`` is the box centre of the
    before snapshot.  A ``radius`` (or ``diameter``) column, as ``dump custom ... radius`` writes it for
    granular atoms, gives the grains' radii: ``meta["radii_before"]`` and ``meta["radii_after"]`` (finite and
    > 0), from which the fit takes the grain diameter (screening length in grain diameters, default ``r_max``).

    The two snapshots must hold the same atom ids: dumps of one simulation do, so different ids mean
    another run or lost atoms, and the files are refused with the counts (nothing is matched
    partially, so ``n_unmatched`` is always 0). ``NUMBER OF ATOMS`` must be within
    0 ... :data:`~oddgrowth.analysis.data.readers.MAX_PARTICLES`; a count larger than the lines present
    makes that snapshot truncated (refused when selected). Box bounds and coordinates must be
    finite and within :data:`~oddgrowth.analysis.data.displacement.MAX_COORDINATE`.

    Parameters
    ----------
    before, after : path
        Dumps of the states before and after growth (``after=None``: both from ``before``, which
        then needs ``frames``). gzip-compressed dumps are read too.
    frame : int, optional
        Snapshot index (0-based, negative from the end) used in each file; default the last.
    frames : pair of int, optional
        Snapshot indices ``(A, B)`` for before and after (instead of ``frame``).

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "run.dump")
    >>> snapshot = ("ITEM: TIMESTEP\\n{}\\nITEM: NUMBER OF ATOMS\\n2\\nITEM: BOX BOUNDS pp pp pp\\n"
    ...             "0 4\\n0 4\\n0 1\\nITEM: ATOMS id x y\\n2 1.0 1.0\\n1 3.0 {}\\n")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write(snapshot.format(0, 1.0) + snapshot.format(100, 1.5))
    >>> data = read_lammps_dumps(path, frames=(0, 1))
    >>> data.ids.tolist(), (data.positions_after - data.positions_before).tolist(), data.center.tolist()
    ([1, 2], [[0.0, 0.5], [0.0, 0.0]], [2.0, 2.0])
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

    # both snapshots are one table of the read: 3 numbers (id, x, y) per atom line, 4 with a grain size, counted
    # before parsing either
    sized = any(_grain_size_column([c.lower() for c in snap.columns]) for snap in (snap_before, snap_after))
    _check_values(source, f"snapshots {snap_before.index} and {snap_after.index}",
                  snap_before.available + snap_after.available, 4 if sized else 3)
    ids_b, xy_b, radii_b = _parse_atoms(source_before, snap_before)
    ids_a, xy_a, radii_a = _parse_atoms(source_after, snap_after)
    _check_same_ids(source, ids_b, ids_a, "atom")
    box = snap_before.box
    center = np.array([0.5 * (box[0, 0] + box[0, 1]), 0.5 * (box[1, 0] + box[1, 1])])
    meta = {"format": "lammps",
            "snapshot_before": snap_before.index, "snapshot_after": snap_after.index,
            "snapshots_before": snap_before.count, "snapshots_after": snap_after.count,
            "timestep_before": snap_before.timestep, "timestep_after": snap_after.timestep,
            "coordinates_before": snap_before.coordinates, "coordinates_after": snap_after.coordinates,
            "box_before": box.tolist(), "box_after": snap_after.box.tolist()}
    meta.update(_radii_meta(radii_b, radii_a))
    return DisplacementData(source=source, positions_before=xy_b, positions_after=xy_a, ids=ids_b, center=center,
                            meta=meta)


class _Snapshot:
    """Header of one LAMMPS snapshot: where its atom lines are and how to read them."""

    __slots__ = ("available", "box", "columns", "coordinates", "count", "first_line", "index", "lines", "n_atoms",
                 "timestep", "truncated")

    def __init__(self, **values):
        for key in self.__slots__:
            setattr(self, key, values.get(key))


def _index_lammps(source, lines):
    """Walk the ``ITEM:`` headers of the text ``lines`` (:class:`._text._Lines`; atom blocks are skipped, not
    parsed)."""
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
            n_atoms = _int_token(source, i + 2, value_line(i + 1, "NUMBER OF ATOMS"), "number of atoms")
            if not 0 <= n_atoms <= MAX_PARTICLES:
                _fail(source, f"line {i + 2}: number of atoms {n_atoms} is outside 0 ... {MAX_PARTICLES}")
            current["n_atoms"] = n_atoms
            i += 2
        elif upper.startswith("BOX BOUNDS"):
            flags = item.split()[2:]
            if any(flag.lower() in ("xy", "xz", "yz") for flag in flags):
                _fail(source, f"line {i + 1}: triclinic boxes are not supported ({line})")
            current["box"] = np.array([_box_line(source, j, value_line(j, "BOX BOUNDS")) for j in range(i + 1, i + 4)])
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
                                       lines=lines, truncated=available < n_atoms, available=available))
            current = {}
            i += 1 + n_atoms
        else:  # ITEM: UNITS, ITEM: TIME (dump_modify units/time yes): one value line
            i += 2
    if not snapshots:
        _fail(source, "no snapshot (no ITEM: ATOMS section)")
    for snap in snapshots:
        snap.count = len(snapshots)
    return snapshots


def _box_line(source, j, text):
    """One ``lo hi`` line of ``ITEM: BOX BOUNDS`` (0-based line index ``j``)."""
    fields = text.split()
    try:
        lo, hi = float(fields[0]), float(fields[1])
    except (ValueError, IndexError):
        _fail(source, f"line {j + 1}: box bounds {_clip(text)!r} are not two numbers")
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
        _fail(source, f"line {j + 1}: box bounds {lo!r} {hi!r} must be finite with lo < hi")
    if max(abs(lo), abs(hi)) > MAX_COORDINATE:
        _fail(source, f"line {j + 1}: box bounds {lo:.3g} {hi:.3g} are beyond the limit {MAX_COORDINATE:g} "
                      f"in magnitude")
    return lo, hi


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
    """Parse the selected snapshot: ids (sorted), positions ``[n, 2]`` and radii ``[n]`` (None without a
    ``radius`` or ``diameter`` column)."""
    where = f"snapshot {snap.index} (timestep {snap.timestep})"
    columns = [name.lower() for name in snap.columns]
    if "id" not in columns:
        _fail(source, f"{where}: ITEM: ATOMS has no id column (it has {' '.join(snap.columns) or 'none'})")
    for cx, cy, scaled in LAMMPS_COORDINATES:  # noqa: B007 (the pair found is used after the loop)
        if cx in columns and cy in columns:
            break
    else:
        _fail(source, f"{where}: ITEM: ATOMS needs x y, xu yu, xs ys or xsu ysu (it has {' '.join(snap.columns)})")
    use = [columns.index("id"), columns.index(cx), columns.index(cy)]
    names = ["id", cx, cy]
    size = _grain_size_column(columns)
    if size is not None:
        use.append(columns.index(size[0]))
        names.append(size[0])
    values = np.empty((snap.available, len(use)))
    lines, top = snap.lines, snap.first_line
    for first, block in lines.blocks(top, top + snap.available):
        values[first - top:first - top + len(block)] = _loadtxt(source, block, use, delimiter=None,
                                                                first_line=first + 1, names=names,
                                                                n_columns=len(columns))
    x, y = values[:, 1], values[:, 2]
    first_number = top + 1  # line number of the snapshot's first atom

    def locate(ks):
        return [(top + int(k) + 1, lines[top + int(k)]) for k in ks]

    ids = _integer_column(source, values[:, 0], locate, use[0], delimiter=None, what="atom id")
    finite = np.isfinite(x) & np.isfinite(y)
    if not np.all(finite):
        bad = int(np.argmax(~finite))
        _fail(source, f"line {first_number + bad}: {cx} {cy} = {float(x[bad])!r} {float(y[bad])!r} is NaN or inf")
    _check_bounded(source, first_number, x, y, f"{cx} {cy}")
    if scaled:
        (xlo, xhi), (ylo, yhi) = snap.box[0], snap.box[1]
        x = xlo + x * (xhi - xlo)
        y = ylo + y * (yhi - ylo)
        _check_bounded(source, first_number, x, y, f"{cx} {cy} scaled with the box to x y")
    order = np.argsort(ids, kind="stable")
    ids = ids[order]
    repeated = np.flatnonzero(ids[1:] == ids[:-1])
    if repeated.size:
        _fail(source, f"{where}: duplicate atom id {ids[repeated[0]]} ({repeated.size} duplicate "
                      f"line{'s' if repeated.size != 1 else ''})")
    snap.coordinates = f"{cx} {cy}"
    radii = None
    if size is not None:
        radii = _check_radii(source, f"{where}: column {size[0]} (rows counted from the snapshot's first atom line)",
                             values[:, 3])[order] * size[1]
    return ids, np.column_stack([x[order], y[order]]), radii


def _check_bounded(source, first_number, x, y, what):
    """Fail at the first atom (atom ``k`` is on line ``first_number + k``) with a coordinate beyond
    :data:`MAX_COORDINATE`."""
    beyond = (x > MAX_COORDINATE) | (x < -MAX_COORDINATE) | (y > MAX_COORDINATE) | (y < -MAX_COORDINATE)
    if beyond.any():
        bad = int(np.argmax(beyond))
        _fail(source, f"line {first_number + bad}: {what} = {float(x[bad]):.3g} {float(y[bad]):.3g} is beyond the "
                      f"limit {MAX_COORDINATE:g} in magnitude")
