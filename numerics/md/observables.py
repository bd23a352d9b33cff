r"""Measurements on a packing: pressures, contact numbers, mean contact force.

**Pressure.**  The contact-virial pressure of the disk-disk contacts is
``P = (1/(2A)) sum_contacts |F_ij| |r_ij|`` with ``A = pi Rc^2``; the wall
pressure is ``sum_i |F_wall,i| / (2 pi Rc)``.  Both use the elastic force (at
force balance the damping force vanishes).
"""

from __future__ import annotations

import numpy as np

from .forces import Disks, pair_geometry
from .hertz import hertz_force
from .wall import wall_geometry

__all__ = ["contact_numbers", "mean_contact_force", "pressures"]


def pressures(positions, disks: Disks, nlist):
    """Contact-virial pressure and wall pressure (elastic forces).

    Returns
    -------
    (P, P_wall) : tuple of float
        ``P = (1/(2 A)) sum_contacts |F_ij| |r_ij|``, ``A = pi Rc^2``;
        ``P_wall = sum_i |F_wall,i| / (2 pi Rc)``.

    Examples
    --------
    >>> from oddgrowth.numerics.md import neighbors
    >>> pos = np.array([[-0.49, 0.0], [0.49, 0.0]])
    >>> disks = Disks([0.5, 0.5], container_radius=5.0)
    >>> p, p_wall = pressures(pos, disks, neighbors.build(pos, disks.radii))
    >>> round(p, 6), p_wall  # 2.828427 * 0.98 / (2 pi 25)
    (0.017646, 0.0)
    """
    _dx, _dy, dist, overlap = pair_geometry(positions, nlist)
    f = hertz_force(overlap, nlist.r_eff, disks.kn)
    area = np.pi * disks.container_radius**2
    p_virial = float(np.sum(np.abs(f) * dist) / (2.0 * area))
    _s, w_overlap, w_reff = wall_geometry(positions, disks)
    p_wall = float(np.sum(hertz_force(w_overlap, w_reff, disks.kn)) / (2.0 * np.pi * disks.container_radius))
    return p_virial, p_wall


def mean_contact_force(positions, disks: Disks, nlist) -> float:
    """Mean elastic force magnitude over the disk-disk contacts (0 if there are none)."""
    _dx, _dy, _dist, overlap = pair_geometry(positions, nlist)
    contact = overlap > 0
    if not np.any(contact):
        return 0.0
    return float(np.mean(hertz_force(overlap[contact], nlist.r_eff[contact], disks.kn)))


def contact_numbers(positions, disks: Disks, nlist, include_wall: bool = True) -> np.ndarray:
    """Number of contacts (overlap > 0) of every disk, ``[n]`` int.

    Examples
    --------
    >>> from oddgrowth.numerics.md import neighbors
    >>> pos = np.array([[-0.49, 0.0], [0.49, 0.0], [3.0, 0.0]])
    >>> disks = Disks([0.5, 0.5, 0.5], container_radius=3.4)
    >>> contact_numbers(pos, disks, neighbors.build(pos, disks.radii)).tolist()
    [1, 1, 1]
    """
    _dx, _dy, _dist, overlap = pair_geometry(positions, nlist)
    contact = overlap > 0
    z = np.bincount(nlist.i[contact], minlength=disks.n) + np.bincount(nlist.j[contact], minlength=disks.n)
    if include_wall:
        z = z + (wall_geometry(positions, disks)[1] > 0)
    return z.astype(int)
