r"""Solution of the axisymmetric system ``D L1[v] + Gamma v = -lam r/R^2 e_r``, ``v(r_out) = 0`` (App. C).

Notation: ``lam = (1 + nu)/(1 - nu)``, ``D = diag(1 + lam, 1)``,
``Gamma = kappa Rot(theta)``, ``A = D^{-1} Gamma``; every formula is written
in ``nu`` (``1 + lam = 2/(1 - nu)``) so that nothing overflows as ``nu -> 1``.

* ``L1[J1(omega r)] = -omega^2 J1(omega r)``, so ``J1(omega r) a`` solves the
  homogeneous system iff ``(A - omega^2) a = 0``: ``omega^2`` is an
  eigenvalue of ``A``, ``trace A = kappa cos(theta) (3 - nu)/2``,
  ``det A = kappa^2 (1 - nu)/2``, i.e.
  ``omega_mp^2 = (kappa/4) [(3 - nu) cos(theta) -+ sqrt((3 - nu)^2 cos^2(theta) - 8 (1 - nu))]``
  = the paper's formula exactly when its undefined ``lambda`` is ``lam``;
  eigenvector ``a(w) = (w - kappa cos(theta), kappa sin(theta))``.
* particular solution ``v = r gamma``, ``Gamma gamma = -(lam/R^2) e_r``;
* closed form, with no ``1/kappa`` cancellation:
  ``v(r) = s h_r(A) e_r``, ``s = (1 + nu) r_out/(2 R^2)``,
  ``h_r(x) = (J1(sqrt(x) r)/J1(sqrt(x) r_out) - r/r_out)/x`` (entire in ``x``
  away from the resonances ``J1(sqrt(x) r_out) = 0``); for distinct roots
  ``h(A) = [h(w_p)(A - w_m) - h(w_m)(A - w_p)]/(w_p - w_m)`` (Sylvester), at the
  double root ``h(A) = h(w) + h'(w)(A - w)``;
* ``kappa -> 0``: ``h(A) = sum_k h_k A^k`` gives the elastic
  ``d_r = (1 + nu) r (r_out^2 - r^2)/(16 R^2)`` and the corrections in ``kappa``.
"""

from __future__ import annotations

import functools

import mpmath
import sympy as sp

from . import polar
from .energy import rotation
from .symbols import R, kappa, lam_of_nu, nu, r, r_out, theta

__all__ = [
    "A_matrix",
    "bessel_series_coeffs",
    "closed_form",
    "closed_form_mp",
    "h_series",
    "mode_vector",
    "omega_sq",
    "omega_sq_paper",
    "paper_solution_mp",
    "particular_slope",
    "response_prefactor",
    "screening_invariants",
    "small_kappa_series",
]

w = sp.Symbol("w")  # an eigenvalue omega^2 of A
lam_paper = sp.Symbol("lambda")  # the paper's undefined lambda (App. C)


def lower_bessel(expr: sp.Expr) -> sp.Expr:
    """Rewrite every ``besselj(n, z)`` with integer ``n >= 2`` through ``J_n = 2(n-1)/z J_{n-1} - J_{n-2}``."""
    while True:
        new = expr.replace(
            lambda e: isinstance(e, sp.besselj) and e.args[0].is_Integer and e.args[0] >= 2,
            lambda e: (
                2 * (e.args[0] - 1) / e.args[1] * sp.besselj(e.args[0] - 1, e.args[1])
                - sp.besselj(e.args[0] - 2, e.args[1])
            ),
        )
        if new == expr:
            return expr
        expr = new


def A_matrix() -> sp.Matrix:
    """``A = D^{-1} Gamma`` in terms of ``nu``."""
    return sp.cancel(polar.D_matrix(lam_of_nu).inv() * kappa * rotation(theta)).applyfunc(sp.cancel)


def screening_invariants():
    A = A_matrix()
    return sp.factor(A.trace()), sp.factor(sp.trigsimp(A.det()))


def omega_sq():
    """``(omega_m^2, omega_p^2)`` in terms of ``nu`` (principal square root)."""
    disc = (3 - nu) ** 2 * sp.cos(theta) ** 2 - 8 * (1 - nu)
    return kappa / 4 * ((3 - nu) * sp.cos(theta) - sp.sqrt(disc)), kappa / 4 * (
        (3 - nu) * sp.cos(theta) + sp.sqrt(disc)
    )


