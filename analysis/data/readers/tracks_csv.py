"""The tracking-CSV reader: long form ``frame, particle, x, y`` (trackpy's ``to_csv``), two frames matched by id."""

from __future__ import annotations

import numpy as np

from ..displacement import DisplacementData
from ._checks import MAX_COORDINATE, _beyond_limit, _check_radii, _grain_size_column, _list_values
from ._errors import _fail, _name, _pair
from ._source import _read_text
from ._text import TRACK_COLUMNS, _csv_columns, _csv_header

__all__ = ["TRACK_COLUMNS", "read_tracks_csv"]


def read_tracks_csv(path, *, frames=None, _text=None) -> DisplacementData:
    """Read a long-form tracking CSV (``frame, particle, x, y``; trackpy's ``to_csv`` output).

    ``frames=(A, B)`` are values of the ``frame`` column; required when the file has more than two
    frames. Particles present in both frames are matched by ``particle`` (the output ``ids``,
    sorted, exact integers). The particles left without a partner are counted, never dropped
    silently: ``n_unmatched`` (also ``meta["dropped_unmatched"]``) counts the rows of the two
    frames without a partner, ``meta["dropped_before"]`` and ``meta["dropped_after"]`` split it by
    frame, and ``warnings`` holds one line saying so. An unnamed first column (pandas' index) and
    any extra columns are ignored, except a ``radius`` (or ``diameter``) column: the grains' radii in the two
    frames, ``meta["radii_before"]`` and ``meta["radii_after"]`` (finite, > 0), from which the fit takes the
    grain diameter (trackpy's ``size`` is the blob's radius of gyration in pixels, not a grain size, and is
    not read); ``x, y`` must be finite and within
    :data:`~oddgrowth.analysis.data.displacement.MAX_COORDINATE` in the two frames used.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "tracks.csv")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("frame,particle,x,y\\n0,1,0.0,0.0\\n0,2,1.0,0.0\\n1,1,0.5,0.0\\n")
    >>> data = read_tracks_csv(path)
    >>> data.ids.tolist(), data.n_unmatched
    ([1], 1)
    >>> print(data.warnings[0])  # doctest: +ELLIPSIS
    /.../tracks.csv: 1 unmatched particles left out: 1 of the 2 in frame 0 are missing from frame 1, ...
    """
    source = _name(path)
    lines = _read_text(path) if _text is None else _text
    header = _csv_header(source, lines)
    size = _grain_size_column(header.names)
    wanted = [*TRACK_COLUMNS, *([size[0]] if size else [])]
    table = _csv_columns(source, header, lines, wanted, need=TRACK_COLUMNS, integers=("frame",))
    frame_col = table["frame"]
    present = np.unique(frame_col)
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
        listed_frames = set(present.tolist())
        for value in (first, second):
            if value not in listed_frames:
                _fail(source, f"frame {value} is not in the file (it has {present.size} frames: "
                              f"{_list_values(present)})")

    def one_frame(value):
        rows = np.flatnonzero(frame_col == value)
        particle = table.exact_integers(source, "particle", rows)  # only the frames used must be clean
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
    x, y = table["x"], table["y"]
    before, after = (np.column_stack([x[rows], y[rows]]) for rows in (rows_a, rows_b))
    for rows, xy in ((rows_a, before), (rows_b, after)):
        finite = np.all(np.isfinite(xy), axis=1)
        if not np.all(finite):
            bad = rows[np.flatnonzero(~finite)[0]]
            _fail(source, f"line {table.line_number(bad)}: x, y = {float(x[bad])!r}, {float(y[bad])!r} is NaN or inf")
        beyond = _beyond_limit(xy)
        if beyond.size:
            bad = rows[beyond[0]]
            _fail(source, f"line {table.line_number(bad)}: x, y = {float(x[bad]):.3g}, {float(y[bad]):.3g} "
                          f"is beyond the limit {MAX_COORDINATE:g} in magnitude")
    dropped_before, dropped_after = ids_a.size - common.size, ids_b.size - common.size
    n_unmatched = int(dropped_before + dropped_after)
    notes: tuple[str, ...] = ()
    if n_unmatched:
        notes = (f"{source}: {n_unmatched} unmatched particles left out: {dropped_before} of the {ids_a.size} in "
                 f"frame {first} are missing from frame {second}, {dropped_after} of the {ids_b.size} in frame "
                 f"{second} are missing from frame {first}; {common.size} matched particles used",)
    meta = {"format": "tracks", "frames": (first, second), "dropped_unmatched": n_unmatched,
            "dropped_before": int(dropped_before), "dropped_after": int(dropped_after)}
    if size is not None:
        for key, rows, value in (("radii_before", rows_a, first), ("radii_after", rows_b, second)):
            meta[key] = _check_radii(source, f"column {size[0]} of frame {value}", table[size[0]][rows]) * size[1]
    return DisplacementData(source=source, positions_before=before, positions_after=after, ids=common,
                            meta=meta, n_unmatched=n_unmatched, warnings=notes)
