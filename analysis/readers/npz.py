"""The NPZ reader: the archive ``oddgrowth simulate`` writes (named arrays, no pickles).

Required keys ``positions_before``, ``positions_after`` (``[n, 2]``); optional ``ids``, ``center``,
``r_out``, ``R``, ``radii_before``, ``radii_after``; anything else is kept in ``meta``.
"""

from __future__ import annotations

import zipfile

import numpy as np

from ..displacement_data import DisplacementData
from ._checks import _check_positions, _integer_ids, _plain, _real_array
from ._errors import _fail, _name, _one_line

__all__ = ["NPZ_REQUIRED", "read_npz"]

#: NPZ keys that must be present.
NPZ_REQUIRED = ("positions_before", "positions_after")


def read_npz(path) -> DisplacementData:
    """Read the NPZ that ``oddgrowth simulate`` writes.

    Required keys ``positions_before``, ``positions_after`` (``[n, 2]``); optional ``ids``
    (integers, ``[n]``), ``center`` (``[2]``), ``r_out``, ``R`` (numbers > 0), ``radii_before``,
    ``radii_after`` (``[n]``, kept in ``meta``). Every other key goes to ``meta``: 0-d arrays as
    python scalars or strings, larger arrays as numpy arrays. Pickled (object) arrays are refused.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> path = os.path.join(tempfile.mkdtemp(), "run.npz")
    >>> np.savez(path, positions_before=np.zeros((3, 2)), positions_after=np.ones((3, 2)), r_out=np.float64(2.0))
    >>> data = read_npz(path)
    >>> data.n, data.r_out, data.meta["format"]
    (3, 2.0, 'npz')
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
            arrays[key] = _member(source, archive, key)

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


def _member(source, archive, key):
    """One array of the archive (a damaged member or a pickled array fails with its key)."""
    try:
        return archive[key]
    except (ValueError, OSError, EOFError, zipfile.BadZipFile) as exc:
        _fail(source, f"cannot read key {key} ({_one_line(exc)})")
