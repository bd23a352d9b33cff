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

from .checks import Step, random_points, run_step
from .symbols import R, r, r_out

__all__ = [
    "christoffel",
    "riemann",
    "gaussian_curvature",
    "conformal_polar_metric",
    "phi_family",
    "phi_paper",
    "c_paper",
    "area_of_disk",
    "phi_expansion",
    "derive",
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
            [sp.cancel(sum(inv[a, d] * (dg[d][b][c] + dg[d][c][b] - dg[b][c][d]) for d in range(n)) / 2) for c in range(n)]
            for b in range(n)
        ]
        for a in range(n)
    ]


def riemann(metric: sp.Matrix, coords) -> list:
    """All-lower ``R_{abcd} = g_{ae} R^e_{bcd}``, ``R^a_{bcd} = d_c G^a_{db} - d_d G^a_{cb} + G^a_{ce} G^e_{db} - G^a_{de} G^e_{cb}``."""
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
        [[[sp.cancel(sum(metric[a, e] * Rup[e][b][c][d] for e in range(n))) for d in range(n)] for c in range(n)] for b in range(n)]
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


def _body(step: Step) -> None:
    f = sp.Function("f")
    coords = (r, t_angle)
    # --- the general formula on known cases --------------------------------
    step.symbolic_zero("metric: K of flat metric in polar coordinates is 0", lambda: gaussian_curvature(sp.diag(1, r**2), coords))
    a_s = sp.Symbol("a_s", positive=True)  # sphere radius
    th, ph = sp.symbols("theta_s phi_s", positive=True)
    step.symbolic_zero(
        "metric: K of the sphere metric a^2(dtheta^2 + sin^2 dphi^2) is 1/a^2",
        lambda: gaussian_curvature(sp.diag(a_s**2, a_s**2 * sp.sin(th) ** 2), (th, ph)) - 1 / a_s**2,
    )
    # --- conformal formula, derived -----------------------------------------
    varphi = f(r)
    K_conf = gaussian_curvature(conformal_polar_metric(sp.exp(2 * varphi)), coords)
    lap = sp.diff(varphi, r, 2) + sp.diff(varphi, r) / r
    step.symbolic_zero(
        "metric: K(e^{2 varphi} eta) = -e^{-2 varphi} Lap varphi (general varphi(r))",
        lambda: sp.expand(sp.powsimp(sp.expand(K_conf + sp.exp(-2 * varphi) * lap))),
        reduce=lambda e: e,
    )
    paper_K = -sp.exp(2 * varphi) * lap
    step.symbolic_true(
        "metric: paper's -e^{+2 varphi} Lap varphi differs from the derived K",
        lambda: (K_conf - paper_K).subs(varphi, r**2).doit().subs(r, sp.Rational(1, 2)) != 0,
    )
    step.symbolic_zero(
        "metric: the paper's expression -e^{2 varphi} Lap varphi evaluated on the paper's phi is phi^2/R^2 (not constant)",
        lambda: (-phi_paper() * (sp.diff(sp.log(phi_paper()) / 2, r, 2) + sp.diff(sp.log(phi_paper()) / 2, r) / r)) - phi_paper() ** 2 / R**2,
    )
    # --- the paper's phi has K = 1/R^2 --------------------------------------
    K_paper = gaussian_curvature(conformal_polar_metric(phi_paper()), coords)
    step.symbolic_zero("metric: K(phi_paper eta) = 1/R^2 for every c", lambda: K_paper - 1 / R**2)
    K_c = gaussian_curvature(conformal_polar_metric(phi_paper(c_paper())), coords)
    step.symbolic_zero("metric: K of the paper's metric with c = sqrt(4 - (r_out/R)^2) is 1/R^2", lambda: K_c - 1 / R**2)
    step.results["curvature"] = K_c
    # --- the constant-curvature family --------------------------------------
    tt = sp.Symbol("t", real=True)
    w = sp.Function("w")(tt)
    # Lap varphi in t = ln r with varphi = w - t:  r^{-2} w''; the equation -e^{-2 varphi} Lap varphi = 1/R^2
    varphi_t = (w - tt).subs(tt, sp.log(r))
    lap_t = sp.diff(varphi_t, r, 2) + sp.diff(varphi_t, r) / r
    step.symbolic_zero(
        "metric: with t = ln r, w = varphi + t, Lap varphi = r^{-2} w''(t)",
        lambda: sp.expand(lap_t - sp.diff(w, tt, 2).subs(tt, sp.log(r)) / r**2),
        reduce=lambda e: sp.expand(e.doit()),
    )
    a, t0 = sp.symbols("a t_0", positive=True)
    w_sol = sp.log(a * R / sp.cosh(a * (tt - t0)))
    step.symbolic_zero(
        "metric: e^w = a R / cosh(a (t - t0)) solves w'' = -e^{2w}/R^2",
        lambda: sp.diff(w_sol, tt, 2) + sp.exp(2 * w_sol) / R**2,
        reduce=lambda e: sp.cancel(sp.expand(e.rewrite(sp.exp))),
    )
    step.symbolic_zero(
        "metric: first integral w'^2 + e^{2w}/R^2 = a^2 > 0 (so no other real branch)",
        lambda: sp.diff(w_sol, tt) ** 2 + sp.exp(2 * w_sol) / R**2 - a**2,
        reduce=lambda e: sp.cancel(sp.expand(e.rewrite(sp.exp))),
    )
    # that solution, as phi(r) with r0 = c R, is phi_family
    phi_from_w = sp.exp(2 * w_sol).subs(tt, sp.log(r)) / r**2
    step.numeric_close(
        "metric: e^{2 w(ln r)}/r^2 with t0 = ln(cR) equals phi_family(a, c)",
        lambda a_, c_, R_, r_: sp.N(phi_from_w.subs({a: a_, t0: sp.log(c_ * R_), R: R_, r: r_}), 45),
        lambda a_, c_, R_, r_: sp.N(phi_family().subs({a_exp: a_, c_sym: c_, R: R_, r: r_}), 45),
        random_points(4, {"a": (0.3, 3.0), "c": (0.5, 2.0), "R": (1.0, 5.0), "r": (0.1, 3.0)}, seed=1),
    )
    K_fam = gaussian_curvature(conformal_polar_metric(phi_family()), coords)
    step.symbolic_zero(
        "metric: K(phi_family(a, c) eta) = 1/R^2 for all a, c",
        lambda: K_fam - 1 / R**2,
        reduce=lambda e: sp.cancel(sp.powsimp(sp.expand_power_base(sp.expand(e), force=True), force=True)),
    )
    jac = sp.Matrix([sp.log(phi_family()), sp.diff(sp.log(phi_family()), r)]).jacobian([a_exp, c_sym])
    step.symbolic_true(
        "metric: phi_family has two independent constants (Jacobian of (phi, phi') w.r.t. (a, c) != 0), so it is the general solution",
        lambda: sp.N(jac.subs({a_exp: sp.Rational(3, 2), c_sym: sp.Rational(7, 5), R: 2, r: sp.Rational(1, 3)}).det(), 30) != 0,
    )
    lead = sp.limit(phi_family() / r ** (2 * a_exp - 2), r, 0)
    step.symbolic_zero(
        "metric: phi_family ~ 4 a^2 c^{-2a} (r/R)^{2a-2} at r -> 0: finite and non-zero iff a = 1",
        lambda: lead - 4 * a_exp**2 * c_sym ** (-2 * a_exp) * R ** (2 - 2 * a_exp),
        reduce=lambda e: sp.cancel(sp.powsimp(sp.expand_power_base(e, force=True), force=True)),
    )
    step.symbolic_zero("metric: phi_family(a=1, c) is the paper's phi", lambda: phi_family(1) - phi_paper())
    # --- area and c -------------------------------------------------------------
    area = sp.cancel(area_of_disk(phi_paper()))
    step.symbolic_zero(
        "metric: area = 4 pi r_out^2 / (c^2 + (r_out/R)^2) (paper App. A)",
        lambda: area - 4 * sp.pi * r_out**2 / (c_sym**2 + (r_out / R) ** 2),
    )
    c2_solutions = sp.solve(sp.Eq(area, sp.pi * r_out**2), c_sym)
    step.symbolic_true(
        "metric: area = pi r_out^2 has the single positive root c = sqrt(4 - (r_out/R)^2) (needs R > r_out/2)",
        lambda: len(c2_solutions) == 1 and sp.cancel(c2_solutions[0] ** 2 - c_paper() ** 2) == 0,
    )
    area_c = sp.cancel(area_of_disk(phi_paper(c_paper())))
    step.symbolic_zero("metric: area integral of the paper's phi (c substituted before integrating) is pi r_out^2", lambda: area_c - sp.pi * r_out**2)
    step.results["area"] = area_c
    step.results["c"] = c_paper()
    phi_c = phi_paper(c_paper())
    step.symbolic_zero(
        "metric: phi with this c is 4(4 - eps^2)/(4 + (r/R)^2 - eps^2)^2 (paper App. A)",
        lambda: phi_c - 4 * (4 - (r_out / R) ** 2) / (4 + (r / R) ** 2 - (r_out / R) ** 2) ** 2,
    )
    step.symbolic_zero(
        "metric: area of phi(c = sqrt(4 - eps^2)) is pi r_out^2",
        lambda: area.subs(c_sym, c_paper()) - sp.pi * r_out**2,
    )
    # --- expansion in r_out/R ---------------------------------------------------
    expansion = phi_expansion(6)
    step.symbolic_zero(
        "metric: phi = 1 + eps^2 (1/4 - rho^2/2) + eps^4 (1/16 - rho^2/4 + 3 rho^4/16) + O(eps^6)",
        lambda: expansion - (1 + eps**2 * (sp.Rational(1, 4) - rho**2 / 2) + eps**4 * (sp.Rational(1, 16) - rho**2 / 4 + 3 * rho**4 / 16)),
        reduce=sp.expand,
    )
    dphi_exact = sp.diff(phi_c, r)
    lead_source = sp.series(sp.cancel(dphi_exact.subs(R, r_out / eps).subs(r, rho * r_out) * r_out), eps, 0, 4).removeO()
    step.symbolic_zero(
        "metric: phi'(r) = -r/R^2 (1 + O(eps^2)), i.e. -phi ~ const + r^2/(2 R^2) as in App. C Eq. (C1)",
        lambda: lead_source - (-rho * eps**2),
        reduce=sp.expand,
    )
    step.results["phi"] = phi_c
    step.results["phi_leading"] = 1 + (r_out**2 / 4 - r**2 / 2) / R**2
    step.results["dphi_dr_leading"] = -r / R**2
    # --- errata -----------------------------------------------------------------
    step.erratum(
        line=206,
        paper=r"Gaussian curvature of e^{2\varphi}\eta is -e^{2\varphi(r)}\Delta\varphi(r)",
        correct=r"K = -e^{-2\varphi(r)}\Delta\varphi(r)",
        evidence="checks 'metric: K(e^{2 varphi} eta) = -e^{-2 varphi} Lap varphi' and 'metric: paper's -e^{+2 varphi} Lap varphi differs' "
        "(Christoffel -> Riemann, general varphi(r)) and 'metric: the paper's expression ... is phi^2/R^2 (not constant)'",
        kind="error",
        anchor=r"is $-e^{2\varphi\left(r\right)}\Delta \varphi\left(r\right)$",
    )
    step.erratum(
        line=208,
        paper="the constant-curvature equation and its solution with constants c_1, c_2 (equation bodies at lines 208-214 are empty in the source)",
        correct="-e^{-2 varphi} Lap varphi = 1/R^2; all real radial solutions phi_a = 4 a^2 c^{2a} (r/R)^{2a-2}/((r/R)^{2a} + c^{2a})^2, "
        "a > 0; regular (phi(0) finite and non-zero) iff a = 1 (the paper's c_1 = 1)",
        evidence="checks 'metric: e^w = a R / cosh...', 'metric: first integral ...', 'metric: K(phi_family(a, c) eta) = 1/R^2', "
        "'metric: phi_family ~ ... iff a = 1'",
        kind="ambiguity",
        anchor=r"\begin{equation}",
    )


def derive() -> Step:
    """Run every App. A derivation and check; see the module docstring."""
    return run_step("metric", _body)


if __name__ == "__main__":
    for chk in derive().checks:
        print(chk.passed, f"{chk.seconds:6.2f}", chk.name, chk.detail)
