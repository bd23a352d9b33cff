"""Checks of :mod:`.inclusion`: the derivation step ``inclusion`` (``derive() -> Step``), run by ``oddgrowth
derive``."""

from __future__ import annotations

import math

import mpmath
import sympy as sp

from . import inclusion as inc
from . import polar
from .checks import Step, random_points, run_step
from .sliding import traction
from .symbols import delta, nu, r, r_in, r_out, theta

__all__ = ["derive"]

#: terms of the series checked symbolically (the numerics use 16; the identity holds order by order)
SERIES_ORDER = 8
#: the plain basis's wall system at kappa r_out^2 = 3000, complex frequencies: its condition exceeds this ...
PLAIN_BASIS_ILL = 1e15
#: ... while the scaled basis's stays below this (measured 2.6e15 and 2.6)
SCALED_BASIS_WELL = 1e3


def _ode_and_walls_mp(r_, kappa_, theta_, nu_, rin_, ro_, inner, wall):
    """Residual of ``D L1 v + Gamma v`` at ``r_`` and the four boundary conditions, offset by 1 (relative check)."""
    lam = (1 + nu_) / (1 - nu_)
    delta_ = mpmath.mpf(1)
    closed = inc.closed_form_solution(kappa_, theta_, nu_, rin_, delta_, ro_, inner, wall)
    memo: dict = {}

    def sol(x):  # both components from one evaluation (the derivative stencils of d_r and d_theta coincide)
        key = (x, mpmath.mp.prec)  # mpmath.diff evaluates at raised precisions
        if key not in memo:
            memo[key] = closed(x)
        return memo[key]

    f = [lambda x, i=i: sol(x)[i] for i in range(2)]

    def L1(g, x):
        return mpmath.diff(g, x, 2) + mpmath.diff(g, x) / x - g(x) / x**2

    def shear(x):
        return mpmath.diff(f[1], x) - f[1](x) / x

    v = sol(r_)
    c, s = mpmath.cos(theta_), mpmath.sin(theta_)
    res_r = (1 + lam) * L1(f[0], r_) + kappa_ * (c * v[0] - s * v[1])
    res_t = L1(f[1], r_) + kappa_ * (s * v[0] + c * v[1])
    scale = max(abs(sol(rin_)[0]), abs(sol(r_)[0]), abs(sol(r_)[1])) / r_**2
    inner_t = f[1](rin_) if inner == "clamped" else shear(rin_) * rin_
    outer_t = f[1](ro_) if wall == "clamped" else shear(ro_) * ro_
    return [1 + res_r / ((1 + lam) * scale), 1 + res_t / scale, f[0](rin_), 1 + inner_t, 1 + f[0](ro_), 1 + outer_t]


