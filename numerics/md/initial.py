"""Reading a relaxed packing to start from (``initial=``): positions, radii, container, centre.

Accepted NPZ layouts: ``positions``, ``radii``, ``container_radius`` (optional
``center``, default the origin), or an output of
:func:`oddgrowth.numerics.md.protocol.simulate` (``positions_before``,
``radii_before``, ``r_out``, ``center``).
"""

from __future__ import annotations

import os

import numpy as np

__all__ = ["load_initial"]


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
    with np.load(path, allow_pickle=False) as f:
        keys = set(f.files)
        if {"positions", "radii", "container_radius"} <= keys:
            positions, radii, rc = f["positions"], f["radii"], f["container_radius"]
        elif {"positions_before", "radii_before", "r_out"} <= keys:
            positions, radii, rc = f["positions_before"], f["radii_before"], f["r_out"]
        else:
            raise ValueError(f"initial={os.fspath(path)!r} lacks the keys positions, radii, container_radius "
                             f"(or positions_before, radii_before, r_out); it has {sorted(keys)}")
        center = np.array(f["center"], dtype=float) if "center" in keys else np.zeros(2)
    positions = np.array(positions, dtype=float)
    radii = np.array(radii, dtype=float)
    rc = float(np.asarray(rc))
    if positions.ndim != 2 or positions.shape[1] != 2 or radii.shape != (positions.shape[0],):
        raise ValueError(f"initial={os.fspath(path)!r}: positions {positions.shape} and radii {radii.shape} "
                         "must be [n, 2] and [n]")
    if center.shape != (2,):
        raise ValueError(f"initial={os.fspath(path)!r}: center has shape {center.shape}, expected (2,)")
    return positions, radii, rc, center
