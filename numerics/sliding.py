r"""Closed form of the sliding (frictionless) wall for the leading growth source, every regime.

The problem
-----------
``D L1[v] + Gamma v = -(lam r/R^2) e_r`` with ``d_r(r_out) = 0`` and zero shear traction
``d_theta'(r_out) - d_theta(r_out)/r_out = 0`` (derived and checked in :mod:`oddgrowth.derivations.sliding`).

The formulation
---------------
The general regular solution is ``v = r gamma + r G_r(A) c`` with ``G_r(x) = g(x r^2)``,
``g(w) = J1(sqrt w)/(sqrt(w)/2)`` entire, ``A gamma = -(s/r_out) e_r``.  The wall's two conditions give a 2x2
system whose Cramer solution, rearranged so that no ``1/kappa`` and no clamped-wall pole
(``J1(omega r_out) = 0``, where the sliding problem is regular) appears, reads in ``X = x r_out^2``, ``u = r/r_out``:

.. math::

    d_r = s r_\mathrm{out}^2\,u\,\hat A_{\theta\theta}\,(\omega_P + \beta_P n_{rr})/\Delta, \qquad
    d_\theta = s r_\mathrm{out}^2\,u\,\hat A_{\theta r}\,(\beta_W + \hat A_{\theta\theta}\beta_P)/\Delta,

    \Delta = (\omega_W - m\beta_W)\hat A_{\theta\theta} + \beta_W \det\hat A ,

with the three entire functions ``G(X) = g(X)``, ``k(X) = 2 g'(X) = -2 J2(Z)/Z^2`` and
``E_u(X) = (g(X u^2) - g(X))/X`` (``Z = sqrt X``), and the symmetric combinations over the eigenvalues ``X1, X2``
of ``A r_out^2``: ``W = G adj(k)``, ``P = E_u adj(k)``, i.e. ``omega_W = (G1 k2 + G2 k1)/2``,
``beta_W = (G1 k2 - G2 k1)/(X1 - X2)`` and the same with ``E`` for ``P``.  ``Delta = 0`` is the sliding wall's
own resonance.  Branches as for the clamped wall:

``"series"``  ``max |X_i| <= 1``: Taylor coefficients of ``G, k, E_u`` with power sums and complete symmetric
    polynomials of the eigenvalues (exact through ``kappa -> 0`` and the double root).
``"bessel"``  separated eigenvalues: exponentially scaled ``j1/jv``, ``i1e/ive`` or ``jve`` (every product
    ``F(X1) F'(X2)`` carries the same scale ``exp(|Im Z1| + |Im Z2|)``, which cancels in the ratio); a mode
    inside the series disk ``|X_i| <= 1`` by its Taylor series (the Bessel form of ``E_u`` cancels like ``1/X``);
    real eigenvalues both outside it summed as ``a1 J1(z1 u) + a2 J1(z2 u) + a0 u`` (two ``j1`` calls per point).
``"confluent"``  near the double root: divided differences by 8-point Gauss-Legendre quadrature of the
    derivatives (the functions are entire: no pole to subtract).

``kappa -> 0``: ``d_theta -> B0 r`` with ``B0 = -(1 + nu) r_out^2 tan(theta)/(48 R^2)`` (the odd body force's net
torque, which a frictionless wall cannot take, is balanced by a rigid rotation).  At ``kappa = 0`` exactly the
rotation is undetermined; we return that limit (continuous in ``kappa`` along each ray ``theta = const``;
``B0 = 0`` for the elastic ``theta = 0``).

Conditioning: finite differences of the solution in relative input perturbations (``kappa``, ``theta``, ``nu``),
which see both the cancellation in ``Delta`` next to a resonance and the Bessel sensitivities.
"""

from __future__ import annotations

import math

import numpy as np

from . import _generated as gen
from . import _special as special
from .array_cache import cache_on_array
from .bessel_branch import two_j1_sum
from .regimes import CONFLUENT_RATIO, NEAR_DOUBLE_ROOT, SERIES_RADIUS, oriented_sqrt
from .series_branch import COLUMNS_CACHE_MAX_SIZE, N_SERIES, geometric_columns

