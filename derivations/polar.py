r"""Axisymmetric reduction of ``Lap d + lam grad(div d - phi) + Gamma d = 0`` (paper Eq. 3).

The ansatz ``d = d_r(r) e_r + d_theta(r) e_theta`` is written in Cartesian
components, the operator is applied in Cartesian coordinates, and the result
is projected back on ``(e_r, e_theta)``.  With ``v = (d_r, d_theta)``:

.. math::  D\,L_1[v] + \Gamma v = \lambda\,\phi'(r)\,e_r,\qquad
           D = \mathrm{diag}(1+\lambda, 1),\quad L_1 = \partial_r^2 + r^{-1}\partial_r - r^{-2},

(``Gamma`` keeps the same matrix in the polar frame because it commutes with
rotations).  Source: exactly ``lam phi'(r)`` with the paper's ``phi``; to
leading order in ``r_out/R`` it is ``-lam r/R^2`` (paper App. C Eq. C1).
"""

from __future__ import annotations

import functools

import sympy as sp

from .energy import rotation
from .symbols import R, kappa, lam_of_nu, r, r_out, theta

__all__ = ["L1", "D_matrix", "ode_residual", "polar_operator", "source_exact", "source_leading"]

lam = sp.Symbol("lambda", positive=True)  # kept symbolic here; lam = (1 + nu)/(1 - nu)


def L1(f: sp.Expr) -> sp.Expr:
    """``f'' + f'/r - f/r^2`` (the radial part of the vector Laplacian on e_r, e_theta components)."""
    return sp.diff(f, r, 2) + sp.diff(f, r) / r - f / r**2


def D_matrix(lam_value=lam) -> sp.Matrix:
    return sp.diag(1 + lam_value, 1)


def ode_residual(v: sp.Matrix, dphi: sp.Expr, lam_value=lam, Gamma=None) -> sp.Matrix:
    """``D L1[v] + Gamma v - lam phi' e_r`` for a column ``v = (d_r, d_theta)``."""
    Gamma = kappa * rotation(theta) if Gamma is None else Gamma
    return D_matrix(lam_value) * v.applyfunc(L1) + Gamma * v - sp.Matrix([lam_value * dphi, 0])


@functools.cache
def polar_operator():
    """``(F_r, F_theta, angle_free, d_r, d_theta, phi)`` of ``Lap d + lam grad(div d - phi) + Gamma d``.

    The Cartesian operator is applied to the axisymmetric ansatz and projected on ``e_r``, ``e_theta``.
    The polar angle enters through the rational parametrisation ``cos = (1 - q^2)/(1 + q^2)``,
    ``sin = 2q/(1 + q^2)``, so that its disappearance is an exact rational identity (``cancel``), not a
    trigonometric simplification whose run time depends on term order.  ``F_r``, ``F_theta`` are returned
    at ``q = 0``; ``angle_free`` says whether they are the same for every ``q``.
    """
    x, y = sp.symbols("x y", real=True)
    q = sp.Symbol("q", real=True)
    d_r, d_t, phi = sp.Function("d_r"), sp.Function("d_theta"), sp.Function("phi")
    rho = sp.sqrt(x**2 + y**2)
    dx = d_r(rho) * x / rho - d_t(rho) * y / rho
    dy = d_r(rho) * y / rho + d_t(rho) * x / rho
    div = sp.diff(dx, x) + sp.diff(dy, y)
    lapv = lambda f: sp.diff(f, x, 2) + sp.diff(f, y, 2)  # noqa: E731
    F = sp.Matrix([lapv(dx) + lam * sp.diff(div - phi(rho), x), lapv(dy) + lam * sp.diff(div - phi(rho), y)])
    F = F + kappa * rotation(theta) * sp.Matrix([dx, dy])
    Fr, Ft = (F[0] * x + F[1] * y) / rho, (-F[0] * y + F[1] * x) / rho

    def to_polar(e):
        e = e.replace(lambda a: a.is_Pow and a.base == x**2 + y**2, lambda a: r ** (2 * a.exp)).doit()
        return sp.cancel(e.subs({x: r * (1 - q**2) / (1 + q**2), y: r * 2 * q / (1 + q**2)}))

    Fr_q, Ft_q = to_polar(Fr), to_polar(Ft)
    Fr0, Ft0 = sp.expand(Fr_q.subs(q, 0)), sp.expand(Ft_q.subs(q, 0))
    angle_free = sp.cancel(Fr_q - Fr0) == 0 and sp.cancel(Ft_q - Ft0) == 0
    return Fr0, Ft0, angle_free, d_r(r), d_t(r), phi(r)


def source_exact() -> sp.Expr:
    """``lam phi'(r) = -16 lam c^2 r / (R^2 (c^2 + (r/R)^2)^3)``, ``c^2 = (2 - r_out/R)(2 + r_out/R)`` (checked "
        "in :func:`derive`)."""
    c2 = (2 - r_out / R) * (2 + r_out / R)
    return -16 * lam_of_nu * c2 * r / (R**2 * (c2 + (r / R) ** 2) ** 3)


def source_leading() -> sp.Expr:
    """Leading order in ``r_out/R``: ``-lam r / R^2``."""
    return -lam_of_nu * r / R**2
