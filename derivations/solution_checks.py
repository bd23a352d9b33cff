"""Checks of :mod:`.solution`: the derivation step ``solution`` (``derive() -> Step``), run by ``oddgrowth derive``.

Every statement of :mod:`.solution` is verified here (symbolically, or numerically with mpmath), and the
paper's errata it finds are recorded.
"""

from __future__ import annotations

import mpmath
import sympy as sp

from . import polar
from .checks import Step, random_points, run_step
from .energy import rotation
from .solution import (
    A_matrix,
    _A_mp,
    _h_of,
    bessel_series_coeffs,
    closed_form,
    closed_form_mp,
    critical_theta_mp,
    lam_paper,
    lower_bessel,
    mode_vector,
    omega_sq,
    omega_sq_paper,
    paper_solution_mp,
    particular_slope,
    response_prefactor,
    screening_invariants,
    small_kappa_series,
    w,
)
from .symbols import R, kappa, lam_of_nu, nu, r, r_out, theta

__all__ = ["derive"]


def _ode_residual_mp(r_, kappa_, theta_, nu_, R_, r_out_, double_root=False):
    """``D L1[v] + Gamma v`` by mpmath differentiation of the closed form (to compare with ``-lam r/R^2 e_r``)."""
    lam = (1 + nu_) / (1 - nu_)

    def comp(i):
        f = lambda rr: closed_form_mp(rr, kappa_, theta_, nu_, R_, r_out_, double_root)[i]  # noqa: E731
        return mpmath.diff(f, r_, 2) + mpmath.diff(f, r_) / r_ - f(r_) / r_**2

    v = closed_form_mp(r_, kappa_, theta_, nu_, R_, r_out_, double_root)
    c, s_ = mpmath.cos(theta_), mpmath.sin(theta_)
    return ((1 + lam) * comp(0) + kappa_ * (c * v[0] - s_ * v[1]), comp(1) + kappa_ * (s_ * v[0] + c * v[1]))


def _points(kind: str, n: int, seed: int):
    """Admissible random points ``(r, kappa, theta, nu, R, r_out)``; ``kind`` picks the branch of omega."""
    base = random_points(
        n, {"u": (0.05, 0.95), "kappa": (0.2, 6.0), "t": (0.05, 0.95), "nu": (-0.9, 0.9), "R": (3.0, 30.0)}, seed
    )
    out = []
    for u, kap, t, nu_, R_ in base:
        tc = critical_theta_mp(nu_)
        theta_ = {
            "real+": t * tc,
            "real-": -t * tc,
            "complex+": tc + t * (mpmath.pi - tc),
            "complex-": -(tc + t * (mpmath.pi - tc)),
        }[kind]
        out.append((u, kap, theta_, nu_, R_, mpmath.mpf(1)))  # r_out = 1 sets the length unit
    return out


