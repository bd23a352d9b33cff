r"""Stable closed-form solution of the flattened-sphere problem (paper App. C).

The problem
-----------
For ``r_out << R`` the axisymmetric displacement ``v = (d_r, d_theta)`` obeys

.. math::

    D\,L_1[v] + \Gamma v = -\frac{\lambda r}{R^2}\,e_r, \qquad v(r_\mathrm{out}) = 0,

``D = diag(1 + lam, 1)``, ``Gamma = kappa Rot(theta)``, ``L1 = d^2/dr^2 + (1/r)
d/dr - 1/r^2`` (see :mod:`oddgrowth.theory.material`).

The formulation used here
-------------------------
With ``A = D^{-1} Gamma`` the solution is ``v = [r I - r_out psi(A)] gamma``,
``Gamma gamma = -(lam/R^2) e_r``, ``psi(x) = J1(sqrt(x) r)/J1(sqrt(x) r_out)``.
Because ``psi(0) = r/r_out`` the ``1/kappa`` of ``gamma`` cancels exactly:

.. math::

    v(r) = s\, h(A)\, e_r, \qquad s = \frac{\lambda r_\mathrm{out}}{(1+\lambda)R^2}
         = \frac{(1+\nu) r_\mathrm{out}}{2R^2}, \qquad
    h(x) = \frac{\psi(x) - r/r_\mathrm{out}}{x},

and ``h`` is an entire function of ``x`` away from the resonances
``J1(sqrt(x) r_out) = 0``.  In the dimensionless variable ``X = x r_out^2``,
``H(X) = h(x)/r_out^2``, ``u = r/r_out``, the 2x2 matrix function is the
midpoint form of the divided difference over the eigenvalues ``X1, X2`` of
``A r_out^2`` (``omega_m^2 r_out^2``, ``omega_p^2 r_out^2``), mean ``m``:

.. math::

    H(\hat A)\,e_r = \alpha\, e_r + \beta\,(\hat A - m I)\,e_r,\qquad
    \alpha = \tfrac12\,[H(X_1) + H(X_2)],\quad \beta = H[X_1, X_2],

with ``(A - m I) e_r = kappa (-(1 + nu) cos(theta)/4, sin(theta))`` free of
cancellation.  ``alpha`` and ``beta`` are symmetric in ``X1, X2``, hence real
also for a complex-conjugate pair.  So

.. math::

    d_r = s\,r_\mathrm{out}^2\,[\alpha - \beta\,\hat\kappa\,(1+\nu)\cos\theta/4],
    \qquad d_\theta = s\,r_\mathrm{out}^2\,\beta\,\hat\kappa\sin\theta,
    \qquad \hat\kappa = \kappa r_\mathrm{out}^2 .

Branches (the ``regime`` reported)
----------------------------------
``"elastic"``
    ``kappa == 0``: ``d_r = (1 + nu) r (r_out^2 - r^2)/(16 R^2)``, ``d_theta = 0``.
``"series"``
    ``max |X_i| <= SERIES_RADIUS``: ``H(X) = sum_m eta_m(u) X^m`` (radius of
    convergence ``j_{1,1}^2 ~ 14.68``), and ``alpha``, ``beta`` from the power
    sums ``(X1^m + X2^m)/2`` and complete symmetric polynomials
    ``S_{m-1}(X1, X2)``, both by real three-term recurrences in the trace and
    determinant.  No division by ``kappa`` or by ``X1 - X2``: exact through
    ``kappa -> 0`` and through the double root.
``"bessel"``
    Eigenvalues well separated: ``H(X_i)`` from exponentially scaled Bessel
    ratios (``j1`` for real ``Z = sqrt(X)``, ``i1e`` for imaginary, ``jve`` for
    complex; ``H`` by its series where ``|X_i| <= SERIES_RADIUS``), then the
    divided difference ``(H1 - H2)/(X1 - X2)`` with ``X1 - X2`` taken from the
    discriminant, not by subtraction.
``"confluent"``
    ``|X1 - X2| <= CONFLUENT_RATIO * 2 sqrt|m|`` (near the double root
    ``(3 - nu)^2 cos^2 theta = 8 (1 - nu)``): ``beta = int_0^1 H'(...) dt`` by
    Gauss-Legendre quadrature on the segment between the eigenvalues, with
    ``dPsi/dZ = [u J0(Zu) - Psi J0(Z)]/J1(Z)``.

Conditioning
------------
The sensitivity of ``psi`` to a relative perturbation of ``Z = omega r_out`` is
``|Z J1'(Z)/J1(Z)|``; we report ``condition = max_i (1 + |Z_i J0(Z_i)/J1(Z_i)|)``
(1 in the series branch).  Near a resonance it is ``~ 1/|Z/j_{1,k} - 1|``;
above :data:`RESONANCE_CONDITION_LIMIT` the problem is singular to working
precision and :class:`~oddgrowth.theory.errors.ResonanceError` is raised.
"""

