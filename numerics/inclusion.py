r"""The inflated-inclusion scene: the annulus ``r_in <= r <= r_out`` without body force, every regime, float64.

The problem
-----------
:class:`~oddgrowth.theory.growth.inclusion.Inclusion` (``r_in``, ``delta``, ``inner``) on a disk of radius
``r_out``: ``D L1 v + Gamma v = 0`` for ``v = (d_r, d_theta)`` (``D = diag(1 + lam, 1)``,
``Gamma = kappa Rot(theta)``, :mod:`oddgrowth.theory.material`), with

* at ``r_in``: ``d_r = delta``, and ``d_theta = 0`` (``inner="clamped"``) or ``d_theta' - d_theta/r = 0``
  (``inner="sliding"``);
* at ``r_out``: ``d = 0`` (``wall="clamped"``) or ``d_r = 0``, ``d_theta' - d_theta/r = 0`` (``wall="sliding"``).

The response is linear in ``delta``; everything below is per unit ``delta``, in ``u = r/r_out``, with
``A = D^{-1} Gamma r_out^2 = kappa r_out^2 [[(1 - nu) cos/2, -(1 - nu) sin/2], [sin, cos]]``.  Derived and checked
in :mod:`oddgrowth.derivations.inclusion`; the 30-digit oracle is :mod:`oddgrowth.numerics.reference_inclusion`.

The formulation: a basis normalised at the wall it decays from
----------------------------------------------------------------
For an eigenvalue ``X`` of ``A`` (``omega^2 r_out^2``) with eigenvector ``a``, ``f(u) a`` solves the system when
``L1 f = -X f``: two cylinder functions per mode, four in all.  A plain ``J1``/``Y1`` pair is the textbook basis but
for complex ``Z = sqrt(X)`` both grow like ``exp(Im Z u)``: they are nearly parallel, and at ``kappa r_out^2 = 3000``
the 4x4 wall system in that basis has condition ~1e20 where the problem's own is below 1e3
(``derivations.inclusion.plain_basis_condition``).  Here each mode gets one function that grows outward,
normalised at ``r_out``, and one that grows inward, normalised at ``r_in``; exponentially scaled, so that every
value is ``O(1)`` at its wall and below it elsewhere (with ``Z`` of ``Im Z >= 0``):

=====================  =======================================  ==================================================
eigenvalue             outward (``P``, norm at ``u = 1``)        inward (``Q``, norm at ``u = u_in``)
=====================  =======================================  ==================================================
real ``X > 0``         ``J1(Z u) / hypot(J1(Z), J2(Z))``        ``Y1(Z u) / |H1(Z u_in)|`` (``j1``, ``y1``)
real ``X < 0``         ``I1(y u) / hypot(I1(y), I2(y))``         ``K1(y u) / K1(y u_in)``, ``y = sqrt(-X)`` (``i1e``,
                                                                ``k1e``)
complex pair           ``J1(Z u) / hypot(|J1(Z)|, |J2(Z)|)``     ``H1(Z u) / |H1(Z u_in)|`` (``jve``, ``hankel1e``)
=====================  =======================================  ==================================================

(the normalisers cannot vanish: ``J1, J2`` have no common zero, ``H1`` no zero with ``Im Z >= 0``).  As
``kappa -> 0`` these become ``u`` and ``u_in/u``, the elastic modes, and the eigenvectors do not depend on
``kappa``: the basis has a regular limit, so small ``kappa`` needs no series.  A complex pair is one mode and its
conjugate (``J1(-conj z) = -conj J1(z)``, ``H1(-conj z) = conj H1(z)``): the real basis is the real and imaginary
parts of the first mode's ``P a`` and ``Q a`` (two complex Bessel calls per radius).  The wall's shear is
``(d/du - 1/u) Z1(Z u) = -Z Z2(Z u)`` (``+y I2``, ``-y K2``).

Branches (the ``regime`` reported)
----------------------------------
``"elastic"``  ``kappa r_out^2 <= KAPPA_HAT_ELASTIC`` (0 included): ``d_r = u_in (1/u - u)/(1 - u_in^2)``
    (every wall), ``d_theta = 0`` but with both walls sliding, where the rigid rotation is free at ``kappa = 0``
    and the limit ``kappa -> 0+`` is returned: ``d_theta = B r``, ``B = -delta r_in tan(theta)/(r_out^2 + r_in^2)``
    (torque balance; the generated ``inclusion_rotation_limit``).
``"series"``  both ``|X_i| <= SERIES_RADIUS``: the matrix functions ``P(A) e_j``, ``Q(A) e_j`` of the entire
    functions ``P(x; u) = 2 J1(sqrt(x) u)/sqrt(x) = sum_k c_k x^k u^(2k+1)`` and
    ``Q(x; u) = u_in [1/u + sum_k c_k x^(k+1) u^(2k+1) (h_k - log(u)/2)]`` (the inward mode with its
    ``log sqrt(x)`` removed; ``h_k = (H_k + H_{k+1})/4``, generated), ``f(A) = alpha_f + beta_f (A - m)`` with
    ``alpha``, ``beta`` from the power sums and complete symmetric polynomials of the eigenvalues (real
    recurrences in trace and determinant).  No eigenvector, no division by ``kappa`` or by ``X1 - X2``: exact through
    ``kappa -> 0`` and the double root, and ``d_theta`` (``O(kappa)``) keeps its own relative accuracy.
``"bessel"``  separated eigenvalues: the modal basis above, eigenvectors from the spectral projectors
    ``(A - X_2)/(X_1 - X_2)``.
``"confluent"``  ``|X1 - X2| <= CONFLUENT_RATIO min(|m|, 2 sqrt|m|)`` (``m`` their mean; near the double root
    ``(3 - nu)^2 cos^2 theta = 8 (1 - nu)`` the eigenvectors coalesce): the matrix functions
    ``f(A) = alpha_f + beta_f (A - m)`` of one analytic ``f`` (``J1, Y1`` of ``sqrt(x)`` for ``m > 0``, ``I1, K1`` of
    ``sqrt(-x)`` for ``m < 0``), ``beta_f`` = the divided difference by Gauss-Legendre quadrature of ``df/dx`` on the
    segment between the eigenvalues; columns ``f(A) e_r``, ``f(A) e_theta``.

Both walls sliding: for ``kappa > 0`` the outer shear condition is, given the inner one, the torque balance
``int u^2 (sin d_r + cos d_theta) du = 0`` (``[u^2 shear]_{u_in}^1 = -kappa r_out^2 x torque``); its row is used
below :data:`TORQUE_BELOW` (the shear row's condition grows like ``1/kappa``: the rotation is pinned only by the odd
coupling), integrated by composite Gauss-Legendre quadrature in ``log u``.

Conditioning and error bound
----------------------------
``condition`` is the problem's own: the sensitivity of the solution (normwise, on probe radii) to relative
perturbations of its inputs ``kappa, theta, nu, r_in/r_out``, by finite differences (as for the sliding wall).  It
sees the resonances and the ``~|Z|`` sensitivity of every oscillating or exponential mode to its argument (an
input rounded to float64 is such a perturbation), not the basis: in this basis the wall system's own condition
stays close to it (``derivations.inclusion.wall_system_condition``).  ``error_bound`` is
``ROUNDING_FACTOR x max(condition, amplification) x eps``, where ``amplification`` bounds the evaluation's own
rounding to first order: the componentwise (Skeel) condition of the 4x4 system, weighted by the coefficients and by
the cancellation between the columns.  It exceeds ``condition`` where data of the wall system matter more than the
inputs, e.g. with the inner wall clamped and the outer sliding: the rotation is pinned only by the inner clamp,
whose lever arm is ``r_in`` (shear data at the outer wall move it like ``(r_out/r_in)^2``), with a resonance at
``kappa r_out^2 cos(theta) ~ 8 (r_in/r_out)^2`` (generated ``inclusion_cs_resonance``).  Above
:data:`~.regimes.RESONANCE_CONDITION_LIMIT` :class:`~oddgrowth.theory.errors.ResonanceError` is raised
(``mode="inclusion"``).

The growth source: none.  ``source=None`` only; ``"leading"``/``"exact"`` name models of a body force the scene
does not have and are refused (one-line ``ValueError``); the result's ``source`` is ``"none"``.  ``tol`` is
accepted: there is one model and one evaluator, and ``error_bound`` says what it achieved.

Limits: ``kappa r_out^2`` to 1e6 and beyond (every function exponentially scaled; validated against the oracle to
1e5, against the closed form at high precision to 1e6); ``r_in/r_out >= MIN_INNER_RATIO``; ``nu`` in (-1, 1).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from ..theory.errors import ResonanceError
from ..theory.growth.inclusion import Inclusion
from ..theory.material import Material, eigenvalues, eigenvalues_from_invariants
from . import _generated as gen
from . import _special as special
from . import blocks
from .fields import register_solver
from .regimes import CONFLUENT_RATIO, NEAR_DOUBLE_ROOT, RESONANCE_CONDITION_LIMIT, accurate_discriminant
from .result import ROUNDING_FACTOR, Solution

__all__ = [
    "KAPPA_HAT_ELASTIC",
    "MIN_INNER_RATIO",
    "TORQUE_BELOW",
    "evaluate_inclusion",
    "inclusion_profile",
    "inclusion_response",
    "solve_inclusion",
]

EPS = float(np.finfo(float).eps)
#: ``kappa r_out^2`` at or below which the elastic limit is returned: the first-order terms are at most
#: ``kappa r_out^2 (r_out/r_in)^2 <= 1e-84`` of the solution there (far below rounding), while above it every Bessel
#: argument ``|Z| u_in >= 1e-66`` keeps ``Y2 ~ 1/z^2`` finite (no overflow), so the branches join continuously.
KAPPA_HAT_ELASTIC = 1e-100
#: Smallest ``r_in/r_out``: below it the inner clamp's pinning of the rotation (condition ``~(r_out/r_in)^2``) and
#: the inward modes' range (``Y1 ~ 1/(Z u_in)``) leave float64; the scene then is the full disk with a point force.
MIN_INNER_RATIO = 1e-8
#: Both walls sliding: the torque-balance row below this ``kappa r_out^2`` (the shear row's conditioning grows like
#: ``1/(kappa r_out^2)``), the shear row above (where the torque integral of an oscillating field would need many
#: nodes); the same switch as the spectral solver's (``chebyshev.TORQUE_BELOW``).
TORQUE_BELOW = 10.0
#: Composite Gauss-Legendre in ``s = log u`` for the torque integral: panels of at most this length ...
TORQUE_PANEL = 1.0
#: ... with this many nodes each (the integrand ``u^3 v(u)`` is entire in ``s``; with ``|Z| <= sqrt(TORQUE_BELOW)``
#: 16 nodes on a panel of length 1 integrate it to rounding: checked against the closed-form torque in the tests)
TORQUE_NODES = 16
#: The torque integral starts at ``max(u_in, TORQUE_FLOOR)``: below it the integrand (``<= u^2 max|v|``) adds less
#: than ``TORQUE_FLOOR^3 / 3`` of ``max|v|``, below rounding.
TORQUE_FLOOR = 1e-6
#: Gauss-Legendre nodes on the segment between two close eigenvalues (confluent): the segment is at most
#: ``CONFLUENT_RATIO`` of the distance over which ``f`` varies (or to its branch point), so 6 nodes give
#: ``~(CONFLUENT_RATIO/4)^12 < 1e-22``.
CONFLUENT_NODES = 6
#: ``"series"`` branch: both ``|X_i| <= SERIES_RADIUS`` (the same disk as the full-disk closed forms) ...
SERIES_RADIUS = 1.0
#: ... with this many terms: ``|c_k| = 1/(4^k k! (k+1)!)`` falls below 1e-26 at ``k = 12``; ``|log u| <= 18.5`` and the
#: harmonic numbers ``h_k < 1`` leave that far below rounding
N_SERIES = 16
#: relative input step of the finite-difference condition estimate (repeated smaller next to a resonance)
CONDITION_STEP = 1e-8
#: probe radii of the condition estimates: Chebyshev-Lobatto points of [u_in, 1] and geometric points from u_in
N_PROBE_LINEAR = 9
N_PROBE_GEOMETRIC = 8

_CONF_NODES, _CONF_WEIGHTS = np.polynomial.legendre.leggauss(CONFLUENT_NODES)
_CONF_WEIGHTS = _CONF_WEIGHTS / 2.0  # int_0^1 f'(X2 + t delta) dt = sum w_q f'(m + t_q delta/2)
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(TORQUE_NODES)
_C = np.array(gen.BESSEL_SERIES_COEFFS[:N_SERIES])
_H = np.array(gen.INCLUSION_INWARD_COEFFS[:N_SERIES])
_K = np.arange(N_SERIES)


# --------------------------------------------------------------------------------------------------------------
# the mode functions of one eigenvalue ("bessel" branch)
# --------------------------------------------------------------------------------------------------------------
class _Mode:
    """The outward and inward functions ``P, Q`` of one eigenvalue ``X`` (``L1 f = -X f`` in ``u``), normalised.

    ``kind``: ``"JY"`` (real ``X > 0``), ``"IK"`` (real ``X < 0``), ``"H"`` (complex ``X``; ``Z = i sqrt(-X)``,
    ``Im Z > 0``).  :meth:`values` and :meth:`shears` broadcast over ``u`` in ``[u_in, 1]``.
    """

    def __init__(self, X: complex, u_in: float):
        self.u_in = u_in
        self.z: float | complex
        if X.imag == 0.0 and X.real > 0.0:
            self.kind, z = "JY", math.sqrt(X.real)
            self.z = z
            zi = z * u_in
            self.norm_p = math.hypot(float(special.j1(z)), float(special.jv(2, z)))
            self.norm_q = math.hypot(float(special.j1(zi)), float(special.y1(zi)))
        elif X.imag == 0.0:
            self.kind, y = "IK", math.sqrt(-X.real)
            self.z = y
            self.norm_p = math.hypot(float(special.i1e(y)), float(special.ive(2, y)))  # x exp(-y)
            self.norm_q = float(special.k1e(y * u_in))  # x exp(+y u_in)
        else:
            self.kind = "H"
            Z = complex(1j * np.sqrt(-complex(X)))
            self.z = Z
            self.norm_p = math.hypot(abs(complex(special.jve(1, Z))), abs(complex(special.jve(2, Z))))
            self.norm_q = abs(complex(special.hankel1e(1, Z * u_in)))

    def values(self, u):
        """``(P(u), Q(u))``: real arrays (``"JY"``, ``"IK"``) or complex (``"H"``)."""
        z, u_in = self.z, self.u_in
        if self.kind == "JY":
            return special.j1(z * u) / self.norm_p, special.y1(z * u) / self.norm_q
        if self.kind == "IK":
            return (special.i1e(z * u) * np.exp(z * (u - 1.0)) / self.norm_p,
                    special.k1e(z * u) * np.exp(-z * (u - u_in)) / self.norm_q)
        zu = z * u
        p = special.jve(1, zu) * (np.exp(z.imag * (u - 1.0)) / self.norm_p)
        q = special.hankel1e(1, zu) * (np.exp(1j * z * (u - u_in)) / self.norm_q)
        return p, q

    def shears(self, u):
        """``((d/du - 1/u) P, (d/du - 1/u) Q)``: ``-Z Z2(Z u)`` (``+y I2``, ``-y K2``), normalised alike."""
        z, u_in = self.z, self.u_in
        if self.kind == "JY":
            return -z * special.jv(2, z * u) / self.norm_p, -z * special.yv(2, z * u) / self.norm_q
        if self.kind == "IK":
            return (z * special.ive(2, z * u) * np.exp(z * (u - 1.0)) / self.norm_p,
                    -z * special.kve(2, z * u) * np.exp(-z * (u - u_in)) / self.norm_q)
        zu = z * u
        return (-z * special.jve(2, zu) * (np.exp(z.imag * (u - 1.0)) / self.norm_p),
                -z * special.hankel1e(2, zu) * (np.exp(1j * z * (u - u_in)) / self.norm_q))


# --------------------------------------------------------------------------------------------------------------
# the analytic functions of the confluent branch
# --------------------------------------------------------------------------------------------------------------
class _Analytic:
    """``P(x; u)``, ``Q(x; u)`` analytic in ``x`` near the mean ``m`` of two close eigenvalues, and ``d/dx``.

    ``m > 0``: ``J1, Y1`` of ``Z = sqrt(x)`` (principal); ``m < 0``: ``I1, K1`` of ``w = sqrt(-x)``.  The
    normalisations (and exponential scales) are constants taken at ``m``, so that one function serves both
    eigenvalues and the quadrature nodes between them.
    """

    def __init__(self, m: float, u_in: float):
        self.u_in, self.positive = u_in, m > 0
        if self.positive:
            zm = math.sqrt(m)
            self.norm_p = math.hypot(float(special.j1(zm)), float(special.jv(2, zm)))
            self.norm_q = math.hypot(float(special.j1(zm * u_in)), float(special.y1(zm * u_in)))
        else:
            wm = math.sqrt(-m)
            self.wm = wm
            self.norm_p = math.hypot(float(special.i1e(wm)), float(special.ive(2, wm)))  # x exp(-wm)
            self.norm_q = float(special.k1e(wm * u_in))  # x exp(+wm u_in)

    def _scales(self, w, u):
        """``exp(Re(w) u - wm) / norm_p`` and ``exp(-w u + wm u_in) / norm_q`` (``m < 0``: ``ive``, ``kve`` scaled)."""
        return (np.exp(w.real * u - self.wm) / self.norm_p, np.exp(-w * u + self.wm * self.u_in) / self.norm_q)

    def values(self, x: complex, u, shear: bool):
        """``(P, Q)`` at ``x``, or their shears ``(d/du - 1/u)`` (complex arrays shaped like ``u``)."""
        if self.positive:
            Z = np.sqrt(complex(x))
            zu = Z * u
            if shear:
                return -Z * special.jv(2, zu) / self.norm_p, -Z * special.yv(2, zu) / self.norm_q
            return special.jv(1, zu) / self.norm_p, special.yv(1, zu) / self.norm_q
        w = np.sqrt(-complex(x))
        wu = w * u
        sp_, sq = self._scales(w, u)
        if shear:
            return w * special.ive(2, wu) * sp_, -w * special.kve(2, wu) * sq
        return special.ive(1, wu) * sp_, special.kve(1, wu) * sq

    def derivatives(self, x: complex, u, shear: bool):
        """``d/dx`` of :meth:`values`: ``d/dx = (1/2Z) d/dZ`` (``-(1/2w) d/dw``) with
        ``d/dZ J1(Zu) = u J0(Zu) - J1(Zu)/Z``, ``d/dZ [-Z J2(Zu)] = J2(Zu) - Zu J1(Zu)`` (likewise ``Y``);
        ``d/dw I1(wu) = u I0 - I1/w``, ``d/dw K1(wu) = -u K0 - K1/w``, ``d/dw [w I2] = wu I1 - I2``,
        ``d/dw [-w K2] = wu K1 + K2`` (all checked in :mod:`oddgrowth.derivations.inclusion`)."""
        if self.positive:
            Z = np.sqrt(complex(x))
            zu = Z * u
            f = 1.0 / (2.0 * Z)
            j1, y1 = special.jv(1, zu), special.yv(1, zu)
            if shear:
                return (f * (special.jv(2, zu) - zu * j1) / self.norm_p,
                        f * (special.yv(2, zu) - zu * y1) / self.norm_q)
            return (f * (u * special.jv(0, zu) - j1 / Z) / self.norm_p,
                    f * (u * special.yv(0, zu) - y1 / Z) / self.norm_q)
        w = np.sqrt(-complex(x))
        wu = w * u
        sp_, sq = self._scales(w, u)
        f = -1.0 / (2.0 * w)
        i1, k1 = special.ive(1, wu), special.kve(1, wu)
        if shear:
            return f * (wu * i1 - special.ive(2, wu)) * sp_, f * (wu * k1 + special.kve(2, wu)) * sq
        return f * (u * special.ive(0, wu) - i1 / w) * sp_, f * (-u * special.kve(0, wu) - k1 / w) * sq


# --------------------------------------------------------------------------------------------------------------
# the bases: four real vector columns, evaluable anywhere in [u_in, 1]
# --------------------------------------------------------------------------------------------------------------
def _unit_operator(theta: float, nu: float) -> np.ndarray:
    """``A / (kappa r_out^2) = D^{-1} Rot(theta)`` (generated)."""
    return np.array(gen.inclusion_unit_operator(theta, nu), dtype=float).reshape(2, 2)


def _power_sums(trace: float, det: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``(X1^j + X2^j)/2`` and the complete symmetric ``S_j(X1, X2)`` for ``j < n``, by real recurrences (no
    eigenvalue is formed: exact through the double root and ``kappa -> 0``)."""
    p, s = np.empty(n), np.empty(n)
    p[0], p[1], s[0], s[1] = 2.0, trace, 1.0, trace
    for j in range(2, n):
        p[j] = trace * p[j - 1] - det * p[j - 2]
        s[j] = trace * s[j - 1] - det * s[j - 2]
    return p / 2.0, s


