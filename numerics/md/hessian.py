r"""Sparse Hessian of the elastic energy of disks in a circular container (Newton's relaxer).

For a pair potential ``U(r)`` with ``U' = -F`` and ``U'' = k`` (the contact
stiffness :func:`~.hertz.hertz_stiffness`) the diagonal block of a contact is

.. math::  k\, n n^T - \frac{F}{r} (I - n n^T)

and the off-diagonal block its negative; for the wall ``U(s)`` with
``U' = +F_w`` the block is ``k_w n n^T + (F_w/s)(I - n n^T)``.
"""

from __future__ import annotations

import numpy as np

from .forces import Disks, pair_geometry
from .hertz import hertz_force, hertz_stiffness
from .wall import wall_geometry

__all__ = ["hessian"]


def hessian(positions, disks: Disks, nlist):
    """Sparse Hessian ``[2n, 2n]`` CSR, dof order ``(x_0..x_{n-1}, y_0..y_{n-1})``.

    Examples
    --------
    >>> from oddgrowth.numerics.md import neighbors
    >>> pos = np.array([[-0.49, 0.0], [0.49, 0.0]])
    >>> disks = Disks([0.5, 0.5], container_radius=5.0)
    >>> h = hessian(pos, disks, neighbors.build(pos, disks.radii)).toarray()
    >>> round(float(h[0, 0]), 6), round(float(h[0, 1]), 6)  # k = 1.5 Kn sqrt(R_eff delta) along x
    (212.132034, -212.132034)
    """
    from scipy import sparse

    n = disks.n
    dx, dy, dist, overlap = pair_geometry(positions, nlist)
    contact = overlap > 0
    i = nlist.i[contact]
    j = nlist.j[contact]
    nx = dx[contact] / dist[contact]
    ny = dy[contact] / dist[contact]
    f = hertz_force(overlap[contact], nlist.r_eff[contact], disks.kn)
    k = hertz_stiffness(overlap[contact], nlist.r_eff[contact], disks.kn)
    t = -f / dist[contact]
    hxx = k * nx * nx + t * (1 - nx * nx)
    hyy = k * ny * ny + t * (1 - ny * ny)
    hxy = (k - t) * nx * ny

    s, w_overlap, w_reff = wall_geometry(positions, disks)
    wall = np.flatnonzero(w_overlap > 0)
    wnx = positions[wall, 0] / s[wall]
    wny = positions[wall, 1] / s[wall]
    fw = hertz_force(w_overlap[wall], w_reff[wall], disks.kn)
    kw = hertz_stiffness(w_overlap[wall], w_reff[wall], disks.kn)
    tw = fw / s[wall]
    wxx = kw * wnx * wnx + tw * (1 - wnx * wnx)
    wyy = kw * wny * wny + tw * (1 - wny * wny)
    wxy = (kw - tw) * wnx * wny

    ix, iy, jx, jy = i, i + n, j, j + n
    rows = np.concatenate([ix, iy, ix, iy, jx, jy, jx, jy, ix, iy, ix, iy, jx, jy, jx, jy,
                           wall, wall + n, wall, wall + n])
    cols = np.concatenate([ix, iy, iy, ix, jx, jy, jy, jx, jx, jy, jy, jx, ix, iy, iy, ix,
                           wall, wall + n, wall + n, wall])
    data = np.concatenate([hxx, hyy, hxy, hxy, hxx, hyy, hxy, hxy, -hxx, -hyy, -hxy, -hxy, -hxx, -hyy, -hxy, -hxy,
                           wxx, wyy, wxy, wxy])
    return sparse.csr_matrix((data, (rows, cols)), shape=(2 * n, 2 * n))
