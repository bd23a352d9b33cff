"""Checks of :mod:`.metric`: the derivation step ``metric`` (``derive() -> Step``), run by ``oddgrowth derive``.

Every statement of :mod:`.metric` is verified here (symbolically, or numerically with mpmath), and the
paper's errata it finds are recorded.
"""

from __future__ import annotations

import sympy as sp

from .checks import Step, random_points, run_step
from .metric import (
    a_exp,
    area_of_disk,
    c_paper,
    c_sym,
    conformal_polar_metric,
    eps,
    gaussian_curvature,
    phi_expansion,
    phi_family,
    phi_paper,
    rho,
    t_angle,
)
from .symbols import R, r, r_out

__all__ = ["derive"]


def _body(step: Step) -> None:
    f = sp.Function("f")
    coords = (r, t_angle)
    # --- the general formula on known cases --------------------------------
    step.symbolic_zero(
        "metric: K of flat metric in polar coordinates is 0", lambda: gaussian_curvature(sp.diag(1, r**2), coords)
    )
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
        "metric: the paper's expression -e^{2 varphi} Lap varphi evaluated on the paper's phi is phi^2/R^2 (not "
            "constant)",
        lambda: (
            (-phi_paper() * (sp.diff(sp.log(phi_paper()) / 2, r, 2) + sp.diff(sp.log(phi_paper()) / 2, r) / r))
            - phi_paper() ** 2 / R**2
        ),
    )
    # --- the paper's phi has K = 1/R^2 --------------------------------------
    K_paper = gaussian_curvature(conformal_polar_metric(phi_paper()), coords)
    step.symbolic_zero("metric: K(phi_paper eta) = 1/R^2 for every c", lambda: K_paper - 1 / R**2)
    K_c = gaussian_curvature(conformal_polar_metric(phi_paper(c_paper())), coords)
    step.symbolic_zero(
        "metric: K of the paper's metric with c = sqrt(4 - (r_out/R)^2) is 1/R^2", lambda: K_c - 1 / R**2
    )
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
        "metric: phi_family has two independent constants (Jacobian of (phi, phi') w.r.t. (a, c) != 0), so it is "
            "the general solution",
        lambda: (
            sp.N(jac.subs({a_exp: sp.Rational(3, 2), c_sym: sp.Rational(7, 5), R: 2, r: sp.Rational(1, 3)}).det(), 30)
            != 0
        ),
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
    step.symbolic_zero(
        "metric: area integral of the paper's phi (c substituted before integrating) is pi r_out^2",
        lambda: area_c - sp.pi * r_out**2,
    )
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
        lambda: (
            expansion
            - (
                1
                + eps**2 * (sp.Rational(1, 4) - rho**2 / 2)
                + eps**4 * (sp.Rational(1, 16) - rho**2 / 4 + 3 * rho**4 / 16)
            )
        ),
        reduce=sp.expand,
    )
    dphi_exact = sp.diff(phi_c, r)
    lead_source = sp.series(
        sp.cancel(dphi_exact.subs(R, r_out / eps).subs(r, rho * r_out) * r_out), eps, 0, 4
    ).removeO()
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
        evidence="checks 'metric: K(e^{2 varphi} eta) = -e^{-2 varphi} Lap varphi' and 'metric: paper's -e^{+2 "
            "varphi} Lap "
            "varphi differs' "
        "(Christoffel -> Riemann, general varphi(r)) and 'metric: the paper's expression ... is phi^2/R^2 (not "
            "constant)'",
        kind="error",
        anchor=r"is $-e^{2\varphi\left(r\right)}\Delta \varphi\left(r\right)$",
    )
    step.erratum(
        line=208,
        paper="the constant-curvature equation and its solution with constants c_1, c_2 (equation bodies at lines "
            "208-214 are empty in the source)",
        correct="-e^{-2 varphi} Lap varphi = 1/R^2; all real radial solutions phi_a = 4 a^2 c^{2a} "
            "(r/R)^{2a-2}/((r/R)^{2a} + c^{2a})^2, "
        "a > 0; regular (phi(0) finite and non-zero) iff a = 1 (the paper's c_1 = 1)",
        evidence="checks 'metric: e^w = a R / cosh...', 'metric: first integral ...', 'metric: K(phi_family(a, "
            "c) eta) = "
            "1/R^2', "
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
