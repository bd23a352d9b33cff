r"""Energy functional of App. B -> Euler-Lagrange equations -> equilibrium equation in ``d`` alone.

Cartesian coordinates ``(x, y)``, flat metric ``eta = I``.  Fields: the
displacement ``d = (d1, d2)``, the traceless symmetric anelastic strain
``q = [[q11, q12], [q12, -q11]]`` and the given growth field ``phi``.

* total strain ``u = (grad d + grad d^T)/2`` (linearised ``(g - eta)/2``);
* elastic strain, App. B Eq. (B1): ``u_el = (g - g0 - q)/2 = u - (phi - 1) eta/2 - q/2``;
* ``A^{abcd} = nu Y/(1 - nu^2) (eta^{ab} eta^{cd} + (1 - nu)/(2 nu) (eta^{ac} eta^{bd} + eta^{ad} eta^{bc}))``;
* ``Q^{ab} = eps^{am} eps^{bn} q_mn`` (``= -q`` for traceless ``q``), ``P^a = d_b Q^{ab}``;
* ``U = A u_el u_el / 2 - Y q:q / (8 (1 + nu)) + P.P / (2 kappa_p)`` (``Lambda_P = eta/kappa_p``).

Derived (each a recorded check): the ``q``-independent local cost of ``q``
cancels exactly; varying ``d`` gives ``Lap d + lam grad(div d - phi) + P = 0``
with ``lam = (1 + nu)/(1 - nu)``; varying ``q`` gives
``(d1,1 - d2,2) + 2 (1 + nu)/(Y kappa_p) Lap q11 = 0`` and
``(d1,2 + d2,1) + 2 (1 + nu)/(Y kappa_p) Lap q12 = 0``; hence
``Lap(P - mu kappa_p d) = 0`` with ``mu = Y/(2 (1 + nu))``, and in the gauge
``P = mu kappa_p d`` the equation in ``d`` alone is
``Lap d + lam grad(div d - phi) + mu kappa_p d = 0``.  The odd extension
replaces ``mu kappa_p I`` by ``Gamma = kappa Rot(theta)``.
"""

from __future__ import annotations

import functools

import sympy as sp
from sympy.calculus.euler import euler_equations

from .symbols import Y, kappa_p, nu

__all__ = ["P_over_d", "energy_density", "euler_lagrange", "fields", "rotation"]

x, y = sp.symbols("x y", real=True)
X = (x, y)


@functools.cache
def fields():
    """``(d1, d2, q11, q12, phi)`` as functions of ``(x, y)``."""
    return tuple(sp.Function(n)(x, y) for n in ("d1", "d2", "q11", "q12", "phi"))


def _tensors():
    d1, d2, q11, q12, phi = fields()
    d = sp.Matrix([d1, d2])
    grad_d = sp.Matrix(2, 2, lambda i, j: sp.diff(d[j], X[i]))  # (grad d)_{ij} = d_i d_j
    u = (grad_d + grad_d.T) / 2
    q = sp.Matrix([[q11, q12], [q12, -q11]])
    return d, u, q, phi


def elastic_tensor(a, b, c, e):
    """App. B ``A^{abcd}`` with ``eta = I``, exactly as printed (the ``1/nu`` cancels)."""
    k = lambda i, j: 1 if i == j else 0  # noqa: E731
    return sp.cancel(
        nu * Y / (1 - nu**2) * (k(a, b) * k(c, e) + (1 - nu) / (2 * nu) * (k(a, c) * k(b, e) + k(a, e) * k(b, c)))
    )


def levi_civita(a, b):
    return sp.LeviCivita(a, b)


def dipole_density(q: sp.Matrix) -> sp.Matrix:
    """``P^a = d_b Q^{ab}``, ``Q^{ab} = eps^{am} eps^{bn} q_mn``."""
    Q = sp.Matrix(
        2, 2, lambda a, b: sum(levi_civita(a, m) * levi_civita(b, n) * q[m, n] for m in range(2) for n in range(2))
    )
    return sp.Matrix([sum(sp.diff(Q[a, b], X[b]) for b in range(2)) for a in range(2)]), Q


HALF = sp.Rational(1, 2)


def energy_density(growth_factor=HALF, q_factor=HALF) -> sp.Expr:
    """``U`` with ``u_el = u - growth_factor (phi - 1) eta - q_factor q``.

    App. B Eq. (B1) is ``growth_factor = q_factor = 1/2``; the main text
    (line 105) writes ``1`` for both.
    """
    _, u, q, phi = _tensors()
    u_el = u - growth_factor * (phi - 1) * sp.eye(2) - q_factor * q
    P, _ = dipole_density(q)
    U_el = (
        sum(
            elastic_tensor(a, b, c, e) * u_el[a, b] * u_el[c, e]
            for a in range(2)
            for b in range(2)
            for c in range(2)
            for e in range(2)
        )
        / 2
    )
    U_q = -Y / (8 * (1 + nu)) * sum(q[a, b] ** 2 for a in range(2) for b in range(2))
    U_p = (P.T * P)[0] / (2 * kappa_p)
    return sp.expand(U_el + U_q + U_p)


@functools.cache
def euler_lagrange(growth_factor=HALF, q_factor=HALF):
    """Euler-Lagrange expressions (``= 0``) for ``d1, d2, q11, q12``, in that order."""
    d1, d2, q11, q12, _ = fields()
    eqs = euler_equations(energy_density(growth_factor, q_factor), [d1, d2, q11, q12], X)
    return tuple(sp.expand(e.lhs - e.rhs) for e in eqs)


def lap(f):
    return sp.diff(f, x, 2) + sp.diff(f, y, 2)


def P_over_d() -> sp.Expr:
    """The constant ``P = (P_over_d) d`` after eliminating ``q``: ``Y kappa_p / (2 (1 + nu))``."""
    return Y * kappa_p / (2 * (1 + nu))


def rotation(angle) -> sp.Matrix:
    """``Rot(angle) = [[cos, -sin], [sin, cos]]`` (main text Eq. 5)."""
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])
