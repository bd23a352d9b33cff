"""The Bessel branch: ``H(X)``, ``H'(X)`` and the conditioning from exponentially scaled Bessel ratios.

``Psi = J1(Z u)/J1(Z)`` with ``j1`` for real ``Z = sqrt(X)``, ``i1e`` for imaginary and ``jve`` for complex ``Z``;
by the series of :mod:`.series_branch` inside ``|X| <= SERIES_RADIUS``.
"""

from __future__ import annotations

import math

import numpy as np

from . import _special as special
from .regimes import SERIES_RADIUS, oriented_sqrt
from .series_branch import dh_series, h_series

__all__ = ["SUM_BLOCK", "h_and_dh", "h_at", "h_bessel", "j0_over_j1", "mode_condition", "psi", "two_j1_sum"]

#: Points per block of :func:`two_j1_sum`: three 64 kB buffers stay in the core's cache, and the ~2 us of Python
#: per block is ~2 % of the block's two ``j1`` calls.
SUM_BLOCK = 8192


def psi(u: np.ndarray, Z: complex) -> np.ndarray:
    """``Psi = J1(Z u)/J1(Z)``, overflow-free.

    Real ``Z``: plain ``j1``.  Imaginary ``Z = i y``: ``J1(iy u)/J1(iy) = I1(yu)/I1(y)``
    with ``i1e`` (scaled by ``exp(-y)``).  Otherwise ``jve`` (scaled by
    ``exp(-|Im Z|)``).  The scale factors combine to ``exp(|Im Z| (u - 1)) <= 1``.
    """
    if Z.imag == 0.0:  # in place: no temporary array beyond j1's output (large grids are memory bound)
        out = special.j1(Z.real * u)
        out /= special.j1(Z.real)
        return out
    if Z.real == 0.0:
        y = abs(Z.imag)
        return special.i1e(y * u) * np.exp(y * (u - 1.0)) / special.i1e(y)
    ratio = special.jve(1, Z * u) * np.exp(abs(Z.imag) * (u - 1.0)) / special.jve(1, Z)
    # complex division w/w need not round to 1: impose Psi(r_out) = 1, i.e. d(r_out) = 0, exactly
    return np.where(u == 1.0, 1.0, ratio)


def j0_over_j1(u: np.ndarray, Z: complex):
    """``J0(Z)/J1(Z)`` and ``J0(Z u)/J1(Z)``, overflow-free (same scalings as :func:`psi`)."""
    if Z.imag == 0.0:
        j1_out = special.j1(Z.real)
        return special.j0(Z.real) / j1_out, special.j0(Z.real * u) / j1_out
    if Z.real == 0.0:
        # J0(iy) = I0(y), J1(iy) = i I1(y) for y > 0 (and -i I1(y) for Z = -iy)
        y = abs(Z.imag)
        factor = -1j if Z.imag > 0 else 1j
        i1_out = special.i1e(y)
        return factor * special.i0e(y) / i1_out, factor * special.i0e(y * u) * np.exp(y * (u - 1.0)) / i1_out
    j1_out = special.jve(1, Z)
    return special.jve(0, Z) / j1_out, special.jve(0, Z * u) * np.exp(abs(Z.imag) * (u - 1.0)) / j1_out


def h_bessel(u: np.ndarray, X: complex) -> np.ndarray:
    """``H(X) = (Psi - u)/X`` from the Bessel ratio (``|X| > SERIES_RADIUS``); real arithmetic for real ``X``."""
    H = psi(u, oriented_sqrt(X))  # a fresh array: updated in place
    H -= u
    H /= X.real if X.imag == 0.0 else X
    return H


def h_and_dh(u: np.ndarray, X: complex):
    """``(H(X), H'(X))`` from one Bessel ratio, ``H' = (Psi'(X) - H)/X`` with
    ``Psi'(X) = [u J0(Zu) - Psi J0(Z)] / (2 Z J1(Z))``; by the series inside ``|X| <= SERIES_RADIUS``."""
    if abs(X) <= SERIES_RADIUS:
        return h_series(u, X), dh_series(u, X)
    Z = oriented_sqrt(X)
    ratio = psi(u, Z)
    j0_j1, j0u_j1 = j0_over_j1(u, Z)
    H = (ratio - u) / X
    return H, ((u * j0u_j1 - ratio * j0_j1) / (2.0 * Z) - H) / X


