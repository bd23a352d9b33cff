"""Checks of :mod:`.fields`: the derivation step ``fields`` (``derive() -> Step``), run by ``oddgrowth derive``."""

from __future__ import annotations

import sympy as sp

from . import metric, polar, sliding
from .checks import Step, random_points, run_step
from .fields import (
    bump_profile,
    bump_profile_series_coeffs,
    bump_torque,
    bump_torque_series_coeffs,
    curvature_of,
    e1,
    elastic_d_r,
    elastic_residual,
    gaussian_B0_blocks,
    gaussian_B0_closed,
    gaussian_curvature_closed,
    gaussian_elastic_blocks,
    gaussian_elastic_closed,
    phi_gaussian,
    phi_scaled_sphere,
    phi_uniform,
    rotation_limit,
    scaled_sphere_curvature_closed,
    source,
    sphere_exact_elastic_blocks,
    sphere_exact_elastic_closed,
    total_curvature,
    with_helpers_defined,
    x_bump,
)
from .symbols import A_amp, E_amp, R, lam_of_nu, nu, r, r_out, theta, width

__all__ = ["derive"]

_G, _H = sp.symbols("G H", positive=True)  # exp(-r^2/(2 w^2)), exp(-r_out^2/(2 w^2))


def _exp_free(e: sp.Expr) -> sp.Expr:
    """``e`` with every ``exp(-(m r^2 + n r_out^2)/(2 w^2))`` written as ``G^m H^n`` (``G = exp(-r^2/(2w^2))``,
    ``H = exp(-r_out^2/(2w^2))``), so that ``cancel`` decides whether a rational function of them is zero."""

    def as_powers(a):
        arg = sp.expand(-2 * width**2 * a.args[0])
        m, n = arg.coeff(r, 2), arg.coeff(r_out, 2)
        if sp.expand(arg - m * r**2 - n * r_out**2) != 0:
            return a
        return _G**m * _H**n

    return e.replace(lambda a: isinstance(a, sp.exp), as_powers)


def _cancel_exp(e: sp.Expr) -> sp.Expr:
    return sp.cancel(_exp_free(e))


def _wide(expr: sp.Expr) -> sp.Expr:
    """``expr`` of the bump in the limit ``w -> oo`` at ``A = w^2/R^2`` (fixed central curvature ``1/R^2``)."""
    q = sp.Symbol("q", positive=True)
    return sp.limit(expr.subs(A_amp, width**2 / R**2).subs(width, 1 / q), q, 0, "+")


def _mp(expr: sp.Expr, *symbols):
    return sp.lambdify(symbols, expr, "mpmath")