from __future__ import annotations

import cmath
import functools
import math
from dataclasses import dataclass

import numpy as np
from scipy import special

from ..theory import validate
from ..theory.errors import ResonanceError
from ..theory.material import Material
from . import _generated as gen

__all__ = [
    "Solution",
    "displacement",
    "solve",
    "eigenvalues",
    "evaluate_unchecked",
    "modal_coefficients",
    "modal_derivatives",
    "SERIES_RADIUS",
    "CONFLUENT_RATIO",
    "RESONANCE_CONDITION_LIMIT",
]

#: Largest ``|omega^2| r_out^2`` evaluated by power series.  At 1 the series
#: terms fall by ``1/14.68`` each (24 terms: < 1e-27), while the Bessel form
#: ``(Psi - u)/X`` beyond it loses at most a factor ~10 to cancellation.
SERIES_RADIUS = 1.0

#: Relative eigenvalue separation, ``|X1 - X2| / (2 sqrt|m|)``, below which the
#: divided difference is taken by quadrature.  ``2 sqrt|m|`` is the scale on
#: which ``H`` varies (``dX = 2 Z dZ``, ``Psi`` varies on ``dZ ~ 1``).  At 0.05
#: the subtraction loses < 20 ulps and the 8-point rule is exact to ~0.05^16.
CONFLUENT_RATIO = 0.05

#: Condition number beyond which the boundary system counts as singular: the
#: relative distance to the resonance is then below ~1e-14 (tens of ulps), and
#: the error floor ``condition * eps`` exceeds 1 %.
RESONANCE_CONDITION_LIMIT = 1e14

#: ``|tr^2 - 4 det| <= NEAR_DOUBLE_ROOT tr^2``: the discriminant is recomputed at 40 digits (cost ~20 us),
#: because below this its float64 value has lost more than ~3 of its digits to cancellation.
NEAR_DOUBLE_ROOT = 1e-3

#: Relative input step of the finite-difference condition estimate (confluent regime): small enough to stay
#: linear in the eigenvalue split, large enough that rounding is negligible in the difference.
CONDITION_STEP = 1e-9

#: A pole of ``H`` within this many half-lengths of the confluent segment is subtracted before the
#: quadrature: at 20 the 8-point rule converges like (2 x 20)^-16 ~ 1e-26 on the remainder.
POLE_SUBTRACT_RATIO = 20.0
#: Zeros of J1 tabulated for the pole search: the 2000th is ~6284, i.e. kappa r_out^2 up to ~4e7.
N_J1_ZEROS = 2000

_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(8)
_GL_WEIGHTS = _GL_WEIGHTS / 2.0  # average over [-1, 1]

_C = np.array(gen.BESSEL_SERIES_COEFFS)  # g(w) = J1(sqrt w)/(sqrt(w)/2) = sum c_k w^k
#: terms of ``H``'s series (at ``|X| <= 1`` the m-th is ``< 14.68**-m``: 23 terms reach 1e-27)
_N_SERIES = min(24, len(_C) - 1)


def _reciprocal_series(coeffs: np.ndarray, n: int) -> np.ndarray:
    """Taylor coefficients of ``1/g`` from those of ``g`` (``g(0) = 1``)."""
    b = np.zeros(n)
    b[0] = 1.0
    for j in range(1, n):
        b[j] = -np.dot(coeffs[1 : j + 1], b[j - 1 :: -1][:j])
    return b


_B = _reciprocal_series(_C, _N_SERIES)  # 1/g(w) = sum b_j w^j
_RECIPROCAL_TOEPLITZ = np.array([[_B[m - k] if m >= k else 0.0 for m in range(_N_SERIES)] for k in range(_N_SERIES)])