__all__ = ["sliding_profile", "sliding_rotation_limit"]

_C = np.array(gen.BESSEL_SERIES_COEFFS)
_G_TAYLOR = _C[:N_SERIES]
_K_TAYLOR = 2.0 * np.arange(1, N_SERIES + 1) * _C[1 : N_SERIES + 1]
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)
_GL_WEIGHTS = _GL_WEIGHTS / 2.0
#: relative input step of the condition estimate (repeated smaller when the response is not linear)
CONDITION_STEP = 1e-8
_PROBE_POINTS = (0.25, 0.5, 0.75, 1.0)
_PROBE_U = np.array(_PROBE_POINTS)


def _e_taylor(u: np.ndarray) -> np.ndarray:
    """Taylor coefficients of ``E_u(X) = sum_k c_{k+1} (u^{2k+2} - 1) X^k``; shape ``u.shape + (N,)``.

    Cached for grids of at most :data:`~.series_branch.COLUMNS_CACHE_MAX_SIZE` radii (a fit's); larger grids are
    computed afresh, so that their ``N`` coefficients per radius do not stay in the cache after the call.
    """
    u = np.asarray(u)
    compute = _e_taylor_values if u.size > COLUMNS_CACHE_MAX_SIZE else _e_taylor_flat
    return compute(u.ravel()).reshape((*u.shape, N_SERIES))


def _e_taylor_values(u: np.ndarray) -> np.ndarray:
    return (u * u - 1.0)[..., None] * geometric_columns(u)


_e_taylor_flat = cache_on_array(maxsize=8)(_e_taylor_values)


def _symmetric_sums(trace_hat: float, det_hat: float) -> tuple[np.ndarray, np.ndarray]:
    """``p_m/2 = (X1^m + X2^m)/2`` and ``S_{m-1}`` (complete symmetric), m < N, by real recurrences."""
    n = N_SERIES
    p, s = np.empty(n), np.empty(n)
    p[0], p[1], s[0], s[1] = 2.0, trace_hat, 0.0, 1.0
    for m in range(2, n):
        p[m] = trace_hat * p[m - 1] - det_hat * p[m - 2]
        s[m] = trace_hat * s[m - 1] - det_hat * s[m - 2]
    return p / 2.0, s


def _scaled_values(u: np.ndarray, X: complex, sigma: float, derivative: bool = False):
    """``(G, k, E_u)`` at ``X`` (or their X-derivatives), times ``exp(-sigma)``; Bessel forms, for ``|X| > 1``.

    With ``f_n(Z) = J_n(Z)/Z^n`` (even in ``Z``, entire in ``X = Z^2``, ``f_n(0) = 1/(2^n n!)``):
    ``G = 2 f_1``, ``k = -2 f_2``, ``d f_n/dX = -f_{n+1}/2``, so ``G' = -f_2``, ``k' = f_3``.  Real ``Z``: ``jv``;
    ``Z = i y``: ``f_n = I_n(y)/y^n`` with ``ive``; complex ``Z``: ``jve``; the scale factors are put back relative
    to ``exp(sigma)``.
    """
    if not derivative and abs(X) <= SERIES_RADIUS:
        return _series_values(u, X, sigma)
    Z = oriented_sqrt(X)
    z: float | complex
    zu: np.ndarray
    grow_u: float | np.ndarray
    if Z.imag == 0.0:
        bessel, z, zu = special.jv, Z.real, Z.real * u
        grow, grow_u = math.exp(-sigma), math.exp(-sigma)
    elif Z.real == 0.0:
        y = abs(Z.imag)
        bessel, z, zu = special.ive, y, y * u
        grow, grow_u = math.exp(y - sigma), np.exp(y * u - sigma)
    else:
        bessel, z, zu = special.jve, Z, Z * u
        grow, grow_u = math.exp(abs(Z.imag) - sigma), np.exp(abs(Z.imag) * u - sigma)
    limit = {1: 0.5, 2: 0.125, 3: 1.0 / 48.0}

    def f(n):
        if n == 1 and bessel is special.jv:  # the same function as fu(1): E_u(X) = 0 exactly at u = 1
            return special.j1(z) / z * grow
        return bessel(n, z) * grow / z**n

    def fu(n):
        with np.errstate(invalid="ignore", divide="ignore"):
            if n == 1 and bessel is special.jv:  # the common case: one j1 call per point, then in place
                val = special.j1(zu)
                val /= zu
                if not (np.ndim(grow_u) == 0 and grow_u == 1.0):
                    val *= grow_u
            else:
                val = bessel(n, zu) * grow_u / zu**n
        if np.ndim(val) == 0:
            return limit[n] * grow_u if u == 0.0 else val
        val[u == 0.0] = (limit[n] * np.broadcast_to(grow_u, u.shape))[u == 0.0]
        return val

    if X.imag == 0.0:  # real arithmetic on the arrays for real eigenvalues
        X = X.real
    G = 2.0 * f(1)
    E = fu(1)  # fresh: (2 fu(1) - G)/X in place
    E *= 2.0
    E -= G
    E /= X
    if not derivative:
        return G, -2.0 * f(2), E
    dG = -f(2)
    return dG, f(3), (-(u * u) * fu(2) - dG) / X - E / X


