"""Reading a relaxed packing to start from (``initial=``): positions, radii, container, centre.

Accepted NPZ layouts: ``positions``, ``radii``, ``container_radius`` (optional
``center``, default the origin), or an output of
:func:`oddgrowth.numerics.md.protocol.simulate` (``positions_before``,
``radii_before``, ``r_out``, ``center``).  A file that is not such an NPZ
(truncated, garbage, pickled, wrong shapes, non-finite values, more than
:data:`~.parameters.MAX_N` disks) raises ``ValueError`` naming the file; array
sizes are read from the headers before anything is allocated.
:func:`file_sha256` is the content hash a checkpoint keeps of its initial file.
"""

from __future__ import annotations

import hashlib
import os
import zipfile

import numpy as np

from .parameters import MAX_N

__all__ = ["file_sha256", "load_initial"]

_LAYOUTS = (("positions", "radii", "container_radius"), ("positions_before", "radii_before", "r_out"))


def file_sha256(path) -> str:
    """Hex SHA-256 of the file's bytes.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "x.bin")
    >>> _ = open(path, "wb").write(b"abc")
    >>> file_sha256(path)[:16]
    'ba7816bf8f01cfea'
    """
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _header_shapes(path: str) -> dict:
    """``{key: shape}`` of every array in the NPZ, from the ``.npy`` headers (nothing is allocated)."""
    shapes = {}
    with zipfile.ZipFile(path) as archive:
        for name in archive.namelist():
            if not name.endswith(".npy"):
                continue
            with archive.open(name) as member:
                version = np.lib.format.read_magic(member)
                if version == (1, 0):
                    shape, _fortran, dtype = np.lib.format.read_array_header_1_0(member)
                else:
                    shape, _fortran, dtype = np.lib.format.read_array_header_2_0(member)
            if dtype.hasobject:
                raise ValueError(f"array {name[:-4]!r} holds Python objects (pickled data is refused)")
            shapes[name[:-4]] = tuple(shape)
    return shapes


def load_initial(path):
    """Read a relaxed packing: ``(positions [n,2], radii [n], container_radius, center [2])``.

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "pack.npz")
    >>> np.savez(path, positions=[[0.0, 0.0], [1.0, 0.0]], radii=[0.5, 0.5], container_radius=2.0)
    >>> positions, radii, rc, center = load_initial(path)
    >>> positions.shape, rc, center.tolist()
    ((2, 2), 2.0, [0.0, 0.0])
    """
    name = os.fspath(path)
    try:
        shapes = _header_shapes(name)
    except FileNotFoundError:
        raise FileNotFoundError(f"initial={name!r}: no such file") from None
    except IsADirectoryError:
        raise ValueError(f"initial={name!r}: is a directory, not an NPZ file") from None
    except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"initial={name!r}: not a readable NPZ file ({reason})") from None
    layout = next((keys for keys in _LAYOUTS if set(keys) <= set(shapes)), None)
    if layout is None:
        raise ValueError(f"initial={name!r} lacks the keys positions, radii, container_radius "
                         f"(or positions_before, radii_before, r_out); it has {sorted(shapes)}")
    pos_key, radii_key, rc_key = layout
    pos_shape, radii_shape = shapes[pos_key], shapes[radii_key]
    if len(pos_shape) != 2 or pos_shape[1] != 2 or radii_shape != (pos_shape[0],) or shapes[rc_key] != ():
        raise ValueError(f"initial={name!r}: {pos_key} {pos_shape}, {radii_key} {radii_shape} and {rc_key} "
                         f"{shapes[rc_key]} must be [n, 2], [n] and a scalar")
    if pos_shape[0] > MAX_N:
        raise ValueError(f"initial={name!r} holds {pos_shape[0]} disks; at most N={MAX_N} are supported")
    if "center" in shapes and shapes["center"] != (2,):
        raise ValueError(f"initial={name!r}: center has shape {shapes['center']}, expected (2,)")
    try:
        with np.load(name, allow_pickle=False) as f:
            positions = np.array(f[pos_key], dtype=float)
            radii = np.array(f[radii_key], dtype=float)
            rc = float(np.asarray(f[rc_key], dtype=float))
            center = np.array(f["center"], dtype=float) if "center" in shapes else np.zeros(2)
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, TypeError) as exc:
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ValueError(f"initial={name!r}: not a readable NPZ file ({reason})") from None
    for key, values in ((pos_key, positions), (radii_key, radii), (rc_key, rc), ("center", center)):
        if not np.all(np.isfinite(values)):
            raise ValueError(f"initial={name!r}: {key} has non-finite values")
    return positions, radii, rc, center