class _Basis:
    """Four real solutions ``C_k(u) = (C_r, C_t)`` of the homogeneous system (see the module docstring).

    :meth:`columns` returns ``(C_r, C_t, mag)`` with shapes ``u.shape + (4,)``: the components and a bound of each
    column's size there (the scale of its rounding errors); :meth:`shears` the theta-shear ``(d/du - 1/u) C_t`` and
    its size bound.  Regimes: ``"series"`` and ``"confluent"`` are matrix functions ``f(A) b_j`` (columns
    ``(P, b_1), (P, b_2), (Q, b_1), (Q, b_2)``), ``"bessel"`` the modes ``P_i a_i, Q_i a_i``.
    """

    def __init__(self, kappa_hat: float, theta: float, nu: float, u_in: float):
        self.u_in = u_in
        unit = _unit_operator(theta, nu)
        self.A = kappa_hat * unit
        trace1, det1 = (float(x) for x in gen.screening_invariants(1.0, theta, nu))
        disc1 = trace1 * trace1 - 4.0 * det1
        if abs(disc1) <= NEAR_DOUBLE_ROOT * trace1 * trace1:
            disc1 = accurate_discriminant(1.0, theta, nu)
        xi1, xi2 = eigenvalues_from_invariants(trace1, det1, disc1)
        self.X1, self.X2 = kappa_hat * xi1, kappa_hat * xi2
        # the split |X1 - X2| from the (accurate) discriminant, not by subtraction; real, or imaginary for a pair
        root = kappa_hat * math.sqrt(abs(disc1))
        self.delta = complex(0.0, root) if disc1 < 0 else complex(root)
        self.m = kappa_hat * trace1 / 2.0
        self.trace, self.det = kappa_hat * trace1, kappa_hat * kappa_hat * det1
        self.pair = disc1 < 0
        scale = min(abs(self.m), 2.0 * math.sqrt(abs(self.m)))
        if max(abs(self.X1), abs(self.X2)) <= SERIES_RADIUS:
            self.regime = "series"
        elif abs(self.delta) <= CONFLUENT_RATIO * scale:
            self.regime = "confluent"
        else:
            self.regime = "bessel"
        if self.regime == "bessel":
            self._init_modal()
        else:
            self.N = N = self.A - self.m * np.eye(2)
            if self.regime == "series":  # e_r, e_theta: d_theta = O(kappa) keeps its relative accuracy
                self.vecs = np.eye(2)
            else:  # the range of N (~ the eigenvector) and its normal: near the double root N is nearly nilpotent
                # with |N| ~ |m|, so N e_r and N e_theta are nearly parallel and f(A) e_j would be too
                k = int(np.argmax(np.abs(N).max(axis=0)))
                b1 = N[:, k] / np.max(np.abs(N[:, k]))
                self.vecs = np.column_stack([b1, [-b1[1], b1[0]]])
            self.Nb = N @ self.vecs
            self.b_size = np.max(np.abs(self.vecs), axis=0)
            self.nb_size = np.max(np.abs(self.Nb), axis=0)
            if self.regime == "confluent":
                self.analytic = _Analytic(self.m, u_in)
                self.nodes = [self.m + t * self.delta / 2.0 for t in _CONF_NODES]
            else:
                self.sums = _power_sums(self.trace, self.det, N_SERIES + 1)

    # --- the modal basis (separated eigenvalues) ---------------------------------------------------------------
    def _init_modal(self):
        A, X1, X2 = self.A, self.X1, self.X2
        delta = X1 - X2
        proj1 = (A - X2 * np.eye(2)) / delta  # spectral projectors (complex for a pair)
        k = int(np.argmax(np.abs(proj1).max(axis=0)))
        a1 = proj1[:, k] / np.max(np.abs(proj1[:, k]))
        self.mode1 = _Mode(X1, self.u_in)
        if self.pair:
            self.vectors = (a1,)
            return
        proj2 = (X1 * np.eye(2) - A) / delta
        k2 = int(np.argmax(np.abs(proj2).max(axis=0)))
        a2 = proj2[:, k2] / np.max(np.abs(proj2[:, k2]))
        self.mode2 = _Mode(X2, self.u_in)
        self.vectors = (a1.real, a2.real)

    def _modal(self, u, shear: bool):
        if self.pair:
            (a1,) = self.vectors
            p, q = self.mode1.shears(u) if shear else self.mode1.values(u)
            pa_r, pa_t, qa_r, qa_t = p * a1[0], p * a1[1], q * a1[0], q * a1[1]
            C_r = np.stack([pa_r.real, pa_r.imag, qa_r.real, qa_r.imag], axis=-1)
            C_t = np.stack([pa_t.real, pa_t.imag, qa_t.real, qa_t.imag], axis=-1)
            ap, aq = np.abs(p), np.abs(q)
            return C_r, C_t, np.stack([ap, ap, aq, aq], axis=-1)
        a1, a2 = self.vectors
        p1, q1 = self.mode1.shears(u) if shear else self.mode1.values(u)
        p2, q2 = self.mode2.shears(u) if shear else self.mode2.values(u)
        C_r = np.stack([p1 * a1[0], p2 * a2[0], q1 * a1[0], q2 * a2[0]], axis=-1)
        C_t = np.stack([p1 * a1[1], p2 * a2[1], q1 * a1[1], q2 * a2[1]], axis=-1)
        return C_r, C_t, np.abs(np.stack([p1, p2, q1, q2], axis=-1))

    # --- the matrix functions (series, confluent) --------------------------------------------------------------
    def _series_coefficients(self, u, shear: bool):
        """``alpha_f, beta_f`` of ``P(x;u) = sum_k c_k x^k u^(2k+1)`` and ``Q(x;u) = u_in F(x;u)``,
        ``F = 1/u + sum_k c_k x^(k+1) u^(2k+1) (h_k - log(u)/2)`` (or of their shears), from the power sums:
        ``alpha = sum_j f_j (X1^j + X2^j)/2``, ``beta = sum_j f_j S_{j-1}``.  The shears ``(d/du - 1/u)``:
        ``P -> sum 2k c_k x^k u^(2k)``, ``F -> -2/u^2 + sum c_k x^(k+1) u^(2k) (2k h_k - k log(u) - 1/2)``.
        One ``(len(u), N_SERIES)`` table of powers per call (a block's at most: :mod:`.blocks`)."""
        half_p, S = self.sums
        n, k = N_SERIES, _K
        u_in = self.u_in
        flat = u.reshape(-1)
        lg = np.log(flat)[:, None] / 2.0
        powers = flat[:, None] ** (2 * k if shear else 2 * k + 1)  # u^(2k) or u^(2k+1)
        if shear:
            p_terms = powers * (2 * k * _C)
            q_terms = powers * (u_in * _C * (2 * k * _H - 0.5) - (u_in * _C * k) * (2.0 * lg))
            a_q0 = -2.0 * u_in / (flat * flat)
        else:
            p_terms = powers * _C
            q_terms = (powers * (u_in * _C)) * (_H - lg)
            a_q0 = u_in / flat
        a_p = p_terms @ half_p[:n]
        b_p = p_terms[:, 1:] @ S[: n - 1]
        a_q = q_terms @ half_p[1 : n + 1] + a_q0
        b_q = q_terms @ S[:n]
        return tuple(x.reshape(u.shape) for x in (a_p, b_p, a_q, b_q))

    def _confluent_coefficients(self, u, shear: bool):
        an = self.analytic
        v1 = an.values(self.X1, u, shear)
        v2 = [np.conj(v) for v in v1] if self.pair else an.values(self.X2, u, shear)
        a_p, a_q = (np.real(0.5 * (a + b)) for a, b in zip(v1, v2))
        b_p, b_q = np.zeros_like(u), np.zeros_like(u)
        for x, wq in zip(self.nodes, _CONF_WEIGHTS):
            d_p, d_q = an.derivatives(x, u, shear)
            b_p = b_p + wq * np.real(d_p)
            b_q = b_q + wq * np.real(d_q)
        return a_p, b_p, a_q, b_q

    def _matrix(self, u, shear: bool):
        """``f(A) b_j = alpha_f b_j + beta_f N b_j`` for ``(f, j)`` = (P, 1), (P, 2), (Q, 1), (Q, 2), with
        ``b = (e_r, e_theta)`` (series) or (range of ``N``, its normal) (confluent)."""
        coefficients = self._series_coefficients if self.regime == "series" else self._confluent_coefficients
        a_p, b_p, a_q, b_q = coefficients(u, shear)
        b, Nb = self.vecs, self.Nb
        C_r = np.stack([a_p * b[0, 0] + b_p * Nb[0, 0], a_p * b[0, 1] + b_p * Nb[0, 1],
                        a_q * b[0, 0] + b_q * Nb[0, 0], a_q * b[0, 1] + b_q * Nb[0, 1]], axis=-1)
        C_t = np.stack([a_p * b[1, 0] + b_p * Nb[1, 0], a_p * b[1, 1] + b_p * Nb[1, 1],
                        a_q * b[1, 0] + b_q * Nb[1, 0], a_q * b[1, 1] + b_q * Nb[1, 1]], axis=-1)
        ap, bp, aq, bq = (np.abs(x) for x in (a_p, b_p, a_q, b_q))
        bs, ns = self.b_size, self.nb_size
        mag = np.stack([ap * bs[0] + bp * ns[0], ap * bs[1] + bp * ns[1], aq * bs[0] + bq * ns[0],
                        aq * bs[1] + bq * ns[1]], axis=-1)
        return C_r, C_t, mag

    # --- the interface -----------------------------------------------------------------------------------------
    def columns(self, u):
        u = np.asarray(u, dtype=float)
        return self._modal(u, False) if self.regime == "bessel" else self._matrix(u, False)

    def shears(self, u):
        """``(S_t, mag)``: the theta-shear ``(d/du - 1/u) C_t`` of every column at ``u`` and its size bound."""
        u = np.asarray(u, dtype=float)
        _, S_t, mag = self._modal(u, True) if self.regime == "bessel" else self._matrix(u, True)
        return S_t, mag


