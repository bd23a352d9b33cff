"""The NPZ reader: the archive ``oddgrowth simulate`` writes (named arrays, no pickles).

Required keys ``positions_before``, ``positions_after`` (``[n, 2]``); optional ``ids``, ``center``,
``r_out``, ``R``, ``radii_before``, ``radii_after``, ``growth`` and ``growth_json`` (the growth field, read
into :attr:`~oddgrowth.analysis.data.displacement.DisplacementData.growth`; without them, the paper's sphere
of radius ``R``, as every file written before growth fields existed); anything else is kept in ``meta``.

Sizes are checked before any array is read: the ``.npy`` header of every member (read with
:func:`numpy.lib.format.read_magic` and ``read_array_header_1_0`` / ``_2_0``) announces its shape
and dtype, and an array larger than :data:`MAX_ARRAY_BYTES` (an ``[n, 2]`` float64 array of
:data:`~oddgrowth.analysis.data.readers.MAX_PARTICLES` rows), all members together larger than
:data:`MAX_NPZ_BYTES`, or a member shorter than its header announces (a truncated or forged file)
is refused with the key's name, before numpy allocates anything.
"""

from __future__ import annotations

import math
import struct
import zipfile
import zlib

import numpy as np

from ..displacement import DisplacementData
from ._checks import MAX_PARTICLES, _check_positions, _integer_ids, _plain, _real_array
from ._errors import _fail, _InputError, _name, _one_line
from ._source import _open_regular

__all__ = ["MAX_ARRAY_BYTES", "MAX_NPZ_BYTES", "NPZ_REQUIRED", "read_npz"]

#: NPZ keys that must be present.
NPZ_REQUIRED = ("positions_before", "positions_after")
#: Largest array an NPZ member may hold: ``[MAX_PARTICLES, 2]`` float64 (1.6 GB).
MAX_ARRAY_BYTES = 16 * MAX_PARTICLES
#: Largest total of all members (uncompressed): room for positions, ids, radii at the particle limit.
MAX_NPZ_BYTES = 4 * MAX_ARRAY_BYTES
#: What reading a damaged zip archive can raise (zipfile and zlib report corruption in all of these).
_ZIP_ERRORS = (ValueError, OSError, EOFError, zipfile.BadZipFile, zlib.error, struct.error, NotImplementedError,
               RuntimeError, KeyError)
#: The first bytes of a zip archive (a local file header, or the end record of an empty archive).
_ZIP_PREFIXES = (b"PK\x03\x04", b"PK\x05\x06")
_NPY_PREFIX = b"\x93NUMPY"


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
    with _open_regular(path) as fh:  # one open file for the checks and the arrays: it cannot be swapped between
        _check_sizes(source, fh)
        try:
            fh.seek(0)
            archive = np.load(fh, allow_pickle=False)
        except _ZIP_ERRORS as exc:
            _fail(source, f"not a readable NPZ archive ({_one_line(exc)})")
        if not isinstance(archive, np.lib.npyio.NpzFile):  # _check_sizes lets only zip archives through
            _fail(source, "is not an NPZ archive")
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
    growth, growth_keys = _growth(source, arrays)
    if growth is not None and "R" not in growth.params() and math.isnan(scalars.get("R", 0.0)):
        scalars.pop("R", None)  # simulate records R = NaN for a field without a sphere radius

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
    meta.update(growth_keys)
    return DisplacementData(source=source, positions_before=before, positions_after=after, ids=ids,
                            center=center, r_out=scalars.get("r_out"), R=scalars.get("R"), meta=meta, growth=growth)


