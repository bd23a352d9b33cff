"""Checks of :mod:`.energy`: the derivation step ``energy`` (``derive() -> Step``), run by ``oddgrowth derive``.

Every statement of :mod:`.energy` is verified here (symbolically, or numerically with mpmath), and the
paper's errata it finds are recorded.
"""

from __future__ import annotations

import sympy as sp

from .checks import Step, run_step
from .energy import (
    P_over_d,
    X,
    _tensors,
    dipole_density,
    elastic_tensor,
    energy_density,
    euler_lagrange,
    fields,
    lap,
    rotation,
    x,
    y,
)
from .symbols import Y, kappa, kappa_p, lam_of_nu, nu, theta

__all__ = ["derive"]


def _body(step: Step) -> None:
    d1, d2, q11, q12, phi = fields()
    d, _, q, _ = _tensors()
    mu = Y / (2 * (1 + nu))
    lam = lam_of_nu
    P, Q = dipole_density(q)
    step.symbolic_zero("energy: Q = eps eps q equals -q for traceless symmetric q", lambda: Q + q)
    # isotropic tensor: Lame lambda_L = nu Y/(1 - nu^2), mu = Y/(2(1 + nu))
    step.symbolic_zero(
        "energy: A^{abcd} is isotropic with Lame constants nu Y/(1-nu^2) and Y/(2(1+nu))",
        lambda: sp.Matrix(
            [
                elastic_tensor(a, b, c, e)
                - (
                    nu * Y / (1 - nu**2) * int(a == b) * int(c == e)
                    + mu * (int(a == c) * int(b == e) + int(a == e) * int(b == c))
                )
                for a in range(2)
                for b in range(2)
                for c in range(2)
                for e in range(2)
            ]
        ),
    )

    # the local (derivative-free) cost of q cancels against U_q only with u_el's factor 1/2
    def local_q_cost(q_factor):
        U = energy_density(sp.Rational(1, 2), q_factor)
        zero = {sp.Derivative(f, v): 0 for f in (d1, d2, q11, q12, phi) for v in X}
        return sp.expand(sp.diff(U, q11, 2).subs(zero).doit())

    step.symbolic_zero(
        "energy: U_q cancels the local q^2 cost of U_el exactly (u_el = (g - g0 - q)/2)",
        lambda: local_q_cost(sp.Rational(1, 2)),
    )
    step.symbolic_zero(
        "energy: with main-text u_el = u - ... - q the q^2 cost does not cancel (d^2U/dq11^2 = 3Y/(2(1+nu)))",
        lambda: local_q_cost(1) - 3 * Y / (2 * (1 + nu)),
    )
    EL = euler_lagrange()
    div_d = sp.diff(d1, x) + sp.diff(d2, y)
    expected_d = [lap(d[i]) + lam * sp.diff(div_d - phi, X[i]) + P[i] for i in range(2)]
    step.symbolic_zero(
        "energy: delta/delta d gives -(Y/(2(1+nu))) [Lap d + lam grad(div d - phi) + P] with lam = (1+nu)/(1-nu)",
        lambda: sp.Matrix([EL[i] / (-mu) - expected_d[i] for i in range(2)]),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    EL_main = euler_lagrange(1, 1)
    step.symbolic_zero(
        "energy: with the main-text u_el = u - (phi - 1) I - q the growth term is 2 lam grad phi (and the dipole "
            "term 2 P)",
        lambda: sp.Matrix(
            [EL_main[i] / (-mu) - (lap(d[i]) + lam * sp.diff(div_d - 2 * phi, X[i]) + 2 * P[i]) for i in range(2)]
        ),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    c_q = 2 * (1 + nu) / (Y * kappa_p)
    expected_q = [
        sp.diff(d1, x) - sp.diff(d2, y) + c_q * lap(q11),
        sp.diff(d1, y) + sp.diff(d2, x) + c_q * lap(q12),
    ]
    step.symbolic_zero(
        "energy: delta/delta q11 gives (d1,x - d2,y) + 2(1+nu)/(Y kappa_p) Lap q11 (times -Y/(2(1+nu)))",
        lambda: EL[2] / (-mu) - expected_q[0],
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    step.symbolic_zero(
        "energy: delta/delta q12 gives (d1,y + d2,x) + 2(1+nu)/(Y kappa_p) Lap q12 (times -Y/(2(1+nu)))",
        lambda: EL[3] / (-mu) - expected_q[1],
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    paper_q12 = sp.diff(d1, y) - sp.diff(d2, x) + c_q * lap(q12)
    step.symbolic_true(
        "energy: the paper's q12 equation (d1,y - d2,x) is not the Euler-Lagrange equation",
        lambda: sp.expand(EL[3] / (-mu) - paper_q12) != 0,
    )
    # eliminate q: Lap q_ab from the q-equations, then Lap P = -div(Lap q)
    L11, L12 = sp.Function("L11")(x, y), sp.Function("L12")(x, y)  # stand for Lap q11, Lap q12
    sol = sp.solve([expected_q[0].subs(lap(q11), L11), expected_q[1].subs(lap(q12), L12)], [L11, L12], dict=True)[0]
    lapP = sp.Matrix([-(sp.diff(L11, x) + sp.diff(L12, y)), -(sp.diff(L12, x) - sp.diff(L11, y))])  # Lap P, P = -div q
    step.symbolic_zero(
        "energy: P = -(q11,x + q12,y, q12,x - q11,y), so Lap P = -div(Lap q) as used",
        lambda: P - sp.Matrix([-(sp.diff(q11, x) + sp.diff(q12, y)), -(sp.diff(q12, x) - sp.diff(q11, y))]),
    )
    lapP_d = lapP.subs({L11: sol[L11], L12: sol[L12]}).doit()
    step.symbolic_zero(
        "energy: eliminating q, Lap(P - Y kappa_p/(2(1+nu)) d) = 0",
        lambda: sp.Matrix([lapP_d[i] - P_over_d() * lap(d[i]) for i in range(2)]),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    # with the paper's constant in the q-equations, P = d / constant, not constant * d:
    # the paper's constant 2 kappa_p (1+nu)/Y is the derived 2(1+nu)/(Y kappa_p) with kappa_p -> 1/kappa_p
    c_paper = 2 * kappa_p * (1 + nu) / Y
    step.symbolic_zero(
        "energy: from the paper's own q11/q12 equations (constant 2 kappa_p (1+nu)/Y) P would be d * Y/(2 kappa_p "
            "(1+nu))",
        lambda: sp.Matrix([lapP_d.subs(kappa_p, 1 / kappa_p)[i] * 1 - (1 / c_paper) * lap(d[i]) for i in range(2)]),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    step.symbolic_true(
        "energy: paper's P/d = 2 kappa_p (1+nu)/Y differs from the derived Y kappa_p/(2(1+nu)) (ratio mu^2)",
        lambda: sp.cancel(P_over_d() / c_paper - mu**2) == 0 and sp.cancel(P_over_d() - c_paper) != 0,
    )
    step.results["P_over_d"] = P_over_d()
    # the d-only equation and the odd extension
    step.symbolic_zero(
        "energy: with P = mu kappa_p d the d-equation is Lap d + lam grad(div d - phi) + mu kappa_p d = 0",
        lambda: sp.Matrix(
            [
                expected_d[i].subs({P[0]: P_over_d() * d1, P[1]: P_over_d() * d2})
                - (lap(d[i]) + lam * sp.diff(div_d - phi, X[i]) + P_over_d() * d[i])
                for i in range(2)
            ]
        ),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    ke, ko = kappa * sp.cos(theta), kappa * sp.sin(theta)
    app_b = sp.Matrix([[ke, ko], [-ko, ke]])
    step.symbolic_zero(
        "energy: main-text Gamma [[k_e, -k_o], [k_o, k_e]] = kappa Rot(theta)",
        lambda: sp.Matrix([[ke, -ko], [ko, ke]]) - kappa * rotation(theta),
    )
    step.symbolic_zero(
        "energy: App. B matrix [[k_e, k_o], [-k_o, k_e]] (k_o = kappa sin theta) is kappa Rot(-theta), the transpose",
        lambda: app_b - kappa * rotation(-theta),
        reduce=lambda e: sp.expand(sp.expand_trig(e)),
    )
    step.symbolic_zero(
        "energy: Gamma commutes with rotations (so it is isotropic)",
        lambda: rotation(theta) * rotation(sp.Symbol("alpha")) - rotation(sp.Symbol("alpha")) * rotation(theta),
        reduce=sp.trigsimp,
    )
    step.symbolic_zero(
        "energy: theta and theta + pi have the same tan(theta) = k_o/k_e but Gamma(theta + pi) = -Gamma(theta)",
        lambda: kappa * rotation(theta + sp.pi) + kappa * rotation(theta),
    )
    step.symbolic_zero(
        "energy: the d-equation keeps the growth term -lam grad(phi) after the odd extension (it is Eq. 3, not Eq. 2)",
        lambda: sp.Matrix([sp.diff(expected_d[i], sp.Derivative(phi, X[i])) + lam for i in range(2)]),
    )
    step.results["Gamma"] = kappa * rotation(theta)
    step.results["lam"] = lam
    # --- errata ---------------------------------------------------------------
    step.erratum(
        line=97,
        paper=r"\kappa = \sqrt{\kappa_e^2 + \kappa_o^2}, \tan\theta_k = \kappa_o/\kappa_e",
        correct=r"\theta_k = atan2(\kappa_o, \kappa_e) in (-\pi, \pi]: \tan\theta_k = \kappa_o/\kappa_e fixes \theta_k "
            r"only modulo \pi, and \theta_k + \pi flips the sign of \Gamma (screening vs anti-screening) at the same "
            r"\kappa > 0",
        evidence="check 'energy: theta and theta + pi have the same tan(theta) = k_o/k_e but Gamma(theta + pi) = "
            "-Gamma(theta)'",
        kind="ambiguity",
        anchor=r"$\tan \theta_k=\kappa_{\rm o}/\kappa_{\rm e}$",
    )
    step.erratum(
        line=288,
        paper=r"\mathcal{A} = \frac{\nu Y}{1-\nu^2}(\eta\eta + \frac{1-\nu}{2\nu}(\eta\eta + \eta\eta))",
        correct=r"\mathcal{A} = \frac{\nu Y}{1-\nu^2}\eta^{\alpha\beta}\eta^{\gamma\delta} + "
            r"\frac{Y}{2(1+\nu)}(\eta^{\alpha\gamma}\eta^{\beta\delta} + \eta^{\alpha\delta}\eta^{\beta\gamma}) (the "
            r"same tensor, but the printed form is 0 * (1/0) at \nu = 0, a value inside the fitted range, cf. \nu = "
            r"-0.1 at line 161)",
        evidence="check 'energy: A^{abcd} is isotropic with Lame constants nu Y/(1-nu^2) and Y/(2(1+nu))'",
        kind="ambiguity",
        anchor=r"\frac{1-\nu}{2\nu}",
    )
    step.erratum(
        line=351,
        paper=r"which is equation \eqref{Equilibrium}",
        correct=r"which is Eq. \eqref{eq:Equilibrium_with_expansion} (main text Eq. 3, with the growth term); Eq. "
            r"\eqref{Equilibrium} (Eq. 2) has no \phi",
        evidence="check 'energy: the d-equation keeps the growth term -lam grad(phi) after the odd extension (it "
            "is Eq. 3, "
            "not Eq. 2)'",
        kind="error",
        anchor=r"which is equation \eqref{Equilibrium}.",
    )
    step.erratum(
        line=105,
        paper=r"u_el = u - (\phi(x) - 1) I - q",
        correct=r"u_el = u - (\phi - 1) I/2 - q/2 (App. B Eq. u_el = (g - \bar g_0 - q)/2); only this gives \lambda "
            r"\nabla\phi in Eq. (3) and lets U_q cancel the local q^2 cost",
        evidence="checks 'energy: delta/delta d gives ...' and 'energy: with the main-text u_el ... 2 lam grad phi', "
        "'energy: with main-text u_el = u - ... - q the q^2 cost does not cancel'",
        kind="error",
        anchor=r"u_\mathrm{el} = u - (\phi(\mathrm{x})-1) \B{I} - q",
    )
    step.erratum(
        line=317,
        paper=r"\nabla_1 d_1 - \nabla_2 d_2 + \frac{2\kappa_p(1+\nu)}{Y}\Delta q_{11} = 0",
        correct=r"\nabla_1 d_1 - \nabla_2 d_2 + \frac{2(1+\nu)}{Y\kappa_p}\Delta q_{11} = 0 (with \Lambda_P = "
            r"\eta/\kappa_p of Eq. B4)",
        evidence="check 'energy: delta/delta q11 gives ...' (sympy euler_equations of the App. B energy)",
        kind="error",
        anchor=r"\nabla_{1}d_{1}-\nabla_{2}d_{2}+\frac{2\kappa_{p}\left(1+\nu\right)}{Y}\Delta q_{11}",
    )
    step.erratum(
        line=318,
        paper=r"\nabla_2 d_1 - \nabla_1 d_2 + \frac{2\kappa_p(1+\nu)}{Y}\Delta q_{12} = 0",
        correct=r"\nabla_2 d_1 + \nabla_1 d_2 + \frac{2(1+\nu)}{Y\kappa_p}\Delta q_{12} = 0 (the shear strain "
            r"2u_{12}); "
            r"with the minus sign \Delta P is not proportional to \Delta d",
        evidence="checks 'energy: delta/delta q12 gives ...' and 'energy: the paper's q12 equation (d1,y - d2,x) "
            "is not "
            "the Euler-Lagrange equation'",
        kind="error",
        anchor=r"\nabla_{2}d_{1}-\nabla_{1}d_{2}",
    )
    step.erratum(
        line=325,
        paper=r"P_dip = \frac{2\kappa_p(1+\nu)}{Y}(d - d_0)",
        correct=r"P_dip = \frac{Y\kappa_p}{2(1+\nu)}(d - d_0) = \mu\kappa_p (d - d_0); even from the paper's "
            r"own Eq. (B7) "
            r"constant c one gets P = (d - d_0)/c, not c (d - d_0)",
        evidence="checks 'energy: eliminating q, Lap(P - Y kappa_p/(2(1+nu)) d) = 0', 'energy: from the paper's own "
            "q11/q12 equations ...', "
        "'energy: paper's P/d = ... differs'",
        kind="error",
        anchor=r"\mathbf{P}_\mathrm{dip}=\frac{2\kappa_{p}\left(1+\nu\right)}{Y}\left(\mathbf{d}-\mathbf{d}_{0}\right)",
    )
    step.erratum(
        line=328,
        paper="d_0 are integration constants (a solid translation)",
        correct="eliminating q gives only Lap(P - mu kappa_p d) = 0: d_0 is any harmonic vector field; d_0 = 0 "
            "is a gauge "
            "choice (cf. main text line 82), not a consequence",
        evidence="check 'energy: eliminating q, Lap(P - Y kappa_p/(2(1+nu)) d) = 0'",
        kind="ambiguity",
        anchor=r"where $\mathbf{d}_{0}$ are integration constants",
    )
    step.erratum(
        line=331,
        paper=r"\Delta d + \frac{1+\nu}{1-\nu}\nabla(\nabla\cdot d - \phi) + \frac{2\kappa_p(1+\nu)}{Y} d = 0",
        correct=r"\Delta d + \frac{1+\nu}{1-\nu}\nabla(\nabla\cdot d - \phi) + \frac{Y\kappa_p}{2(1+\nu)} d = 0",
        evidence="check 'energy: with P = mu kappa_p d the d-equation is ...'",
        kind="error",
        anchor=r"+\frac{2\kappa_{p}\left(1+\nu\right)}{Y}\mathbf{d}=0",
    )
    step.erratum(
        line=338,
        paper=r"P_dip = [[\tilde\kappa_e, \tilde\kappa_o], [-\tilde\kappa_o, \tilde\kappa_e]] d, then written "
            r"as \kappa "
            r"Rot(\theta_k) with Rot = [[cos, -sin], [sin, cos]]",
        correct=r"[[\kappa_e, \kappa_o], [-\kappa_o, \kappa_e]] = \kappa Rot(-\theta_k) (the transpose); main text Eq. "
            r"(5) and Eq. (B10) use \kappa Rot(+\theta_k), which we follow. The sign of \theta_k (hence of d_\theta) "
            r"depends on the choice",
        evidence="check 'energy: App. B matrix [[k_e, k_o], [-k_o, k_e]] ... is kappa Rot(-theta), the transpose'",
        kind="ambiguity",
        anchor=r"\begin{matrix}\tilde{\kappa}_e & \tilde{\kappa}_o\\",
    )


def derive() -> Step:
    """Run every App. B derivation and check; see the module docstring."""
    return run_step("energy", _body)


if __name__ == "__main__":
    for chk in derive().checks:
        print(chk.passed, f"{chk.seconds:6.2f}", chk.name, chk.detail)