def _gaussian(step: Step) -> None:
    phi = phi_gaussian()
    step.results["gaussian_phi"] = phi
    # --- curvature: the general formula, its closed form, what it looks like ----------------------------------
    K_general = curvature_of(phi)
    K = gaussian_curvature_closed()
    step.symbolic_zero("fields: K of the Gaussian bump's metric phi (dr^2 + r^2 dtheta^2) (Christoffel -> Riemann) = "
                       "A e [(2w^2 - r^2)(1 - A g0) + 2 A w^2 e] / (2 w^4 phi^3), e = exp(-r^2/(2w^2))",
                       lambda: K_general - K, reduce=_cancel_exp)
    step.results["gaussian_curvature"] = K
    step.symbolic_zero("fields: K(0) = A/(w^2 phi(0)^2) (the sign of A at the centre)",
                       lambda: K.subs(r, 0) - A_amp / (width**2 * phi.subs(r, 0) ** 2), reduce=_cancel_exp)
    step.symbolic_zero("fields: to first order in A, K = A (1 - r^2/(2w^2)) e^{-r^2/(2w^2)}/w^2: a cap of the sign of "
                       "A inside r = sqrt(2) w, a ring of the opposite sign outside it",
                       lambda: sp.diff(K, A_amp).subs(A_amp, 0)
                       - (1 - r**2 / (2 * width**2)) * sp.exp(-(r**2) / (2 * width**2)) / width**2,
                       reduce=_cancel_exp)
    step.symbolic_zero("fields: 2 pi K phi r = d/dr(-pi r phi'/phi), so int K dA = -pi r_out phi'(r_out)/phi(r_out)",
                       lambda: sp.diff(-r * sp.diff(phi, r) / (2 * phi), r) - K * phi * r, reduce=_cancel_exp)
    total = total_curvature(phi)
    step.symbolic_zero("fields: the bump's total curvature is pi A (r_out/w)^2 e^{-x}/phi(r_out) (the sign of A; "
                       "-> 0 for a narrow bump)",
                       lambda: total - sp.pi * A_amp * r_out**2 / width**2 * sp.exp(-(r_out**2) / (2 * width**2))
                       / phi.subs(r, r_out), reduce=_cancel_exp)
    step.results["gaussian_total_curvature"] = total
    # --- area, source ----------------------------------------------------------------------------------------------
    area = metric.area_of_disk(phi)
    step.symbolic_zero("fields: the bump's reference area is pi r_out^2 for every amplitude and width",
                       lambda: area - sp.pi * r_out**2, reduce=_cancel_exp)
    step.results["gaussian_area"] = sp.pi * r_out**2
    src = source(phi)
    step.symbolic_zero("fields: the bump's source lam phi' = -lam A (r/w^2) exp(-r^2/(2w^2))",
                       lambda: src + lam_of_nu * A_amp * r / width**2 * sp.exp(-(r**2) / (2 * width**2)),
                       reduce=_cancel_exp)
    step.symbolic_zero("fields: phi is a function of r^2 (phi(-r) = phi(r): phi'/r is smooth in r^2, as the spectral "
                       "solver assumes)", lambda: phi.subs(r, -r) - phi, reduce=_cancel_exp)
    step.results["gaussian_source"] = src
    # --- kappa = 0, both walls -------------------------------------------------------------------------------------
    d_r = gaussian_elastic_closed()
    step.symbolic_zero("fields: the bump's elastic d_r = (1 + nu)/(2r) int_0^r s (phi - 1) ds = (1 + nu) A r/4 "
                       "[E1(r^2/(2w^2)) - E1(r_out^2/(2w^2))], E1(s) = (1 - e^{-s})/s",
                       lambda: elastic_d_r(phi) - d_r, reduce=_cancel_exp)
    step.symbolic_zero("fields: the bump's elastic d_r solves D L1 v = lam phi' e_r (kappa = 0) with d_theta = 0",
                       lambda: elastic_residual(d_r, phi), reduce=_cancel_exp)
    step.symbolic_zero("fields: the bump's elastic d_r(r_out) = 0 (both walls) and d_r/r is finite at r = 0",
                       lambda: sp.Matrix([d_r.subs(r, r_out), sp.limit(d_r / r, r, 0)
                                          - (1 + nu) * A_amp / 4 * (1 - e1(x_bump))]), reduce=_cancel_exp)
    step.results["gaussian_elastic_d_r"] = d_r
    b0 = gaussian_B0_closed()
    step.symbolic_zero("fields: sliding wall, kappa -> 0+: the torque balance gives d_theta = B0 r, B0 = -(1 + nu) A "
                       "tan(theta)/2 * (1 - E1(x)(1 + x/2))/x, x = r_out^2/(2w^2) (B0 r has zero traction: "
                       "sliding step)", lambda: rotation_limit(d_r) - b0, reduce=_cancel_exp)
    step.results["gaussian_sliding_B0"] = b0
    step.symbolic_zero("fields: wide bump (w -> oo at A = w^2/R^2) -> the sphere's leading-order phi, elastic d_r "
                       "and B0",
                       lambda: sp.Matrix([_wide(phi) - (1 + (r_out**2 / 4 - r**2 / 2) / R**2),
                                          _wide(d_r) - sliding.elastic_d_r(),
                                          _wide(b0) - sliding.rotation_limit()]),
                       reduce=sp.simplify)
    # --- the generated building blocks: series where the closed forms cancel -----------------------------------------
    y, xs = sp.symbols("y x", positive=True)
    n_profile = 8
    coeffs = bump_profile_series_coeffs(n_profile)

    def profile_series():
        h = [sp.Integer(1)]
        for m in range(1, n_profile):
            h.append(sp.expand(y * h[-1] + xs**m))
        return (xs - y) * sum(c * h[k] for k, c in enumerate(coeffs))

    step.symbolic_zero("fields: E1(y) - E1(x) = (x - y) sum_k c_k h_{k-1}(x, y) (c_k = (-1)^(k+1)/(k+1)!, h complete "
                       "symmetric): the first 8 terms are its Taylor polynomial",
                       lambda: sp.expand(sp.series(bump_profile(y * sp.Symbol("z"), xs * sp.Symbol("z")),
                                                   sp.Symbol("z"), 0, n_profile + 1).removeO().subs(sp.Symbol("z"), 1)
                                         - profile_series()))
    step.symbolic_zero("fields: the generated blocks (1 + nu) A r/4 _bump_profile(y, x, x - y) and -(1 + nu) A "
                       "tan(theta)/2 _bump_torque(x) are the bump's elastic d_r and B0",
                       lambda: sp.Matrix([with_helpers_defined(gaussian_elastic_blocks()) - d_r,
                                          with_helpers_defined(gaussian_B0_blocks()) - b0]), reduce=_cancel_exp)
    t_coeffs = bump_torque_series_coeffs(8)
    step.symbolic_zero("fields: (1 - E1(x)(1 + x/2))/x = x/12 - x^2/24 + x^3/80 - ... (the torque's series)",
                       lambda: sp.expand(sp.series(bump_torque(xs), xs, 0, 8).removeO()
                                         - sum(c * xs**k for k, c in enumerate(t_coeffs))))