@functools.lru_cache(maxsize=32)
def _torque_rule(u_in: float):
    """Nodes ``u_q`` and weights ``w_q`` with ``sum w_q g(u_q) ~ int_{u_in}^1 u^2 g(u) du`` (composite Gauss-Legendre
    in ``s = log u``, ``du = u ds``; from ``max(u_in, TORQUE_FLOOR)``)."""
    s0 = math.log(max(u_in, TORQUE_FLOOR))
    n_panels = max(1, math.ceil(-s0 / TORQUE_PANEL))
    edges = np.linspace(s0, 0.0, n_panels + 1)
    half = (edges[1:] - edges[:-1]) / 2.0
    mid = (edges[1:] + edges[:-1]) / 2.0
    s = (mid[:, None] + half[:, None] * _GL_NODES[None, :]).ravel()
    w = (half[:, None] * _GL_WEIGHTS[None, :]).ravel()
    u = np.exp(s)
    weights = w * u**3
    for arr in (u, weights):
        arr.setflags(write=False)
    return u, weights


@functools.lru_cache(maxsize=32)
def _wall_probes(u_in: float) -> np.ndarray:
    """The probes of :func:`inclusion_response`: the two walls and the geometric midpoint (a cheap amplification)."""
    probes = np.array([u_in, math.sqrt(u_in), 1.0])
    probes.setflags(write=False)
    return probes


