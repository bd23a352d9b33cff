"""The extended-XYZ reader: two frames of one file, or the frame of a reference file and of a deformed one.

Extended XYZ (ASE, OVITO, QUIP, LAMMPS ``dump xyz``) is a plain XYZ file whose comment lines say what its
columns are.  Each frame is a particle count, one comment line and one line per particle.  The comment
line holds ``key=value`` pairs (a value with spaces in double quotes); the reader uses

- ``Properties=name:type:count:...``: the columns, in order (``species:S:1:pos:R:3:radius:R:1``); types
  ``S`` (string), ``R`` (real), ``I`` (integer), ``L`` (logical).  Without it (plain XYZ) the columns are
  ``species:S:1:pos:R:3``, as ASE reads them;
- ``Lattice="ax ay az bx by bz cx cy cz"`` and ``Origin="x y z"`` (OVITO; default 0): the cell, whose
  centre (``Origin + (a + b + c)/2`` in the plane) is the growth centre, as a LAMMPS dump's box centre is.

A frame is indexed by its count and comment lines first (particle blocks are skipped, not parsed), and only
the selected frames are parsed, a block of lines at a time into arrays of the announced size, so long
trajectories cost little more than their bytes.
"""

from __future__ import annotations

import re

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
from ._errors import _clip, _fail, _frame_choice, _int_token, _name
from ._source import XYZ_SUFFIXES, _decode, _read_text, _sniff
from ._text import _integer_column, _loadtxt

__all__ = ["XYZ_ID_COLUMNS", "XYZ_POSITION_COLUMNS", "XYZ_SUFFIXES", "read_xyz"]

#: Names of the positions property (ASE writes ``pos``, OVITO ``pos`` or ``Position``), lower case.
XYZ_POSITION_COLUMNS = ("pos", "position", "positions")
#: Names of a particle-id property (OVITO's ``Particle Identifier`` is written ``id``), lower case.
XYZ_ID_COLUMNS = ("id", "ids", "particle_id")
#: Properties of a plain XYZ file (no ``Properties=``): ASE's default.
PLAIN_PROPERTIES = "species:S:1:pos:R:3"
#: Most columns of one property: a 3 x 3 tensor (a virial, a deformation gradient) is the widest extended XYZ has.
MAX_PROPERTY_COLUMNS = 9
#: Property types of extended XYZ: string, real, integer, logical.
PROPERTY_TYPES = ("S", "R", "I", "L")
#: ``key=value`` of a comment line: a double-quoted value (spaces inside), a braced one, or one word.
_PAIR = re.compile(r'([A-Za-z_][\w-]*)\s*=\s*(?:"([^"]*)"|\{([^}]*)\}|(\S+))')