def _series_values(u: np.ndarray, X: complex, sigma: float):
    """``(G, k, E_u)`` at ``|X| <= SERIES_RADIUS`` by their Taylor series, times ``exp(-sigma)``.

    In the ``"bessel"`` regime one eigenvalue may lie inside the unit disk (e.g. ``X1 ~ 0.01``, ``X2 > 1``); there
    the Bessel form of ``E_u = (g(X u^2) - g(X))/X`` cancels like ``1/|X|`` (measured: errors ~1e-12 against the
    oracle at ``X1 ~ 0.01``), the series does not.
    """
    X = X.real if X.imag == 0.0 else X
    powers = X ** np.arange(N_SERIES)
    scale = math.exp(-sigma)
    return (_G_TAYLOR @ powers) * scale, (_K_TAYLOR @ powers) * scale, (_e_taylor(u) @ powers) * scale


def _alpha_beta_series(u, trace_hat, det_hat):
    half_p, s = _symmetric_sums(trace_hat, det_hat)
    e = _e_taylor(u)
    return ((_G_TAYLOR @ half_p, _G_TAYLOR @ s), (_K_TAYLOR @ half_p, _K_TAYLOR @ s), (e @ half_p, e @ s))


def _combine(g_ab, k_ab, e_ab, delta_sq):
    (aG, bG), (ak, bk), (aE, bE) = g_ab, k_ab, e_ab
    omega_W = aG * ak - bG * bk * delta_sq / 4.0
    beta_W = bG * ak - aG * bk
    omega_P = aE * ak - bE * bk * delta_sq / 4.0
    beta_P = bE * ak - aE * bk
    return omega_W, beta_W, omega_P, beta_P


def _cartesian_discriminant(k_e: float, k_o: float, nu: float, accurate: bool) -> float:
    """``trace^2 - 4 det`` of ``A r_out^2`` in Cartesian screening; at 40 digits next to the double root."""
    if not accurate:
        trace = k_e * (3.0 - nu) / 2.0
        return trace * trace - 2.0 * (k_e * k_e + k_o * k_o) * (1.0 - nu)
    import mpmath

    with mpmath.workdps(40):
        e, o, n = mpmath.mpf(k_e), mpmath.mpf(k_o), mpmath.mpf(nu)
        return float(e * e * ((3 - n) ** 2 / 4 - 2 * (1 - n)) - 2 * o * o * (1 - n))


def _split(k_e, k_o, nu):
    """``(trace, det, disc, X1, X2, mean, delta, pair, regime)`` of ``A r_out^2`` in Cartesian screening."""
    from ..theory.material import eigenvalues_from_invariants

    trace = k_e * (3.0 - nu) / 2.0
    det = (k_e * k_e + k_o * k_o) * (1.0 - nu) / 2.0
    disc = _cartesian_discriminant(k_e, k_o, nu, False)
    if abs(disc) <= NEAR_DOUBLE_ROOT * trace * trace:
        disc = _cartesian_discriminant(k_e, k_o, nu, True)
    X1, X2 = eigenvalues_from_invariants(trace, det, disc)
    mean = trace / 2.0
    delta = complex(0.0, -math.sqrt(-disc)) if disc < 0 else complex(-math.sqrt(disc))
    pair = X1.imag != 0.0
    if max(abs(X1), abs(X2)) <= SERIES_RADIUS:
        regime = "series"
    elif abs(delta) <= CONFLUENT_RATIO * 2.0 * math.sqrt(abs(mean)):
        regime = "confluent"
    else:
        regime = "bessel"
    return trace, det, disc, X1, X2, mean, delta, pair, regime


