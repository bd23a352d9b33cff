"""The Bessel branch: ``H(X)``, ``H'(X)`` and the conditioning from exponentially scaled Bessel ratios.

``Psi = J1(Z u)/J1(Z)`` with ``j1`` for real ``Z = sqrt(X)``, ``i1e`` for imaginary and ``jve`` for complex ``Z``;
by the series of :mod:`.series_branch` inside ``|X| <= SERIES_RADIUS``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from .regimes import SERIES_RADIUS, oriented_sqrt
from .series_branch import dh_series, h_series

__all__ = ["h_and_dh", "h_at", "h_bessel", "j0_over_j1", "mode_condition", "psi"]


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
