r"""Sliding (frictionless) wall: ``d_r(r_out) = 0`` and zero shear traction ``d_theta' - d_theta/r = 0`` at r_out.

Builders (sympy expressions and an mpmath evaluator of the closed form); checked in :mod:`.sliding_checks`.

* traction of a mode: ``d/dr J1(k r) - J1(k r)/r = -k J2(k r)``;
* ``r^2 L1[f] = (r^2 (f' - f/r))'``: integrating the theta equation ``L1 d_theta + kappa (sin d_r + cos d_theta) = 0``
  against ``r^2`` gives ``r_out^2 (d_theta' - d_theta/r)(r_out) = -kappa int_0^r_out r^2 (sin d_r + cos d_theta) dr``,
  so for ``kappa > 0`` the wall condition is the torque balance ``int r^2 (sin d_r + cos d_theta) dr = 0``;
* ``kappa = 0``: ``d_theta = B r`` (a rigid rotation) solves ``L1 d_theta = 0`` with zero traction for every ``B``;
  as ``kappa -> 0+`` the torque balance with the elastic ``d_r`` fixes
  ``B0 = -(1 + nu) r_out^2 tan(theta)/(48 R^2)`` (:func:`rotation_limit`), also obtained from the solvability
  condition of the ``O(kappa)`` problem (:func:`rotation_limit_from_perturbation`);
* ``theta = pi/2``: ``v = lam r/(kappa R^2) e_theta``, a pure rotation, is the exact solution;
* closed form ``v = r gamma + r G_r(A) c`` with the boundary system solved by Cramer's rule
  (:func:`closed_form_mp`; the float64 evaluation is :mod:`oddgrowth.numerics.sliding`).
"""

from __future__ import annotations

import mpmath
import sympy as sp

from . import polar
from .solution import lower_bessel
from .symbols import R, kappa, lam_of_nu, nu, r, r_out, theta

__all__ = [
    "B",
    "closed_form_mp",
    "elastic_d_r",
    "r2_L1_as_divergence",
    "rotation_limit",
    "rotation_limit_from_perturbation",
    "traction",
    "traction_of_mode",
]

B = sp.Symbol("B", real=True)  # amplitude of a rigid rotation d_theta = B r


def traction(f: sp.Expr) -> sp.Expr:
    """``f' - f/r``: twice the shear strain ``u_{r theta}`` of ``d_theta = f`` (the wall's second condition)."""
    return sp.diff(f, r) - f / r


def traction_of_mode() -> sp.Expr:
    """``traction(J1(k r)) + k J2(k r)`` (zero: the identity used by the boundary system)."""
    k = sp.Symbol("k", positive=True)
    return lower_bessel(traction(sp.besselj(1, k * r)) + k * sp.besselj(2, k * r))


def r2_L1_as_divergence(f: sp.Expr) -> sp.Expr:
    """``r^2 L1[f] - (r^2 traction(f))'`` (zero for every ``f``)."""
    return r**2 * polar.L1(f) - sp.diff(r**2 * traction(f), r)


def elastic_d_r() -> sp.Expr:
    """``d_r`` at ``kappa = 0``: ``(1 + nu) r (r_out^2 - r^2)/(16 R^2)`` (either wall: ``d_r(r_out) = 0``)."""
    return (1 + nu) * r * (r_out**2 - r**2) / (16 * R**2)


def rotation_limit() -> sp.Expr:
    """``B0``: the rotation fixed by the torque balance with the elastic ``d_r`` (the ``kappa -> 0+`` limit)."""
    torque = sp.integrate(r**2 * (sp.sin(theta) * elastic_d_r() + sp.cos(theta) * B * r), (r, 0, r_out))
    (solution,) = sp.solve(sp.Eq(torque, 0), B)
    return sp.simplify(solution)