def _real_positive(split) -> bool:
    """The ``"bessel"`` regime with real eigenvalues outside the series disk (real frequencies), where
    :func:`_real_positive_pair` is accurate (inside the disk its ``E_u`` cancels like ``1/X``)."""
    X1, X2, pair, regime = split[3], split[4], split[7], split[8]
    return regime == "bessel" and not pair and X1.real > SERIES_RADIUS and X2.real > SERIES_RADIUS


def _profile_values(u, k_e, k_o, nu, split=None):
    """``(f_r, f_t, regime)``: ``d = S u (f_r, f_t)``-like values (without S), no condition estimate.

    ``split``: :func:`_split` of the same arguments, if already known."""
    if split is None:
        split = _split(k_e, k_o, nu)
    trace, det, disc, X1, X2, mean, delta, pair, regime = split
    if regime == "series":
        parts = _alpha_beta_series(u, trace, det)
        omega_W, beta_W, omega_P, beta_P = _combine(*parts, disc)
    elif regime == "confluent":
        sigma = abs(oriented_sqrt(complex(mean)).imag)
        v1, v2 = _scaled_values(u, X1, sigma), _scaled_values(u, X2, sigma)
        alphas = [0.5 * (a + b) for a, b in zip(v1, v2)]
        betas = [0.0 * a for a in alphas]
        for t, w in zip(_GL_NODES, _GL_WEIGHTS):
            x = complex(mean + t * delta / 2.0)
            for i, d in enumerate(_scaled_values(u, x, sigma, derivative=True)):
                betas[i] = betas[i] + w * d
        parts = tuple((np.real(a), np.real(b)) for a, b in zip(alphas, betas))
        omega_W, beta_W, omega_P, beta_P = _combine(*parts, disc)
    else:
        if _real_positive(split):
            f_r, f_t = _real_positive_pair(u, X1.real, X2.real, delta.real, mean, det, k_e, k_o, nu)
            return f_r, f_t, regime
        y1, y2 = abs(oriented_sqrt(X1).imag), abs(oriented_sqrt(X2).imag)
        G1, k1, E1 = _scaled_values(u, X1, y1)
        if pair:  # X2 = conj X1: the combinations are real and imaginary parts
            omega_W, beta_W = (G1 * k1.conjugate()).real, (G1 * k1.conjugate()).imag / X1.imag
            ek = E1 * k1.conjugate()
            omega_P, beta_P = ek.real, ek.imag / X1.imag
        else:
            G2, k2, E2 = _scaled_values(u, X2, y2)
            G1, k1, G2, k2 = (complex(v).real for v in (G1, k1, G2, k2))
            split = delta.real
            omega_W = (G1 * k2 + G2 * k1) / 2.0
            beta_W = (G1 * k2 - G2 * k1) / split
            # the same algebra as below with the scalar factors gathered: f = u (a1 E1 + a2 E2 [+ a0]), four
            # array temporaries for 1e5 radii instead of a dozen
            n_rr = -(1.0 + nu) * k_e / 4.0
            Delta = (omega_W - mean * beta_W) * k_e + beta_W * det
            with np.errstate(divide="ignore", invalid="ignore"):
                r1, t1 = k_e / Delta, k_o / Delta
                f_r = E1 * (k2 * (0.5 + n_rr / split) * r1)
                f_r += E2 * (k1 * (0.5 - n_rr / split) * r1)
                f_r *= u
                f_t = E1 * (k_e * k2 / split * t1)
                f_t -= E2 * (k_e * k1 / split * t1)
                f_t += beta_W * t1
                f_t *= u
            f_r, f_t = np.asarray(f_r, dtype=float), np.asarray(f_t, dtype=float)
            f_r += 0.0  # no signed zeros
            f_t += 0.0
            return f_r, f_t, regime
    n_rr = -(1.0 + nu) * k_e / 4.0
    Delta = (omega_W - mean * beta_W) * k_e + beta_W * det
    with np.errstate(divide="ignore", invalid="ignore"):
        f_r = np.real(beta_P * n_rr)  # u k_e (omega_P + beta_P n_rr)/Delta, in place
        f_r += np.real(omega_P)
        f_r *= np.real(k_e / Delta)
        f_r *= u
        f_t = np.real(k_e * beta_P)  # u k_o (beta_W + k_e beta_P)/Delta
        f_t += np.real(beta_W)
        f_t *= np.real(k_o / Delta)
        f_t *= u
    f_r = np.asarray(f_r, dtype=float)
    f_t = np.asarray(f_t, dtype=float)
    f_r += 0.0  # no signed zeros
    f_t += 0.0
    return f_r, f_t, regime


