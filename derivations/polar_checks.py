"""Checks of :mod:`.polar`: the derivation step ``polar`` (``derive() -> Step``), run by ``oddgrowth derive``.

Every statement of :mod:`.polar` is verified here (symbolically, or numerically with mpmath), and the
paper's errata it finds are recorded.
"""

from __future__ import annotations

import sympy as sp

from . import metric
from .checks import Step, run_step
from .polar import (
    lam,
    ode_residual,
    polar_operator,
    source_exact,
    source_leading,
)
from .symbols import R, lam_of_nu, r, r_out

__all__ = ["derive"]


def _body(step: Step) -> None:
    Fr, Ft, angle_free, d_r, d_t, phi = polar_operator()
    v = sp.Matrix([d_r, d_t])
    expected = ode_residual(v, sp.diff(phi, r))
    step.symbolic_zero(
        "polar: axisymmetric Eq. (3) is D L1[v] + Gamma v = lam phi'(r) e_r (Cartesian operator projected on e_r, "
            "e_theta)",
        lambda: sp.Matrix([Fr, Ft]) - expected,
        reduce=lambda e: sp.expand(e),
    )
    step.symbolic_true(
        "polar: the projected equations do not depend on the polar angle",
        lambda: angle_free,
    )
    eps, rho = metric.eps, metric.rho
    exact = source_exact()
    step.symbolic_zero(
        "polar: exact source lam phi' = -16 lam c^2 r /(R^2 (c^2 + (r/R)^2)^3), c^2 = 4 - (r_out/R)^2",
        lambda: exact - lam_of_nu * sp.diff(metric.phi_paper(metric.c_paper()), r),
    )
    series = sp.series(
        sp.cancel((exact / lam_of_nu).subs(R, r_out / eps).subs(r, rho * r_out) * r_out), eps, 0, 6
    ).removeO()
    step.symbolic_zero(
        "polar: source = -lam r/R^2 [1 + (1/2 - 3 rho^2/4)(r_out/R)^2 + O((r_out/R)^4)], rho = r/r_out",
        lambda: series - (-rho * eps**2 - eps**4 * rho * (sp.Rational(1, 2) - 3 * rho**2 / 4)),
        reduce=sp.expand,
    )
    step.results["source_exact"] = exact
    step.results["source_leading"] = source_leading()
    step.results["ode_d_r"] = expected[0].subs(lam, lam_of_nu)
    step.results["ode_d_theta"] = expected[1]


def derive() -> Step:
    """Run the axisymmetric reduction and its checks; see the module docstring."""
    return run_step("polar", _body)


if __name__ == "__main__":
    for chk in derive().checks:
        print(chk.passed, f"{chk.seconds:6.2f}", chk.name, chk.detail)