def read_xyz(before, after=None, *, frame=None, frames=None, _text=None) -> DisplacementData:
    """Read two frames of an extended-XYZ file, or one frame of each of two files (before and after growth).

    The columns must include the positions (``pos``, 2 or 3 real columns; ``z`` is ignored: the disks lie in
    the plane).  An id property (``id``, integer) matches the particles of the two frames by id (both must hold
    the same ids; sorted by id); without one they are matched by their order (both frames must hold the same
    number).  A ``radius`` (or ``diameter``) property gives the grains' radii: ``meta["radii_before"]`` and
    ``meta["radii_after"]`` (finite and > 0), from which the fit takes the grain diameter.  ``center`` is the
    centre of the before frame's ``Lattice`` (none without one).  Particle counts must be within
    0 ... :data:`~oddgrowth.analysis.data.readers.MAX_PARTICLES`, coordinates and the cell finite and within
    :data:`~oddgrowth.analysis.data.displacement.MAX_COORDINATE`.

    Parameters
    ----------
    before, after : path
        The file of the state before growth, and of the state after (``after=None``: both frames from
        ``before``).  gzip-compressed files are read too.
    frame : int, optional
        With ``after``: the frame index (0-based, negative from the end) used in each file; default the last.
    frames : pair of int, optional
        Frame indices ``(A, B)`` for before and after; without ``after`` both index ``before``, and may be
        left out when the file holds exactly two frames (then ``(0, 1)``).

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "run.xyz")
    >>> frame = ('2\\nLattice="4 0 0 0 4 0 0 0 1" Properties=species:S:1:id:I:1:pos:R:3:radius:R:1\\n'
    ...          'A 2 1.0 1.0 0 0.5\\nA 1 3.0 {} 0 0.5\\n')
    >>> with open(path, "w") as fh:
    ...     _ = fh.write(frame.format(1.0) + frame.format(1.5))
    >>> data = read_xyz(path)
    >>> data.ids.tolist(), (data.positions_after - data.positions_before).tolist(), data.center.tolist()
    ([1, 2], [[0.0, 0.5], [0.0, 0.0]], [2.0, 2.0])
    """
    source_before = _name(before)
    text_before = _read_text(before) if _text is None else _text
    if after is None:
        index = _index_xyz(source_before, text_before)
        first, second, labels = _frame_choice(source_before, frame, frames, one_file=True, count=lambda: len(index))
        frame_before = _pick_frame(source_before, index, first, labels[0])
        frame_after = _pick_frame(source_before, index, second, labels[1])
        source_after, source = source_before, source_before
    else:
        source_after = _name(after)
        kind, raw = _sniff(after)
        if kind not in ("xyz", "text"):
            _fail(source_after, "is not an extended-XYZ text file (its first line must be the particle count)")
        text_after = _decode(source_after, raw)
        first, second, labels = _frame_choice(source_before, frame, frames, one_file=False)
        frame_before = _pick_frame(source_before, _index_xyz(source_before, text_before), first, labels[0])
        frame_after = _pick_frame(source_after, _index_xyz(source_after, text_after), second, labels[1])
        source = f"{source_before} + {source_after}"

    parsed = [_columns(src, f) for src, f in ((source_before, frame_before), (source_after, frame_after))]
    width = max(len(use) for use, _names, _kinds in parsed)
    _check_values(source, f"frames {frame_before.index} and {frame_after.index}",
                  frame_before.n + frame_after.n, width)
    ids_b, xy_b, radii_b = _parse_particles(source_before, frame_before, *parsed[0])
    ids_a, xy_a, radii_a = _parse_particles(source_after, frame_after, *parsed[1])
    if (ids_b is None) != (ids_a is None):
        which = "before" if ids_b is not None else "after"
        _fail(source, f"only the frame {which} growth has an id property; give both frames ids, or neither (then "
                      "the particles are matched by their order)")
    if ids_b is None:
        if xy_b.shape[0] != xy_a.shape[0]:
            _fail(source, f"different particle counts ({xy_b.shape[0]} before, {xy_a.shape[0]} after); without an "
                          "id property the particles are matched by their order, so both frames must hold the same")
    else:
        _check_same_ids(source, ids_b, ids_a, "particle")
    cell = _cell(source_before, frame_before)
    center = None if cell is None else cell[0][:2] + 0.5 * cell[1].sum(axis=0)[:2]
    meta = {"format": "xyz", "frame_before": frame_before.index, "frame_after": frame_after.index,
            "frames_before": frame_before.count, "frames_after": frame_after.count,
            "properties_before": frame_before.properties, "properties_after": frame_after.properties,
            "matched_by": "id" if ids_b is not None else "order"}
    if cell is not None:
        meta["lattice_before"] = cell[1].tolist()
        meta["origin_before"] = cell[0].tolist()
    meta.update(_radii_meta(radii_b, radii_a))
    return DisplacementData(source=source, positions_before=xy_b, positions_after=xy_a, ids=ids_b, center=center,
                            meta=meta)


class _Frame:
    """The two header lines of one frame: where its particle lines are and what its comment says."""

    __slots__ = ("available", "comment", "comment_line", "count", "first_line", "index", "lines", "n", "n_columns",
                 "properties", "size_factor", "truncated")

    def __init__(self, **values):
        for key in self.__slots__:
            setattr(self, key, values.get(key))