def _real_positive_pair(u, X1, X2, split, mean, det, k_e, k_o, nu):
    """The ``"bessel"`` branch for real positive eigenvalues, summed as ``A1 J1(z1 u) + A2 J1(z2 u) + C u``.

    The same algebra as the general branch (``E_i = (2 J1(z_i u)/(z_i u) - G_i)/X_i``, so ``u E_i =
    (2/(X_i z_i)) J1(z_i u) - (G_i/X_i) u``) with every scalar factor gathered (:func:`_real_pair_coefficients`):
    two ``j1`` calls per point (:func:`~.bessel_branch.two_j1_sum`), the cost of evaluating the printed formula.
    ``d_r(r_out) = 0`` is imposed exactly.
    """
    z1, z2, first, second = _real_pair_coefficients(X1, X2, split, mean, det, k_e, k_o, nu)
    return two_j1_sum(u, z1, z2, first, second, wall=1.0, zero_second=False)


def _real_pair_coefficients(X1, X2, split, mean, det, k_e, k_o, nu):
    """``(z1, z2, (A1, A2, C)_r, (A1, A2, C)_t)``: ``f = A1 J1(z1 u) + A2 J1(z2 u) + C u`` for both components."""
    z1, z2 = math.sqrt(X1), math.sqrt(X2)
    j1_1, j1_2 = float(special.j1(z1)), float(special.j1(z2))
    G1, G2 = 2.0 * j1_1 / z1, 2.0 * j1_2 / z2
    k1, k2 = -2.0 * float(special.jv(2, z1)) / X1, -2.0 * float(special.jv(2, z2)) / X2
    omega_W = (G1 * k2 + G2 * k1) / 2.0
    beta_W = (G1 * k2 - G2 * k1) / split
    n_rr = -(1.0 + nu) * k_e / 4.0
    Delta = (omega_W - mean * beta_W) * k_e + beta_W * det
    if Delta == 0.0:  # exactly resonant: non-finite coefficients, which the condition estimate reports as inf
        r1 = t1 = math.inf
    else:
        r1, t1 = k_e / Delta, k_o / Delta
    a1, a2 = k2 * (0.5 + n_rr / split) * r1, k1 * (0.5 - n_rr / split) * r1  # f_r = u (a1 E1 + a2 E2)
    b1, b2 = k_e * k2 / split * t1, -k_e * k1 / split * t1  # f_t = u (b1 E1 + b2 E2 + beta_W t1)
    c_r = -(a1 * G1 / X1 + a2 * G2 / X2)
    c_t = beta_W * t1 - (b1 * G1 / X1 + b2 * G2 / X2)
    first = (2.0 * a1 / (X1 * z1), 2.0 * a2 / (X2 * z2), c_r)
    second = (2.0 * b1 / (X1 * z1), 2.0 * b2 / (X2 * z2), c_t)
    return z1, z2, first, second


def sliding_rotation_limit(theta: float, nu: float, R: float, r_out: float) -> float:
    """``B0 = lim_{kappa -> 0+} d_theta/r = -(1 + nu) r_out^2 tan(theta)/(48 R^2)`` (generated from the derivation)."""
    return float(gen.sliding_rotation_limit(theta, nu, R, r_out))