@functools.lru_cache(maxsize=32)
def _probes(u_in: float) -> np.ndarray:
    """Probe radii of the condition estimates: Chebyshev-Lobatto points of ``[u_in, 1]`` and geometric points."""
    t = (1.0 - np.cos(np.pi * np.arange(N_PROBE_LINEAR) / (N_PROBE_LINEAR - 1))) / 2.0
    linear = u_in + (1.0 - u_in) * t
    geometric = u_in * (1.0 / u_in) ** (np.arange(1, N_PROBE_GEOMETRIC + 1) / (N_PROBE_GEOMETRIC + 1))
    probes = np.unique(np.concatenate([linear, geometric, [u_in, 1.0]]))
    probes.setflags(write=False)
    return probes


# --------------------------------------------------------------------------------------------------------------
# the wall system and its solution
# --------------------------------------------------------------------------------------------------------------
class _Setup:
    """The basis, the coefficients of the solution (per unit ``delta``), its values on the probes and the
    evaluation's amplification of rounding."""

    def __init__(self, kappa_hat: float, theta: float, nu: float, u_in: float, inner: str, wall: str,
                 probes: np.ndarray, extra: np.ndarray | None = None):
        self.basis = basis = _Basis(kappa_hat, theta, nu, u_in)
        self.regime = basis.regime
        torque = wall == "sliding" and inner == "sliding" and kappa_hat < TORQUE_BELOW
        n_probe = probes.size
        parts = [np.array([u_in, 1.0]), probes]
        n_extra = 0 if extra is None else extra.size
        if extra is not None:  # radii evaluated with the walls' columns (one basis call: inclusion_response)
            parts.append(extra)
        if torque:
            u_q, w_q = _torque_rule(u_in)
            parts.append(u_q)
        C_r, C_t, mag = basis.columns(np.concatenate(parts))
        if inner == "sliding" or (wall == "sliding" and not torque):
            S_t, S_mag = basis.shears(np.array([u_in, 1.0]))
        rows = [C_r[0], C_t[0] if inner == "clamped" else S_t[0], C_r[1]]
        mags = [mag[0], mag[0] if inner == "clamped" else S_mag[0], mag[1]]
        if wall == "clamped":
            rows.append(C_t[1])
            mags.append(mag[1])
        elif torque:
            s, c = math.sin(theta), math.cos(theta)
            q = slice(2 + n_probe + n_extra, None)
            rows.append(w_q @ (s * C_r[q] + c * C_t[q]))
            mags.append(w_q @ mag[q])
        else:
            rows.append(S_t[1])
            mags.append(S_mag[1])
        M, E = np.array(rows), np.array(mags)
        # equilibrate the rows (LU pivoting on comparable rows); the componentwise measure below is invariant
        row_scale = 1.0 / np.maximum(np.max(E, axis=1), np.finfo(float).tiny)
        M, E = M * row_scale[:, None], E * row_scale[:, None]
        b = np.array([row_scale[0], 0.0, 0.0, 0.0])
        with np.errstate(all="ignore"):
            try:
                coef = np.linalg.solve(M, b)
                inverse = np.linalg.inv(M)
            except np.linalg.LinAlgError:
                coef, inverse = np.full(4, np.nan), np.full((4, 4), np.nan)
            self.coef = coef
            # first-order rounding of the coefficients: |dc| <= eps |M^-1| (E |c| + |b|)  (Skeel)
            coef_error = np.abs(inverse) @ (E @ np.abs(coef) + np.abs(b))
            p = slice(2, 2 + n_probe)
            self.probe_values = np.concatenate([C_r[p] @ coef, C_t[p] @ coef])
            e = slice(2 + n_probe, 2 + n_probe + n_extra)
            #: ``(d_r, d_theta)`` at ``extra`` (per unit ``delta``; the same sums as :meth:`evaluate`)
            self.extra_values = (C_r[e] @ coef, C_t[e] @ coef)
            norm = np.max(np.hypot(C_r[p] @ coef, C_t[p] @ coef))
            bound = np.max(mag[p] @ (np.abs(coef) + coef_error))
        ok = np.isfinite(norm) and np.isfinite(bound) and norm > 0
        #: the relative rounding error of the evaluation in units of eps (first order, over the probes)
        self.amplification = float(bound / norm) if ok else math.inf

    def evaluate(self, u):
        """``(d_r, d_theta)`` per unit ``delta`` at ``u`` (fresh float arrays shaped like ``u``)."""
        C_r, C_t, _ = self.basis.columns(u)
        return C_r @ self.coef, C_t @ self.coef


