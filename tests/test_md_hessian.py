"""Sparse Hessian of the elastic energy (numerics/md/hessian.py)."""

import numpy as np
from _md_systems import overlapping_cluster

from oddgrowth.numerics.md import forces, hessian, neighbors


def test_hessian_matches_finite_difference_of_forces():
    pos, disks = overlapping_cluster(seed=5)
    nl = neighbors.build(pos, disks.radii, skin=1.0)
    n = disks.n
    hess = hessian.hessian(pos, disks, nl).toarray()
    np.testing.assert_allclose(hess, hess.T, atol=1e-10 * np.abs(hess).max())
    h = 1e-7
    numeric = np.zeros((2 * n, 2 * n))
    for col in range(2 * n):
        k, d = col % n, col // n
        p1, p2 = pos.copy(), pos.copy()
        p1[k, d] += h
        p2[k, d] -= h
        f1 = forces.total_force(p1, disks, nl, damped=False)
        f2 = forces.total_force(p2, disks, nl, damped=False)
        numeric[:, col] = -np.concatenate(((f1 - f2)[:, 0], (f1 - f2)[:, 1])) / (2 * h)
    # Forces ~100, round-off 1e-14/1e-7 ~ 1e-7 relative to stiffness ~1e3; atol 1e-5 x max.
    np.testing.assert_allclose(hess, numeric, atol=1e-5 * np.abs(hess).max())
