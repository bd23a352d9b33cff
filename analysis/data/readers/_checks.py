"""Limits and checks on what a reader found: real dtypes, ``[n, 2]`` bounded positions, exact integer ids.

Shared by the formats so that the same problem reads the same way whatever the file
("positions_after contains NaN or inf (first at row 3)", "duplicate particle id 7 in column id"),
and so that every format has the same limits (:data:`MAX_PARTICLES`, :data:`MAX_COORDINATE`,
:data:`MAX_TEXT_BYTES`), checked before the data are allocated where the file announces a size.
"""

from __future__ import annotations

import numpy as np

from ..displacement import MAX_COORDINATE
from ._errors import _fail

__all__ = ["FLOAT_EXACT_INTEGERS", "GRAIN_SIZE_COLUMNS", "MAX_COORDINATE", "MAX_PARTICLES", "MAX_TEXT_BYTES",
           "MAX_TEXT_VALUES"]

#: Most particles a file may hold (or announce: a LAMMPS ``NUMBER OF ATOMS``, an NPZ array header).
#: An ``[n, 2]`` float64 array at this size is 1.6 GB; ten times the largest packings we simulate.
MAX_PARTICLES = 10**8
#: Largest text file (after gzip decompression) the text readers load: 1 GiB, about 2e7 lines of a
#: wide CSV. Larger data sets go into an NPZ, which is read without parsing. The bytes are held once
#: while the file is parsed, so they bound the first part of a read's memory and
#: :data:`MAX_TEXT_VALUES` the second: a read takes the text's bytes plus at most about 3 float64 per
#: number parsed, plus a few MiB (module ``_text``).  Measured (tracemalloc peak; process maxrss with
#: numpy and oddgrowth imported, 28 MiB of it the import): a 5 MB gzip bomb of 5 GB is refused holding
#: 0.3 MiB (decompressed 64 KiB at a time and only counted: module ``_source``; 2.1 GB of process
#: before); the largest accepted files, at both limits: a tracking CSV of 954 MiB 2.44 GiB (2.81 GiB of
#: process), a wide CSV of 891 MiB 1.87 GiB (2.48), a LAMMPS dump of two 11.2-million-atom snapshots of
#: 934 MiB 1.92 GiB (2.11); two dump files (``after=``) hold both texts.
MAX_TEXT_BYTES = 2**30
#: Most numbers one read parses from text (a CSV: rows x columns read; LAMMPS: 3 per atom line of the
#: two snapshots), refused from the count of rows before any array is allocated: 2**26 numbers, 512 MiB
#: as float64, e.g. 1.3e7 rows of a wide CSV with ids, 1.7e7 rows of a tracking CSV (1,100 frames of
#: 15,000 particles), two LAMMPS snapshots of 1.1e7 atoms. Without it the bytes alone would not bound
#: the arrays: one-character numbers ("1,2,3,4") make 4 float64 bytes of every byte of text.
MAX_TEXT_VALUES = 2**26
#: Integers up to this magnitude are exact in float64; an id written as a float ("3.0") beyond it is
#: refused, because neighbouring integers there share one float (2**53 + 1 reads as 2**53).
FLOAT_EXACT_INTEGERS = 2**53


#: Column names that give each grain's size, in order of preference, with the factor to its radius: a LAMMPS
#: ``dump custom ... radius`` (or ``diameter``), a CSV's ``radius``/``diameter`` column.  The fit takes the grain
#: diameter ``2 mean(radius)`` from them (screening length in grain diameters, default ``r_max``).
GRAIN_SIZE_COLUMNS = (("radius", 1.0), ("diameter", 0.5))


def _grain_size_column(names) -> tuple[str, float] | None:
    """``(column, factor to the radius)`` of the first of :data:`GRAIN_SIZE_COLUMNS` among ``names``, else None."""
    return next(((name, factor) for name, factor in GRAIN_SIZE_COLUMNS if name in names), None)


def _check_radii(source, what, radii):
    """Grain radii (a ``radius`` column, or half a ``diameter`` column): finite, > 0, within MAX_COORDINATE."""
    radii = np.asarray(radii, dtype=float)
    bad = np.flatnonzero(~(np.isfinite(radii) & (radii > 0) & (radii <= MAX_COORDINATE)))
    if bad.size:
        _fail(source, f"{what} holds {float(radii[bad[0]])!r} (first at row {int(bad[0])}); grain sizes must be "
                      f"finite, > 0 and at most {MAX_COORDINATE:g}")
    return radii


def _real_array(source, key, value):
    """``value`` as a float array; other dtypes (strings, objects, complex) fail."""
    array = np.asarray(value)
    if array.dtype.kind not in "iuf":
        _fail(source, f"{key} has dtype {array.dtype}, expected real numbers")
    return array.astype(float)