def _input_condition(kappa_hat, theta, nu, u_in, inner, wall, base, probes) -> float:
    """``1 + max |relative change of v| / step`` over relative steps of ``kappa, theta, nu, u_in`` (as the sliding
    wall's estimate: the step shrinks next to a resonance to stay in the linear regime), at the same probe radii
    (the basis is analytic a step beyond ``u_in``)."""
    norm = float(np.max(np.abs(base)))
    if not (math.isfinite(norm) and norm > 0):
        return math.inf
    worst = 0.0
    for which in range(4):
        step, estimate = CONDITION_STEP, 0.0
        for _ in range(3):
            p = [kappa_hat, theta, nu, u_in]
            p[which] += step * (abs(p[which]) if p[which] != 0 else 1.0)
            if not (-1 < p[2] < 1 and 0 < p[3] < 1):
                break
            values = _Setup(p[0], p[1], p[2], p[3], inner, wall, probes).probe_values
            change = float(np.max(np.abs(values - base))) / norm
            if not math.isfinite(change):
                return math.inf
            estimate = change / step
            if estimate * step < 1e-2 or step < 1e-14:
                break
            step = max(1e-3 / estimate, 1e-15)
        worst = max(worst, estimate)
    return 1.0 + worst


# --------------------------------------------------------------------------------------------------------------
# the evaluator
# --------------------------------------------------------------------------------------------------------------
def inclusion_profile(u, kappa_hat: float, theta: float, nu: float, u_in: float, *, inner: str, wall: str):
    """Response per unit ``delta`` on ``u = r/r_out``: ``(d_r, d_theta, regime, condition)``.

    Parameters
    ----------
    u : ndarray
        ``r/r_out`` in ``[u_in, 1]`` (any shape; more than :data:`~.blocks.BLOCK_SIZE` values are evaluated in
        blocks, bounded work arrays).
    kappa_hat : float
        ``kappa r_out^2 >= 0``.
    theta, nu : float
        Odd phase (any finite real) and Poisson ratio in (-1, 1).
    u_in : float
        ``r_in/r_out`` in ``[MIN_INNER_RATIO, 1)``.
    inner, wall : {"clamped", "sliding"}

    Returns
    -------
    d_r, d_theta : ndarray shaped like ``u``
    regime : str
        ``"elastic"``, ``"series"``, ``"bessel"`` or ``"confluent"``.
    condition : float
        The problem's own condition number (sensitivity to relative input perturbations; inf at an exact
        resonance); the caller decides what counts as resonant.
    error_bound : float
        ``ROUNDING_FACTOR x max(condition, amplification) x eps`` (normwise relative; see the module docstring).

    Examples
    --------
    >>> d_r, d_t, regime, cond, bound = inclusion_profile(np.array([0.1, 0.5, 1.0]), 0.0, 0.3, 0.35, 0.1,
    ...                                                   inner="clamped", wall="clamped")
    >>> regime, [round(float(x), 12) for x in d_r], [float(x) for x in d_t]
    ('elastic', [1.0, 0.151515151515, 0.0], [0.0, 0.0, 0.0])
    """
    u = np.asarray(u, dtype=float)
    if kappa_hat <= KAPPA_HAT_ELASTIC:
        d_r, d_t, regime, condition = _elastic(u, theta, u_in, inner, wall)
        return d_r, d_t, regime, condition, ROUNDING_FACTOR * condition * EPS
    probes = _probes(u_in)
    setup = _Setup(kappa_hat, theta, nu, u_in, inner, wall, probes)
    amplification = max(1.0, setup.amplification)
    condition = math.inf
    if math.isfinite(amplification):
        condition = _input_condition(kappa_hat, theta, nu, u_in, inner, wall, setup.probe_values, probes)
    bound = ROUNDING_FACTOR * max(condition, amplification) * EPS
    if u.size <= blocks.BLOCK_SIZE:
        d_r, d_t = _finish(setup.evaluate(u), u, u_in, inner, wall)
        return d_r, d_t, setup.regime, condition, bound
    flat = u.reshape(-1)
    d_r, d_t = np.empty(flat.size), np.empty(flat.size)
    for part in blocks.block_slices(flat.size):
        d_r[part], d_t[part] = _finish(setup.evaluate(flat[part]), flat[part], u_in, inner, wall)
    return d_r.reshape(u.shape), d_t.reshape(u.shape), setup.regime, condition, bound


