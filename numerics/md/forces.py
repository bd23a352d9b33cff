r"""The system and its total force: disks in a circular container, summed over a neighbour list.

:class:`Disks` (defined in :mod:`.system`, re-exported here) freezes what does not change during a
relaxation (radii, container radius, contact constants, wall convention).
:func:`hertz_neighbor_list` sums the Hertz law of :mod:`.hertz` over the
candidate pairs of a :class:`~oddgrowth.numerics.md.neighbors.NeighborList`;
:func:`total_force` adds the wall of :mod:`.wall`.  The Hessian is in
:mod:`.hessian`, pressures and contact counts in :mod:`.observables`.

Arrays: ``positions``, ``velocities``, forces ``[n, 2]``; ``radii`` ``[n]``.
"""

from __future__ import annotations

import math

import numpy as np

from . import jit
from .hertz import effective_mass, hertz_force_rooted
from .kernel import NUMPY, Kernel
from .result import NonFiniteForceError
from .system import Disks  # defined below the wall (:mod:`.system`), imported from here as before
from .wall import wall_force

__all__ = ["Disks", "NonFiniteForceError", "elastic_energy", "hertz_neighbor_list", "max_particle_force",
           "pair_geometry", "total_force"]


def pair_geometry(positions, nlist):
    """``(dx, dy, dist, overlap)`` of every candidate pair of ``nlist``, each ``[m]``."""
    x = positions[:, 0]
    y = positions[:, 1]
    dx = x[nlist.i] - x[nlist.j]
    dy = y[nlist.i] - y[nlist.j]
    dist = np.sqrt(dx * dx + dy * dy)
    return dx, dy, dist, nlist.radius_sum - dist


def hertz_neighbor_list(positions, disks: Disks, nlist, velocities=None, *, damped=True, energy=False):
    """Disk-disk forces over the candidate pairs of a neighbour list.

    Parameters
    ----------
    positions : ndarray [n, 2]
    disks : Disks
    nlist : NeighborList
        Built for ``disks.radii`` and still valid for ``positions``.
    velocities : ndarray [n, 2], optional
        Needed for the damping term; ignored when ``damped`` is False.
    damped : bool
        Include ``-gamma_n m_eff v_n`` (dynamics) or not (energy minimisers).
    energy : bool
        Also return the elastic energy.

    Returns
    -------
    forces : ndarray [n, 2]; and ``energy`` (float) if requested.

    Examples
    --------
    >>> from oddgrowth.numerics.md import neighbors
    >>> pos = np.array([[-0.49, 0.0], [0.49, 0.0]])
    >>> disks = Disks([0.5, 0.5], container_radius=5.0)
    >>> f = hertz_neighbor_list(pos, disks, neighbors.build(pos, disks.radii))
    >>> [round(float(x), 6) for x in f[:, 0]]  # the same as hertz.hertz_pair
    [-2.828427, 2.828427]
    """
    # Complex coordinates z = x + i y (a view of the [n, 2] memory): two gathers per pair instead of four,
    # and the pair forces f (z_i - z_j)/|z_i - z_j| are, viewed as floats, the interleaved (x, y) pairs that
    # two bincounts add into forces [n, 2] without a copy.  BENCHMARKS.md, bench_md_kernel: the time per call.
    n = disks.n
    z = _as_complex(positions)
    damping = damped and velocities is not None and disks.gamma_n != 0.0
    if disks.kernel.compiled:  # the same arithmetic compiled (module jit): bitwise identical forces
        v = _as_complex(velocities) if damping else None
        damping_rate = disks.gamma_n * effective_mass(disks.mass, disks.mass)
        forces, delta, f = jit.hertz_pairs(z, nlist, disks.kn, v, damping_rate)
        _check_finite(forces, positions, nlist)
        if energy:
            return forces, float(0.4 * np.dot(delta, f))
        return forces
    dz = z.take(nlist.i) - z.take(nlist.j)
    dist = _modulus(dz)
    delta = np.maximum(nlist.radius_sum - dist, 0.0)
    root, f = hertz_force_rooted(delta, nlist.sqrt_r_eff, disks.kn)  # sqrt(R_eff delta), the elastic force
    elastic = float(0.4 * np.dot(delta, f)) if energy else 0.0  # hertz_energy = 0.4 delta F_el
    with np.errstate(divide="ignore", invalid="ignore"):  # a zero distance: NaN, refused below
        if damping:
            v = _as_complex(velocities)
            dv = v.take(nlist.i) - v.take(nlist.j)
            v_n = (dv.real * dz.real + dv.imag * dz.imag) / dist
            f -= root * (disks.gamma_n * effective_mass(disks.mass, disks.mass)) * v_n  # hertz_force's damping
        f /= dist
        dz *= f
    pair = dz.view(np.float64)  # (f_x, f_y) of each pair on its i, interleaved
    flat = np.bincount(nlist.scatter_i, weights=pair, minlength=2 * n).astype(float, copy=False)  # int if no pair
    flat -= np.bincount(nlist.scatter_j, weights=pair, minlength=2 * n)
    forces = flat.reshape(n, 2)
    _check_finite(forces, positions, nlist)
    if energy:
        return forces, elastic
    return forces