def _body(step: Step) -> None:
    A = A_matrix()
    D = polar.D_matrix(lam_of_nu)
    tr, det = screening_invariants()
    step.symbolic_zero(
        "solution: trace A = kappa cos(theta) (3 - nu)/2", lambda: tr - kappa * sp.cos(theta) * (3 - nu) / 2
    )
    step.symbolic_zero(
        "solution: det A = kappa^2 (1 - nu)/2",
        lambda: det - kappa**2 * (1 - nu) / 2,
        reduce=lambda e: sp.cancel(sp.trigsimp(e)),
    )
    # Bessel modes
    kk = sp.Symbol("k", positive=True)
    step.symbolic_zero(
        "solution: L1[J1(k r)] = -k^2 J1(k r)",
        lambda: lower_bessel(polar.L1(sp.besselj(1, kk * r)) + kk**2 * sp.besselj(1, kk * r)),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    charpoly = sp.expand(w**2 - tr * w + det)
    step.symbolic_zero(
        "solution: det(A - w) is w^2 - trace w + det",
        lambda: (A - w * sp.eye(2)).det() - charpoly,
        reduce=lambda e: sp.cancel(sp.trigsimp(sp.expand(e))),
    )
    wm, wp = omega_sq()
    step.symbolic_zero(
        "solution: omega_m^2, omega_p^2 = (kappa/4)[(3-nu) cos -+ sqrt((3-nu)^2 cos^2 - 8(1-nu))] are the roots",
        lambda: sp.Matrix([charpoly.subs(w, wm), charpoly.subs(w, wp)]),
        reduce=sp.expand,
    )
    step.results["omega_m_sq"] = wm
    step.results["omega_p_sq"] = wp
    # the paper's lambda
    pm, pp = omega_sq_paper()
    lam_solutions = sp.solve(sp.Eq(sp.expand(pm * pp), det), lam_paper)
    step.symbolic_true(
        "solution: the paper's omega's are the eigenvalues iff lambda = (1+nu)/(1-nu) (product fixes it)",
        lambda: len(lam_solutions) == 1 and sp.cancel(lam_solutions[0] - lam_of_nu) == 0,
    )
    step.symbolic_zero(
        "solution: with lambda = (1+nu)/(1-nu) the paper's omega_m^2 + omega_p^2 = trace A",
        lambda: sp.expand(pm + pp).subs(lam_paper, lam_of_nu) - tr,
    )
    paper_w = omega_sq_paper(lam_of_nu)
    step.numeric_close(
        "solution: paper's omega^2 (lambda = (1+nu)/(1-nu), principal sqrt) equal the nu-form roots (real and complex)",
        lambda *p: [sp.N(e.subs(dict(zip((kappa, theta, nu), p))), 45) for e in paper_w],
        lambda *p: [sp.N(e.subs(dict(zip((kappa, theta, nu), p))), 45) for e in (wm, wp)],
        random_points(6, {"kappa": (0.1, 5.0), "theta": (-3.1, 3.1), "nu": (-0.95, 0.95)}, seed=2),
    )
    step.symbolic_zero(
        "solution: (A - w) a(w) = (-(w^2 - trace w + det), 0)^T, so a(w) = (w - kappa cos, kappa sin) is the "
            "eigenvector",
        lambda: (A - w * sp.eye(2)) * mode_vector() - sp.Matrix([-charpoly * (1 - nu) / 2 * 2 / (1 - nu), 0]),
        reduce=lambda e: sp.cancel(sp.expand(sp.expand_trig(e)).subs(sp.sin(theta) ** 2, 1 - sp.cos(theta) ** 2)),
    )
    gamma = particular_slope()
    step.symbolic_zero(
        "solution: Gamma gamma = -(lam/R^2) e_r",
        lambda: kappa * rotation(theta) * gamma + sp.Matrix([lam_of_nu / R**2, 0]),
        reduce=lambda e: sp.cancel(sp.trigsimp(e)),
    )
    step.symbolic_zero(
        "solution: v = r gamma, gamma = -(lam/(kappa R^2))(cos, -sin) solves D L1 v + Gamma v = -lam r/R^2 e_r",
        lambda: polar.ode_residual(r * gamma, polar.source_leading() / lam_of_nu, lam_of_nu).subs(polar.lam, lam_of_nu),
        reduce=lambda e: sp.cancel(sp.trigsimp(e)),
    )
    s = response_prefactor()
    step.symbolic_zero(
        "solution: s = lam r_out/((1+lam) R^2) = (1+nu) r_out/(2 R^2)", lambda: s - (1 + nu) * r_out / (2 * R**2)
    )
    # closed form h_r(A): L1 h_r(x) = -(x h_r(x) + r/r_out), h_{r_out}(x) = 0
    xs = sp.Symbol("x", positive=True)
    hx = _h_of(xs)
    step.symbolic_zero(
        "solution: L1[h_r(x)] = -(x h_r(x) + r/r_out) for h_r(x) = (J1(sqrt(x) r)/J1(sqrt(x) r_out) - r/r_out)/x",
        lambda: lower_bessel(polar.L1(hx) + xs * hx + r / r_out),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    step.symbolic_zero("solution: h_r(x) = 0 at r = r_out (boundary condition)", lambda: hx.subs(r, r_out))
    # residual of v = s sum_pm H_pm P_pm e_r using only L1 h = -(w h + r/r_out)
    Hm, Hp = sp.symbols("H_m H_p")
    Pp = (A - wm * sp.eye(2)) / (wp - wm)
    Pm = (A - wp * sp.eye(2)) / (wm - wp)
    e_r = sp.Matrix([1, 0])
    v = s * (Hp * Pp + Hm * Pm) * e_r
    L1v = s * (-(wp * Hp + r / r_out) * Pp - (wm * Hm + r / r_out) * Pm) * e_r
    step.symbolic_zero(
        "solution: v = s h_r(A) e_r (Sylvester form) satisfies D L1 v + Gamma v = -lam r/R^2 e_r",
        lambda: D * L1v + kappa * rotation(theta) * v - sp.Matrix([polar.source_leading(), 0]),
        reduce=lambda e: sp.cancel(sp.expand(sp.expand(e).subs(sp.sin(theta) ** 2, 1 - sp.cos(theta) ** 2))),
    )
    d_r, d_t = closed_form()
    step.results["d_r"] = d_r
    step.results["d_theta"] = d_t
    # numeric substitution check of the closed form (all branches)
    for kind in ("real+", "real-", "complex+", "complex-"):
        pts = _points(kind, 2, seed=10 + len(kind))
        step.numeric_close(
            f"solution: closed form satisfies the ODE (mpmath diff, omega {kind})",
            lambda *p: list(_ode_residual_mp(*p)),
            lambda r_, k_, t_, n_, R_, ro_: [-(1 + n_) / (1 - n_) * r_ / R_**2, 0],
            pts,
            rtol=mpmath.mpf(10)
            ** -25,  # mpmath.diff (extrapolated differences) of a Bessel ratio: 25 digits of 40 leave margin
        )
        step.numeric_close(
            f"solution: closed form vanishes at r = r_out (omega {kind})",
            lambda r_, k_, t_, n_, R_, ro_: (
                [*closed_form_mp(ro_, k_, t_, n_, R_, ro_), (1 + n_) * ro_ / (2 * R_**2)]
            ),
            lambda r_, k_, t_, n_, R_, ro_: [0, 0, (1 + n_) * ro_ / (2 * R_**2)],
            pts,
        )
    # boundary system with symbolic amplitudes, for a generic 2x2 A with eigenvalues W_m != W_p
    # (A11 = a, A21 = b free; A22, A12 from Vieta), J_x = J1(omega_x r), J_xo = J1(omega_x r_out)
    a_, b_, Wm_, Wp_, s_, Jm_, Jp_, Jmo_, Jpo_ = sp.symbols("a b W_m W_p s J_m J_p J_mo J_po")
    A22 = Wm_ + Wp_ - a_
    Ag = sp.Matrix([[a_, (a_ * A22 - Wm_ * Wp_) / b_], [b_, A22]])
    gam = -(s_ / r_out) * Ag.inv() * sp.Matrix([1, 0])  # Gamma gamma = -(lam/R^2) e_r  <=>  A gamma = -(s/r_out) e_r
    am, ap = sp.Matrix([Wm_ - A22, b_]), sp.Matrix([Wp_ - A22, b_])
    bm, bp = sp.symbols("b_m b_p")
    amps = sp.solve(list(r_out * gam + bm * Jmo_ * am + bp * Jpo_ * ap), [bm, bp], dict=True)[0]
    v_modes = r * gam + amps[bm] * Jm_ * am + amps[bp] * Jp_ * ap
    hm_, hp_ = (Jm_ / Jmo_ - r / r_out) / Wm_, (Jp_ / Jpo_ - r / r_out) / Wp_
    v_syl = s_ * (hp_ * (Ag - Wm_ * sp.eye(2)) - hm_ * (Ag - Wp_ * sp.eye(2))) / (Wp_ - Wm_) * sp.Matrix([1, 0])
    step.symbolic_zero(
        "solution: eigenvectors a(W) = (W - A22, A21) of a generic A with eigenvalues W_m, W_p (Vieta)",
        lambda: sp.Matrix([*((Ag - Wm_ * sp.eye(2)) * am), *((Ag - Wp_ * sp.eye(2)) * ap)]),
    )
    step.symbolic_zero(
        "solution: particular + modes with amplitudes solving v(r_out) = 0 equals s h_r(A) e_r (symbolic amplitudes)",
        lambda: v_modes - v_syl,
    )

    # mode sum with amplitudes from the boundary system == closed form
    def mode_sum(r_, k_, t_, n_, R_, ro_):
        a11, a12, a21, a22 = _A_mp(k_, t_, n_)
        tr_, det_ = a11 + a22, a11 * a22 - a12 * a21
        root = mpmath.sqrt(mpmath.mpc(tr_**2 - 4 * det_))
        lam_ = (1 + n_) / (1 - n_)
        g = [-(lam_ / (k_ * R_**2)) * mpmath.cos(t_), (lam_ / (k_ * R_**2)) * mpmath.sin(t_)]
        modes = []
        for ws in ((tr_ - root) / 2, (tr_ + root) / 2):
            a = [ws - k_ * mpmath.cos(t_), k_ * mpmath.sin(t_)]
            modes.append((mpmath.sqrt(ws), a))
        M = mpmath.matrix([[mpmath.besselj(1, om * ro_) * a[i] for om, a in modes] for i in range(2)])
        b = mpmath.lu_solve(M, mpmath.matrix([-ro_ * g[0], -ro_ * g[1]]))
        return [
            r_ * g[i] + sum(b[j] * mpmath.besselj(1, modes[j][0] * r_) * modes[j][1][i] for j in range(2))
            for i in range(2)
        ]

    pts_all = _points("real+", 2, 21) + _points("complex-", 2, 22)
    step.numeric_close(
        "solution: particular + mode sum with amplitudes from the boundary system equals s h_r(A) e_r",
        mode_sum,
        lambda *p: list(closed_form_mp(*p)),
        pts_all,
    )
    # --- comparison with the paper's printed d_r, d_theta, C --------------------------------
    kap = sp.Symbol("kappa", positive=True)
    Wm, Wp, Jm, Jp, Jmo, Jpo, sn = sp.symbols("W_m W_p J_m J_p J_mo J_po sn")
    h = lambda W, J, Jo: (J / Jo - r / r_out) / W  # noqa: E731
    a11 = (Wm + Wp) * Wm * Wp / (kap**2 + Wm * Wp)  # kappa cos(theta)/(1 + lam) via Vieta
    s_vieta = (kap**2 - Wm * Wp) * r_out / (kap**2 * R**2)
    true_dr = s_vieta * (h(Wp, Jp, Jpo) * (a11 - Wm) - h(Wm, Jm, Jmo) * (a11 - Wp)) / (Wp - Wm)
    true_dt = s_vieta * (h(Wp, Jp, Jpo) - h(Wm, Jm, Jmo)) * kap * sn / (Wp - Wm)
    C = (kap**2 - Wm * Wp) / (R**2 * kap * Wm * Wp * (Wm - Wp) * (kap**2 + Wm * Wp) * Jmo * Jpo)
    paper_dr = (
        C
        / kap
        * (
            Jmo * (kap**2 * (Wp**2 - Wm**2) * Jpo * r + r_out * Wm**2 * (kap**2 - Wp**2) * Jp)
            - r_out * Wp**2 * (kap**2 - Wm**2) * Jpo * Jm
        )
    )
    paper_dt_no_root = C * (Jmo * ((Wm - Wp) * Jpo * r - r_out * Wm * Jp) + r_out * Wp * Jpo * Jm)
    vieta_check = [
        sp.cancel(sp.expand((wm + wp) * wm * wp / (kappa**2 + wm * wp) - A[0, 0])),
        sp.cancel(sp.expand((kappa**2 - wm * wp) * r_out / (kappa**2 * R**2) - s)),
    ]
    step.symbolic_true(
        "solution: Vieta: kappa cos/(1+lam) = (W_m+W_p) W_m W_p/(kappa^2 + W_m W_p) and s = (kappa^2 - W_m W_p) "
            "r_out/(kappa^2 R^2)",
        lambda: all(e == 0 for e in vieta_check),
    )
    step.symbolic_zero(
        "solution: paper's printed d_r (with C) equals the closed form identically", lambda: true_dr - paper_dr
    )
    step.symbolic_zero(
        "solution: (kappa^2 - omega_m^4)(kappa^2 - omega_p^4) = (kappa^2 + omega_m^2 omega_p^2)^2 sin^2(theta)",
        lambda: (kappa**2 - wm**2) * (kappa**2 - wp**2) - (kappa**2 + wm * wp) ** 2 * sp.sin(theta) ** 2,
        reduce=lambda e: sp.expand(sp.expand(e).subs(sp.sin(theta) ** 2, 1 - sp.cos(theta) ** 2)),
    )
    step.symbolic_zero(
        "solution: paper's d_theta equals the closed form iff its sqrt is (kappa^2 + omega_m^2 omega_p^2) "
            "sin(theta), i.e. iff sin(theta) >= 0",
        lambda: true_dt - paper_dt_no_root * (kap**2 + Wm * Wp) * sn,
    )
    for kind, same_dt in (("real+", True), ("real-", False), ("complex+", True), ("complex-", False)):
        pts = _points(kind, 3, seed=30 + len(kind) + same_dt)
        step.numeric_close(
            f"solution: paper's printed d_r equals the closed form (mpmath, omega {kind})",
            lambda *p: [paper_solution_mp(*p)[0]],
            lambda *p: [closed_form_mp(*p)[0]],
            pts,
        )
        step.numeric_close(
            f"solution: paper's printed d_theta {'equals' if same_dt else 'is minus'} the closed form (mpmath, "
                f"omega {kind})",
            lambda *p: [paper_solution_mp(*p)[1]],
            lambda *p, _sg=(1 if same_dt else -1): [_sg * closed_form_mp(*p)[1]],
            pts,
        )
    # --- kappa -> 0 -----------------------------------------------------------------
    (dr0, dr1, dr2), (dt0, dt1, dt2) = small_kappa_series(3)
    elastic = (1 + nu) * r * (r_out**2 - r**2) / (16 * R**2)
    step.symbolic_zero(
        "solution: kappa^0 term is the elastic d_r = (1+nu) r (r_out^2 - r^2)/(16 R^2), d_theta = 0",
        lambda: sp.Matrix([dr0 - elastic, dt0]),
    )
    step.symbolic_zero(
        "solution: elastic d_r solves (1+lam) L1 d_r = -lam r/R^2 with d_r(r_out) = 0",
        lambda: sp.Matrix([(1 + lam_of_nu) * polar.L1(elastic) - polar.source_leading(), elastic.subs(r, r_out)]),
    )
    step.results["elastic_d_r"] = elastic
    _growth_exponent(step, elastic)
    vs = [sp.Matrix([dr0, dt0]), sp.Matrix([dr1, dt1]), sp.Matrix([dr2, dt2])]
    Gam1 = rotation(theta)
    step.symbolic_zero(
        "solution: kappa^1, kappa^2 terms solve D L1 v_k + Rot(theta) v_{k-1} = 0, v_k(r_out) = 0",
        lambda: sp.Matrix(
            [
                *(D * vs[k].applyfunc(polar.L1) + Gam1 * vs[k - 1] for k in (1, 2)),
                vs[1].subs(r, r_out),
                vs[2].subs(r, r_out),
            ]
        ),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    step.numeric_close(
        "solution: closed form - (series to kappa^2) = O(kappa^3) (ratio at kappa = 1e-4 vs 2e-4 is 8)",
        lambda r_, t_, n_: [
            (
                closed_form_mp(r_, 2 * mpmath.mpf(10) ** -4, t_, n_, 1, 1)[i]
                - sum(
                    sp.N(e.subs({r: r_, theta: t_, nu: n_, R: 1, r_out: 1}), 45) * (2 * mpmath.mpf(10) ** -4) ** k
                    for k, e in enumerate(ser)
                )
            )
            / (
                closed_form_mp(r_, mpmath.mpf(10) ** -4, t_, n_, 1, 1)[i]
                - sum(
                    sp.N(e.subs({r: r_, theta: t_, nu: n_, R: 1, r_out: 1}), 45) * mpmath.mpf(10) ** (-4 * k)
                    for k, e in enumerate(ser)
                )
            )
            for i, ser in enumerate(((dr0, dr1, dr2), (dt0, dt1, dt2)))
        ],
        lambda *p: [8, 8],
        random_points(3, {"r": (0.1, 0.9), "theta": (0.2, 1.2), "nu": (-0.8, 0.8)}, seed=40),
        rtol=mpmath.mpf(10) ** -3,  # the O(kappa^4) remainder shifts the ratio by ~kappa = 1e-4
    )
    step.results["d_r_kappa1"] = dr1
    step.results["d_r_kappa2"] = dr2
    step.results["d_theta_kappa1"] = dt1
    step.results["d_theta_kappa2"] = dt2
    # --- double root ------------------------------------------------------------------
    hf = sp.Function("h")
    delta = sp.Symbol("delta")
    Wm_ = sp.Symbol("W")
    Ad = sp.MatrixSymbol("A", 2, 2).as_explicit()
    syl = (
        sp.Matrix([hf(Wm_) + delta * sp.Symbol("h1") + delta**2 * sp.Symbol("h2") / 2])[0] * (Ad - Wm_ * sp.eye(2))
        - hf(Wm_) * (Ad - (Wm_ + delta) * sp.eye(2))
    ) / delta
    step.symbolic_zero(
        "solution: Sylvester h(A) -> h(w) + h'(w)(A - w) as omega_p^2 -> omega_m^2 = w (Taylor to O(delta^2))",
        lambda: (
            syl.applyfunc(lambda e: sp.expand(e).subs(delta, 0))
            - (hf(Wm_) * sp.eye(2) + sp.Symbol("h1") * (Ad - Wm_ * sp.eye(2)))
        ),
        reduce=sp.expand,
    )
    step.symbolic_zero(
        "solution: double root iff (3 - nu)^2 cos^2(theta) = 8 (1 - nu) (discriminant of the characteristic equation)",
        lambda: tr**2 - 4 * det - kappa**2 * ((3 - nu) ** 2 * sp.cos(theta) ** 2 - 8 * (1 - nu)) / 4,
        reduce=sp.expand,
    )
    # points carry the sign of theta_c; theta_c itself is computed inside the check, at NUMERIC_DPS
    dr_pts = [
        (u, k_, mpmath.mpf(sg), n_, R_, ro_) for (u, k_, _, n_, R_, ro_), sg in zip(_points("real+", 2, 50), (1, -1))
    ]
    at_tc = lambda f: lambda r_, k_, sg, n_, R_, ro_: f(r_, k_, sg * critical_theta_mp(n_), n_, R_, ro_)  # noqa: E731
    step.numeric_close(
        "solution: confluent (double-root) form satisfies the ODE at theta = +-theta_c",
        at_tc(lambda r_, k_, t_, n_, R_, ro_: list(_ode_residual_mp(r_, k_, t_, n_, R_, ro_, double_root=True))),
        lambda r_, k_, t_, n_, R_, ro_: [-(1 + n_) / (1 - n_) * r_ / R_**2, 0],
        dr_pts,
        rtol=mpmath.mpf(10) ** -25,  # mpmath.diff in r as above; h'(w) is analytic
    )
    step.numeric_close(
        "solution: Sylvester form at theta_c(1 - 1e-16) approaches the confluent form (difference O(1e-16): h(A) "
            "is analytic in the discriminant)",
        at_tc(
            lambda r_, k_, t_, n_, R_, ro_: list(closed_form_mp(r_, k_, t_ * (1 - mpmath.mpf(10) ** -16), n_, R_, ro_))
        ),
        at_tc(lambda r_, k_, t_, n_, R_, ro_: list(closed_form_mp(r_, k_, t_, n_, R_, ro_, double_root=True))),
        dr_pts,
        rtol=mpmath.mpf(10) ** -13,  # the discriminant is ~1e-16 there; 1e-13 leaves 3 digits for its prefactor
    )
    # derivative identity used by numerics
    Z, uu = sp.symbols("Z u", positive=True)
    Psi = sp.besselj(1, Z * uu) / sp.besselj(1, Z)
    step.symbolic_zero(
        "solution: dPsi/dZ = [u J0(Zu) - Psi J0(Z)]/J1(Z) for Psi = J1(Zu)/J1(Z)",
        lambda: lower_bessel(
            sp.diff(Psi, Z) - (uu * sp.besselj(0, Z * uu) - Psi * sp.besselj(0, Z)) / sp.besselj(1, Z)
        ),
        reduce=lambda e: sp.cancel(sp.expand(e)),
    )
    # Bessel series coefficients
    cks = bessel_series_coeffs(30)
    step.symbolic_zero(
        "solution: c_k from the recurrence equal (-1/4)^k/(k!(k+1)!) (k < 30)",
        lambda: sp.Matrix(
            [c - sp.Rational(-1, 4) ** k / (sp.factorial(k) * sp.factorial(k + 1)) for k, c in enumerate(cks)]
        ),
    )
    gw = sp.Function("g")(w)
    step.symbolic_zero(
        "solution: J1(z) = (z/2) g(z^2) turns Bessel's equation into 4 w g'' + 8 g' + g = 0",
        lambda: _bessel_to_g(gw),
        reduce=sp.expand,
    )
    step.numeric_close(
        "solution: sum_k c_k w^k equals J1(sqrt(w))/(sqrt(w)/2) (mpmath, |w| < 4, 30 terms)",
        lambda wv: [sum(mpmath.mpf(c.p) / c.q * wv**k for k, c in enumerate(cks))],
        lambda wv: [mpmath.besselj(1, mpmath.sqrt(wv)) / (mpmath.sqrt(wv) / 2)],
        random_points(5, {"w": (-4.0, 4.0)}, seed=60),
    )
    # --- errata -----------------------------------------------------------------------
    step.erratum(
        line=377,
        paper=r"d_\theta = C\sqrt{(\kappa^2 - \omega_m^4)(\kappa^2 - \omega_p^4)}\{...\}",
        correct=r"the square root is (\kappa^2 + \omega_m^2\omega_p^2)\sin\theta_k = \kappa^2 "
            r"(\lambda+2)\sin\theta_k/(\lambda+1); the principal root gives |\sin\theta_k|, so the printed d_\theta "
            r"has the wrong sign for \theta_k < 0 (correct for 0 <= \theta_k <= \pi)",
        evidence="checks 'solution: (kappa^2 - omega_m^4)(kappa^2 - omega_p^4) = ...', 'solution: paper's "
            "d_theta equals "
            "the closed form iff ...', "
        "and the mpmath comparisons 'paper's printed d_theta is minus the closed form (omega real-/complex-)'",
        kind="error",
        anchor=r"d_{\theta}\left(r\right) & = C\sqrt{",
    )
    step.erratum(
        line=123,
        paper=r"the solution 'takes the form' of an equation that is empty in the source (lines 119-122), with "
            r"parameters \alpha_i, \beta_i, \gamma_i, l_i 'see App. C'",
        correct=r"App. C never defines \alpha_i, \beta_i, \gamma_i, l_i; the solution is d = s h_r(A) e_r, i.e. d_r, "
            r"d_\theta are combinations of r, J_1(\omega_m r), J_1(\omega_p r) with the coefficients of App. C (see "
            r"results d_r, d_theta)",
        evidence="checks 'solution: v = s h_r(A) e_r (Sylvester form) satisfies ...' and 'solution: paper's "
            "printed d_r "
            "(with C) equals the closed form identically'",
        kind="ambiguity",
        anchor=r"with the parameters $\alpha_i, \beta_i, \gamma_i$ and $l_i$",
    )
    step.erratum(
        line=402,
        paper=r"\omega_{m,p} = \sqrt{\kappa/(2(\lambda+1))}\sqrt{(\lambda+2)\cos\theta_k \mp "
            r"\sqrt{(\lambda+2)^2\cos^2\theta_k - 4(\lambda+1)}} with \lambda never defined",
        correct=r"\lambda = (1+\nu)/(1-\nu) (the coefficient of \nabla\nabla\cdot d in Eq. 3, not a Lame "
            r"constant): the "
            r"only value for which \omega_m^2, \omega_p^2 are the eigenvalues of D^{-1}\Gamma; equivalently \omega^2 "
            r"= (\kappa/4)[(3-\nu)\cos\theta_k \mp \sqrt{(3-\nu)^2\cos^2\theta_k - 8(1-\nu)}]",
        evidence="checks 'solution: the paper's omega's are the eigenvalues iff lambda = (1+nu)/(1-nu)' and 'solution: "
            "paper's omega^2 ... equal the nu-form roots'",
        kind="ambiguity",
        anchor=r"\omega_{m} & =\sqrt{\frac{\kappa}{2(\lambda+1)}}",
    )
    step.erratum(
        line=393,
        paper=r"C = \frac{1}{R^2}\frac{\kappa^2 - \omega_m^2\omega_p^2}{\kappa\omega_m^2\omega_p^2(\omega_m^2 - "
            r"\omega_p^2)(\kappa^2 + \omega_m^2\omega_p^2)J_1(\omega_m r_out)J_1(\omega_p r_out)}",
        correct=r"the printed solution is 0/0 at the double root (\lambda+2)^2\cos^2\theta_k = 4(\lambda+1) and "
            r"at \kappa "
            r"= 0 (its terms cancel to leading order as \kappa -> 0, a loss of digits in floating point); both limits "
            r"exist: d = s h_r(A) e_r with h(A) = h(\omega^2) + h'(\omega^2)(A - \omega^2) at the double root and d_r "
            r"-> (1+\nu) r (r_out^2 - r^2)/(16R^2) as \kappa -> 0",
        evidence="checks 'solution: Sylvester h(A) -> h(w) + h'(w)(A - w) ...', 'solution: confluent "
            "(double-root) form "
            "satisfies the ODE', 'solution: kappa^0 term is the elastic d_r'",
        kind="ambiguity",
        anchor=r"{\kappa\omega_{m}^{2}\omega_{p}^{2}\left(\omega_{m}^{2}-\omega_{p}^{2}\right)",
    )


def _bessel_to_g(gw):
    z = sp.Symbol("z", positive=True)
    J = z / 2 * gw.subs(w, z**2)
    bessel = z**2 * sp.diff(J, z, 2) + z * sp.diff(J, z) + (z**2 - 1) * J
    g_eq = (4 * w * sp.diff(gw, w, 2) + 8 * sp.diff(gw, w) + gw).subs(w, z**2)
    return sp.expand(bessel.doit() - z**3 / 2 * g_eq.doit())


def derive() -> Step:
    """Run every App. C derivation and check; see the module docstring."""
    return run_step("solution", _body)


if __name__ == "__main__":
    for chk in derive().checks:
        print(chk.passed, f"{chk.seconds:6.2f}", chk.name, chk.detail)


def _growth_exponent(step: Step, elastic: sp.Expr) -> None:
    r"""The growth exponent ``a`` (radii times ``phi^a``) against the PDE, and the map ``nu_fit = 2a(1 + nu) - 1``.

    A grain grown to ``phi^a`` times its radius has the area factor ``phi^(2a)``, so its reference metric is
    ``phi^(2a) eta`` and its linear growth strain ``(phi^(2a) - 1)/2 = a (phi - 1) + O((phi - 1)^2)``: the printed
    PDE's source ``lam grad(phi)`` (``g0 = phi eta``) is ``a = 1/2``, and any other ``a`` multiplies the source by
    ``2a``.  The elastic response is linear in the source and depends on ``nu`` only through ``(1 + nu)``, so data
    grown with ``a`` and fitted with the printed PDE return ``nu_fit = 2a(1 + nu) - 1`` exactly when ``kappa = 0``.
    """
    a, eps = sp.Symbol("a", positive=True), sp.Symbol("epsilon")
    step.symbolic_zero(
        "growth exponent: radii x phi^a give the linear growth strain (phi^(2a) - 1)/2 = a (phi - 1) + O((phi - 1)^2)",
        lambda: sp.series(((1 + eps) ** (2 * a) - 1) / 2, eps, 0, 2).removeO() - a * eps,
    )
    grown = 2 * a * elastic
    step.symbolic_zero(
        "growth exponent: d_r = 2a (1+nu) r (r_out^2 - r^2)/(16 R^2) solves (1+lam) L1 d_r = -2a lam r/R^2, "
        "d_r(r_out) = 0",
        lambda: sp.Matrix([(1 + lam_of_nu) * polar.L1(grown) - 2 * a * polar.source_leading(), grown.subs(r, r_out)]),
    )
    nu_fit = 2 * a * (1 + nu) - 1
    step.symbolic_zero(
        "growth exponent: the printed PDE (a = 1/2) with nu_fit = 2a(1 + nu) - 1 gives exactly the elastic d_r of "
        "exponent a",
        lambda: elastic.subs(nu, nu_fit) - grown,
    )
    step.symbolic_zero(
        "growth exponent: a = 1/4 (the authors' LAMMPS script) gives nu_fit = (nu - 1)/2",
        lambda: nu_fit.subs(a, sp.Rational(1, 4)) - (nu - 1) / 2,
    )
    quarter = nu_fit.subs(a, sp.Rational(1, 4))
    step.symbolic_true(
        "growth exponent: at a = 1/4, nu_fit increases with nu and maps (-1, 1) onto (-1, 0): never positive; "
        "nu_fit = -0.1 is nu = 0.8",
        lambda: sp.diff(quarter, nu) > 0 and quarter.subs(nu, -1) == -1 and quarter.subs(nu, 1) == 0
        and sp.solve(sp.Eq(quarter, sp.Rational(-1, 10)), nu) == [sp.Rational(4, 5)],
    )

    def script_factor(r_, R_, r_out_):  # in.2D-Ring-Inflate: the diameter times sqrt(Func)
        func = 2 * R_ * mpmath.sqrt(4 * R_**2 - r_out_**2) / (r_**2 + 4 * R_**2 - r_out_**2)
        return mpmath.sqrt(func)

    def phi_quarter(r_, R_, r_out_):
        c = mpmath.sqrt(4 - (r_out_ / R_) ** 2)
        return (4 * c**2 / (c**2 + (r_ / R_) ** 2) ** 2) ** mpmath.mpf(0.25)

    points = [(u * ro, ratio * ro, ro) for u, ratio, ro in random_points(12, {"u": (0.0, 1.0), "ratio": (0.6, 48.0),
                                                                              "r_out": (10.0, 200.0)})]
    step.numeric_close(
        "growth exponent: the authors' script's diameter factor sqrt(2 R sqrt(4R^2 - r_out^2)/(r^2 + 4R^2 - r_out^2)) "
        "is phi^(1/4)",
        script_factor, phi_quarter, points,
    )
    step.erratum(
        line=412,
        paper=r"each disc is inflated according to Eq.~(\ref{inflation}) (\phi is an area factor; how a disc's radius "
            r"follows from it is not stated)",
        correct=r"the PDE (g_0 = \phi\eta, u_el = (g - g_0 - q)/2) fixes radii \times \phi^{1/2} (growth strain "
            r"(\phi - 1)/2); the authors' group's public LAMMPS script (GitHub GreenTomat0/anamalous_elasticity, "
            r"in.2D-Ring-Inflate) sets diameters \times \phi^{1/4}, half that growth. Data grown by \phi^a and fitted "
            r"with the printed PDE give \nu_fit = 2a(1+\nu) - 1 exactly when \kappa = 0: \nu_fit = (\nu - 1)/2 at "
            r"a = 1/4, always in (-1, 0), not a Poisson ratio (\nu_fit = -0.1 is \nu = 0.8)",
        evidence="checks 'growth exponent: radii x phi^a give ...', 'growth exponent: the printed PDE (a = 1/2) with "
            "nu_fit = 2a(1 + nu) - 1 ...', 'growth exponent: a = 1/4 ... gives nu_fit = (nu - 1)/2', 'growth exponent: "
            "the authors' script's diameter factor ... is phi^(1/4)'",
        kind="ambiguity",
        anchor=r"each disc is inflated according to Eq.~(\ref{inflation})",
    )
