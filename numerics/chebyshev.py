r"""Chebyshev spectral solver of the axisymmetric growth problem: any source, clamped or sliding wall.

The problem, in ``t = (r/r_out)^2`` with ``v = (d_r, d_theta) = r w(t)``: ``L1[r w] = (4 r/r_out^2)(t w'' + 2 w')``,
so ``D L1 v + Gamma v = lam phi'(r) e_r`` becomes, with ``K = kappa r_out^2 D^{-1} Rot(theta)``,

.. math::

    4\,(t\,w'' + 2\,w') + K w = \frac{(1+\nu)}{2}\,r_\mathrm{out}^2\,\frac{\phi'(r)}{r}\,e_r ,

regular at ``t = 0`` (the origin) by construction: ``w`` is a smooth function of ``t`` (``v`` is odd in ``r``).
The source is a function, the growth field's ``dphi_dr`` (:func:`solve_source`; :func:`sphere_source` gives the
paper's sphere, its closed-form leading part and the remainder): no field's formula is written here.

Discretisation: the ultraspherical (Olver-Townsend) spectral method.  ``w`` is a Chebyshev series of degree ``N`` in
``x = 2t - 1``; the operator ``4 (t d^2/dt^2 + 2 d/dt)`` and ``K`` act on the coefficients as banded matrices into the
``C^(2)`` (ultraspherical) basis, the source enters as the coefficients of its degree-``N`` interpolant at the
Chebyshev-Lobatto points of ``t``, and the last equation of each component is replaced by the wall's condition:

``"clamped"``
    ``w(1) = 0``.
``"sliding"``
    ``w_r(1) = 0`` and the shear-traction condition ``w_theta'(1) = 0`` (``d_theta' - d_theta/r =
    2 t w_theta'/r_out``), or, for ``kappa r_out^2 <`` :data:`TORQUE_BELOW`, the torque balance
    ``int_0^1 t (sin(theta) w_r + cos(theta) w_theta) dt = 0`` that it implies (integrate the theta equation
    against ``t``: ``4 w_theta'(1) = -K-terms``).  Equivalent for ``kappa > 0``; the torque row stays well
    conditioned as ``kappa -> 0``, and at ``kappa = 0`` it selects the limit ``kappa -> 0+`` (the rigid rotation
    ``B0 r``).  The traction condition then holds to the truncation error.

Unlike collocation (used before issue 28: differentiation matrices with entries ``~N^4``, whose rounding grew like
``N^4 eps``, 5e-7 at ``N = 1024`` for the sliding wall), the banded operators keep the rounding error at
``~N eps condition`` or below (measured: no growth from ``N = 64`` to 1024; ``tests/test_chebyshev.py``), which the
narrow fields need (a Gaussian bump of width ``r_out/100`` takes ``N = 512-1024``).

Limit: the solution oscillates like ``J1(omega r_out u)``; beyond ``Re(omega) r_out =`` :data:`MAX_OMEGA_R_OUT`
(``kappa r_out^2 ~ 1.2e6`` at ``theta = 0``, ``3e6`` at ``theta = 1.2``) :data:`N_MAX` points are not trusted to
resolve it and :class:`SpectralResolutionError` is raised (for complex frequencies conservatively).

Error estimate: ``N`` doubles from 16 (or from where the source is resolved, :func:`source_resolution`) until the
last three Chebyshev coefficients of ``w`` fall below the tolerance (relative to the largest); the estimate returned
is twice that tail plus the dropped coefficients plus a rounding floor :data:`ROUNDING_FACTOR` ``N eps condition``
(all relative to ``max |w|``; ``condition`` of the boundary problem, from the closed form;
:meth:`SpectralSolution.relative_error_bound` turns it into a bound relative to ``max |d|``).  Validated against the
mpmath oracles (:mod:`oddgrowth.numerics.reference_walls`) in ``tests/test_chebyshev.py``,
``tests/test_exact_source.py`` and ``tests/test_smooth_field.py``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..theory.growth import Sphere

__all__ = ["MAX_OMEGA_R_OUT", "N_MAX", "N_MIN", "ORIGIN_RADIUS", "TRUNCATION_SHARE", "SourceFunction",
           "SpectralResolutionError", "SpectralSolution", "solve_source", "solve_spectral", "source_resolution",
           "sphere_source"]

#: ``phi'(r)`` of a growth field at an array of radii (1/length): what the solver needs of a field
SourceFunction = Callable[[np.ndarray], np.ndarray]

#: smallest and largest number of Chebyshev intervals; the solution at ``kappa r_out^2 = X`` oscillates like
#: ``J1(omega r_out u)``, ``omega r_out ~ sqrt(X)``, i.e. about ``omega r_out/pi`` times on ``[0, 1]``
N_MIN = 16
N_MAX = 1024
#: Largest real part of ``omega r_out`` (over both eigen-frequencies) that :data:`N_MAX` points are trusted to
#: resolve.  Set with the collocation method of earlier versions (normwise errors <= 9e-9 up to ``omega r_out ~
#: 1000``, ``kappa r_out^2 = 1e6``; 1.2 at 3000), on the leading source against the closed form; the ultraspherical
#: method does better there (2.8e-11 at 1000, 2e-11 at 1650 and 3000 with ``N = 512-1024``, the same check), but a
#: field whose oscillating part is a larger share of the response than the leading source's is not validated
#: beyond 1000, so the limit stays.  Applied to complex frequencies too, conservatively (a boundary layer at the wall:
#: errors 3e-11 at ``kappa r_out^2 = 1e7``, ``theta = 1.2``).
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
#: Largest ``N`` solved with dense matrices; beyond it the banded operators (plus the two dense wall rows) are solved
#: by a sparse LU.  Measured (one thread): dense 0.2 / 0.9 / 5.6 / 380 ms at ``N = 64 / 128 / 256 / 1024``, sparse
#: 3.6 / 4.6 / 7.4 / 78 ms (the wall rows fill the factors in: an almost-banded QR would be O(N), not needed yet)
DENSE_UP_TO = 256
#: Rounding floor of the solution, in units of ``N x eps x condition`` (relative to ``max |w|``).  Measured errors
#: against the 30-digit tables: at most 120 ``condition x eps`` over tests/data/field_reference.json (``N = 16-64``),
#: 320 for a bump of width ``r_out/50`` (``N = 256``), and ``~130 condition x eps`` at ``kappa r_out^2 = 1e4``
#: independent of ``N`` from 256 to 1024; ``16 N`` (>= 256 at ``N = 16``) covers them.
ROUNDING_FACTOR = 16.0
#: ``r/r_out`` at which ``phi'(r)/r`` stands in for its limit ``phi''(0)`` at the origin (the Lobatto point
#: ``t = 0``): ``phi'(r)/r`` is smooth in ``t = (r/r_out)^2``, so the substitute differs from the limit by
#: ``O(ORIGIN_RADIUS^2)`` times its ``t``-derivative, i.e. ``5e-32 x`` the scale of the source's variation
#: (``r_out^2/(2 w^2)`` for a Gaussian bump): far below rounding for every field the solver resolves.
ORIGIN_RADIUS = float(EPS)


def _lobatto(n: int) -> np.ndarray:
    """The ``n + 1`` Chebyshev-Lobatto points of ``t`` in ``[0, 1]``: ``t_j = (1 + cos(pi j/n))/2`` (``t_0 = 1``)."""
    return (1.0 + np.cos(np.pi * np.arange(n + 1) / n)) / 2.0


@functools.lru_cache(maxsize=16)
def _operators(n: int):
    """``(L, S)`` on degree-``n`` Chebyshev coefficients, both into the ``C^(2)`` basis (rows ``0 .. n``): dense
    arrays up to :data:`DENSE_UP_TO`, sparse (CSR) beyond.

    ``L = 4 (t d^2/dt^2 + 2 d/dt)`` and the conversion ``S: T -> C^(2)``, from the banded relations
    (``x = 2t - 1``): ``d^2 T_k/dx^2 = 2k C2_{k-2}``, ``d T_k/dx = k C1_{k-1}``, ``C1_j = (C2_j - C2_{j-2})/(j + 1)``,
    ``T_0 = C1_0``, ``T_1 = C1_1/2``, ``T_k = (C1_k - C1_{k-2})/2``,
    ``x C2_j = ((j+1) C2_{j+1} + (j+3) C2_{j-1})/(2(j+2))``, which give
    ``L T_k = 16 k C2_{k-2} + 8 (k+1) C2_{k-1} + 8 (k-1) C2_{k-3}``.
    """
    from scipy import sparse

    k = np.arange(n + 1, dtype=float)
    # L T_k = 16 k C2_{k-2} + 8 (k + 1) C2_{k-1} + 8 (k - 1) C2_{k-3}: diagonals +2, +1, +3
    L = sparse.diags([8.0 * (k[1:] + 1.0), 16.0 * k[2:], 8.0 * (k[3:] - 1.0)], [1, 2, 3], shape=(n + 1, n + 1))
    # S0: T -> C1 (diagonal 1/2, 1 at k = 0; -1/2 at +2), S1: C1 -> C2 (1/(j+1) at 0, -1/(j+1) at +2)
    s0_main = np.full(n + 1, 0.5)
    s0_main[0] = 1.0
    S0 = sparse.diags([s0_main, np.full(n - 1, -0.5)], [0, 2], shape=(n + 1, n + 1))
    S1 = sparse.diags([1.0 / (k + 1.0), -1.0 / (k[2:] + 1.0)], [0, 2], shape=(n + 1, n + 1))
    L, S = L.tocsr(), (S1 @ S0).tocsr()
    if n > DENSE_UP_TO:
        return L, S
    dense = L.toarray(), S.toarray()
    for arr in dense:
        arr.setflags(write=False)
    return dense


def _solve_system(n: int, K: np.ndarray, f: np.ndarray, wall_rows: tuple) -> np.ndarray:
    """Coefficients ``(n + 1, 2)`` of ``(L + K S) a = S f``, the last equation of each component replaced by its
    wall row (``wall_rows = ((row on a_r, row on a_theta) for d_r, (...) for d_theta)``, ``None`` for a zero part)."""
    L, S = _operators(n)
    m = n + 1
    rhs = np.zeros(2 * m)
    rhs[:n] = (S @ f)[:n]
    if n <= DENSE_UP_TO:
        A = np.empty((2 * m, 2 * m))
        A[:m, :m] = L + K[0, 0] * S
        A[:m, m:] = K[0, 1] * S
        A[m:, :m] = K[1, 0] * S
        A[m:, m:] = L + K[1, 1] * S
        for row, (on_r, on_t) in zip((n, 2 * m - 1), wall_rows):
            A[row, :m] = 0.0 if on_r is None else on_r
            A[row, m:] = 0.0 if on_t is None else on_t
        return np.linalg.solve(A, rhs).reshape(2, m).T
    from scipy import sparse
    from scipy.sparse.linalg import splu

    keep = np.ones(m)
    keep[n] = 0.0  # the last equation of each block gives way to the wall row
    P = sparse.diags(keep)
    blocks_ = sparse.bmat([[P @ (L + K[0, 0] * S), P @ (K[0, 1] * S)], [P @ (K[1, 0] * S), P @ (L + K[1, 1] * S)]])
    rows, cols, vals = [], [], []
    for row, parts in zip((n, 2 * m - 1), wall_rows):
        for offset, part in zip((0, m), parts):
            if part is not None:
                rows.append(np.full(m, row))
                cols.append(offset + np.arange(m))
                vals.append(part)
    walls = sparse.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                              shape=(2 * m, 2 * m))
    # the two components interleaved (a_r0, a_t0, a_r1, ...): a band of width ~10 but for the two wall rows, which
    # halves the LU's work against the block order
    order = np.empty(2 * m, dtype=int)
    order[0::2], order[1::2] = np.arange(m), m + np.arange(m)
    system = (blocks_ + walls).tocsr()[order][:, order].tocsc()
    solution = np.empty(2 * m)
    solution[order] = splu(system).solve(rhs[order])
    return solution.reshape(2, m).T


@functools.lru_cache(maxsize=16)
def _boundary_rows(n: int):
    """``(value, slope, torque)`` rows on the coefficients: ``w(1) = sum a_k``, ``dw/dt(1) = 2 sum k^2 a_k``,
    ``int_0^1 t w dt = (1/4) int_{-1}^1 (1 + x) w dx`` (``int T_k = 2/(1 - k^2)`` for even ``k``, 0 for odd;
    ``x T_k = (T_{k+1} + T_{|k-1|})/2``)."""
    k = np.arange(n + 2)
    integral = np.where(k % 2 == 0, 2.0 / (1.0 - np.where(k % 2 == 0, k, 0) ** 2.0), 0.0)
    kk = np.arange(n + 1)
    x_integral = 0.5 * (integral[kk + 1] + integral[np.abs(kk - 1)])
    x_integral[0] = 0.0
    rows = (np.ones(n + 1), 2.0 * kk.astype(float) ** 2, 0.25 * (integral[: n + 1] + x_integral))
    for row in rows:
        row.setflags(write=False)
    return rows


def _coefficients(values: np.ndarray) -> np.ndarray:
    """Chebyshev coefficients (in ``x = 2t - 1``) of the interpolant through the Lobatto values (columns)."""
    n = values.shape[0] - 1
    ext = np.concatenate([values, values[-2:0:-1]], axis=0)
    a = np.fft.rfft(ext, axis=0).real / n
    a[0] /= 2.0
    a[n] /= 2.0
    return a[: n + 1]


def _source_rhs(t: np.ndarray, nu: float, r_out: float, dphi_dr: SourceFunction) -> np.ndarray:
    """``(1 + nu)/2 r_out^2 phi'(r)/r`` at ``t = (r/r_out)^2`` (dimensionless), from the field's ``phi'`` alone.

    At the origin ``phi'(r)/r`` is its limit ``phi''(0)``; it is taken at ``r = ORIGIN_RADIUS r_out`` instead
    (see :data:`ORIGIN_RADIUS`).
    """
    u = np.sqrt(t)
    u[u == 0.0] = ORIGIN_RADIUS
    values = np.asarray(dphi_dr(r_out * u), dtype=float)
    return (0.5 * (1.0 + nu) * r_out) * (values / u)


def sphere_source(R: float, r_out: float, source: str) -> SourceFunction:
    """``phi'(r)`` of the paper's sphere (:class:`~oddgrowth.theory.growth.Sphere`; no formula is written here).

    ``source="exact"``: the field's ``dphi_dr``; ``"leading"``: its closed-form part ``s r``
    (``s = field.leading_source()``); ``"remainder"``: the difference, ``O((r_out/R)^2)`` of the whole.
    """
    if source not in ("leading", "exact", "remainder"):
        raise ValueError(f"source={source!r} is not one of 'leading', 'exact', 'remainder'")
    field = Sphere(R, r_out=r_out)
    slope = field.leading_source()
    if source == "leading":
        return lambda r: slope * r
    if source == "exact":
        return field.dphi_dr
    return lambda r: field.dphi_dr(r) - slope * r


def source_resolution(nu: float, r_out: float, dphi_dr: SourceFunction, tol: float) -> tuple[float, int]:
    """``(tail, n)``: the relative size of the last three of the :data:`N_MAX` ``+ 1`` Chebyshev coefficients (in ``t``)
    of the source term, and the smallest ``n = N_MIN 2^k`` whose interpolant's last three meet ``tol`` (:data:`N_MAX`
    if none does).

    The solution cannot be resolved better than its source: a narrow Gaussian bump, ``exp(-t r_out^2/(2 w^2))``, needs
    about ``5 r_out/w`` points for 1e-13; the solver starts its doubling there instead of at :data:`N_MIN`.
    """
    t = _lobatto(N_MAX)
    coeffs = np.abs(_coefficients(_source_rhs(t, nu, r_out, dphi_dr)[:, None])[:, 0])
    scale = float(np.max(coeffs))
    if not (math.isfinite(scale) and scale > 0):
        return (0.0, N_MIN) if scale == 0 else (math.inf, N_MAX)
    n = N_MIN
    while n < N_MAX and float(np.max(coeffs[n - 2 : n + 1])) > tol * scale:  # (the coefficients of degree n-2 .. n)
        n *= 2
    return float(np.max(coeffs[-3:])) / scale, n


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
    r_out, wall
        The disk radius and the wall (which boundary conditions :meth:`evaluate` imposes exactly at ``r_out``).
    d_size : float
        ``max |d|`` over the Lobatto points relative to ``r_out`` times the largest coefficient (see
        :meth:`relative_error_bound`).
    rounding_floor : float
        The rounding part ``N^2 eps condition`` of :attr:`error_estimate`.
    """

    coeffs: np.ndarray
    n: int
    error_estimate: float
    converged: bool
    r_out: float
    wall: str = "clamped"
    d_size: float = math.nan
    rounding_floor: float = 0.0

    def relative_error_bound(self, safety: float) -> float:
        """``safety`` times the truncation part of :attr:`error_estimate` plus its rounding floor, made relative to
        ``max |d|`` on the disk (the measure of :attr:`~oddgrowth.numerics.result.Solution.error_bound`).

        The estimate is relative to ``max |w|`` (the largest coefficient), and ``|d| = r |w| <= r_out |w|``, so it
        is divided by ``max|d| / (r_out max|w|)`` (:attr:`d_size`, at most 1; small when ``w`` peaks near the
        origin, as for a narrow bump).  A source that is zero at every point (uniform growth: ``phi' = 0``) gives
        the exact solution ``d = 0``, every coefficient zero: its bound is 0.
        """
        if not np.any(self.coeffs):
            return 0.0
        truncation = self.error_estimate - self.rounding_floor
        return (safety * truncation + self.rounding_floor) / self.d_size if self.d_size > 0 else math.inf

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
    """Spectral solution of the paper's sphere (parameters as in :func:`oddgrowth.displacement`, already valid).

    ``source``: ``"exact"``, ``"leading"`` or ``"remainder"`` (:func:`sphere_source`); the rest as in
    :func:`solve_source`.

    Examples
    --------
    >>> sol = solve_spectral(0.026, 0.5236, 0.35, 450.0, 75.0, wall="sliding", source="exact")
    >>> bool(sol.converged), bool(sol.error_estimate < 1e-12)
    (True, True)
    """
    return solve_source(kappa, theta, nu, r_out, sphere_source(R, r_out, source), wall=wall, tol=tol,
                        condition=condition,
                        advice="the exact growth source is not available there; use the leading source (closed "
                        "form, any kappa)")