def _index_xyz(source, lines):
    """Walk the frames of the text ``lines`` (:class:`._text._Lines`): count and comment lines only."""
    end = len(lines)
    while end > 0 and not lines[end - 1].strip():
        end -= 1
    start = 0
    while start < end and not lines[start].strip():
        start += 1
    frames = []
    i = start
    while i < end:
        text = lines[i].strip()
        if not text:
            _fail(source, f"line {i + 1}: blank line where the particle count of frame {len(frames)} should be")
        n = _int_token(source, i + 1, text, "particle count")
        if not 0 <= n <= MAX_PARTICLES:
            _fail(source, f"line {i + 1}: particle count {n} is outside 0 ... {MAX_PARTICLES}")
        if i + 1 >= end:
            _fail(source, f"line {i + 1}: the file ends after the particle count (no comment line)")
        available = min(n, end - (i + 2))
        frames.append(_Frame(index=len(frames), n=n, comment_line=i + 1, first_line=i + 2, lines=lines,
                             available=available, truncated=available < n))
        i += 2 + n
    if not frames:
        _fail(source, "no frame (the first line must be a particle count)")
    for f in frames:
        f.count = len(frames)
    return frames


def _pick_frame(source, frames, index, what):
    count = len(frames)
    if not -count <= index < count:
        _fail(source, f"{what}={index} is out of range: the file has {count} frame{'s' if count != 1 else ''} "
                      f"(valid {-count} ... {count - 1})")
    f = frames[index]
    if f.truncated:
        _fail(source, f"frame {f.index} is truncated: {f.n} particles announced at line {f.comment_line}, "
                      f"{f.available} lines present")
    if f.n == 0:
        _fail(source, f"frame {f.index} has no particles")
    f.comment = _comment(source, f.comment_line + 1, f.lines[f.comment_line])
    return f


def _comment(source, number, text) -> dict:
    """The ``key=value`` pairs of a comment line, keys in lower case (a repeated key fails)."""
    pairs: dict[str, str] = {}
    for match in _PAIR.finditer(text):
        key = match.group(1).lower()
        if key in pairs:
            _fail(source, f"line {number}: the key {match.group(1)} appears twice in the comment line")
        pairs[key] = next(g for g in match.groups()[1:] if g is not None)
    return pairs


def _columns(source, f):
    """``(use, names, kinds)``: the columns of frame ``f`` to parse (x, y, then id and grain size if present),
    their names for messages and kinds (``"x"``, ``"y"``, ``"id"``, ``"size"``: the grain size, ``f.size_factor`` to
    the radius)."""
    number = f.comment_line + 1
    spec = f.comment.get("properties", PLAIN_PROPERTIES)
    parts = spec.split(":")
    if len(parts) % 3 != 0 or not parts[0]:
        _fail(source, f"line {number}: Properties={_clip(spec)!r} is not a list of name:type:count")
    offset, columns = 0, {}
    for k in range(0, len(parts), 3):
        name, kind, count_text = parts[k].strip(), parts[k + 1].strip().upper(), parts[k + 2].strip()
        if kind not in PROPERTY_TYPES or not count_text.isdigit() or not 1 <= int(count_text) <= MAX_PROPERTY_COLUMNS \
                or not name:
            entry = _clip(":".join(parts[k:k + 3]))
            _fail(source, f"line {number}: Properties entry {entry!r} must be name:type:count with a type in "
                          f"{', '.join(PROPERTY_TYPES)} and a count in 1 ... {MAX_PROPERTY_COLUMNS}")
        key = name.lower()
        if key in columns:
            _fail(source, f"line {number}: property {name} appears twice in Properties")
        columns[key] = (offset, kind, int(count_text), name)
        offset += int(count_text)
    f.properties = spec
    position = next((columns[name] for name in XYZ_POSITION_COLUMNS if name in columns), None)
    if position is None:
        _fail(source, f"line {number}: Properties={_clip(spec)!r} has no positions (pos:R:3)")
    if position[1] != "R" or position[2] < 2:
        _fail(source, f"line {number}: the positions property {position[3]} must be real with 2 or 3 columns "
                      f"(it is {position[1]}:{position[2]})")
    use, names, kinds = [position[0], position[0] + 1], [f"{position[3]} x", f"{position[3]} y"], ["x", "y"]
    ident = next((columns[name] for name in XYZ_ID_COLUMNS if name in columns), None)
    if ident is not None:
        if ident[1] not in ("I", "R") or ident[2] != 1:
            _fail(source, f"line {number}: the id property {ident[3]} must be one integer column "
                          f"(it is {ident[1]}:{ident[2]})")
        use.append(ident[0])
        names.append(ident[3])
        kinds.append("id")
    size = _grain_size_column(list(columns))
    if size is not None:
        entry = columns[size[0]]
        if entry[1] not in ("R", "I") or entry[2] != 1:
            _fail(source, f"line {number}: the grain-size property {entry[3]} must be one real column "
                          f"(it is {entry[1]}:{entry[2]})")
        use.append(entry[0])
        names.append(entry[3])
        kinds.append("size")
        f.size_factor = size[1]
    f.n_columns = offset
    return use, names, kinds