def _growth(source, arrays):
    """``(field or None, {key: text})``: the growth field of the keys ``growth`` and ``growth_json`` (removed from
    ``arrays``), without its disk; ``(None, {})`` for a file without them."""
    from ....theory.growth import field_from_json

    texts = {}
    for key in ("growth", "growth_json"):
        if key in arrays:
            value = _plain(arrays.pop(key))
            if not isinstance(value, str):
                _fail(source, f"{key} is not a string (it holds {type(value).__name__} {value!r})")
            texts[key] = value
    if "growth_json" not in texts:
        if "growth" in texts:
            _fail(source, f"growth={texts['growth']!r} without growth_json: the field's parameters are not recorded")
        return None, {}
    try:
        field = field_from_json(texts["growth_json"])
    except (ValueError, TypeError) as exc:
        _fail(source, f"growth_json is not a growth field ({_one_line(exc)})")
    if texts.get("growth", field.name) != field.name:
        _fail(source, f"growth={texts['growth']!r} differs from the field of growth_json ({field.name!r})")
    return field, texts


def _member(source, archive, key):
    """One array of the archive (a damaged member or a pickled array fails with its key)."""
    try:
        return archive[key]
    except _ZIP_ERRORS as exc:
        _fail(source, f"cannot read key {key} ({_one_line(exc)})")


def _check_sizes(source, fh):
    """Refuse, from the headers alone, an archive (the open file ``fh``) whose arrays would exceed the limits or
    the file."""
    try:
        head = fh.read(len(_NPY_PREFIX))
    except OSError as exc:
        _fail(source, f"cannot read ({exc.strerror or _one_line(exc)})")
    if head.startswith(_NPY_PREFIX):
        _fail(source, "is a single .npy array, not an NPZ archive of named arrays")
    if not head.startswith(_ZIP_PREFIXES):
        _fail(source, "not a readable NPZ archive (not a zip archive)")
    try:
        fh.seek(0)
        with zipfile.ZipFile(fh) as archive:
            members = archive.infolist()
            total = sum(info.file_size for info in members)
            if total > MAX_NPZ_BYTES:
                _fail(source, f"the archive holds {total} bytes uncompressed, beyond the limit of {MAX_NPZ_BYTES}")
            for info in members:
                _check_member(source, archive, info)
    except _InputError:
        raise
    except _ZIP_ERRORS as exc:
        _fail(source, f"not a readable NPZ archive ({_one_line(exc)})")


def _check_member(source, archive, info):
    """One member: its ``.npy`` header must announce at most MAX_ARRAY_BYTES, all present in the member."""
    key = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
    if info.file_size > MAX_ARRAY_BYTES:
        _fail(source, f"key {key} holds {info.file_size} bytes, beyond the limit of {MAX_ARRAY_BYTES}")
    with archive.open(info) as member:
        if member.read(len(_NPY_PREFIX)) != _NPY_PREFIX:
            return  # not an array: np.load returns its bytes, already bounded by file_size
    with archive.open(info) as member:
        try:
            version = np.lib.format.read_magic(member)
            if version == (1, 0):
                shape, _, dtype = np.lib.format.read_array_header_1_0(member)
            elif version == (2, 0):
                shape, _, dtype = np.lib.format.read_array_header_2_0(member)
            else:
                _fail(source, f"key {key}: .npy format version {version[0]}.{version[1]} is not supported")
        except _InputError:
            raise
        except ValueError as exc:
            _fail(source, f"cannot read key {key} ({_one_line(exc)})")
        header_bytes = member.tell()
    if dtype.hasobject:
        return  # refused by np.load (allow_pickle=False), which names the key
    announced = math.prod(shape) * dtype.itemsize
    if announced > MAX_ARRAY_BYTES:
        _fail(source, f"key {key}: the header announces shape {shape} of {dtype} ({announced:.3g} bytes), beyond "
                      f"the limit of {MAX_ARRAY_BYTES:.3g} bytes ({MAX_PARTICLES} particles)")
    if header_bytes + announced > info.file_size:
        _fail(source, f"key {key} is truncated: the header announces shape {shape} of {dtype} ({announced} bytes), "
                      f"the member holds {info.file_size - header_bytes}")