@dataclass(frozen=True)
class Solution:
    """Displacement field and how it was computed.

    Attributes
    ----------
    r, d_r, d_theta : ndarray
        Radii and displacement components (length), all shaped like the input ``r``.
    regime : str
        ``"elastic"``, ``"series"``, ``"bessel"`` or ``"confluent"`` (see module doc).
    condition : float
        Condition number of the boundary problem; ``condition * 2.2e-16`` is
        the relative error floor of any float64 evaluation.
    omega_sq : tuple of complex
        ``(omega_m^2, omega_p^2)`` (1/length^2).
    """

    r: np.ndarray
    d_r: np.ndarray
    d_theta: np.ndarray
    regime: str
    condition: float
    omega_sq: tuple


def eigenvalues(kappa: float, theta: float, nu: float) -> tuple[complex, complex]:
    """``(omega_m^2, omega_p^2)``: eigenvalues of ``A = D^{-1} Gamma`` without cancellation.

    ``omega_m^2 = (T - sqrt(T^2 - 4 det))/2`` with the principal square root,
    as in the paper; the root of smaller magnitude of a real pair is taken as
    ``det / (larger root)``.
    """
    trace, det = (float(x) for x in gen.screening_invariants(kappa, theta, nu))
    return _eigenvalues(trace, det, trace * trace - 4.0 * det)


def _eigenvalues(trace: float, det: float, disc: float) -> tuple[complex, complex]:
    """Roots of ``x^2 - trace x + det`` given ``disc = trace^2 - 4 det`` (see :func:`eigenvalues`)."""
    if disc >= 0.0:
        root = math.sqrt(disc)
        if trace == 0.0:
            return complex(-root / 2), complex(root / 2)
        big = (trace + math.copysign(root, trace)) / 2.0
        small = det / big
        return (complex(small), complex(big)) if trace > 0 else (complex(big), complex(small))
    half_im = math.sqrt(-disc) / 2.0
    return complex(trace / 2.0, -half_im), complex(trace / 2.0, half_im)


def _geometric_columns(u: np.ndarray) -> np.ndarray:
    """``c_k (u^{2k} - 1)/(u^2 - 1) = c_k sum_{j<k} u^{2j}`` for k = 1..N; shape ``u.shape + (N,)``.

    Written as a geometric sum so that nothing cancels as ``u -> 1``.
    """
    u2 = u * u
    out = np.empty(u.shape + (_N_SERIES,))
    geometric = np.zeros_like(u)
    power_u = np.ones_like(u)
    for k in range(1, _N_SERIES + 1):
        geometric = geometric + power_u
        power_u = power_u * u2
        out[..., k - 1] = _C[k] * geometric
    return out


def _h_series_single(u: np.ndarray, X: complex) -> np.ndarray:
    """``H(X) = u (u^2 - 1) [sum_k c_k X^{k-1} (u^{2k}-1)/(u^2-1)] / g(X)``, ``|X| <= SERIES_RADIUS``."""
    X = X.real if X.imag == 0.0 else X
    powers = X ** np.arange(_N_SERIES)
    g = np.polyval(_C[: _N_SERIES + 1][::-1], X)
    return u * (u * u - 1.0) * (_geometric_columns(u) @ powers) / g


def _dh_series_single(u: np.ndarray, X: complex) -> np.ndarray:
    """``H'(X)`` from the same series: ``u (u^2 - 1) (e' g - e g') / g^2``."""
    X = X.real if X.imag == 0.0 else X
    k = np.arange(_N_SERIES)
    powers = X**k
    dpowers = np.concatenate([[0.0], k[1:] * X ** (k[1:] - 1)])
    coeffs = _C[: _N_SERIES + 1]
    g = np.polyval(coeffs[::-1], X)
    dg = np.polyval((coeffs[1:] * np.arange(1, _N_SERIES + 1))[::-1], X)
    cols = _geometric_columns(u)
    return u * (u * u - 1.0) * ((cols @ dpowers) * g - (cols @ powers) * dg) / (g * g)


def _eta(u: np.ndarray) -> np.ndarray:
    """Taylor coefficients ``eta_m(u)`` of ``H(X) = sum_m eta_m X^m``; shape ``u.shape + (N,)``.

    ``H = u (u^2 - 1) e(X) / g(X)``: ``eta = u (u^2 - 1) (e * (1/g))``, a Toeplitz product.
    """
    return (u * (u * u - 1.0))[..., None] * (_geometric_columns(u) @ _RECIPROCAL_TOEPLITZ)


