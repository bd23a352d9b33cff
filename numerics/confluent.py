"""The confluent branch: the divided difference ``H[X1, X2]`` near the double root by Gauss-Legendre quadrature.

``beta = int_0^1 H'(X2 + t (X1 - X2)) dt``; a resonance pole of ``H`` close to the segment is subtracted first.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from . import _special as special
from .bessel_branch import h_and_dh

__all__ = ["N_J1_ZEROS", "POLE_SUBTRACT_RATIO", "confluent_divided_difference", "j1_zeros", "nearest_pole"]

#: A pole of ``H`` within this many half-lengths of the confluent segment is subtracted before the
#: quadrature: at 20 the 8-point rule converges like (2 x 20)^-16 ~ 1e-26 on the remainder.
POLE_SUBTRACT_RATIO = 20.0
#: Zeros of J1 tabulated for the pole search: the 2000th is ~6284, i.e. kappa r_out^2 up to ~4e7.
N_J1_ZEROS = 2000

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)
_GL_WEIGHTS = _GL_WEIGHTS / 2.0  # average over [-1, 1]


@functools.lru_cache(maxsize=1)
def j1_zeros() -> np.ndarray:
    """The first :data:`N_J1_ZEROS` positive zeros of ``J1`` (computed once)."""
    return special.jn_zeros(1, N_J1_ZEROS)


def nearest_pole(mean: float):
    """``(X_p, residue-factor)`` of the pole of ``H`` nearest to ``mean``: ``X_p = j^2``, ``J1(j) = 0``.

    Near ``X_p``, ``J1(sqrt X) ~ J0(j) (X - X_p)/(2 j)``, so ``H(X) ~ c(u)/(X - X_p)`` with
    ``c(u) = 2 J1(j u)/(j J0(j))``.  Returns ``None`` when ``mean <= 0`` (poles lie on the positive axis)
    or beyond the tabulated zeros.
    """
    if mean <= 0:
        return None
    zeros = j1_zeros()
    k = int(np.searchsorted(zeros, math.sqrt(mean)))
    near = [zeros[i] for i in (k - 1, k) if 0 <= i < zeros.size]
    if not near:
        return None
    j = min(near, key=lambda z: abs(z * z - mean))
    return j * j, j


def confluent_divided_difference(u, mean, delta, pair):
    """``beta = H[X1, X2]`` for nearly equal eigenvalues ``mean -+ delta/2``.

    ``H[X1, X2] = int_0^1 H'(X2 + t delta) dt`` by 8-point Gauss-Legendre.  A pole of ``H`` (a resonance
    ``J1(sqrt X) = 0``) closer than :data:`POLE_SUBTRACT_RATIO` half-lengths of the segment spoils the
    quadrature, so its principal part ``c/(X - X_p)`` is subtracted and its divided difference added back
    in closed form, ``-c/((X1 - X_p)(X2 - X_p))`` with ``(X1 - X_p)(X2 - X_p) = (mean - X_p)^2 - delta^2/4``.
    """
    pole = nearest_pole(mean)
    half = abs(delta) / 2.0
    subtract = pole is not None and abs(pole[0] - mean) < POLE_SUBTRACT_RATIO * max(half, 1e-300)
    if subtract:
        X_p, j = pole
        c = 2.0 * special.j1(j * u) / (j * special.j0(j))

    def regular_derivative(x):
        d = h_and_dh(u, x)[1]
        return d + c / (x - X_p) ** 2 if subtract else d

    if pair:  # nodes come in conjugate pairs: 2 Re over the half with t > 0
        beta = sum(2.0 * w * regular_derivative(complex(mean + t * delta / 2.0)).real
                   for t, w in zip(_GL_NODES, _GL_WEIGHTS) if t > 0)
    else:
        beta = sum(w * regular_derivative(complex(mean + t * delta / 2.0)) for t, w in zip(_GL_NODES, _GL_WEIGHTS))
    if subtract:
        beta = beta - c / ((mean - X_p) ** 2 - (delta / 2.0) ** 2)
    return beta
