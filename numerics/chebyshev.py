r"""Chebyshev spectral solver of the axisymmetric growth problem: any source, clamped or sliding wall.

The problem, in ``t = (r/r_out)^2`` with ``v = (d_r, d_theta) = r w(t)``: ``L1[r w] = (4 r/r_out^2)(t w'' + 2 w')``,
so ``D L1 v + Gamma v = lam phi'(r) e_r`` becomes, with ``K = kappa r_out^2 D^{-1} Rot(theta)``,

.. math::

    4\,(t\,w'' + 2\,w') + K w = \frac{(1+\nu)}{2}\,r_\mathrm{out}^2\,\frac{\phi'(r)}{r}\,e_r ,

regular at ``t = 0`` (the origin) by construction: ``w`` is a smooth function of ``t`` (``v`` is odd in ``r``).
Collocation at the ``N + 1`` Chebyshev-Gauss-Lobatto points of ``t`` in ``[0, 1]``; the equations at ``t = 1``
are replaced by the wall's boundary conditions:

``"clamped"``
    ``w(1) = 0``.
``"sliding"``
    ``w_r(1) = 0`` and the shear-traction condition ``w_theta'(1) = 0`` (``d_theta' - d_theta/r =
    2 t w_theta'/r_out``), or, for ``kappa r_out^2 <`` :data:`TORQUE_BELOW`, the torque balance
    ``int_0^1 t (sin(theta) w_r + cos(theta) w_theta) dt = 0`` that it implies (integrate the theta equation
    against ``t``: ``4 w_theta'(1) = -K-terms``).  Equivalent for ``kappa > 0``; the torque row stays well
    conditioned as ``kappa -> 0``, and at ``kappa = 0`` it selects the limit ``kappa -> 0+`` (the rigid rotation
    ``B0 r``).  The traction condition then holds to the truncation error.

Limit: the solution oscillates like ``J1(omega r_out u)``; beyond ``Re(omega) r_out =`` :data:`MAX_OMEGA_R_OUT`
(``kappa r_out^2 ~ 1.2e6`` at ``theta = 0``, ``3e6`` at ``theta = 1.2``) :data:`N_MAX` points do not resolve it
and :class:`SpectralResolutionError` is raised (for complex frequencies conservatively).

Error estimate: ``N`` doubles from 16 until the last three Chebyshev coefficients of ``w`` fall below the
tolerance (relative to the largest); the estimate returned is twice that tail plus a rounding floor
``N^2 eps condition`` (both relative to ``max |w|``; ``condition`` of the boundary problem, from the closed
form).  Validated against the mpmath oracle (:mod:`oddgrowth.numerics.reference_walls`) in
``tests/test_chebyshev.py``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..theory.growth import sphere_c

__all__ = ["MAX_OMEGA_R_OUT", "N_MAX", "N_MIN", "TRUNCATION_SHARE", "SpectralResolutionError", "SpectralSolution",
           "solve_spectral"]

#: smallest and largest number of Chebyshev intervals; the solution at ``kappa r_out^2 = X`` oscillates like
#: ``J1(omega r_out u)``, ``omega r_out ~ sqrt(X)``, i.e. about ``omega r_out/pi`` times on ``[0, 1]``
N_MIN = 16
N_MAX = 1024
#: Largest real part of ``omega r_out`` (over both eigen-frequencies) that :data:`N_MAX` points resolve.  Measured
#: on the leading source against the closed form (``benchmarks``-free check in ``tests/test_chebyshev.py``):
#: normwise errors <= 9e-9 up to ``omega r_out ~ 1000`` (``kappa r_out^2 = 1e6``), 2e-8 at 1650, and 1.2 (no digit
#: right, while the tail estimate said 6e-4) at 3000.  Applied to complex frequencies too, conservatively: with a
#: large imaginary part the mode is a boundary layer that the Lobatto points resolve (errors 1e-9 at
#: ``kappa r_out^2 = 1e7``, ``theta = 1.2``, ``Re(omega) r_out = 2000``), but that is not validated against an oracle.
MAX_OMEGA_R_OUT = 1100.0


#: Share of the tolerance spent on dropping trailing coefficients after convergence (added to the estimate): the
#: evaluation on a large grid costs one Clenshaw step per kept coefficient.
TRUNCATION_SHARE = 0.5


class SpectralResolutionError(ArithmeticError):
    """The Chebyshev solver cannot resolve the solution (its oscillation is beyond :data:`MAX_OMEGA_R_OUT`)."""
#: sliding wall: the torque row for ``kappa r_out^2`` below this (the traction row's conditioning grows like
#: ``1/(kappa r_out^2)``), the traction row above (the torque integral of an oscillating field cancels)
TORQUE_BELOW = 10.0
EPS = np.finfo(float).eps


@functools.lru_cache(maxsize=16)
def _grid(n: int):
    """Lobatto points ``t_j = (1 + cos(pi j/n))/2`` (``t_0 = 1``), ``d/dt``, ``t d2/dt2 + 2 d/dt`` and the weights
    of ``int_0^1 f dt`` (Clenshaw-Curtis)."""
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    dx = x[:, None] - x[None, :]
    Dx = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    Dx -= np.diag(Dx.sum(axis=1))
    Dt = 2.0 * Dx
    t = (1.0 + x) / 2.0
    L = 4.0 * (t[:, None] * (Dt @ Dt) + 2.0 * Dt)
    # Clenshaw-Curtis weights on [-1, 1], halved for [0, 1]
    theta = np.pi * j / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n * n - 1)
        for k in range(1, n // 2):
            v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k * k - 1)
        v -= np.cos(n * theta[1:-1]) / (n * n - 1)
    else:
        w[0] = w[n] = 1.0 / (n * n)
        for k in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k * k - 1)
    w[1:-1] = 2.0 * v / n
    for arr in (t, L, w):
        arr.setflags(write=False)
    return t, L, w / 2.0


@functools.lru_cache(maxsize=16)
def _derivative_row(n: int) -> np.ndarray:
    """``d/dt`` at ``t = 1`` on the Lobatto values (first row of the differentiation matrix)."""
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    row = np.empty(n + 1)
    row[1:] = c[0] / c[1:] / (1.0 - x[1:])
    row[0] = (2.0 * n * n + 1.0) / 6.0
    return 2.0 * row


def _coefficients(values: np.ndarray) -> np.ndarray:
    """Chebyshev coefficients (in ``x = 2t - 1``) of the interpolant through the Lobatto values (columns)."""
    n = values.shape[0] - 1
    ext = np.concatenate([values, values[-2:0:-1]], axis=0)
    a = np.fft.rfft(ext, axis=0).real / n
    a[0] /= 2.0
    a[n] /= 2.0
    return a[: n + 1]


def _source_rhs(t: np.ndarray, nu: float, R: float, r_out: float, source: str) -> np.ndarray:
    """``(1 + nu)/2 r_out^2 phi'(r)/r`` at ``t = (r/r_out)^2`` (dimensionless)."""
    eps2 = (r_out / R) ** 2
    if source == "leading":
        return np.full_like(t, -(1.0 + nu) * eps2 / 2.0)
    c2 = sphere_c(R, r_out) ** 2
    exact = -8.0 * (1.0 + nu) * c2 * eps2 / (c2 + eps2 * t) ** 3
    if source == "exact":
        return exact
    if source == "remainder":  # exact - leading, O((r_out/R)^4)
        return exact + (1.0 + nu) * eps2 / 2.0
    raise ValueError(f"source={source!r} is not one of 'leading', 'exact', 'remainder'")