def _series_alpha_beta(u: np.ndarray, trace_hat: float, det_hat: float):
    """``alpha``, ``beta`` from the series, via real recurrences in ``T = X1 + X2``, ``D = X1 X2``.

    ``alpha = sum eta_m p_m / 2`` with power sums ``p_m = T p_{m-1} - D p_{m-2}``;
    ``beta = sum eta_m S_{m-1}`` with ``S_j = T S_{j-1} - D S_{j-2}``.
    """
    n = _N_SERIES
    power_sums = np.empty(n)
    symmetric = np.empty(n)  # symmetric[m] = S_{m-1}; S_{-1} = 0
    power_sums[0], power_sums[1] = 2.0, trace_hat
    symmetric[0], symmetric[1] = 0.0, 1.0
    for m in range(2, n):
        power_sums[m] = trace_hat * power_sums[m - 1] - det_hat * power_sums[m - 2]
        symmetric[m] = trace_hat * symmetric[m - 1] - det_hat * symmetric[m - 2]
    eta = _eta_cached(u)
    return eta @ (power_sums / 2.0), eta @ symmetric


def _series_alpha_beta_derivatives(u: np.ndarray, trace_hat: float, det_hat: float):
    """``d(alpha, beta)/d(T, D)`` of :func:`_series_alpha_beta`, by differentiating its recurrences."""
    n = _N_SERIES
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
    eta = _eta_cached(u)
    return eta @ (p_T / 2.0), eta @ (p_D / 2.0), eta @ s_T, eta @ s_D


_ETA_CACHE: dict = {}
_ETA_CACHE_SIZE = 8  # distinct radius grids kept (a fit evaluates one grid hundreds of times)


def _eta_cached(u: np.ndarray) -> np.ndarray:
    """:func:`_eta`, memoised on the bytes of ``u`` (the coefficients depend on the radii only)."""
    key = (u.shape, u.tobytes())
    eta = _ETA_CACHE.get(key)
    if eta is None:
        if len(_ETA_CACHE) >= _ETA_CACHE_SIZE:
            _ETA_CACHE.pop(next(iter(_ETA_CACHE)))
        eta = _ETA_CACHE[key] = _eta(u)
        eta.setflags(write=False)
    return eta


def _oriented_sqrt(X: complex) -> complex:
    """``sqrt(X)`` with an exactly real (or exactly imaginary) result for real ``X`` (or negative ``X``)."""
    Z = cmath.sqrt(X)
    if X.imag == 0.0:
        return complex(Z.real, 0.0) if X.real > 0 else complex(0.0, Z.imag)
    return Z


def _psi(u: np.ndarray, Z: complex) -> np.ndarray:
    """``Psi = J1(Z u)/J1(Z)``, overflow-free.

    Real ``Z``: plain ``j1``.  Imaginary ``Z = i y``: ``J1(iy u)/J1(iy) = I1(yu)/I1(y)``
    with ``i1e`` (scaled by ``exp(-y)``).  Otherwise ``jve`` (scaled by
    ``exp(-|Im Z|)``).  The scale factors combine to ``exp(|Im Z| (u - 1)) <= 1``.
    """
    if Z.imag == 0.0:
        return special.j1(Z.real * u) / special.j1(Z.real)
    if Z.real == 0.0:
        y = abs(Z.imag)
        return special.i1e(y * u) * np.exp(y * (u - 1.0)) / special.i1e(y)
    psi = special.jve(1, Z * u) * np.exp(abs(Z.imag) * (u - 1.0)) / special.jve(1, Z)
    # complex division w/w need not round to 1: impose Psi(r_out) = 1, i.e. d(r_out) = 0, exactly
    return np.where(u == 1.0, 1.0, psi)


def _j0_over_j1(u: np.ndarray, Z: complex):
    """``J0(Z)/J1(Z)`` and ``J0(Z u)/J1(Z)``, overflow-free (same scalings as :func:`_psi`)."""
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


def _h_bessel(u: np.ndarray, X: complex) -> np.ndarray:
    """``H(X) = (Psi - u)/X`` from the Bessel ratio (``|X| > SERIES_RADIUS``)."""
    return (_psi(u, _oriented_sqrt(X)) - u) / X