def sliding_profile(u: np.ndarray, kappa_e_hat: float, kappa_o_hat: float, nu: float):
    """Sliding-wall response in units of ``S = (1 + nu) r_out^3/(2 R^2)``: ``d_r = S f_r``, ``d_theta = S f_t``.

    Parameters
    ----------
    u : ndarray
        ``r / r_out`` in ``[0, 1]``.
    kappa_e_hat, kappa_o_hat : float
        Cartesian screening ``kappa r_out^2 (cos theta, sin theta)``; not both 0 (``kappa = 0`` is handled by
        the caller: elastic ``d_r`` and the rotation :func:`sliding_rotation_limit`).
    nu : float

    Returns
    -------
    f_r, f_t : ndarray shaped like ``u``
    regime : str
        ``"series"``, ``"bessel"`` or ``"confluent"``.
    condition : float
        Relative condition number of the boundary problem (inf at a resonance, ``Delta = 0``); the caller
        decides what counts as resonant (the solver: above ``RESONANCE_CONDITION_LIMIT``).

    Examples
    --------
    >>> f_r, f_t, regime, cond = sliding_profile(np.array([0.5]), 1e-9, 0.0, 0.3)
    >>> regime, round(float(f_r[0]), 6), float(f_t[0])  # elastic: (1 - u^2) u / 8
    ('series', 0.046875, 0.0)
    """
    f_r, f_t, regime = _profile_values(u, kappa_e_hat, kappa_o_hat, nu)
    condition = _condition(kappa_e_hat, kappa_o_hat, nu)
    return f_r, f_t, regime, condition


def _probe_values(k_e: float, k_o: float, nu: float):
    """``(f_r, f_t)`` at the probe points :data:`_PROBE_U` (the condition estimate's evaluations).

    Real frequencies: the sum of :func:`_real_positive_pair` written out on the four points (a few small-array
    operations instead of the large-grid code path); otherwise :func:`_profile_values`.
    """
    split = _split(k_e, k_o, nu)
    if not _real_positive(split):
        f_r, f_t = _profile_values(_PROBE_U, k_e, k_o, nu, split)[:2]
        return f_r.tolist(), f_t.tolist()
    z1, z2, (a1, a2, a0), (b1, b2, b0) = _real_pair_coefficients(split[3].real, split[4].real, split[6].real,
                                                                 split[5], split[1], k_e, k_o, nu)
    f_r, f_t = [], []
    for u in _PROBE_POINTS:  # four points: scalar calls cost less than array operations
        j_first, j_second = float(special.j1(z1 * u)), float(special.j1(z2 * u))
        f_r.append(0.0 if u == 1.0 else a1 * j_first + a2 * j_second + a0 * u)  # the wall condition, as on the grid
        f_t.append(b1 * j_first + b2 * j_second + b0 * u)
    return f_r, f_t


def _condition(k_e: float, k_o: float, nu: float) -> float:
    """``1 + max |relative change of d| / step`` over relative steps of ``kappa``, ``theta``, ``nu``."""
    kappa, theta = math.hypot(k_e, k_o), math.atan2(k_o, k_e)
    base_r, base_t = _probe_values(k_e, k_o, nu)
    norm = max(map(abs, base_r + base_t))
    if not (math.isfinite(norm) and norm > 0):
        return math.inf
    worst = 0.0
    for which in range(3):
        step = CONDITION_STEP
        estimate = 0.0  # (nu stepped out of (-1, 1): no estimate along nu)
        for _ in range(3):
            p = [kappa, theta, nu]
            p[which] += step * (abs(p[which]) if p[which] != 0 else 1.0)
            if not -1 < p[2] < 1:
                break
            e_r, e_t = _probe_values(p[0] * math.cos(p[1]), p[0] * math.sin(p[1]), p[2])
            change = max(abs(a - b) for a, b in zip(e_r + e_t, base_r + base_t)) / norm
            if not math.isfinite(change):
                return math.inf
            estimate = change / step
            if estimate * step < 1e-2 or step < 1e-14:
                break
            step = max(1e-3 / estimate, 1e-15)  # stay in the linear regime next to a resonance
        worst = max(worst, estimate)
    return 1.0 + worst


