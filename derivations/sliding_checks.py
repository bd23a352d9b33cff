"""Checks of :mod:`.sliding`: the derivation step ``sliding`` (``derive() -> Step``), run by ``oddgrowth derive``."""

from __future__ import annotations

import mpmath
import sympy as sp

from . import polar
from .checks import Step, random_points, run_step
from .sliding import (
    B,
    closed_form_mp,
    pure_rotation_residual,
    r2_L1_as_divergence,
    rotation_limit,
    rotation_limit_from_perturbation,
    traction,
    traction_of_mode,
)
from .symbols import R, nu, r, r_out, theta

__all__ = ["derive"]


def _ode_and_walls_mp(r_, kappa_, theta_, nu_, R_, ro_):
    """ODE residual ``D L1 v + Gamma v + lam r/R^2 e_r`` at ``r_`` and the two wall conditions at ``r_out``."""
    lam = (1 + nu_) / (1 - nu_)
    f = [lambda x, i=i: closed_form_mp(x, kappa_, theta_, nu_, R_, ro_)[i] for i in range(2)]

    def L1(g, x):
        return mpmath.diff(g, x, 2) + mpmath.diff(g, x) / x - g(x) / x**2

    v = closed_form_mp(r_, kappa_, theta_, nu_, R_, ro_)
    c, s = mpmath.cos(theta_), mpmath.sin(theta_)
    res_r = (1 + lam) * L1(f[0], r_) + kappa_ * (c * v[0] - s * v[1]) + lam * r_ / R_**2
    res_t = L1(f[1], r_) + kappa_ * (s * v[0] + c * v[1])
    wall_r = f[0](ro_)
    wall_t = mpmath.diff(f[1], ro_) - f[1](ro_) / ro_
    scale = abs(lam * ro_ / R_**2)
    # offset by 1: the check compares relatively, and the exact values are 0
    return [1 + res_r / scale, 1 + res_t / scale, 1 + wall_r / (scale * ro_**2), 1 + wall_t / (scale * ro_)]


def _body(step: Step) -> None:
    step.symbolic_zero("sliding: d/dr J1(k r) - J1(k r)/r = -k J2(k r)", traction_of_mode,
                       reduce=lambda e: sp.cancel(sp.expand(e)))
    f = sp.Function("f")(r)
    step.symbolic_zero("sliding: r^2 L1[f] = (r^2 (f' - f/r))' (theta equation integrates to the wall traction)",
                       lambda: r2_L1_as_divergence(f), reduce=sp.expand)
    step.symbolic_zero("sliding: a rigid rotation d_theta = B r has L1 = 0 and zero traction (kappa = 0: B free)",
                       lambda: sp.Matrix([polar.L1(B * r), traction(B * r)]))
    b0 = rotation_limit()
    step.results["sliding_B0"] = b0
    step.symbolic_zero("sliding: torque balance with the elastic d_r gives B0 = -(1 + nu) r_out^2 tan(theta)/(48 R^2)",
                       lambda: b0 + (1 + nu) * r_out**2 * sp.tan(theta) / (48 * R**2),
                       reduce=lambda e: sp.simplify(sp.expand_trig(e)))
    step.symbolic_zero("sliding: the O(kappa) solvability (zero traction of d_theta1) gives the same B0",
                       lambda: rotation_limit_from_perturbation() - b0, reduce=sp.simplify)
    step.symbolic_zero("sliding: at theta = pi/2, v = lam r/(kappa R^2) e_theta (pure rotation) is the exact solution",
                       pure_rotation_residual, reduce=sp.simplify)
    pts = []
    for seed, (lo, hi) in enumerate(((0.1, 0.5), (1.0, 2.9), (-3.0, -1.8))):  # real, complex, negative theta
        pts += random_points(2, {"u": (0.1, 0.95), "kappa": (0.5, 30.0), "theta": (lo, hi), "nu": (-0.8, 0.8),
                                 "R": (2.0, 20.0)}, seed=70 + seed)
    pts = [(u, k, t, n, R_, mpmath.mpf(1)) for u, k, t, n, R_ in pts]
    step.numeric_close(
        "sliding: the closed form solves D L1 v + Gamma v = -lam r/R^2 e_r with d_r = 0, d_theta' - d_theta/r = 0 "
        "at r_out (real, complex and negative-theta eigenvalues)",
        lambda *p: _ode_and_walls_mp(*p), lambda *p: [1, 1, 1, 1], pts,
        rtol=mpmath.mpf(10) ** -25,  # mpmath.diff (numerical differentiation at 40 digits)
    )
    small = random_points(3, {"r": (0.1, 0.9), "theta": (-1.2, 1.2), "nu": (-0.8, 0.8)}, seed=80)
    step.numeric_close(
        "sliding: as kappa -> 0+ d_theta/r -> B0 (closed form at kappa = 1e-15, r_out = R = 1: difference O(kappa))",
        lambda r_, t_, n_: [closed_form_mp(r_, mpmath.mpf(10) ** -15, t_, n_, 1, 1)[1] / r_],
        lambda r_, t_, n_: [-(1 + n_) * mpmath.tan(t_) / 48],
        small, rtol=mpmath.mpf(10) ** -12,
    )
    step.erratum(
        line=323,
        paper=r"the displacement field is given to vanish at the boundary; the boundary conditions of the "
        r"polarization (anelastic q) field are not stated",
        correct=r"the MD container is frictionless: grains slide along it, d_\theta(r_out) \ne 0. The sliding wall is "
        r"d_r(r_out) = 0 and zero shear traction \sigma_{r\theta} = 2\mu(u_{r\theta} - q_{r\theta}) = 0; "
        r"oddgrowth imposes d_\theta' - d_\theta/r = 0, i.e. it ASSUMES q_{r\theta}(r_out) = 0 (no anelastic shear "
        r"at the wall; the isotropic growth strain carries none). Then for \kappa > 0 the odd force's torque "
        r"balances, and d_\theta \to B_0 r, B_0 = -(1+\nu) r_out^2 \tan\theta_k/(48R^2), as \kappa \to 0+",
        evidence="checks 'sliding: the closed form solves ... with d_r = 0, d_theta' - d_theta/r = 0', "
        "'sliding: torque balance ... gives B0', 'sliding: a rigid rotation ... (kappa = 0: B free)'",
        kind="ambiguity",
        anchor="The displacement field is given to vanish at the boundary",
    )


def derive() -> Step:
    """Run the sliding-wall derivation and its checks."""
    return run_step("sliding", _body)


if __name__ == "__main__":
    for chk in derive().checks:
        print(chk.passed, f"{chk.seconds:6.2f}", chk.name, chk.detail)