def _h_and_dh(u: np.ndarray, X: complex):
    """``(H(X), H'(X))`` from one Bessel ratio, ``H' = (Psi'(X) - H)/X`` with
    ``Psi'(X) = [u J0(Zu) - Psi J0(Z)] / (2 Z J1(Z))``; by the series inside ``|X| <= SERIES_RADIUS``."""
    if abs(X) <= SERIES_RADIUS:
        return _h_series_single(u, X), _dh_series_single(u, X)
    Z = _oriented_sqrt(X)
    psi = _psi(u, Z)
    j0_j1, j0u_j1 = _j0_over_j1(u, Z)
    H = (psi - u) / X
    return H, ((u * j0u_j1 - psi * j0_j1) / (2.0 * Z) - H) / X


def _h_at(u: np.ndarray, X: complex) -> np.ndarray:
    if abs(X) <= SERIES_RADIUS:
        return _h_series_single(u, X)
    return _h_bessel(u, X)


def _condition(X: complex) -> float:
    """``1 + |Z J0(Z)/J1(Z)|`` at ``Z = sqrt(X)`` (1 inside the series disk, where no resonance exists)."""
    if abs(X) <= SERIES_RADIUS:
        return 1.0
    Z = _oriented_sqrt(X)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = _j0_over_j1(np.zeros(()), Z)[0]
    value = 1.0 + abs(Z * ratio)
    return value if math.isfinite(value) else math.inf


def solve(r, *, kappa: float, theta: float, nu: float, R: float, r_out: float) -> Solution:
    """Displacement field of the flattened-sphere growth problem, every regime (paper App. C).

    Parameters
    ----------
    r : array_like
        Radii in ``[0, r_out]`` (any shape; length unit of ``R``).
    kappa : float
        Screening strength ``>= 0`` (1/length^2).
    theta : float
        Odd phase (radians), any finite value.
    nu : float
        Poisson ratio in (-1, 1).
    R : float
        Sphere radius of the growth field, ``> r_out/2``.
    r_out : float
        Disk radius ``> 0``.

    Returns
    -------
    Solution
        ``d_r``, ``d_theta`` shaped like ``r``, the branch used and the condition number.

    Raises
    ------
    ValueError, TypeError
        An argument outside its range (the message names it).
    ResonanceError
        ``J1(omega r_out) = 0`` to working precision: no unique solution.

    Examples
    --------
    >>> sol = solve([0.0, 37.5, 75.0], kappa=0.0, theta=0.0, nu=-0.1, R=450.0, r_out=75.0)
    >>> sol.regime, [round(float(x), 6) for x in sol.d_r]
    ('elastic', [0.0, 0.043945, 0.0])
    """
    material = Material(nu=nu, kappa=kappa, theta=theta)
    r_out = validate.positive("r_out", r_out)
    R = validate.curvature_radius(R, r_out)
    r_arr = validate.radii(r, r_out)
    return evaluate_unchecked(r_arr, material.kappa, material.theta, material.nu, R, r_out)


@functools.lru_cache(maxsize=1)
def _j1_zeros() -> np.ndarray:
    """The first :data:`N_J1_ZEROS` positive zeros of ``J1`` (computed once)."""
    return special.jn_zeros(1, N_J1_ZEROS)


def _nearest_pole(mean: float):
    """``(X_p, residue-factor)`` of the pole of ``H`` nearest to ``mean``: ``X_p = j^2``, ``J1(j) = 0``.

    Near ``X_p``, ``J1(sqrt X) ~ J0(j) (X - X_p)/(2 j)``, so ``H(X) ~ c(u)/(X - X_p)`` with
    ``c(u) = 2 J1(j u)/(j J0(j))``.  Returns ``None`` when ``mean <= 0`` (poles lie on the positive axis)
    or beyond the tabulated zeros.
    """
    if mean <= 0:
        return None
    zeros = _j1_zeros()
    k = int(np.searchsorted(zeros, math.sqrt(mean)))
    near = [zeros[i] for i in (k - 1, k) if 0 <= i < zeros.size]
    if not near:
        return None
    j = min(near, key=lambda z: abs(z * z - mean))
    return j * j, j