def _body(step: Step) -> None:
    reduce_bessel = lambda e: sp.simplify(e)  # noqa: E731  (the builders already reduced to orders 0, 1)
    # --- the modes and their wall functionals --------------------------------------------------------------------
    step.symbolic_zero("inclusion: L1 Z1(k r) = -k^2 Z1(k r) for Z = J, Y and L1 C1(k r) = +k^2 C1(k r) for C = I, K "
                       "(the mode functions)", inc.mode_identities, reduce=reduce_bessel)
    step.symbolic_zero("inclusion: D L1[f a] + Gamma f a = -det(Gamma - mu D) f e_r for L1 f = -mu f, "
                       "a = (mu - kappa cos, kappa sin): f a solves the system iff A a = mu a",
                       inc.modal_residual, reduce=reduce_bessel)
    step.symbolic_zero("inclusion: shear of a mode (d/dr - 1/r) Z1(k r) = -k Z2(k r) (J, Y), +k I2, -k K2",
                       inc.shear_identities, reduce=reduce_bessel)
    step.symbolic_zero("inclusion: torque of a mode int r^2 Z1(k r) dr = r^2 Z2(k r)/k (J, Y), r^2 I2/k, -r^2 K2/k",
                       inc.torque_identities, reduce=reduce_bessel)
    step.symbolic_zero("inclusion: frequency derivatives of the confluent branch (d/dZ J1(Zu) = u J0 - J1/Z, "
                       "d/dZ[-Z J2] = J2 - Zu J1, likewise Y; I1, K1, w I2, -w K2)",
                       inc.frequency_derivative_identities, reduce=reduce_bessel)
    # --- kappa = 0 ---------------------------------------------------------------------------------------------------
    d_r0 = inc.elastic_d_r()
    step.results["inclusion_elastic_d_r"] = sp.factor(d_r0)
    step.symbolic_zero("inclusion: kappa = 0, d_r = delta r_in (r_out^2/r - r)/(r_out^2 - r_in^2) solves L1 d_r = 0 "
                       "with d_r(r_in) = delta, d_r(r_out) = 0 (every wall: the geometry alone)",
                       lambda: sp.Matrix([polar.L1(d_r0), d_r0.subs(r, r_in) - delta, d_r0.subs(r, r_out),
                                          d_r0 - delta * r_in * (r_out**2 / r - r) / (r_out**2 - r_in**2)]))
    dets = {f"{i[0].upper()}{w[0].upper()}": sp.factor(inc.tangential_system(i, w).det()) for i, w in inc.COMBINATIONS}
    step.symbolic_zero("inclusion: kappa = 0, d_theta = c r + e/r: the homogeneous 2x2 systems have determinants "
                       "CC (r_in^2 - r_out^2)/(r_in r_out), CS -2 r_in/r_out^2, SC 2 r_out/r_in^2 (d_theta = 0) and "
                       "SS 0 (a rigid rotation is free)",
                       lambda: sp.Matrix([dets["CC"] - (r_in**2 - r_out**2) / (r_in * r_out),
                                          dets["CS"] + 2 * r_in / r_out**2, dets["SC"] - 2 * r_out / r_in**2,
                                          dets["SS"]]))
    step.symbolic_zero("inclusion: SS at kappa = 0, the rotation B r has L1 = 0 and zero shear at both walls; its "
                       "null vector (c, e) = (1, 0)",
                       lambda: inc.tangential_system("sliding", "sliding") * sp.Matrix([1, 0]))
    step.symbolic_zero("inclusion: r^2 x (theta equation) = (r^2 (d_theta' - d_theta/r))' + kappa r^2 (sin d_r + "
                       "cos d_theta): with zero inner shear, zero outer shear <=> torque balance (kappa > 0)",
                       inc.torque_identity, reduce=sp.expand)
    b = inc.rotation_limit()
    step.results["inclusion_B"] = b
    step.symbolic_zero("inclusion: SS, kappa -> 0+: the torque balance with the elastic d_r fixes d_theta -> B r, "
                       "B = -delta r_in tan(theta)/(r_out^2 + r_in^2)",
                       lambda: b + delta * r_in * sp.tan(theta) / (r_out**2 + r_in**2), reduce=sp.simplify)
    step.symbolic_zero("inclusion: SS, the O(kappa) solvability (particular solution with r log r, zero shear at "
                       "both walls) gives the same B", lambda: inc.rotation_limit_from_perturbation() - b,
                       reduce=sp.simplify)
    # --- resonances at small kappa ---------------------------------------------------------------------------------
    gamma = inc.ss_rotation_resonance()
    step.results["inclusion_ss_resonance"] = gamma
    step.symbolic_zero("inclusion: SS rotation-mode resonance cos(theta_res) = kappa (1 - nu) (r_out^2 - r_in^2)^2/"
                       "(48 (r_out^2 + r_in^2)) + ..., which is the full disk's kappa r_out^2 (1 - nu)/48 at r_in = 0",
                       lambda: sp.Matrix([gamma - (1 - nu) * (r_out**2 - r_in**2) ** 2 / (48 * (r_out**2 + r_in**2)),
                                          gamma.subs(r_in, 0) - (1 - nu) * r_out**2 / 48]), reduce=sp.simplify)
    kc = inc.cs_rotation_resonance()
    step.results["inclusion_cs_resonance"] = kc
    step.symbolic_zero("inclusion: CS weak pinning: the clamped rotation B (r - r_in^2/r) has inner shear 2 B; the "
                       "resonance kappa_res cos(theta) = 8 r_in^2/r_out^4 + O(r_in^4)",
                       lambda: sp.Matrix([traction(inc.B * (r - r_in**2 / r)).subs(r, r_in) - 2 * inc.B,
                                          kc - 8 * r_in**2 / r_out**4]), reduce=sp.simplify)
    # --- the series of the modes in x (the "series" branch) -----------------------------------------------------
    x, u = sp.symbols("x u", positive=True)
    n = SERIES_ORDER

    def series_residuals():
        out = []
        for series in (inc.outward_series(x, u, n), inc.inward_series(x, u, n)):
            res = sp.expand((sp.diff(series, u, 2) + sp.diff(series, u) / u - series / u**2 + x * series) * u**2)
            out.append(sp.expand(sum(res.coeff(x, j) * x**j for j in range(n))))  # orders < n vanish
        return sp.Matrix(out)

    step.symbolic_zero(f"inclusion: the outward series P = sum c_k x^k u^(2k+1) and the inward series F = 1/u + "
                       f"sum c_k x^(k+1) u^(2k+1) (h_k - log(u)/2), h_k = (H_k + H_(k+1))/4, solve L1 f = -x f "
                       f"order by order (to x^{n - 1})", series_residuals)
    h = inc.inward_coefficients(n)
    c = [sp.Rational(-1, 4) ** j / (sp.factorial(j) * sp.factorial(j + 1)) for j in range(n)]

    def shear_series():
        lg = sp.log(u) / 2
        coded = -2 / u**2 + sum(c[j] * x ** (j + 1) * u ** (2 * j) * (2 * j * h[j] - 2 * j * lg - sp.Rational(1, 2))
                                for j in range(n))
        coded_p = sum(2 * j * c[j] * x**j * u ** (2 * j) for j in range(n))
        return sp.Matrix([sp.expand(sp.diff(inc.inward_series(x, u, n), u) - inc.inward_series(x, u, n) / u - coded),
                          sp.expand(sp.diff(inc.outward_series(x, u, n), u) - inc.outward_series(x, u, n) / u
                                    - coded_p)])

    step.symbolic_zero("inclusion: the shear series of P and F used by the float64 series branch", shear_series)
    pts = random_points(4, {"x": (0.05, 3.0), "u": (0.01, 1.0)}, seed=90)
    step.numeric_close(
        "inclusion: the inward series (30 terms) is -(pi sqrt(x)/2) [Y1(sqrt(x) u) - (2/pi) J1(sqrt(x) u) "
        "log(sqrt(x)/2)] + (gamma_E/2) x P(x; u)",
        lambda x_, u_: [sum(mpmath.mpf(cj.p) / cj.q * x_ ** (j + 1) * u_ ** (2 * j + 1)
                            * (mpmath.mpf(hj.p) / hj.q - mpmath.log(u_) / 2)
                            for j, (cj, hj) in enumerate(zip(_c_exact(30), inc.inward_coefficients(30)))) + 1 / u_],
        lambda x_, u_: [inc.inward_bessel_mp(x_, u_)], pts)
    # --- the Bessel solution ----------------------------------------------------------------------------------------
    for inner, wall in inc.COMBINATIONS:
        name = f"{inner[0].upper()}{wall[0].upper()}"
        pts = []
        for seed, (lo, hi) in enumerate(((0.1, 0.5), (1.0, 2.9), (-3.0, -1.8))):  # real, complex, negative theta
            pts += random_points(1, {"r": (0.2, 0.95), "kappa": (0.5, 30.0), "theta": (lo, hi), "nu": (-0.8, 0.8),
                                     "r_in": (0.02, 0.15)}, seed=100 + 10 * seed + len(name) + ord(name[0]))
        pts = [(r_, k_, t_, n_, ri_, mpmath.mpf(1), inner, wall) for r_, k_, t_, n_, ri_ in pts]
        step.numeric_close(
            f"inclusion {name}: the J1/Y1 modes with the 4x4 wall system solve D L1 v + Gamma v = 0, d_r(r_in) = "
            f"delta and the walls' conditions (real, complex and negative-theta eigenvalues)",
            lambda *p: _ode_and_walls_mp(*p), lambda *p: [1, 1, 1, 1, 1, 1], pts,
            rtol=mpmath.mpf(10) ** -25,  # mpmath.diff (numerical differentiation at 40 digits)
        )
    small = random_points(3, {"r": (0.1, 0.9), "theta": (-1.2, 1.2), "nu": (-0.8, 0.8), "r_in": (0.02, 0.2)}, seed=95)
    step.numeric_close(
        "inclusion SS: as kappa -> 0+ d_theta/r -> B (closed form at kappa = 1e-15, r_out = 1: difference O(kappa))",
        lambda r_, t_, n_, ri_: [inc.closed_form_mp(r_, mpmath.mpf(10) ** -15, t_, n_, ri_, 1, 1, "sliding",
                                                    "sliding")[1] / r_],
        lambda r_, t_, n_, ri_: [-ri_ * mpmath.tan(t_) / (1 + ri_**2)],
        small, rtol=mpmath.mpf(10) ** -12,
    )
    step.numeric_close(
        "inclusion SS: the wall determinant vanishes at cos(theta_res) = gamma kappa to O(kappa^2) (kappa r_out^2 = "
        "1e-3; root of the J1/Y1 determinant in theta)",
        lambda n_, ri_: [mpmath.cos(_theta_root(mpmath.mpf("1e-3"), n_, ri_))],
        lambda n_, ri_: [mpmath.mpf("1e-3") * (1 - n_) * (1 - ri_**2) ** 2 / (48 * (1 + ri_**2))],
        random_points(2, {"nu": (-0.5, 0.8), "r_in": (0.02, 0.2)}, seed=97), rtol=mpmath.mpf(10) ** -2,
    )
    step.numeric_close(
        "inclusion CS: the wall determinant vanishes at kappa_res cos(theta) = 8 r_in^2/r_out^4 to O(r_in^2) "
        "(r_in/r_out = 1e-3; root of the J1/Y1 determinant in kappa)",
        lambda t_, n_: [_kappa_root(t_, n_, mpmath.mpf("1e-3")) * mpmath.cos(t_)],
        lambda t_, n_: [8 * mpmath.mpf("1e-3") ** 2], random_points(2, {"theta": (-1.0, 1.0), "nu": (-0.5, 0.8)},
                                                                    seed=98),
        rtol=mpmath.mpf(10) ** -4,
    )
    step.symbolic_true(
        f"inclusion: the plain J1/Y1 basis's wall system at kappa r_out^2 = 3000, theta = 2 (complex frequencies) "
        f"has condition > {PLAIN_BASIS_ILL:.0e}; the scaled basis (J1 at r_out, H1 at r_in) < {SCALED_BASIS_WELL:.0e}",
        _plain_basis_is_ill_conditioned,
    )