def h_at(u: np.ndarray, X: complex) -> np.ndarray:
    if abs(X) <= SERIES_RADIUS:
        return h_series(u, X)
    return h_bessel(u, X)


def mode_condition(X: complex) -> float:
    """``1 + |Z J0(Z)/J1(Z)|`` at ``Z = sqrt(X)`` (1 inside the series disk, where no resonance exists)."""
    if abs(X) <= SERIES_RADIUS:
        return 1.0
    Z = oriented_sqrt(X)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = j0_over_j1(np.zeros(()), Z)[0]
    value = 1.0 + abs(Z * ratio)
    return value if math.isfinite(value) else math.inf


def two_j1_sum(x: np.ndarray, w1: float, w2: float, first: tuple, second: tuple, *, wall: float,
               zero_second: bool = True):
    """Two fields ``a1 J1(w1 x) + a2 J1(w2 x) + a0 x`` and ``b1 J1(w1 x) + b2 J1(w2 x) + b0 x`` from two ``j1`` calls.

    The evaluation of both closed forms for real frequencies (the printed formula's Bessel content): the
    caller gathers every scalar factor into ``first = (a1, a2, a0)`` and ``second = (b1, b2, b0)``; the grid is
    processed in blocks of :data:`SUM_BLOCK` points (two ``j1`` calls in place, then the sums), so the only
    grid-sized arrays are the two results: fewer fresh pages than the two ``j1`` calls alone would touch.

    Parameters
    ----------
    x : ndarray
        Radii (any shape, real); ``w1 x``, ``w2 x`` the Bessel arguments.
    w1, w2 : float
        Real frequencies.
    first, second : tuple of three floats
        Coefficients of ``J1(w1 x)``, ``J1(w2 x)`` and ``x``.
    wall : float
        Where ``x == wall`` the first field (and the second, if ``zero_second``) is set to exactly 0: a wall
        condition the sum meets only to rounding.

    Returns
    -------
    two fresh float arrays shaped like ``x``, without signed zeros.

    Examples
    --------
    >>> x = np.array([0.0, 1.0, 2.0])
    >>> f, g = two_j1_sum(x, 1.5, 2.5, (1.0, 0.0, 0.0), (0.0, 2.0, -1.0), wall=2.0, zero_second=False)
    >>> bool(np.allclose(f[:2], special.j1(1.5 * x[:2]))), float(f[2])
    (True, 0.0)
    >>> bool(np.allclose(g, 2 * special.j1(2.5 * x) - x))
    True
    """
    flat = np.asarray(x, dtype=float).reshape(-1)
    out, other = np.empty(flat.size), np.empty(flat.size)
    block = max(min(SUM_BLOCK, flat.size), 1)
    j_first, j_second, scratch = np.empty(block), np.empty(block), np.empty(block)
    for start in range(0, flat.size, block):  # blocks that stay in cache; no grid-sized temporaries
        xs = flat[start : start + block]
        n = xs.size
        f, s, t = j_first[:n], j_second[:n], scratch[:n]
        np.multiply(xs, w1, out=f)
        special.j1(f, out=f)
        np.multiply(xs, w2, out=s)
        special.j1(s, out=s)
        for field, (c1, c2, c0) in ((out[start : start + n], first), (other[start : start + n], second)):
            np.multiply(f, c1, out=field)
            np.multiply(s, c2, out=t)
            field += t
            np.multiply(xs, c0, out=t)
            field += t
            field += 0.0  # -0.0 -> 0.0 (tidier tables and JSON; values unchanged)
    at_wall = np.flatnonzero(flat == wall)
    out[at_wall] = 0.0
    if zero_second:
        other[at_wall] = 0.0
    shape = np.shape(x)
    return out.reshape(shape), other.reshape(shape)
