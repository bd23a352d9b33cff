r"""A brute-force oracle for the odd-model fit: dense grid over the branches, then polish on the solver.

Independent of the fitter's search (:mod:`~oddgrowth.analysis.fit.search`): every eigenvalue pair of a
dense grid (``Z = omega r_out`` real, imaginary and complex, step ``z_step``) is evaluated with the
public :func:`oddgrowth.numerics.bessel_solution.modal_coefficients` (no Gram matrices, no response
grid), the exact model's chi2 is scanned over ``nu`` (``n_nu`` values over the admissible range) and
the sign of ``kappa_o``, and the best point of every branch (:mod:`~oddgrowth.analysis.fit.branches`) is
polished by Nelder-Mead on chi2 computed from :func:`oddgrowth.numerics.bessel_solution.displacement`
(the solver itself).  Slow (seconds to minutes): for tests and benchmarks, not for fitting.

Only single-scene problems (the fitter's reference scene: every sample with the first one's ``R``,
``r_out``).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from ...numerics import _generated as gen
from ...numerics.bessel_solution import displacement, modal_coefficients
from ...theory.errors import ResonanceError
from .branches import pair_branch
from .problem import Problem

__all__ = ["oracle_odd", "oracle_scene"]


def _chi2_solver(problem: Problem, x) -> float:
    ke, ko, nu = (float(v) for v in x)
    if not -1 < nu < 1:
        return math.inf
    r2 = problem.r_out**2
    kappa, theta = math.hypot(ke, ko) / r2, math.atan2(ko, ke)
    try:
        d_r, d_t = displacement(problem.r, kappa=kappa, theta=theta, nu=nu, R=problem.R, r_out=problem.r_out)
    except (ResonanceError, ValueError):
        return math.inf
    model = np.empty(problem.n)
    model[problem.rows_r], model[problem.rows_t] = d_r, d_t
    value = float(np.sum(((model - problem.y) * problem.w) ** 2))
    return value if math.isfinite(value) else math.inf


def oracle_odd(problem: Problem, *, z_step: float = 0.2, z_max: float = math.sqrt(2000.0), n_nu: int = 60,
               polish: int = 6) -> dict:
    """``{"chi2", "x", "branches"}``: the best odd-model point found by brute force (module docstring).

    ``polish``: the best this many branches are polished on the solver.
    """
    if len(set(problem.scales)) != 1 or len(problem.groups) != 1:
        raise ValueError("the oracle handles one scene only")
    u = problem.u
    w_r, w_t = problem.w[problem.rows_r], problem.w[problem.rows_t]
    y_r, y_t = problem.y[problem.rows_r] * w_r, problem.y[problem.rows_t] * w_t
    S0 = float(gen.response_prefactor(0.0, problem.R, problem.r_out)) * problem.r_out**2  # S = (1 + nu) S0
    Z = np.arange(z_step, z_max + 1e-9, z_step)
    pairs = [(a * a, b * b) for i, a in enumerate(Z) for b in Z[i + 1:]]
    pairs += [(-(a * a), -(b * b)) for i, a in enumerate(Z[::4]) for b in Z[::4][i + 1:]]
    pairs += [(complex(a, b) ** 2, complex(a, -b) ** 2) for a in Z for b in (0.2, 0.6, 1.2, 2.0, 3.0, 4.5, 7.0)]
    best: dict = {}
    t = np.linspace(0.0, 1.0, n_nu)
    for X1, X2 in pairs:
        T, D = float((X1 + X2).real), float((X1 * X2).real)
        alpha, beta, _, _ = modal_coefficients(u, T, D)
        if alpha is None:
            continue
        nu = -0.99 + 1.98 * t
        ke = 2 * T / (3 - nu)
        ko2 = 2 * D / (1 - nu) - ke**2
        ok = (ko2 >= 0) & (ke**2 + ko2 <= z_max**4)
        if not np.any(ok):
            continue
        nu, ke, ko = nu[ok], ke[ok], np.sqrt(ko2[ok])
        S = (1 + nu) * S0
        c_r = -(1 + nu) * ke / 4
        model_r = S[:, None] * (alpha[None, :] + c_r[:, None] * beta[None, :])
        chi2_r = np.sum((model_r * w_r - y_r) ** 2, axis=1)
        for sign in (1.0, -1.0):
            chi2 = chi2_r + np.sum(((S * sign * ko)[:, None] * beta[None, :] * w_t - y_t) ** 2, axis=1)
            k = int(np.argmin(chi2))
            label = pair_branch(X1, X2)
            if label not in best or chi2[k] < best[label][0]:
                best[label] = (float(chi2[k]), np.array([ke[k], sign * ko[k], nu[k]]))
    ranked = sorted(best.items(), key=lambda item: item[1][0])
    branches = []
    for rank, (label, (chi2, x)) in enumerate(ranked):
        if rank < polish:
            res = optimize.minimize(lambda p: _chi2_solver(problem, p), x, method="Nelder-Mead",
                                    options={"xatol": 1e-9, "fatol": 1e-10, "maxiter": 4000, "maxfev": 8000})
            if res.fun < chi2:
                chi2, x = float(res.fun), np.asarray(res.x)
        branches.append({"branch": label, "chi2": chi2, "x": x})
    branches.sort(key=lambda b: b["chi2"])
    return {"chi2": branches[0]["chi2"], "x": branches[0]["x"], "branches": branches}


def _chi2_model(problem: Problem, x) -> float:
    if not -1 < float(x[2]) < 1:
        return math.inf
    try:
        value = float(np.sum(((problem.model(*x) - problem.y) * problem.w) ** 2))
    except (ResonanceError, ValueError):
        return math.inf
    return value if math.isfinite(value) else math.inf


def oracle_scene(problem: Problem, *, n_kappa: int = 40, n_theta: int = 36, n_nu: int = 12, kappa_max: float = 2000.0,
                 polish: int = 3) -> dict:
    """``{"chi2", "x"}``: brute force for any scene model of ``problem`` (sliding wall, exact source).

    No eigenvalue structure at all: every point of a grid in ``kappa r_out^2`` (log-spaced from 0.1 to
    ``kappa_max``, plus 0), ``theta`` (``n_theta`` values on ``(-pi, pi]``) and ``nu`` (``n_nu`` values on
    ``(-0.96, 0.96)``) is evaluated by ``problem.model`` (the solver), and the best ``polish`` points are
    polished by Nelder-Mead in ``(kappa_e, kappa_o, nu)``.  Slow (``n_kappa n_theta n_nu`` solver calls).
    """
    kappas = np.concatenate([[0.0], np.geomspace(0.1, kappa_max, n_kappa)])
    thetas = np.linspace(-math.pi, math.pi, n_theta, endpoint=False) + math.pi / n_theta
    nus = np.linspace(-0.96, 0.96, n_nu)
    points = []
    for kh in kappas:
        for th in thetas if kh > 0 else thetas[:1]:
            for nu in nus:
                x = np.array([kh * math.cos(th), kh * math.sin(th), nu])
                points.append((_chi2_model(problem, x), x))
    points.sort(key=lambda p: p[0])
    best_chi2, best_x = points[0]
    for _, x0 in points[:polish]:
        res = optimize.minimize(lambda x: _chi2_model(problem, x), x0, method="Nelder-Mead",
                                options={"xatol": 1e-10, "fatol": 1e-10, "maxiter": 4000, "maxfev": 4000})
        if res.fun < best_chi2:
            best_chi2, best_x = float(res.fun), np.asarray(res.x)
    return {"chi2": float(best_chi2), "x": [float(v) for v in best_x]}
