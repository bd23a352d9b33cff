"""Readers of particle displacement data: our MD's NPZ, wide CSV, LAMMPS dumps, particle-tracking CSV, extended
XYZ, HOOMD GSD.

Every reader returns a :class:`~oddgrowth.analysis.data.displacement.DisplacementData` (matched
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
extended XYZ (ASE, OVITO,        extension ``.xyz`` or ``.extxyz`` (may be ``.gz``), or a first line that
LAMMPS ``dump xyz``), two        is a particle count alone and a second with ``Properties=``
frames or two files
HOOMD GSD, two frames or two     extension ``.gsd`` or GSD's magic number; needs the ``gsd`` package
files                            (``pip install 'oddgrowth[gsd]'``)
===============================  =====================================================================

Every problem with the input raises :class:`ValueError` whose message is one line that starts with
the file name ("run.csv: missing column y1 (need x0, y0, x1, y1)"); a missing or unreadable file is
reported the same way (not as :class:`OSError`), so a command line needs to catch one type only.

Limits, checked before the data are allocated wherever the file announces a size:

- at most :data:`MAX_PARTICLES` = 1e8 particles (a LAMMPS ``NUMBER OF ATOMS`` outside
  0 ... 1e8 is refused at its line; an NPZ member whose ``.npy`` header announces more than
  :data:`MAX_ARRAY_BYTES` = 1.6e9 bytes, or more than the member holds, is refused from the header,
  and all members together at most :data:`MAX_NPZ_BYTES` = 6.4e9 bytes);
- text files at most :data:`MAX_TEXT_BYTES` = 1 GiB, after gzip decompression too, and at most
  :data:`MAX_TEXT_VALUES` = 2**26 numbers parsed per read (a CSV's rows x columns read, both LAMMPS
  snapshots' atoms x 3), refused from the row count before the arrays are allocated (the memory a read
  takes, measured for a gzip bomb and for the largest accepted files, is at :data:`MAX_TEXT_BYTES`);
- named pipes, devices, directories and sockets are refused from their file mode, never opened for a
  read that could wait forever;
- coordinates, box bounds, ``center``, ``r_out`` and ``R`` finite and at most
  :data:`MAX_COORDINATE` = 1e100 in magnitude (so no later difference or square overflows);
- particle ids are exact 64-bit integers: written as integers they are read from their text
  (``2**53`` and ``2**53 + 1`` stay distinct), written as floats (``3.0``) only below 2**53, and
  an NPZ's integer arrays are taken as they are; anything else is refused.

Nothing is dropped silently: a reader that leaves particles out (a tracking CSV's particles present
in only one of the two frames) counts them in ``DisplacementData.n_unmatched`` and says so in
``DisplacementData.warnings``. Two LAMMPS dumps must hold the same atom ids (refused otherwise).

Text formats are parsed with :func:`numpy.loadtxt` on the selected columns (a C parser); the slow,
line-by-line scan runs only after a parse failure, to name the offending line. A LAMMPS dump is
indexed by its ``ITEM:`` headers first, and only the selected snapshot is parsed, so long dumps
with many snapshots cost little more than one snapshot.

One module per format: :mod:`.npz`, :mod:`.wide_csv`, :mod:`.lammps`, :mod:`.tracks_csv`, :mod:`.xyz`,
:mod:`.hoomd_gsd`; shared
helpers: ``_errors`` (the one-line ``ValueError``), ``_source`` (bytes, gzip, format sniffing),
``_text`` (CSV header and columns), ``_checks`` (positions and ids). This module detects the format.
"""

from __future__ import annotations

from ..displacement import DisplacementData
from ._checks import MAX_COORDINATE, MAX_PARTICLES, MAX_TEXT_BYTES, MAX_TEXT_VALUES
from ._errors import _fail, _name, _reject_options
from ._source import _decode, _sniff
from ._text import TRACK_COLUMNS, WIDE_COLUMNS, _csv_header
from .hoomd_gsd import read_gsd
from .lammps import LAMMPS_COORDINATES, read_lammps_dumps
from .npz import MAX_ARRAY_BYTES, MAX_NPZ_BYTES, NPZ_REQUIRED, read_npz
from .tracks_csv import read_tracks_csv
from .wide_csv import read_wide_csv
from .xyz import read_xyz