def _confluent_divided_difference(u, mean, delta, pair):
    """``beta = H[X1, X2]`` for nearly equal eigenvalues ``mean -+ delta/2``.

    ``H[X1, X2] = int_0^1 H'(X2 + t delta) dt`` by 8-point Gauss-Legendre.  A pole of ``H`` (a resonance
    ``J1(sqrt X) = 0``) closer than :data:`POLE_SUBTRACT_RATIO` half-lengths of the segment spoils the
    quadrature, so its principal part ``c/(X - X_p)`` is subtracted and its divided difference added back
    in closed form, ``-c/((X1 - X_p)(X2 - X_p))`` with ``(X1 - X_p)(X2 - X_p) = (mean - X_p)^2 - delta^2/4``.
    """
    pole = _nearest_pole(mean)
    half = abs(delta) / 2.0
    subtract = pole is not None and abs(pole[0] - mean) < POLE_SUBTRACT_RATIO * max(half, 1e-300)
    if subtract:
        X_p, j = pole
        c = 2.0 * special.j1(j * u) / (j * special.j0(j))

    def regular_derivative(x):
        d = _h_and_dh(u, x)[1]
        return d + c / (x - X_p) ** 2 if subtract else d

    if pair:  # nodes come in conjugate pairs: 2 Re over the half with t > 0
        beta = sum(2.0 * w * regular_derivative(complex(mean + t * delta / 2.0)).real
                   for t, w in zip(_GL_NODES, _GL_WEIGHTS) if t > 0)
    else:
        beta = sum(w * regular_derivative(complex(mean + t * delta / 2.0)) for t, w in zip(_GL_NODES, _GL_WEIGHTS))
    if subtract:
        beta = beta - c / ((mean - X_p) ** 2 - (delta / 2.0) ** 2)
    return beta


@dataclass(frozen=True)
class _Split:
    """Eigenvalues of ``A r_out^2`` and the branch they select (shared by the values and their derivatives)."""

    X1: complex
    X2: complex
    delta: complex  # X1 - X2, from the discriminant (principal root; imaginary for a complex pair)
    mean: float
    pair: bool  # complex-conjugate pair: H(conj X) = conj H(X) (real Taylor coefficients)
    regime: str  # "series", "confluent" or "bessel"


def _split(trace_hat: float, det_hat: float, disc_hat: float | None = None) -> _Split:
    if disc_hat is None:
        disc_hat = trace_hat * trace_hat - 4.0 * det_hat
    X1, X2 = _eigenvalues(trace_hat, det_hat, disc_hat)
    delta = complex(0.0, -math.sqrt(-disc_hat)) if disc_hat < 0 else complex(-math.sqrt(disc_hat))
    mean = trace_hat / 2.0
    if max(abs(X1), abs(X2)) <= SERIES_RADIUS:
        regime = "series"
    elif abs(delta) <= CONFLUENT_RATIO * 2.0 * math.sqrt(abs(mean)):
        regime = "confluent"
    else:
        regime = "bessel"
    return _Split(X1, X2, delta, mean, X1.imag != 0.0, regime)


def modal_coefficients(u: np.ndarray, trace_hat: float, det_hat: float, disc_hat: float | None = None):
    """``alpha(u)``, ``beta(u)`` of ``H(A r_out^2) e_r = alpha e_r + beta (A - m I) r_out^2 e_r``.

    Parameters
    ----------
    u : ndarray
        ``r / r_out`` in ``[0, 1]``.
    trace_hat, det_hat : float
        Trace and determinant of ``A r_out^2`` (``det_hat > 0`` unless ``kappa = 0``).
    disc_hat : float, optional
        ``trace_hat^2 - 4 det_hat`` if known more accurately than that float difference (near the double
        root it is a small difference of large numbers; see :func:`_accurate_discriminant`).

    Returns
    -------
    alpha, beta : ndarray shaped like ``u``
    regime : str
        ``"series"``, ``"bessel"`` or ``"confluent"``.
    conditions : tuple of two floats
        ``1 + |Z J0(Z)/J1(Z)|`` for ``omega_m``, ``omega_p`` (1 in the series branch); the caller
        decides what counts as resonant.  At an exact zero of ``J1`` the values are inf/nan.
    """
    sp = _split(trace_hat, det_hat, disc_hat)
    if sp.regime == "series":
        alpha, beta = _series_alpha_beta(u, trace_hat, det_hat)
        return alpha, beta, "series", (1.0, 1.0)
    conditions = (_condition(sp.X1), _condition(sp.X2))
    if not max(conditions) <= RESONANCE_CONDITION_LIMIT:
        return None, None, "resonant", conditions
    H1 = _h_at(u, sp.X1)
    H2 = None if sp.pair else _h_at(u, sp.X2)
    alpha = H1.real if sp.pair else 0.5 * (H1 + H2)
    if sp.regime == "confluent":
        beta = _confluent_divided_difference(u, sp.mean, sp.delta, sp.pair)
    else:
        # (H1 - conj H1) / (X1 - conj X1) = Im H1 / Im X1
        beta = H1.imag / sp.X1.imag if sp.pair else (H1 - H2) / sp.delta
    return np.real(alpha), np.real(beta), sp.regime, conditions