def _sphere(step: Step) -> None:
    phi = phi_scaled_sphere()
    step.results["scaled_sphere_phi"] = phi
    p = sp.Function("p")(r)
    # p'' of a metric of constant curvature 1/R^2 (the general formula solved for it)
    p2 = (r * sp.diff(p, r) ** 2 - p * sp.diff(p, r) - 2 * r * p**3 / R**2) / (r * p)
    step.symbolic_zero("fields: K(p eta) = 1/R^2 <=> p'' = (r p'^2 - p p' - 2 r p^3/R^2)/(r p) (general formula)",
                       lambda: curvature_of(p).subs(sp.Derivative(p, (r, 2)), p2) - 1 / R**2)
    f = 1 + E_amp * (p - 1)
    closed_p = E_amp * p**2 / (R**2 * f**2) - E_amp * (1 - E_amp) * sp.diff(p, r) ** 2 / (2 * p * f**3)
    step.symbolic_zero("fields: scaled sphere phi = 1 + E (p - 1), K(p) = 1/R^2: K(phi) = E p^2/(R^2 phi^2) "
                       "- E (1 - E) p'^2/(2 p phi^3) (1/R^2 at E = 1)",
                       lambda: (curvature_of(f) - closed_p).subs(sp.Derivative(p, (r, 2)), p2))
    K = scaled_sphere_curvature_closed()
    step.results["scaled_sphere_curvature"] = K
    step.numeric_close("fields: ... the same as the general formula applied to 1 + E (phi_s - 1) itself",
                       _mp(curvature_of(phi), E_amp, R, r, r_out), _mp(K, E_amp, R, r, r_out),
                       random_points(4, {"E": (-1.0, 2.0), "R": (0.6, 10.0), "r": (0.0, 1.0), "r_out": (1.0, 1.0)},
                                     seed=2800))
    k_mp = _mp(K, E_amp, R, r, r_out)
    pts = random_points(6, {"E": (0.05, 1.0), "R": (1.0, 20.0), "u": (0.0, 1.0)}, seed=2801)
    pts += random_points(6, {"E": (-1.0, -0.05), "R": (2.0, 20.0), "u": (0.0, 1.0)}, seed=2802)
    step.numeric_close("fields: K of the scaled sphere has the sign of E on the whole disk (0 < E <= 1, R >= r_out; "
                       "-1 <= E < 0, R >= 2 r_out), to first order E/R^2",
                       lambda E_, R_, u_: [1 if k_mp(E_, R_, u_, 1) * E_ > 0 else 0], lambda *p_: [1], pts)
    step.symbolic_zero("fields: the scaled sphere's reference area is pi r_out^2 for every E",
                       lambda: metric.area_of_disk(phi) - sp.pi * r_out**2)
    d_lead = E_amp * sliding.elastic_d_r()
    d_exact = sphere_exact_elastic_closed()
    step.symbolic_zero("fields: the scaled sphere's elastic d_r (exact source) = E (1 + nu) r (r_out^2 - r^2)/(4 R^2 "
                       "(c^2 + (r/R)^2)), from (1 + nu)/(2r) int_0^r s (phi - 1) ds",
                       lambda: elastic_d_r(phi) - d_exact)
    step.symbolic_zero("fields: it solves D L1 v = lam phi' e_r (kappa = 0), d_r(r_out) = 0; the leading source's is "
                       "E (1 + nu) r (r_out^2 - r^2)/(16 R^2)",
                       lambda: sp.Matrix([*elastic_residual(d_exact, phi), d_exact.subs(r, r_out),
                                          *elastic_residual(d_lead, 1 + E_amp * (r_out**2 / 4 - r**2 / 2) / R**2)]))
    step.results["scaled_sphere_elastic_d_r"] = d_exact
    step.symbolic_zero("fields: the generated sphere_exact_elastic_displacement is it at E = 1",
                       lambda: sphere_exact_elastic_blocks() - d_exact.subs(E_amp, 1))
    b0 = rotation_limit(d_exact)
    a = 4 * R**2 - r_out**2
    q = r_out**2 / a
    b0_closed = -E_amp * (1 + nu) * sp.tan(theta) * a**2 * (q**2 / 2 + q - (1 + q) * sp.log(1 + q)) / (2 * r_out**4)
    step.numeric_close("fields: sliding wall, kappa -> 0+, exact source: B0 = -E (1 + nu) tan(theta) a^2 "
                       "F(q)/(2 r_out^4), a = 4R^2 - r_out^2, q = r_out^2/a, F(q) = q^2/2 + q - (1 + q) ln(1 + q) "
                       "(~ q^3/6: E times the leading B0 to first order)",
                       _mp(b0, E_amp, nu, theta, R, r_out), _mp(b0_closed, E_amp, nu, theta, R, r_out),
                       random_points(5, {"E": (-1.0, 2.0), "nu": (-0.9, 0.9), "theta": (-1.4, 1.4), "R": (0.8, 10.0),
                                         "r_out": (1.0, 1.0)}, seed=2803))
    step.symbolic_zero("fields: ... and the leading source's B0 is E times the paper's",
                       lambda: rotation_limit(d_lead) - E_amp * sliding.rotation_limit(),
                       reduce=lambda e: sp.simplify(sp.expand_trig(e)))
    step.results["scaled_sphere_sliding_B0"] = b0_closed
    step.symbolic_zero("fields: at E = 1 the scaled sphere is the paper's field (phi, K = 1/R^2)",
                       lambda: sp.Matrix([phi.subs(E_amp, 1) - metric.phi_paper(metric.c_paper()),
                                          K.subs(E_amp, 1) - 1 / R**2]))