@dataclass(frozen=True)
class SpectralSolution:
    """Chebyshev coefficients of ``w = v/r`` in ``x = 2 (r/r_out)^2 - 1``, and how well they are resolved.

    Attributes
    ----------
    coeffs : ndarray, shape (M + 1, 2)
        Columns ``w_r``, ``w_theta``: ``(d_r, d_theta) = r w`` (see :meth:`evaluate`); ``M <= N``: the trailing
        coefficients whose sum stays within :data:`TRUNCATION_SHARE` of the tolerance are dropped.
    n : int
        Number of Chebyshev intervals used.
    error_estimate : float
        Estimated normwise relative error (truncation tail + rounding floor).
    converged : bool
        Whether the tail met the requested tolerance before :data:`N_MAX`.
    """

    coeffs: np.ndarray
    n: int
    error_estimate: float
    converged: bool
    r_out: float
    wall: str = "clamped"

    def evaluate(self, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(d_r, d_theta)`` at radii ``r`` (Clenshaw summation, in place: three passes per kept coefficient)."""
        r = np.asarray(r, dtype=float)
        flat = r.reshape(-1)
        u = flat / self.r_out
        x = np.multiply(u, u)
        x *= 2.0
        x -= 1.0
        at_wall = np.flatnonzero(u == 1.0)  # the boundary conditions hold exactly, not to rounding of the summation
        d_r, d_t = _clenshaw(x, self.coeffs[:, 0]), _clenshaw(x, self.coeffs[:, 1])
        d_r *= flat
        d_t *= flat
        d_r[at_wall] = 0.0
        if self.wall == "clamped":
            d_t[at_wall] = 0.0
        return d_r.reshape(r.shape), d_t.reshape(r.shape)


def _clenshaw(x: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``sum_k c_k T_k(x)`` by Clenshaw's recurrence ``b_k = c_k + 2 x b_{k+1} - b_{k+2}``, in place (a fresh
    result; the same recurrence as :func:`numpy.polynomial.chebyshev.chebval`, without its temporaries)."""
    if c.size == 1:
        return np.full_like(x, c[0])
    x2 = np.multiply(x, 2.0)
    b1 = np.full_like(x, c[-1])  # b_{k+1}
    b2 = np.zeros_like(x)  # b_{k+2}
    scratch = np.empty_like(x)
    for ck in c[-2:0:-1]:
        np.multiply(x2, b1, out=scratch)
        scratch -= b2
        scratch += ck
        b1, b2, scratch = scratch, b1, b2
    np.multiply(x, b1, out=scratch)  # c_0 + x b_1 - b_2
    scratch -= b2
    scratch += c[0]
    return scratch


def solve_spectral(kappa: float, theta: float, nu: float, R: float, r_out: float, *, wall: str = "clamped",
                   source: str = "exact", tol: float = 1e-13, condition: float = 1.0) -> SpectralSolution:
    """Spectral solution of the growth problem (parameters as in :func:`oddgrowth.displacement`, already valid).

    ``tol`` is the target of the truncation estimate (normwise relative); the result reports what was reached.
    ``condition``: the boundary problem's condition number (from the closed form of the same wall), which
    multiplies the rounding floor ``N^2 eps``.

    Examples
    --------
    >>> sol = solve_spectral(0.026, 0.5236, 0.35, 450.0, 75.0, wall="sliding", source="exact")
    >>> bool(sol.converged), bool(sol.error_estimate < 1e-12)
    (True, True)
    """
    c, s = math.cos(theta), math.sin(theta)
    X = kappa * r_out * r_out
    K = X * np.array([[(1.0 - nu) * c / 2.0, -(1.0 - nu) * s / 2.0], [s, c]])
    oscillation = max(abs(complex(np.sqrt(complex(mu))).real) for mu in np.linalg.eigvals(K))
    if oscillation > MAX_OMEGA_R_OUT:
        raise SpectralResolutionError(
            f"the spectral solver does not resolve kappa r_out^2={X:.6g} at theta={theta!r}: the solution oscillates "
            f"with Re(omega) r_out = {oscillation:.4g} > {MAX_OMEGA_R_OUT:g} ({N_MAX} Chebyshev points); "
            "the exact growth source is not available there; use the leading source (closed form, any kappa)")
    n = N_MIN
    while True:
        t, L, weights = _grid(n)
        m = n + 1
        M = np.zeros((2 * m, 2 * m))
        M[:m, :m] = L + K[0, 0] * np.eye(m)
        M[:m, m:] = K[0, 1] * np.eye(m)
        M[m:, :m] = K[1, 0] * np.eye(m)
        M[m:, m:] = L + K[1, 1] * np.eye(m)
        rhs = np.zeros(2 * m)
        rhs[:m] = _source_rhs(t, nu, R, r_out, source)
        # boundary rows (t_0 = 1): d_r(r_out) = 0 ...
        M[0, :] = 0.0
        M[0, 0] = 1.0
        rhs[0] = 0.0
        M[m, :] = 0.0
        if wall == "clamped":  # ... and d_theta(r_out) = 0
            M[m, m] = 1.0
        elif X < TORQUE_BELOW:  # ... and the torque balance that zero shear traction implies
            M[m, :m] = s * t * weights
            M[m, m:] = c * t * weights
        else:  # ... and zero shear traction, w_theta'(1) = 0
            M[m, m:] = _derivative_row(n)
        rhs[m] = 0.0
        values = np.linalg.solve(M, rhs).reshape(2, m).T
        coeffs = _coefficients(values)
        scale = max(np.max(np.abs(coeffs)), np.finfo(float).tiny)
        tail = float(np.max(np.abs(coeffs[-3:]))) / scale
        if tail <= tol or n >= N_MAX:
            coeffs, dropped = _truncate(coeffs, TRUNCATION_SHARE * tol * scale)
            estimate = 2.0 * tail + dropped / scale + n * n * EPS * condition
            return SpectralSolution(coeffs, n, estimate, tail <= tol, r_out, wall)
        n *= 2


def _truncate(coeffs: np.ndarray, budget: float) -> tuple[np.ndarray, float]:
    """Drop the trailing coefficients whose absolute sum (both columns' larger) stays within ``budget``.

    ``|T_k| <= 1`` on the interval, so the evaluation changes by at most the dropped sum: the cost of
    :meth:`SpectralSolution.evaluate` then follows the tolerance (a loose one needs a few terms, not ``N + 1``).
    Returns the kept coefficients and the dropped sum.
    """
    size = np.max(np.abs(coeffs), axis=1)
    tails = np.cumsum(size[::-1])[::-1]  # tails[k] = sum_{j >= k} size[j]
    within = np.flatnonzero(tails <= budget)
    keep = max(int(within[0]) if within.size else coeffs.shape[0], 1)
    dropped = float(tails[keep]) if keep < coeffs.shape[0] else 0.0
    return coeffs[:keep], dropped