def _c_exact(n):
    return [sp.Rational(-1, 4) ** j / (sp.factorial(j) * sp.factorial(j + 1)) for j in range(n)]


def _theta_root(kappa_hat, nu_, u_in):
    """The odd phase near pi/2 where the SS wall determinant vanishes (secant from the leading-order guess)."""
    guess = mpmath.acos(kappa_hat * (1 - nu_) * (1 - u_in**2) ** 2 / (48 * (1 + u_in**2)))
    return mpmath.findroot(lambda t: inc.wall_determinant_mp(kappa_hat, t, nu_, u_in, "sliding", "sliding"), guess)


def _kappa_root(theta_, nu_, u_in):
    """``kappa r_out^2`` where the CS wall determinant vanishes (secant from the leading-order guess)."""
    guess = 8 * u_in**2 / mpmath.cos(theta_)
    return mpmath.findroot(lambda k: inc.wall_determinant_mp(k, theta_, nu_, u_in, "clamped", "sliding"), guess)


def _plain_basis_is_ill_conditioned() -> bool:
    with mpmath.workdps(60):
        plain = inc.wall_system_condition(3000, 2.0, 0.35, 0.05, "clamped", "clamped", "JY")
        scaled = inc.wall_system_condition(3000, 2.0, 0.35, 0.05, "clamped", "clamped", "scaled")
    return bool(plain > PLAIN_BASIS_ILL and scaled < SCALED_BASIS_WELL and math.isfinite(float(plain)))


def derive() -> Step:
    """Run the inclusion derivation and its checks."""
    return run_step("inclusion", _body)


if __name__ == "__main__":
    for chk in derive().checks:
        print(chk.passed, f"{chk.seconds:6.2f}", chk.name, chk.detail)