__all__ = ["LAMMPS_COORDINATES", "MAX_ARRAY_BYTES", "MAX_COORDINATE", "MAX_NPZ_BYTES", "MAX_PARTICLES",
           "MAX_TEXT_BYTES", "MAX_TEXT_VALUES", "NPZ_REQUIRED", "TRACK_COLUMNS", "WIDE_COLUMNS", "read_displacements",
           "read_gsd", "read_lammps_dumps", "read_npz", "read_tracks_csv", "read_wide_csv", "read_xyz"]


def read_displacements(path, *, after=None, frame=None, frames=None) -> DisplacementData:
    """Read matched particle positions before and after growth from a file (or two).

    Parameters
    ----------
    path : str or os.PathLike
        The data file: NPZ, wide CSV, tracking CSV, or the LAMMPS dump, extended XYZ or GSD file of the
        state before growth.
    after : str or os.PathLike, optional
        LAMMPS, XYZ and GSD only: the file of the state after growth. Without it, a LAMMPS dump needs
        ``frames=(A, B)`` (both snapshots from the one file), and so does an XYZ or GSD file unless it
        holds exactly two frames.
    frame : int, optional
        LAMMPS, XYZ and GSD, with ``after``: 0-based index of the snapshot to use in each file (negative
        counts from the end, as in python). Default: the last snapshot.
    frames : pair of int, optional
        Tracking CSV: the two values of the ``frame`` column to compare (required when the file has
        more than two frames; with exactly two, the default is both, in increasing order).
        LAMMPS, XYZ, GSD: snapshot indices ``(A, B)``; with ``after`` A indexes the before file and B the
        after file, without it both index ``path``.

    Returns
    -------
    DisplacementData
        Positions in the file's length unit, shape ``[n, 2]``. ``ids`` are the particle ids when
        the file has them (LAMMPS and tracking output is sorted by id); ``center``, ``r_out``,
        ``R`` when the file says (NPZ keys, the LAMMPS box centre of the before file).
        ``meta["format"]`` is ``"npz"``, ``"csv"``, ``"lammps"``, ``"tracks"``, ``"xyz"`` or ``"gsd"``.
        ``n_unmatched`` and ``warnings`` count and describe particles left out (tracking CSV).

    Raises
    ------
    ValueError
        Any problem with the input (missing file, unknown format, missing columns, unparsable
        numbers, NaN/inf, duplicate, mismatched or non-integer ids, a frame out of range, sizes or
        magnitudes beyond the limits above, options that do not apply to the format); the message
        is one line starting with the file name.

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
    if kind == "gsd":
        return read_gsd(path, after, frame=frame, frames=frames)
    text = _decode(source, raw)
    if kind == "lammps":
        return read_lammps_dumps(path, after, frame=frame, frames=frames, _text=text)
    if kind == "xyz":
        return read_xyz(path, after, frame=frame, frames=frames, _text=text)
    header = _csv_header(source, text)
    names = set(header.names)
    if set(WIDE_COLUMNS) <= names or (names & set(WIDE_COLUMNS) and not names & {"frame", "particle"}):
        _reject_options(source, "a wide CSV (x0, y0, x1, y1)", after=after, frame=frame, frames=frames)
        return read_wide_csv(path, _text=text)
    if names & {"frame", "particle"}:
        _reject_options(source, "a tracking CSV (frame, particle, x, y)", after=after, frame=frame)
        return read_tracks_csv(path, frames=frames, _text=text)
    shown = ", ".join(header.names) if header.names else "none"
    _fail(source, f"unrecognised format: the header has columns {shown}; need x0, y0, x1, y1 (wide CSV) "
                  f"or frame, particle, x, y (tracking CSV), or a LAMMPS dump (first line ITEM: TIMESTEP), "
                  f"an extended XYZ file (.xyz, .extxyz), a HOOMD GSD file (.gsd) or an .npz file")
