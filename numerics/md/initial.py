"""Reading a relaxed packing to start from (``initial=``): positions, radii, container, centre.

Accepted NPZ layouts: ``positions``, ``radii``, ``container_radius`` (optional
``center``, default the origin), or an output of
:func:`oddgrowth.numerics.md.protocol.simulate` (``positions_before``,
``radii_before``, ``r_out``, ``center``).  A file that is not such an NPZ
(not a regular file, truncated, garbage, pickled, wrong shapes, non-finite values, more than
:data:`~.parameters.MAX_N` disks) raises ``ValueError`` naming the file; array
sizes are read from the headers before anything is allocated.  So does a packing that is not one:
a disk centre outside the container (:data:`OUTSIDE_RTOL`; the wall would drag it in and the
packing that grows would not be the one given), or two centres that coincide
(:data:`COINCIDENT_RTOL`; their contact has no direction).
:func:`file_sha256` is the content hash a checkpoint keeps of its initial file.
"""

from __future__ import annotations

import hashlib
import os
import stat
import zipfile

import numpy as np

from .parameters import MAX_N

__all__ = ["COINCIDENT_RTOL", "OUTSIDE_RTOL", "check_packing", "file_sha256", "load_initial"]

#: A disk centre may lie at most this fraction of the container radius beyond the wall (round-off of a centre
#: written at the wall in another frame or with 10 significant digits, not a physical allowance: a relaxed
#: disk at the wall has its centre inside, at ``Rc - R_i + delta`` with a small overlap ``delta``).
OUTSIDE_RTOL = 1e-9
#: Two centres closer than this fraction of their contact distance ``R_i + R_j`` coincide.  Exactly coincident
#: centres make the contact direction ``(z_i - z_j)/|z_i - z_j|`` 0/0 (NaN forces); nearly coincident ones give
#: a direction set by the last of the coordinates' 16 digits and an overlap of all but a millionth of the contact
#: distance, where the Hertz law (overlaps of a few per cent) means nothing.
COINCIDENT_RTOL = 1e-6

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
        mode = os.stat(name).st_mode
    except FileNotFoundError:
        raise FileNotFoundError(f"initial={name!r}: no such file") from None
    except OSError as exc:
        raise ValueError(f"initial={name!r}: cannot be read ({exc.strerror})") from None
    if stat.S_ISDIR(mode):
        raise ValueError(f"initial={name!r}: is a directory, not an NPZ file")
    if not stat.S_ISREG(mode):  # a named pipe would block the read forever, a device has no end
        raise ValueError(f"initial={name!r}: is not a regular file (a device, pipe or socket); give an NPZ file")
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
    check_packing(positions, radii, rc, center, what=f"initial={name!r}")
    return positions, radii, rc, center


def check_packing(positions, radii, container_radius: float, center=(0.0, 0.0), *, what: str = "packing") -> None:
    """Refuse (``ValueError`` starting with ``what``) centres outside the container or centres that coincide.

    The rules: every centre within ``container_radius (1 + OUTSIDE_RTOL)`` of ``center``, and no two
    centres closer than ``COINCIDENT_RTOL (R_i + R_j)`` (found with a k-d tree, O(N log N)).

    Examples
    --------
    >>> check_packing([[0.0, 0.0], [1.0, 0.0]], [0.5, 0.5], 2.0)
    >>> check_packing([[0.0, 0.0], [3.0, 0.0]], [0.5, 0.5], 2.0)
    Traceback (most recent call last):
    ...
    ValueError: packing: 1 of 2 disk centres lie outside the container of radius 2: ...
    >>> check_packing([[0.0, 0.0], [0.0, 0.0]], [0.5, 0.5], 2.0)
    Traceback (most recent call last):
    ...
    ValueError: packing: 1 pairs of disks have coincident centres (first: disks 0 and 1 at (0, 0)); ...
    """
    from scipy.spatial import cKDTree

    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    local = positions - np.asarray(center, dtype=float)
    distance = np.hypot(local[:, 0], local[:, 1])
    outside = distance > container_radius * (1.0 + OUTSIDE_RTOL)
    if outside.any():
        worst = int(np.argmax(distance))
        raise ValueError(f"{what}: {int(outside.sum())} of {distance.size} disk centres lie outside the container of "
                         f"radius {container_radius:.6g}: the farthest, disk {worst}, is {distance[worst]:.6g} from "
                         f"its centre, {distance[worst] - container_radius:.3g} beyond the wall (every centre must lie "
                         f"within the container radius, relative tolerance {OUTSIDE_RTOL:g}; the wall would drag "
                         "these disks in)")
    if radii.size < 2:
        return
    reach = COINCIDENT_RTOL * 2.0 * float(radii.max())
    pairs = cKDTree(local).query_pairs(reach, output_type="ndarray")
    if pairs.size:
        gap = np.hypot(*(local[pairs[:, 0]] - local[pairs[:, 1]]).T)
        close = pairs[gap < COINCIDENT_RTOL * (radii[pairs[:, 0]] + radii[pairs[:, 1]])]
        if close.size:
            i, j = (int(k) for k in close[np.lexsort((close[:, 1], close[:, 0]))[0]])
            raise ValueError(f"{what}: {len(close)} pairs of disks have coincident centres (first: disks {i} and {j} "
                             f"at ({positions[i, 0]:.6g}, {positions[i, 1]:.6g})); centres closer than "
                             f"{COINCIDENT_RTOL:g} of their contact distance R_i + R_j are refused (their contact "
                             "force has no direction)")
