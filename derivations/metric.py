r"""Growth metric of App. A: curvature, the constant-curvature family, area, ``c``, small-``r_out/R`` source.

Growth assigns the reference metric ``g0 = phi(r) eta`` (``eta`` the flat
metric, in polar coordinates ``diag(1, r^2)``).  Its Gaussian curvature is
computed here from the general formula -- Christoffel symbols, Riemann tensor,
``K = R_{r theta r theta} / det g`` -- and *not* from a conformal shortcut;
the conformal formula ``K = -e^{-2 varphi} Lap varphi`` (``phi = e^{2 varphi}``)
is then a derived, checked result.

Constant curvature ``1/R^2``: with ``t = ln r`` and ``w = varphi + t`` the
equation ``-e^{-2 varphi} Lap varphi = 1/R^2`` becomes ``w'' = -e^{2w}/R^2``,
whose first integral ``E = w'^2 + e^{2w}/R^2`` is positive, so every real
solution is ``e^w = a R / cosh(a (t - t0))``, i.e. (``r0 = c R``)

.. math::  \phi_a(r) = \frac{4 a^2 c^{2a} (r/R)^{2a-2}}{\big((r/R)^{2a} + c^{2a}\big)^2},
           \qquad a > 0,\ c > 0.

``phi_a(0)`` is finite and non-zero only for ``a = 1`` (the paper's
``c_1 = 1``), which leaves the one-parameter family of paper Eq. (4).
"""

from __future__ import annotations

import sympy as sp

from .symbols import R, r, r_out

__all__ = [
    "area_of_disk",
    "c_paper",
    "christoffel",
    "conformal_polar_metric",
    "gaussian_curvature",
    "phi_expansion",
    "phi_family",
    "phi_paper",
    "riemann",
]

t_angle = sp.Symbol("vartheta", real=True)  # polar angle of the coordinates (not the odd phase)
a_exp = sp.Symbol("a", positive=True)  # exponent of the constant-curvature family (paper's c_1)
c_sym = sp.Symbol("c", positive=True)  # the family parameter (paper's c_2)
eps = sp.Symbol("epsilon", positive=True)  # r_out / R
rho = sp.Symbol("rho", positive=True)  # r / r_out


def christoffel(metric: sp.Matrix, coords) -> list:
    """``Gamma^a_{bc}`` of ``metric`` (a symmetric sympy Matrix) in ``coords``; nested list ``[a][b][c]``."""
    n = len(coords)
    inv = metric.inv()
    dg = [[[sp.diff(metric[i, j], coords[k]) for k in range(n)] for j in range(n)] for i in range(n)]
    return [
        [
            [
                sp.cancel(sum(inv[a, d] * (dg[d][b][c] + dg[d][c][b] - dg[b][c][d]) for d in range(n)) / 2)
                for c in range(n)
            ]
            for b in range(n)
        ]
        for a in range(n)
    ]


def riemann(metric: sp.Matrix, coords) -> list:
    """All-lower ``R_{abcd} = g_{ae} R^e_{bcd}``, ``R^a_{bcd} = d_c G^a_{db} - d_d G^a_{cb} + G^a_{ce} G^e_{db} - "
        "G^a_{de} G^e_{cb}``."""
    n = len(coords)
    G = christoffel(metric, coords)

    def up(a, b, c, d):
        return (
            sp.diff(G[a][d][b], coords[c])
            - sp.diff(G[a][c][b], coords[d])
            + sum(G[a][c][e] * G[e][d][b] - G[a][d][e] * G[e][c][b] for e in range(n))
        )

    Rup = [[[[up(a, b, c, d) for d in range(n)] for c in range(n)] for b in range(n)] for a in range(n)]
    return [
        [
            [[sp.cancel(sum(metric[a, e] * Rup[e][b][c][d] for e in range(n))) for d in range(n)] for c in range(n)]
            for b in range(n)
        ]
        for a in range(n)
    ]


def gaussian_curvature(metric: sp.Matrix, coords) -> sp.Expr:
    """Gaussian curvature of a 2D metric, ``K = R_{1212} / det g`` (general formula)."""
    if metric.shape != (2, 2):
        raise ValueError(f"metric.shape={metric.shape} is not (2, 2)")
    return sp.cancel(riemann(metric, coords)[0][1][0][1] / metric.det())


def conformal_polar_metric(phi: sp.Expr) -> sp.Matrix:
    """``phi(r) * eta`` in polar coordinates ``(r, vartheta)``."""
    return sp.Matrix([[phi, 0], [0, phi * r**2]])


def phi_family(a=a_exp, c=c_sym) -> sp.Expr:
    """All radial metrics of curvature ``1/R^2`` (see module docstring); ``a = 1`` is the regular one."""
    x = r / R
    return 4 * a**2 * c ** (2 * a) * x ** (2 * a - 2) / (x ** (2 * a) + c ** (2 * a)) ** 2


def phi_paper(c=c_sym) -> sp.Expr:
    """Paper Eq. (4): ``4 c^2 / (c^2 + (r/R)^2)^2``."""
    return 4 * c**2 / (c**2 + (r / R) ** 2) ** 2


def c_paper() -> sp.Expr:
    """Paper Eq. (4): ``c = sqrt(4 - (r_out/R)^2)``."""
    return sp.sqrt(4 - (r_out / R) ** 2)


def area_of_disk(phi: sp.Expr) -> sp.Expr:
    """Reference area ``int_0^{r_out} int_0^{2 pi} sqrt(det g0) dvartheta dr`` with ``sqrt(det g0) = phi r``."""
    return sp.integrate(2 * sp.pi * phi * r, (r, 0, r_out))


def phi_expansion(order: int = 6) -> sp.Expr:
    """``phi`` with the area-preserving ``c`` as a series in ``epsilon = r_out/R`` at fixed ``rho = r/r_out``."""
    expr = phi_paper(c_paper()).subs({R: r_out / eps}).subs({r: rho * r_out})
    return sp.series(sp.cancel(expr), eps, 0, order).removeO()