def inclusion_response(u, kappa_hat: float, theta: float, nu: float, u_in: float, *, inner: str, wall: str):
    """:func:`inclusion_profile` without the condition estimate: ``(d_r, d_theta, amplification)`` per unit
    ``delta``, for the fit (:mod:`oddgrowth.analysis.fit.inclusion`), which evaluates it thousands of times.

    The same basis, wall system and sums as :func:`inclusion_profile` (equal to rounding); what it skips is the
    finite-difference estimate of the problem's own condition (eight further wall systems, 5-10 times the cost).
    ``amplification`` is the evaluation's own rounding amplification (the componentwise condition of the wall
    system, see the module docstring), measured at the two walls only (:func:`_wall_probes`; the values at ``u`` do
    not depend on the probes): ``inf`` at an exact resonance, large next to one, so the fit can reject such points
    cheaply; at its optimum the fit takes the full condition from :func:`inclusion_profile`.

    Examples
    --------
    >>> u = np.array([0.1, 0.5, 1.0])
    >>> a = inclusion_response(u, 30.0, 1.0, 0.3, 0.1, inner="clamped", wall="clamped")
    >>> b = inclusion_profile(u, 30.0, 1.0, 0.3, 0.1, inner="clamped", wall="clamped")
    >>> bool(np.allclose(a[0], b[0], rtol=0, atol=1e-15) and np.allclose(a[1], b[1], rtol=0, atol=1e-15))
    True
    """
    u = np.asarray(u, dtype=float)
    if kappa_hat <= KAPPA_HAT_ELASTIC:
        d_r, d_t, _, condition = _elastic(u, theta, u_in, inner, wall)
        return d_r, d_t, condition
    flat = u.reshape(-1)
    setup = _Setup(kappa_hat, theta, nu, u_in, inner, wall, _wall_probes(u_in), extra=flat)
    d_r, d_t = _finish(setup.extra_values, flat, u_in, inner, wall)
    d_r, d_t = d_r.reshape(u.shape), d_t.reshape(u.shape)
    return d_r, d_t, max(1.0, setup.amplification)