def modal_derivatives(u: np.ndarray, trace_hat: float, det_hat: float):
    """``(alpha, beta, alpha_T, alpha_D, beta_T, beta_D)``: :func:`modal_coefficients` and its derivatives in
    trace and determinant (the values come along because the derivatives need them anyway).

    Series branch: the recurrences differentiated exactly.  Separated eigenvalues (``delta = X1 - X2``),
    from ``dX1 = (X1 dT - dD)/delta``, ``dX2 = (dD - X2 dT)/delta``:

    ``alpha_T = (X1 H1' - X2 H2')/(2 delta)``,  ``alpha_D = -(H1' - H2')/(2 delta)``,
    ``beta_T = (X1 H1' + X2 H2' - T beta)/delta^2``,  ``beta_D = -(H1' + H2' - 2 beta)/delta^2``

    (the divided differences ``H[X1, X1, X2]`` etc. written out).  Near the double root
    (the ``"confluent"`` regime) these lose ``(scale/delta)^2`` digits, so ``None`` is returned and the
    caller differentiates numerically.
    """
    sp = _split(trace_hat, det_hat)
    if sp.regime == "series":
        return (*_series_alpha_beta(u, trace_hat, det_hat), *_series_alpha_beta_derivatives(u, trace_hat, det_hat))
    if sp.regime == "confluent":
        return None
    X1, X2, delta = sp.X1, sp.X2, sp.delta
    H1, dH1 = _h_and_dh(u, X1)
    H2, dH2 = (np.conj(H1), np.conj(dH1)) if sp.pair else _h_and_dh(u, X2)
    beta = (H1 - H2) / delta
    alpha_T = (X1 * dH1 - X2 * dH2) / (2.0 * delta)
    alpha_D = -(dH1 - dH2) / (2.0 * delta)
    beta_T = (X1 * dH1 + X2 * dH2 - trace_hat * beta) / (delta * delta)
    beta_D = -(dH1 + dH2 - 2.0 * beta) / (delta * delta)
    alpha = 0.5 * (H1 + H2)
    return tuple(np.real(x) for x in (alpha, beta, alpha_T, alpha_D, beta_T, beta_D))


def evaluate_unchecked(r: np.ndarray, kappa: float, theta: float, nu: float, R: float, r_out: float) -> Solution:
    """:func:`solve` without argument checks, for inner loops (fitting) whose parameters are already valid.

    ``r`` must be a float array in ``[0, r_out]``, ``kappa >= 0``, ``nu`` in (-1, 1),
    ``R > r_out/2``; ``theta`` may be any finite real (only cos and sin enter).
    """
    u = r / r_out
    trace, det = (float(x) for x in gen.screening_invariants(kappa, theta, nu))
    disc = trace * trace - 4.0 * det
    omega_sq = _eigenvalues(trace, det, disc)

    if kappa == 0.0:
        d_r = np.asarray(gen.elastic_displacement(r, nu, R, r_out), dtype=float) + 0.0
        return Solution(r, d_r, np.zeros_like(r), "elastic", 1.0, omega_sq)

    r2 = r_out * r_out
    disc_hat = disc * r2 * r2
    if abs(disc) <= NEAR_DOUBLE_ROOT * trace * trace:
        disc_hat = _accurate_discriminant(kappa, theta, nu) * r2 * r2
    alpha, beta, regime, conditions = modal_coefficients(u, trace * r2, det * r2 * r2, disc_hat)
    condition = max(conditions)
    if not condition <= RESONANCE_CONDITION_LIMIT:
        mode = "omega_m" if conditions[0] >= conditions[1] else "omega_p"
        omega = cmath.sqrt(omega_sq[0] if mode == "omega_m" else omega_sq[1])
        raise ResonanceError(
            f"resonance: J1({mode} r_out) = 0 to working precision ({mode} r_out = {omega * r_out:.15g}, "
            f"condition {condition:.3g} > {RESONANCE_CONDITION_LIMIT:.0e}); the boundary-value problem "
            f"has no unique solution at kappa={kappa!r}, theta={theta!r}, nu={nu!r}, r_out={r_out!r}",
            mode=mode,
            omega=omega,
            condition=condition,
        )

    d_r, d_theta = _assemble(alpha, beta, kappa, theta, nu, R, r_out)
    if regime == "confluent":
        condition = max(condition, _input_condition(u, kappa, theta, nu, R, r_out, d_r, d_theta))
    # "+ 0.0" turns -0.0 into 0.0 (tidier tables and JSON; values unchanged)
    return Solution(r, np.asarray(d_r, dtype=float) + 0.0, np.asarray(d_theta, dtype=float) + 0.0, regime,
                    condition, omega_sq)