def _uniform(step: Step) -> None:
    """Uniform growth: flat, sourceless, and ``d = 0`` the response of every material (the null probe)."""
    phi = phi_uniform()
    step.results["uniform_phi"] = phi
    step.symbolic_zero("fields: K of the uniform growth's metric (1 + A)(dr^2 + r^2 dtheta^2) = 0 (Christoffel -> "
                       "Riemann: a scaled flat metric)", lambda: curvature_of(phi))
    step.symbolic_zero("fields: the uniform growth's source lam phi' = 0", lambda: source(phi))
    step.symbolic_zero("fields: d = 0 solves D L1 d + kappa Rot(theta) d = lam phi' e_r for uniform growth, every "
                       "kappa, theta, nu (no coherent response of any material)",
                       lambda: polar.ode_residual(sp.zeros(2, 1), sp.diff(phi, r), lam_value=lam_of_nu))


def _body(step: Step) -> None:
    _gaussian(step)
    _sphere(step)
    _uniform(step)


def derive() -> Step:
    """Run the growth-field derivations (Gaussian bump, scaled sphere, uniform growth) and their checks."""
    return run_step("fields", _body)


if __name__ == "__main__":
    for chk in derive().checks:
        print(chk.passed, f"{chk.seconds:6.2f}", chk.name, chk.detail)