def omega_sq_paper(lam_value=lam_paper):
    """The squares of paper App. C's ``omega_m``, ``omega_p`` (``sqrt(a)^2 = a`` on every branch)."""
    pre = kappa / (2 * (lam_value + 1))
    root = sp.sqrt((lam_value + 2) ** 2 * sp.cos(theta) ** 2 - 4 * (lam_value + 1))
    return pre * ((lam_value + 2) * sp.cos(theta) - root), pre * ((lam_value + 2) * sp.cos(theta) + root)


def mode_vector(wsq=w) -> sp.Matrix:
    """Eigenvector of ``A`` for eigenvalue ``wsq``: ``(wsq - kappa cos(theta), kappa sin(theta))``."""
    return sp.Matrix([wsq - kappa * sp.cos(theta), kappa * sp.sin(theta)])


def particular_slope() -> sp.Matrix:
    """``gamma`` with ``Gamma gamma = -(lam/R^2) e_r``: ``-(lam/(kappa R^2)) (cos(theta), -sin(theta))``."""
    return (-(lam_of_nu / (kappa * R**2)) * rotation(-theta) * sp.Matrix([1, 0])).applyfunc(
        sp.factor
    )  # Rot(theta)^-1 = Rot(-theta)


def response_prefactor() -> sp.Expr:
    """``s = lam r_out / ((1 + lam) R^2) = (1 + nu) r_out / (2 R^2)``."""
    return sp.factor(sp.cancel(lam_of_nu * r_out / ((1 + lam_of_nu) * R**2)))


@functools.cache
def bessel_series_coeffs(n: int = 30) -> tuple:
    """Exact ``c_k``, ``J1(sqrt(w))/(sqrt(w)/2) = sum_k c_k w^k``, from the Frobenius recurrence of ``4 w g'' + 8 "
        "g' + g = 0``."""
    coeffs = [sp.Integer(1)]
    for k in range(n - 1):
        coeffs.append(-coeffs[-1] / (4 * (k + 1) * (k + 2)))
    return tuple(coeffs)


def _g_poly(arg, n):
    return sum(c * arg**k for k, c in enumerate(bessel_series_coeffs(n)))


@functools.cache
def h_series(order: int = 3) -> tuple:
    """Taylor coefficients ``h_k(r)``, ``h_r(x) = sum_k h_k x^k``, ``k < order`` (polynomials in ``r``, ``r_out``)."""
    x = sp.Symbol("x")
    n = order + 2
    ratio = sp.series(_g_poly(x * r**2, n) / _g_poly(x * r_out**2, n), x, 0, order + 1).removeO()
    h = sp.expand(r / r_out * sp.expand(ratio - 1) / x)
    return tuple(sp.factor(h.coeff(x, k)) for k in range(order))


@functools.cache
def small_kappa_series(order: int = 3):
    """``((d_r0, d_r1, d_r2), (d_t0, d_t1, d_t2))``: coefficients of ``kappa^k`` in ``d_r``, ``d_theta``."""
    A1 = A_matrix() / kappa
    s = response_prefactor()
    hk = h_series(order)
    cols = [(A1**k * sp.Matrix([1, 0])).applyfunc(sp.cancel) for k in range(order)]
    d_r = tuple(sp.factor(s * hk[k] * cols[k][0]) for k in range(order))
    d_t = tuple(sp.factor(s * hk[k] * cols[k][1]) for k in range(order))
    return d_r, d_t


def _h_of(wsq, rr=r):
    z = sp.sqrt(wsq)
    return (sp.besselj(1, z * rr) / sp.besselj(1, z * r_out) - rr / r_out) / wsq


def closed_form():
    """``(d_r, d_theta)`` = ``s h_r(A) e_r`` with the Sylvester formula (distinct roots), as sympy expressions."""
    A = A_matrix()
    wm, wp = omega_sq()
    s = response_prefactor()
    hm, hp = _h_of(wm), _h_of(wp)
    d_r = s * (hp * (A[0, 0] - wm) - hm * (A[0, 0] - wp)) / (wp - wm)
    d_t = s * (hp - hm) * A[1, 0] / (wp - wm)
    return d_r, d_t