def _parse_particles(source, f, use, names, kinds):
    """Parse frame ``f``: ids (sorted, or None), positions ``[n, 2]`` and radii ``[n]`` (or None)."""
    values = np.empty((f.n, len(use)))
    top = f.first_line
    for first, block in f.lines.blocks(top, top + f.n):
        values[first - top:first - top + len(block)] = _loadtxt(source, block, use, delimiter=None,
                                                                first_line=first + 1, names=names,
                                                                n_columns=f.n_columns)
    x, y = values[:, 0], values[:, 1]
    finite = np.isfinite(x) & np.isfinite(y)
    if not np.all(finite):
        bad = int(np.argmax(~finite))
        _fail(source, f"line {top + 1 + bad}: position {float(x[bad])!r} {float(y[bad])!r} is NaN or inf")
    beyond = (np.abs(x) > MAX_COORDINATE) | (np.abs(y) > MAX_COORDINATE)
    if beyond.any():
        bad = int(np.argmax(beyond))
        _fail(source, f"line {top + 1 + bad}: position {float(x[bad]):.3g} {float(y[bad]):.3g} is beyond the limit "
                      f"{MAX_COORDINATE:g} in magnitude")
    order = slice(None)
    ids = None
    if "id" in kinds:
        column = kinds.index("id")

        def locate(ks):
            return [(top + int(k) + 1, f.lines[top + int(k)]) for k in ks]

        ids = _integer_column(source, values[:, column], locate, use[column], delimiter=None, what="particle id")
        order = np.argsort(ids, kind="stable")
        ids = ids[order]
        repeated = np.flatnonzero(ids[1:] == ids[:-1])
        if repeated.size:
            _fail(source, f"frame {f.index}: duplicate particle id {ids[repeated[0]]} ({repeated.size} duplicate "
                          f"line{'s' if repeated.size != 1 else ''})")
    radii = None
    if "size" in kinds:
        column = kinds.index("size")
        radii = _check_radii(source, f"frame {f.index}: property {names[column]} (rows counted from the frame's first "
                                     f"particle line, line {top + 1})", values[:, column])[order] * f.size_factor
    return ids, np.column_stack([x[order], y[order]]), radii


def _cell(source, f):
    """``(origin [3], lattice vectors [3, 3])`` of frame ``f``'s ``Lattice``/``Origin``, or None without a lattice."""
    number = f.comment_line + 1
    if "lattice" not in f.comment:
        return None
    lattice = _numbers(source, number, "Lattice", f.comment["lattice"], 9)
    origin = _numbers(source, number, "Origin", f.comment["origin"], 3) if "origin" in f.comment else np.zeros(3)
    return origin, lattice.reshape(3, 3)


def _numbers(source, number, key, text, count):
    """``count`` finite numbers within :data:`MAX_COORDINATE` of a comment value."""
    fields = text.replace(",", " ").split()
    try:
        values = np.array([float(t) for t in fields])
    except ValueError:
        values = np.array([])
    if values.size != count:
        _fail(source, f"line {number}: {key}={_clip(text)!r} must be {count} numbers")
    if not np.all(np.isfinite(values)) or np.max(np.abs(values)) > MAX_COORDINATE:
        _fail(source, f"line {number}: {key}={_clip(text)!r} must be finite and at most {MAX_COORDINATE:g} in "
                      "magnitude")
    return values
