"""Checks on the arrays a reader found: real dtypes, ``[n, 2]`` finite positions, integer unique ids.

Shared by the formats so that the same problem reads the same way whatever the file
("positions_after contains NaN or inf (first at row 3)", "duplicate particle id 7 in column id").
"""

from __future__ import annotations

import numpy as np

from ._errors import _fail


def _real_array(source, key, value):
    """``value`` as a float array; other dtypes (strings, objects, complex) fail."""
    array = np.asarray(value)
    if array.dtype.kind not in "iuf":
        _fail(source, f"{key} has dtype {array.dtype}, expected real numbers")
    return array.astype(float)


def _check_positions(source, key, array):
    """Positions are ``[n, 2]`` with n >= 1, all finite."""
    if array.ndim != 2 or array.shape[1] != 2:
        _fail(source, f"{key} has shape {array.shape}, expected [n, 2]")
    if array.shape[0] == 0:
        _fail(source, f"{key} has no particles")
    if not np.all(np.isfinite(array)):
        row = int(np.flatnonzero(~np.all(np.isfinite(array), axis=1))[0])
        _fail(source, f"{key} contains NaN or inf (first at row {row})")


def _integer_ids(source, what, value, n):
    """Particle ids: shape ``[n]``, integers (integral floats accepted), no duplicates; as int64."""
    ids = np.asarray(value)
    if ids.shape != (n,):
        _fail(source, f"{what} has shape {ids.shape}, expected [{n}]")
    integral_floats = ids.dtype.kind == "f" and np.all(np.isfinite(ids)) and np.all(ids == np.round(ids))
    if ids.dtype.kind in "iu" or integral_floats:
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
