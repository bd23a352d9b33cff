"""The series branch: ``H(X) = (Psi - u)/X`` and the modal coefficients by power series inside ``|X| <= 1``.

``Psi = J1(Z u)/J1(Z) = u g(X u^2)/g(X)`` with ``g(w) = J1(sqrt w)/(sqrt(w)/2) = sum_k c_k w^k`` (coefficients
generated from the derivation); ``alpha``, ``beta`` from power sums and complete symmetric polynomials of the
eigenvalues by real recurrences: exact through ``kappa -> 0`` and the double root.
"""

from __future__ import annotations

import numpy as np

from . import _generated as gen
from .array_cache import cache_on_array

__all__ = ["N_SERIES", "dh_series", "eta", "geometric_columns", "h_series", "series_alpha_beta",
           "series_alpha_beta_derivatives"]

#: distinct radius grids whose Taylor coefficients are kept (a fit evaluates one grid hundreds of times)
ETA_CACHE_SIZE = 8

_C = np.array(gen.BESSEL_SERIES_COEFFS)  # g(w) = J1(sqrt w)/(sqrt(w)/2) = sum c_k w^k
#: terms of ``H``'s series (at ``|X| <= 1`` the m-th is ``< 14.68**-m``: 23 terms reach 1e-27)
N_SERIES = min(24, len(_C) - 1)


def _reciprocal_series(coeffs: np.ndarray, n: int) -> np.ndarray:
    """Taylor coefficients of ``1/g`` from those of ``g`` (``g(0) = 1``)."""
    b = np.zeros(n)
    b[0] = 1.0
    for j in range(1, n):
        b[j] = -np.dot(coeffs[1 : j + 1], b[j - 1 :: -1][:j])
    return b


_B = _reciprocal_series(_C, N_SERIES)  # 1/g(w) = sum b_j w^j
_RECIPROCAL_TOEPLITZ = np.array([[_B[m - k] if m >= k else 0.0 for m in range(N_SERIES)] for k in range(N_SERIES)])


def geometric_columns(u: np.ndarray) -> np.ndarray:
    """``c_k (u^{2k} - 1)/(u^2 - 1) = c_k sum_{j<k} u^{2j}`` for k = 1..N; shape ``u.shape + (N,)``.

    Written as a geometric sum so that nothing cancels as ``u -> 1``.
    """
    u2 = u * u
    out = np.empty((*u.shape, N_SERIES))
    geometric = np.zeros_like(u)
    power_u = np.ones_like(u)
    for k in range(1, N_SERIES + 1):
        geometric = geometric + power_u
        power_u = power_u * u2
        out[..., k - 1] = _C[k] * geometric
    return out


#: ``g`` and ``g'`` coefficients as Python floats, lowest order first (scalar Horner: no array overhead)
_C_SERIES = tuple(float(c) for c in _C[: N_SERIES + 1])
_DC_SERIES = tuple(float(c) * k for k, c in enumerate(_C_SERIES) if k > 0)
#: grids up to this size keep their geometric columns (a fit evaluates one ~50-bin grid hundreds of times)
COLUMNS_CACHE_MAX_SIZE = 4096


def _horner(coeffs: tuple, X):
    """``sum_k coeffs[k] X^k`` for a scalar ``X`` (real or complex)."""
    value = 0.0
    for c in reversed(coeffs):
        value = value * X + c
    return value


@cache_on_array(maxsize=ETA_CACHE_SIZE)
def _columns_flat(u: np.ndarray) -> np.ndarray:
    return geometric_columns(u)


def _columns(u: np.ndarray) -> np.ndarray:
    """:func:`geometric_columns`, cached for small grids (read-only then)."""
    u = np.asarray(u)
    if u.size > COLUMNS_CACHE_MAX_SIZE:
        return geometric_columns(u)
    return _columns_flat(u.ravel()).reshape((*u.shape, N_SERIES))


def h_series(u: np.ndarray, X: complex) -> np.ndarray:
    """``H(X) = u (u^2 - 1) [sum_k c_k X^{k-1} (u^{2k}-1)/(u^2-1)] / g(X)``, ``|X| <= SERIES_RADIUS``."""
    X = X.real if X.imag == 0.0 else X
    powers = X ** np.arange(N_SERIES)
    return u * (u * u - 1.0) * (_columns(u) @ powers) / _horner(_C_SERIES, X)