def rotation_limit_from_perturbation() -> sp.Expr:
    """``B0`` from the ``O(kappa)`` theta equation ``L1 d1 = -(sin d_r0 + cos B r)``, regular, zero traction.

    The particular solution is a polynomial ``a3 r^3 + a5 r^5`` (``L1 r^n = (n^2 - 1) r^{n-2}``); the free
    ``C r`` has no traction, so the wall condition on ``d1`` alone fixes ``B``.
    """
    a3, a5, C = sp.symbols("a3 a5 C")
    d1 = a3 * r**3 + a5 * r**5 + C * r
    residual = sp.expand(polar.L1(d1) + sp.sin(theta) * elastic_d_r() + sp.cos(theta) * B * r)
    coeffs = sp.solve([residual.coeff(r, 1), residual.coeff(r, 3)], [a3, a5], dict=True)[0]
    wall = traction(d1.subs(coeffs)).subs(r, r_out)
    (solution,) = sp.solve(sp.Eq(wall, 0), B)
    return sp.simplify(solution)


def pure_rotation_residual() -> sp.Matrix:
    """At ``theta = pi/2``: ODE residual and wall conditions of ``v = lam r/(kappa R^2) e_theta`` (all zero)."""
    v = sp.Matrix([0, lam_of_nu * r / (kappa * R**2)])
    gamma = kappa * sp.Matrix([[0, -1], [1, 0]])
    ode = polar.D_matrix(lam_of_nu) * v.applyfunc(polar.L1) + gamma * v - sp.Matrix([polar.source_leading(), 0])
    return sp.Matrix([*ode.applyfunc(sp.simplify), v[0].subs(r, r_out), traction(v[1]).subs(r, r_out)])


# --- mpmath evaluation of the closed form (for the checks) ---------------------------------------------
def _g(w):
    """``g(w) = J1(sqrt w)/(sqrt(w)/2)``, entire (``g(0) = 1``)."""
    if w == 0:
        return mpmath.mpf(1)
    z = mpmath.sqrt(w)
    return 2 * mpmath.besselj(1, z) / z


def _k(w):
    """``k(w) = 2 g'(w) = -2 J2(sqrt w)/w`` (``k(0) = -1/4``)."""
    if w == 0:
        return mpmath.mpf(-1) / 4
    z = mpmath.sqrt(w)
    return -2 * mpmath.besselj(2, z) / w


def closed_form_mp(r_, kappa_, theta_, nu_, R_, r_out_):
    """``(d_r, d_theta)`` of the sliding wall, leading source, from the Cramer form with distinct eigenvalues.

    ``d = s r_out^2 u [beta_W A_tr e_t + A_tt P e_r] / Delta`` (hatted: ``A r_out^2``), ``W = G adj(k)``,
    ``P = E_u adj(k)``; written here in the eigenvalues ``X1 != X2`` directly.
    """
    c, s_ = mpmath.cos(theta_), mpmath.sin(theta_)
    X = kappa_ * r_out_**2
    att, atr = X * c, X * s_
    tr = X * c * (3 - nu_) / 2
    det = X**2 * (1 - nu_) / 2
    root = mpmath.sqrt(mpmath.mpc(tr**2 - 4 * det))
    X1, X2 = (tr + root) / 2, (tr - root) / 2
    u = r_ / r_out_

    def E(w):
        return (_g(w * u**2) - _g(w)) / w

    G1, G2, k1, k2, E1, E2 = _g(X1), _g(X2), _k(X1), _k(X2), E(X1), E(X2)
    omega_W, beta_W = (G1 * k2 + G2 * k1) / 2, (G1 * k2 - G2 * k1) / (X1 - X2)
    omega_P, beta_P = (E1 * k2 + E2 * k1) / 2, (E1 * k2 - E2 * k1) / (X1 - X2)
    n_rr = -(1 + nu_) * att / 4
    Delta = (omega_W - tr / 2 * beta_W) * att + beta_W * det
    S = (1 + nu_) * r_out_ / (2 * R_**2) * r_out_**2
    d_r = S * u * att * (omega_P + beta_P * n_rr) / Delta
    d_t = S * u * atr * (beta_W + att * beta_P) / Delta
    return mpmath.re(d_r), mpmath.re(d_t)