def _check_positions(source, key, array):
    """Positions are ``[n, 2]`` with 1 <= n <= MAX_PARTICLES, all finite and within MAX_COORDINATE."""
    if array.ndim != 2 or array.shape[1] != 2:
        _fail(source, f"{key} has shape {array.shape}, expected [n, 2]")
    if array.shape[0] == 0:
        _fail(source, f"{key} has no particles")
    if array.shape[0] > MAX_PARTICLES:
        _fail(source, f"{key} has {array.shape[0]} particles, beyond the limit of {MAX_PARTICLES}")
    if not np.all(np.isfinite(array)):
        row = int(np.flatnonzero(~np.all(np.isfinite(array), axis=1))[0])
        _fail(source, f"{key} contains NaN or inf (first at row {row})")
    bad = _beyond_limit(array)
    if bad.size:
        _fail(source, f"{key} has a coordinate of magnitude {float(np.max(np.abs(array[bad[0]]))):.3g} "
                      f"(first at row {bad[0]}), beyond the limit {MAX_COORDINATE:g}")


def _beyond_limit(xy):
    """Rows of the finite ``[n, 2]`` array ``xy`` with a coordinate beyond :data:`MAX_COORDINATE` (boolean
    temporaries only: no float copy of ``xy``)."""
    return np.flatnonzero(np.any((xy > MAX_COORDINATE) | (xy < -MAX_COORDINATE), axis=1))


def _check_values(source, what, n_rows, n_columns):
    """Fail if a table of ``n_rows`` x ``n_columns`` numbers exceeds :data:`MAX_TEXT_VALUES` (before allocating it)."""
    if n_rows * n_columns > MAX_TEXT_VALUES:
        _fail(source, f"{what} holds {n_rows * n_columns} numbers ({n_rows} rows of {n_columns}), beyond the limit "
                      f"of {MAX_TEXT_VALUES} numbers the text readers parse per read (write large data sets as NPZ)")


def _integer_ids(source, what, value, n):
    """Particle ids: shape ``[n]``, exact integers, no duplicates; as int64.

    Integer dtypes are taken as they are (uint64 beyond the int64 range fails); floats only when
    every value is integral and below :data:`FLOAT_EXACT_INTEGERS` in magnitude (so the float is
    the integer that was meant).
    """
    ids = np.asarray(value)
    if ids.shape != (n,):
        _fail(source, f"{what} has shape {ids.shape}, expected [{n}]")
    if ids.dtype.kind == "u" and ids.size and int(ids.max()) > np.iinfo(np.int64).max:
        _fail(source, f"{what} holds {int(ids.max())}, beyond the 64-bit signed integer range")
    if ids.dtype.kind == "f":
        exact = np.isfinite(ids) & (ids == np.round(ids)) & (np.abs(ids) < FLOAT_EXACT_INTEGERS)
        if not np.all(exact):
            bad = float(ids[np.flatnonzero(~exact)[0]])
            if np.isfinite(bad) and bad == np.round(bad):
                _fail(source, f"{what} holds the float {bad!r}, beyond 2**53 where floats cannot hold every "
                              f"integer; store ids as integers")
            _fail(source, f"{what} must hold integers")
        ids = ids.astype(np.int64)
    elif ids.dtype.kind in "iu":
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
    """A short listing of integers for a message ("0, 1, 2, ..., 98, 99")."""
    values = [int(v) for v in values]
    if len(values) <= shown:
        return ", ".join(map(str, values))
    return ", ".join(map(str, values[:3])) + ", ..., " + ", ".join(map(str, values[-2:]))


def _check_same_ids(source, ids_before, ids_after, what: str) -> None:
    """The particles before and after growth carry the same ids in the same order (``what``: "atom", "particle")."""
    if ids_before.size == ids_after.size and not np.any(ids_before != ids_after):
        return
    only_b = np.setdiff1d(ids_before, ids_after, assume_unique=True).size
    only_a = np.setdiff1d(ids_after, ids_before, assume_unique=True).size
    counts = (f"different particle counts ({ids_before.size} {what}s before, {ids_after.size} after); "
              if ids_before.size != ids_after.size else "")
    _fail(source, f"{counts}{what} ids do not match: {only_b + only_a} unmatched ({only_b} only before, "
                  f"{only_a} only after)")


def _radii_meta(radii_before, radii_after) -> dict:
    """``meta`` entries ``radii_before``/``radii_after`` for the radii a file gave (None: the file has none)."""
    return {key: radii for key, radii in (("radii_before", radii_before), ("radii_after", radii_after))
            if radii is not None}