def _finish(values, u, u_in, inner, wall):
    """The Dirichlet conditions imposed exactly at the walls (met to rounding by the sum), no signed zeros."""
    d_r, d_t = (np.asarray(v, dtype=float) for v in values)
    d_r[u == u_in] = 1.0
    d_r[u == 1.0] = 0.0
    if inner == "clamped":
        d_t[u == u_in] = 0.0
    if wall == "clamped":
        d_t[u == 1.0] = 0.0
    d_r += 0.0
    d_t += 0.0
    return d_r, d_t


def _elastic(u, theta, u_in, inner, wall):
    """``kappa = 0`` (and below :data:`KAPPA_HAT_ELASTIC`): generated from :mod:`oddgrowth.derivations.inclusion`."""
    d_r = np.asarray(gen.inclusion_elastic_d_r(u, u_in, 1.0), dtype=float) + 0.0
    if inner == wall == "sliding":  # the limit kappa -> 0+: the rotation of the torque balance
        slope = float(gen.inclusion_rotation_limit(theta, u_in, 1.0))
        d_t = slope * u + 0.0
        condition = 1.0 + abs(math.tan(theta))  # B ~ tan(theta): its sensitivity to theta
    else:
        d_t = np.zeros_like(u)
        condition = 1.0
    d_r[u == u_in] = 1.0
    d_r[u == 1.0] = 0.0
    return d_r, np.asarray(d_t, dtype=float), "elastic", condition