def _check_finite(forces, positions, nlist) -> None:
    """Raise :class:`~.result.NonFiniteForceError` naming the cause when ``forces`` holds a NaN or an infinity.

    The test is the sum of all entries, one pass without a temporary array: a NaN or an infinity of a pair term
    propagates into it (``inf - inf`` is NaN), and finite forces sum to a finite value (near 0: the pair forces
    cancel in pairs).  The diagnosis runs only on the error path."""
    if math.isfinite(float(forces.sum())):
        return
    positions = np.asarray(positions, dtype=float)
    bad = np.flatnonzero(~np.isfinite(forces).all(axis=1))
    if not np.isfinite(positions).all():
        count = int(np.count_nonzero(~np.isfinite(positions).all(axis=1)))
        raise NonFiniteForceError(f"pair forces are not finite on {bad.size} disks: the centres of {count} disks "
                                  "are not finite (the relaxation diverged)")
    _dx, _dy, dist, _overlap = pair_geometry(positions, nlist)
    zero = np.flatnonzero(dist == 0.0)
    if zero.size:
        i, j = int(nlist.i[zero[0]]), int(nlist.j[zero[0]])
        raise NonFiniteForceError(f"pair forces are not finite on {bad.size} disks: {zero.size} pairs of disks have "
                                  f"coincident centres (first: disks {i} and {j} at ({positions[i, 0]:.17g}, "
                                  f"{positions[i, 1]:.17g})), where the direction of their contact force is undefined")
    raise NonFiniteForceError(f"pair forces are not finite on {bad.size} disks (first: disk {int(bad[0])})")


def _modulus(dz) -> np.ndarray:
    """``sqrt(x^2 + y^2)`` of complex ``dz``: correctly rounded operations in a fixed order, so the compiled
    kernel (module jit) reproduces it bitwise.  ``np.abs`` of complex numbers is numpy's own hypot loop (chosen
    per CPU instruction set); on this project's machine it differed in the last bit from ``np.hypot`` and from
    this formula for about a third of random arguments, and no compiled loop can promise to match it."""
    square = dz.real * dz.real
    square += dz.imag * dz.imag
    return np.sqrt(square, out=square)


def _as_complex(a) -> np.ndarray:
    """``x + i y`` ``[n]`` of an ``[n, 2]`` array: a view when it is C-contiguous float64, else a copy."""
    return np.ascontiguousarray(a, dtype=np.float64).view(np.complex128).reshape(-1)


def total_force(positions, disks: Disks, nlist, velocities=None, *, damped=True, energy=False):
    """Disk-disk plus wall force ``[n, 2]`` (and total elastic energy if ``energy``)."""
    if energy:
        fp, ep = hertz_neighbor_list(positions, disks, nlist, velocities, damped=damped, energy=True)
        fw, ew = wall_force(positions, disks, velocities, damped=damped, energy=True)
        return fp + fw, ep + ew
    return hertz_neighbor_list(positions, disks, nlist, velocities, damped=damped) + wall_force(
        positions, disks, velocities, damped=damped
    )


def elastic_energy(positions, disks: Disks, nlist) -> float:
    """Total elastic energy (disk-disk and wall)."""
    return total_force(positions, disks, nlist, damped=False, energy=True)[1]


def max_particle_force(forces, kernel: Kernel = NUMPY) -> float:
    """The convergence measure: ``max_i |F_i|`` (not RMS, not mean); ``kernel``: the one to compute it with
    (the relaxers pass their disks'; the same value either way).

    Examples
    --------
    >>> max_particle_force([[3.0, 4.0], [0.0, 1.0]])
    5.0
    """
    forces = np.asarray(forces)
    if kernel.compiled:
        return float(np.sqrt(jit.max_norm_squared(forces)))
    return float(np.sqrt(np.max(forces[:, 0] ** 2 + forces[:, 1] ** 2))) if forces.size else 0.0