def solve_source(kappa: float, theta: float, nu: float, r_out: float, dphi_dr: SourceFunction, *,
                 wall: str = "clamped", tol: float = 1e-13, condition: float = 1.0,
                 advice: str = "no evaluator resolves this scene", n_start: int = N_MIN) -> SpectralSolution:
    """Spectral solution of ``D L1 v + Gamma v = lam phi'(r) e_r`` for any smooth source (arguments valid).

    Parameters
    ----------
    kappa, theta, nu, r_out : float
        As in :func:`oddgrowth.displacement`.
    dphi_dr : callable
        ``phi'(r)`` (1/length) at a float array of radii in ``(0, r_out]``: the growth field's ``dphi_dr`` (or a
        part of it); ``phi`` must be smooth in ``r^2`` (``phi'(r)/r`` is taken at the Lobatto points of ``t``).
    wall : {"clamped", "sliding"}
    tol : float
        Target of the truncation estimate (normwise relative); the result reports what was reached.
    condition : float
        The boundary problem's condition number (from the closed form of the same wall: it does not depend on the
        source), which multiplies the rounding floor ``N^2 eps``.
    advice : str
        The end of the :class:`SpectralResolutionError` message beyond :data:`MAX_OMEGA_R_OUT`.
    n_start : int
        First ``N`` of the doubling (a power-of-two multiple of :data:`N_MIN`; :func:`source_resolution` gives the
        smallest that resolves the source).

    Examples
    --------
    >>> sol = solve_source(0.0, 0.0, 0.0, 1.0, lambda r: -r)  # phi' = -r: d_r = r (1 - r^2)/16 at nu = 0
    >>> round(float(sol.evaluate(np.array([0.5]))[0][0]), 12) == 0.5 * 0.75 / 16
    True
    """
    c, s = math.cos(theta), math.sin(theta)
    X = kappa * r_out * r_out
    K = X * np.array([[(1.0 - nu) * c / 2.0, -(1.0 - nu) * s / 2.0], [s, c]])
    oscillation = max(abs(complex(np.sqrt(complex(mu))).real) for mu in np.linalg.eigvals(K))
    if oscillation > MAX_OMEGA_R_OUT:
        raise SpectralResolutionError(
            f"the spectral solver does not resolve kappa r_out^2={X:.6g} at theta={theta!r}: the solution oscillates "
            f"with Re(omega) r_out = {oscillation:.4g} > {MAX_OMEGA_R_OUT:g} ({N_MAX} Chebyshev points); {advice}")
    n = min(max(n_start, N_MIN), N_MAX)
    while True:
        t = _lobatto(n)
        # the degree-n interpolant of the source, then the wall's two conditions
        f = _coefficients(_source_rhs(t.copy(), nu, r_out, dphi_dr)[:, None])[:, 0]
        value, slope, torque = _boundary_rows(n)
        if wall == "clamped":  # d_r(r_out) = 0 and d_theta(r_out) = 0
            second = (None, value)
        elif X < TORQUE_BELOW:  # d_r(r_out) = 0 and the torque balance that zero shear traction implies
            second = (s * torque, c * torque)
        else:  # d_r(r_out) = 0 and zero shear traction, w_theta'(1) = 0
            second = (None, slope)
        coeffs = _solve_system(n, K, f, ((value, None), second))
        scale = max(np.max(np.abs(coeffs)), np.finfo(float).tiny)
        tail = float(np.max(np.abs(coeffs[-3:]))) / scale
        if tail <= tol or n >= N_MAX:
            rounding = ROUNDING_FACTOR * n * EPS * condition
            d_size = _d_size(coeffs, t) / scale
            coeffs, dropped = _truncate(coeffs, TRUNCATION_SHARE * tol * scale)
            estimate = 2.0 * tail + dropped / scale + rounding
            return SpectralSolution(coeffs, n, estimate, tail <= tol, r_out, wall, d_size, rounding)
        n *= 2


def _d_size(coeffs: np.ndarray, t: np.ndarray) -> float:
    """``max |d| / r_out`` over the Lobatto points ``t`` (``d = r w``, ``r = r_out sqrt(t)``)."""
    x = 2.0 * t - 1.0
    u = np.sqrt(t)
    return max(float(np.max(np.abs(_clenshaw(x, coeffs[:, i]) * u))) for i in range(2))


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