@register_solver(Inclusion)
def solve_inclusion(r: np.ndarray, material: Material, field: Inclusion, *, wall: str, source: str | None,
                    tol: float | None) -> Solution:
    """The evaluator registered for :class:`~oddgrowth.theory.growth.inclusion.Inclusion` (arguments valid, see
    :mod:`.fields`): the closed form of this module, ``source`` must be ``None`` (see the module docstring)."""
    if source is not None:
        raise ValueError(f"source={source!r} has no meaning for the inclusion scene (no body force): give no source")
    return evaluate_inclusion(r, material.kappa, material.theta, material.nu, field.r_in, field.delta,
                              float(field.r_out), inner=field.inner, wall=wall)


def evaluate_inclusion(r: np.ndarray, kappa: float, theta: float, nu: float, r_in: float, delta: float,
                       r_out: float, *, inner: str, wall: str) -> Solution:
    """The inclusion's :class:`~oddgrowth.numerics.result.Solution`, arguments valid (``r`` in ``[r_in, r_out]``).

    Raises :class:`ValueError` for ``r_in/r_out < MIN_INNER_RATIO`` and
    :class:`~oddgrowth.theory.errors.ResonanceError` when the condition exceeds
    :data:`~.regimes.RESONANCE_CONDITION_LIMIT`.

    Examples
    --------
    >>> sol = evaluate_inclusion(np.array([5.0, 75.0]), 0.026, 0.5236, 0.35, 5.0, 0.1, 75.0, inner="clamped",
    ...                          wall="clamped")
    >>> sol.regime, float(sol.d_r[0]), float(sol.d_r[1]), sol.source
    ('bessel', 0.1, 0.0, 'none')
    """
    u_in = r_in / r_out
    if not u_in >= MIN_INNER_RATIO:
        raise ValueError(f"r_in={r_in!r} is below the smallest inclusion the solver takes, "
                         f"MIN_INNER_RATIO x r_out = {MIN_INNER_RATIO * r_out!r}")
    kappa_hat = kappa * r_out * r_out
    u = r / r_out
    d_r, d_t, regime, condition, bound = inclusion_profile(u, kappa_hat, theta, nu, u_in, inner=inner, wall=wall)
    if not condition <= RESONANCE_CONDITION_LIMIT:
        raise ResonanceError(
            f"resonance of the inclusion scene: its wall system is singular to working precision (condition "
            f"{condition:.3g} > {RESONANCE_CONDITION_LIMIT:.0e}) at kappa={kappa!r}, theta={theta!r}, nu={nu!r}, "
            f"r_in={r_in!r}, r_out={r_out!r}, inner={inner!r}, wall={wall!r}",
            mode="inclusion", omega=complex(math.nan), condition=condition,
        )
    d_r *= delta
    d_t *= delta
    d_r += 0.0
    d_t += 0.0
    return Solution(r, d_r, d_t, regime, condition, eigenvalues(kappa, theta, nu), wall, "none", "closed form",
                    bound)