def evaluate_sliding_unchecked(r: np.ndarray, kappa: float, theta: float, nu: float, R: float, r_out: float):
    """The sliding-wall :class:`~oddgrowth.numerics.result.Solution` (leading source), arguments already valid.

    Raises :class:`~oddgrowth.theory.errors.ResonanceError` when the condition number exceeds
    :data:`~oddgrowth.numerics.regimes.RESONANCE_CONDITION_LIMIT` (``Delta = 0`` to working precision).
    More than :data:`~.blocks.BLOCK_SIZE` radii are evaluated in blocks (bounded work arrays, :mod:`.blocks`).
    """
    from . import blocks

    if r.size > blocks.BLOCK_SIZE:
        return blocks.in_blocks(_evaluate_sliding_block, r, kappa, theta, nu, R, r_out)
    return _evaluate_sliding_block(r, kappa, theta, nu, R, r_out)


def _evaluate_sliding_block(r: np.ndarray, kappa: float, theta: float, nu: float, R: float, r_out: float):
    """:func:`evaluate_sliding_unchecked` of one block of radii (its condition depends on the parameters only)."""
    from ..theory.material import eigenvalues
    from .result import ROUNDING_FACTOR, Solution

    omega_sq = eigenvalues(kappa, theta, nu)
    if kappa == 0.0:
        d_r = np.asarray(gen.elastic_displacement(r, nu, R, r_out), dtype=float) + 0.0
        d_t = sliding_rotation_limit(theta, nu, R, r_out) * r + 0.0
        condition = 1.0 + abs(math.tan(theta))  # B0 ~ tan(theta): its sensitivity to theta
        return Solution(r, d_r, np.asarray(d_t, dtype=float), "elastic", condition, omega_sq, "sliding", "leading",
                        "closed form", ROUNDING_FACTOR * condition * EPS)
    X = kappa * r_out * r_out
    k_e, k_o = X * math.cos(theta), X * math.sin(theta)
    split = _split(k_e, k_o, nu)
    if _real_positive(split):  # real frequencies: S and 1/r_out gathered into the coefficients, r used as is
        condition = _condition(k_e, k_o, nu)
        _check_resonance(condition, kappa, theta, nu, r_out)
        S = float(gen.response_prefactor(nu, R, r_out)) * r_out * r_out
        z1, z2, first, second = _real_pair_coefficients(split[3].real, split[4].real, split[6].real, split[5],
                                                        split[1], k_e, k_o, nu)
        d_r, d_t = two_j1_sum(r, z1 / r_out, z2 / r_out, (S * first[0], S * first[1], S * first[2] / r_out),
                              (S * second[0], S * second[1], S * second[2] / r_out), wall=r_out, zero_second=False)
        return Solution(r, d_r, d_t, "bessel", condition, omega_sq, "sliding", "leading", "closed form",
                        ROUNDING_FACTOR * condition * EPS)
    u = r / r_out
    f_r, f_t, regime, condition = sliding_profile(u, k_e, k_o, nu)
    _check_resonance(condition, kappa, theta, nu, r_out)
    S = float(gen.response_prefactor(nu, R, r_out)) * r_out * r_out
    f_r *= S  # fresh float arrays from sliding_profile (no signed zeros): scaled in place
    f_t *= S
    f_r += 0.0
    f_t += 0.0
    return Solution(r, f_r, f_t, regime, condition, omega_sq, "sliding", "leading", "closed form",
                    ROUNDING_FACTOR * condition * EPS)


def _check_resonance(condition, kappa, theta, nu, r_out):
    from ..theory.errors import ResonanceError
    from .regimes import RESONANCE_CONDITION_LIMIT

    if not condition <= RESONANCE_CONDITION_LIMIT:
        raise ResonanceError(
            f"resonance of the sliding wall: the boundary system is singular to working precision (condition "
            f"{condition:.3g} > {RESONANCE_CONDITION_LIMIT:.0e}) at kappa={kappa!r}, theta={theta!r}, nu={nu!r}, "
            f"r_out={r_out!r}",
            mode="sliding", omega=complex(math.nan), condition=condition,
        )


EPS = float(np.finfo(float).eps)