def _accurate_discriminant(kappa: float, theta: float, nu: float) -> float:
    """``tr(A)^2 - 4 det(A) = kappa^2 [(3 - nu)^2 cos^2(theta)/4 - 2 (1 - nu)]`` to full relative precision.

    Near the double root the bracket is a small difference of O(1) numbers, so in float64 it carries an
    absolute error ~eps, i.e. a relative error eps/|bracket|; the eigenvalue split, and next to a resonance
    the whole solution, inherit it.  Evaluated here from the exact input doubles at 40 digits (mpmath;
    only for ``|disc| <= NEAR_DOUBLE_ROOT tr^2``).
    """
    import mpmath

    with mpmath.workdps(40):
        k, t, n = mpmath.mpf(kappa), mpmath.mpf(theta), mpmath.mpf(nu)
        return float(k * k * ((3 - n) ** 2 * mpmath.cos(t) ** 2 / 4 - 2 * (1 - n)))


def _assemble(alpha, beta, kappa, theta, nu, R, r_out):
    """``d = s r_out^2 [alpha e_r + beta (A - tr/2) r_out^2 e_r]`` from the modal coefficients."""
    r2 = r_out * r_out
    s = float(gen.response_prefactor(nu, R, r_out)) * r2
    col_r, col_t = (float(x) for x in gen.screening_column_centered(kappa, theta, nu))
    return s * (alpha + beta * (col_r * r2)), s * beta * (col_t * r2)


def _input_condition(u, kappa, theta, nu, R, r_out, d_r, d_theta) -> float:
    """Relative condition number w.r.t. relative perturbations of ``kappa``, ``theta``, ``nu``.

    Used in the confluent regime, where the per-mode measure misses an effect: near the double root the
    split ``delta^2 = tr^2 - 4 det`` is a small difference of large numbers, so a relative change ``e`` of
    an input moves it by ``~ e tr^2``; next to a resonance (pole distance ``d``) the coefficients react to
    ``delta^2`` like ``1/d^2``, so the floor grows like ``(X/d)^2 e`` rather than ``(X/d) e``.  Estimated by
    one-sided differences with relative step :data:`CONDITION_STEP` (3 extra confluent evaluations).
    """
    norm = max(np.max(np.abs(d_r)), np.max(np.abs(d_theta)), np.finfo(float).tiny)
    r2 = r_out * r_out
    worst = 0.0
    base = (kappa, theta, nu)
    for which in range(3):
        # relative step (absolute where the input is 0, e.g. nu = 0: then rounding scales with 1, not |p|)
        p = list(base)
        p[which] += CONDITION_STEP * (abs(base[which]) if base[which] != 0 else 1.0)
        if not -1 < p[2] < 1:
            continue
        trace, det = (float(x) for x in gen.screening_invariants(*p))
        alpha, beta, _, _ = modal_coefficients(u, trace * r2, det * r2 * r2, _accurate_discriminant(*p) * r2 * r2)
        if alpha is None:  # the step reached a resonance: singular to this precision
            return math.inf
        e_r, e_t = _assemble(alpha, beta, *p, R, r_out)
        change = max(np.max(np.abs(e_r - d_r)), np.max(np.abs(e_t - d_theta))) / norm
        worst = max(worst, change / CONDITION_STEP)
    return 1.0 + worst


def displacement(r, *, kappa: float, theta: float, nu: float, R: float, r_out: float):
    """``(d_r, d_theta)`` of the flattened-sphere growth problem: the stable functional API.

    Same parameters as :func:`solve`; returns two float arrays shaped like ``r``.
    This signature is stable: other tools and checks rely on it.

    Examples
    --------
    >>> d_r, d_theta = displacement(37.5, kappa=0.026, theta=0.5235987755982988, nu=0.35, R=450.0, r_out=75.0)
    >>> d_r.shape, bool(d_theta < 0)
    ((), True)
    """
    sol = solve(r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out)
    return sol.d_r, sol.d_theta