# --- mpmath evaluation (the oracle) -------------------------------------------------
def _A_mp(kappa_, theta_, nu_):
    c, s_ = mpmath.cos(theta_), mpmath.sin(theta_)
    return (kappa_ * (1 - nu_) * c / 2, -kappa_ * (1 - nu_) * s_ / 2, kappa_ * s_, kappa_ * c)


def _h_mp(x, r_, r_out_):
    z = mpmath.sqrt(x)
    return (mpmath.besselj(1, z * r_) / mpmath.besselj(1, z * r_out_) - r_ / r_out_) / x


def _dh_mp(x, r_, r_out_):
    """``d h_r/dx`` in closed form, through ``dPsi/dZ = [u J0(Zu) - Psi J0(Z)]/J1(Z)``."""
    z = mpmath.sqrt(x)
    J0o, J1o = mpmath.besselj(0, z * r_out_), mpmath.besselj(1, z * r_out_)
    F = mpmath.besselj(1, z * r_) / J1o
    dF_dz = (r_ * mpmath.besselj(0, z * r_) - r_out_ * F * J0o) / J1o
    return (dF_dz / (2 * z) * x - (F - r_ / r_out_)) / x**2


def closed_form_mp(r_, kappa_, theta_, nu_, R_, r_out_, double_root=False):
    """``(d_r, d_theta)`` at mpmath precision; ``double_root=True`` uses the confluent formula at ``w = trace/2``."""
    a11, _, a21, a22 = _A_mp(kappa_, theta_, nu_)
    s = (1 + nu_) * r_out_ / (2 * R_**2)
    tr, det = a11 + a22, a11 * a22 - _ * a21
    if double_root:
        w0 = tr / 2
        h0 = _h_mp(w0, r_, r_out_)
        h1 = _dh_mp(w0, r_, r_out_)
        return s * (h0 + h1 * (a11 - w0)), s * h1 * a21
    root = mpmath.sqrt(mpmath.mpc(tr**2 - 4 * det))
    wm, wp = (tr - root) / 2, (tr + root) / 2
    hm, hp = _h_mp(wm, r_, r_out_), _h_mp(wp, r_, r_out_)
    return s * (hp * (a11 - wm) - hm * (a11 - wp)) / (wp - wm), s * (hp - hm) * a21 / (wp - wm)


def paper_solution_mp(r_, kappa_, theta_, nu_, R_, r_out_):
    """Paper App. C ``d_r``, ``d_theta``, ``C``, ``omega_m``, ``omega_p`` as printed, ``lambda = (1+nu)/(1-nu)``, "
        "principal roots."""
    lam = (1 + nu_) / (1 - nu_)
    pre = mpmath.sqrt(kappa_ / (2 * (lam + 1)))
    root = mpmath.sqrt(mpmath.mpc((lam + 2) ** 2 * mpmath.cos(theta_) ** 2 - 4 * (lam + 1)))
    om = pre * mpmath.sqrt((lam + 2) * mpmath.cos(theta_) - root)
    op = pre * mpmath.sqrt((lam + 2) * mpmath.cos(theta_) + root)
    J = lambda z: mpmath.besselj(1, z)  # noqa: E731
    k2 = kappa_**2
    C = (k2 - om**2 * op**2) / (
        R_**2 * kappa_ * om**2 * op**2 * (om**2 - op**2) * (k2 + om**2 * op**2) * J(om * r_out_) * J(op * r_out_)
    )
    d_r = (
        C
        / kappa_
        * (
            J(om * r_out_) * (k2 * (op**4 - om**4) * J(op * r_out_) * r_ + r_out_ * om**4 * (k2 - op**4) * J(op * r_))
            - r_out_ * op**4 * (k2 - om**4) * J(op * r_out_) * J(om * r_)
        )
    )
    d_t = (
        C
        * mpmath.sqrt((k2 - om**4) * (k2 - op**4))
        * (
            J(om * r_out_) * ((om**2 - op**2) * J(op * r_out_) * r_ - r_out_ * om**2 * J(op * r_))
            + r_out_ * op**2 * J(op * r_out_) * J(om * r_)
        )
    )
    return d_r, d_t


def critical_theta_mp(nu_):
    """``theta_c`` in ``(0, pi/2)`` with ``(3 - nu)^2 cos^2(theta_c) = 8 (1 - nu)`` (double root)."""
    return mpmath.acos(mpmath.sqrt(8 * (1 - nu_)) / (3 - nu_))