def dh_series(u: np.ndarray, X: complex) -> np.ndarray:
    """``H'(X)`` from the same series: ``u (u^2 - 1) (e' g - e g') / g^2``."""
    X = X.real if X.imag == 0.0 else X
    k = np.arange(N_SERIES)
    powers = X**k
    dpowers = np.concatenate([[0.0], k[1:] * X ** (k[1:] - 1)])
    g = _horner(_C_SERIES, X)
    dg = _horner(_DC_SERIES, X)
    cols = _columns(u)
    return u * (u * u - 1.0) * ((cols @ dpowers) * g - (cols @ powers) * dg) / (g * g)


def eta(u: np.ndarray) -> np.ndarray:
    """Taylor coefficients ``eta_m(u)`` of ``H(X) = sum_m eta_m X^m``; shape ``u.shape + (N,)`` (also for 0-d ``u``).

    Cached per radius grid of at most :data:`COLUMNS_CACHE_MAX_SIZE` radii
    (:func:`~oddgrowth.numerics.array_cache.cache_on_array`; the result is read-only then).  Larger grids are
    computed afresh: their ``N_SERIES`` coefficients per radius would keep ~200 bytes per radius alive in the
    cache after the call (1.9 GB for a grid of 1e7), and a large grid is not evaluated twice in a fit.

    ``H = u (u^2 - 1) e(X) / g(X)``: ``eta = u (u^2 - 1) (e * (1/g))``, a Toeplitz product.
    """
    u = np.asarray(u)
    compute = _eta_values if u.size > COLUMNS_CACHE_MAX_SIZE else _eta_flat
    return compute(u.ravel()).reshape((*u.shape, N_SERIES))


def _eta_values(u: np.ndarray) -> np.ndarray:
    return (u * (u * u - 1.0))[..., None] * (geometric_columns(u) @ _RECIPROCAL_TOEPLITZ)


_eta_flat = cache_on_array(maxsize=ETA_CACHE_SIZE)(_eta_values)


def series_alpha_beta(u: np.ndarray, trace_hat: float, det_hat: float):
    """``alpha``, ``beta`` from the series, via real recurrences in ``T = X1 + X2``, ``D = X1 X2``.

    ``alpha = sum eta_m p_m / 2`` with power sums ``p_m = T p_{m-1} - D p_{m-2}``;
    ``beta = sum eta_m S_{m-1}`` with ``S_j = T S_{j-1} - D S_{j-2}``.
    """
    n = N_SERIES
    power_sums = np.empty(n)
    symmetric = np.empty(n)  # symmetric[m] = S_{m-1}; S_{-1} = 0
    power_sums[0], power_sums[1] = 2.0, trace_hat
    symmetric[0], symmetric[1] = 0.0, 1.0
    for m in range(2, n):
        power_sums[m] = trace_hat * power_sums[m - 1] - det_hat * power_sums[m - 2]
        symmetric[m] = trace_hat * symmetric[m - 1] - det_hat * symmetric[m - 2]
    coeffs = eta(u)
    return coeffs @ (power_sums / 2.0), coeffs @ symmetric


def series_alpha_beta_derivatives(u: np.ndarray, trace_hat: float, det_hat: float):
    """``d(alpha, beta)/d(T, D)`` of :func:`series_alpha_beta`, by differentiating its recurrences."""
    n = N_SERIES
    p, s = np.zeros(n), np.zeros(n)
    p_T, p_D, s_T, s_D = (np.zeros(n) for _ in range(4))
    p[0], p[1], p_T[1] = 2.0, trace_hat, 1.0
    s[1] = 1.0
    for m in range(2, n):
        p[m] = trace_hat * p[m - 1] - det_hat * p[m - 2]
        s[m] = trace_hat * s[m - 1] - det_hat * s[m - 2]
        p_T[m] = p[m - 1] + trace_hat * p_T[m - 1] - det_hat * p_T[m - 2]
        p_D[m] = trace_hat * p_D[m - 1] - p[m - 2] - det_hat * p_D[m - 2]
        s_T[m] = s[m - 1] + trace_hat * s_T[m - 1] - det_hat * s_T[m - 2]
        s_D[m] = trace_hat * s_D[m - 1] - s[m - 2] - det_hat * s_D[m - 2]
    coeffs = eta(u)
    return coeffs @ (p_T / 2.0), coeffs @ (p_D / 2.0), coeffs @ s_T, coeffs @ s_D

