"""The three nested models, from a search to a reported fit: ``elastic`` ⊂ ``even`` ⊂ ``odd``.

``elastic``: ``nu`` (``kappa = 0``).  ``even``: ``kappa_e, nu`` (``theta`` = 0 or pi: dipole screening
without chirality).  ``odd``: ``kappa_e, kappa_o, nu``.  Each is reported as a
:class:`~oddgrowth.analysis.fit.results.ModelFit` with the same fields; the screening is given in
absolute units (``kappa``, 1/length^2 of the first sample), as ``kappa r_out^2`` (of the first sample),
as the screening length ``1/sqrt(kappa)`` and, when the grain size is known, in grain diameters.

Errors: from the local curvature, ``cov = (J^T J)^-1 max(1, chi2/dof)`` (undetermined parameters: inf, see
:func:`~oddgrowth.analysis.fit.results.covariance`; ``nu`` at its bound +-1: inf for ``nu``, the screening
errors at fixed ``nu``), except next to a resonance
(an eigenvalue within a relative :data:`~oddgrowth.analysis.fit.branches.NEAR_RESONANCE_REL` of a zero of
``J1``, or condition number above :data:`~oddgrowth.analysis.fit.branches.NEAR_RESONANCE_CONDITION`), where
the curvature says nothing: there the errors are percentiles of bootstrap refits (sector-bootstrap
replicates of the profile, or parametric replicates when there are none), each a local fit from the
optimum: ``stderr`` is half the 16-84 % range, ``intervals`` the 2.5-97.5 % range.
"""

from __future__ import annotations

import math

import numpy as np

from ..defaults import N_REFITS
from .branches import J1_ZEROS, NEAR_RESONANCE_CONDITION, condition_of, near_resonance, pair_branch
from .problem import Problem
from .results import ModelFit, covariance, information
from .search import (
    KAPPA_HAT_MAX,
    MAX_NFEV,
    N_POLISH,
    NU_BOUND,
    POLISH_NFEV,
    EvenScan,
    OddScan,
    eigenvalues,
    even_params,
    fit_elastic_params,
    local_fit,
)

__all__ = ["AGREE_CHI2", "N_REFITS", "fit_elastic", "fit_even", "fit_odd", "fit_scene", "polish_starts", "search_even",
           "search_odd"]

#: Starts whose final chi2 is within this (relative, at least absolute 1e-3) of the best agree with it.
AGREE_CHI2 = 1e-3
#: Branches whose best grid chi2 exceeds the best branch's by more than this (relative) start no local fit
#: (even: are not polished).  On 130 synthetic and 11 MD profiles the winning branch's grid chi2 was at most
#: 1.08 times the best grid chi2, but next to a resonance the grid can miss a narrow valley: in one of 230
#: bench_fit cases (kappa r_out^2 = 201, 4 % from j_{1,2}) the winning branch's grid chi2 was 4.6 times the best.
#: A factor 6 covers it (bench_fit: 100 % global success).
START_CHI2 = 5.0
#: Even search: branches whose best grid chi2 is within this (relative) of the best are polished by Brent.  The
#: even grid is dense (step 0.05 in ``sqrt(X_a)``, ~60 points a branch), so a branch's grid minimum is close to
#: its optimum; 0.25 leaves a wide margin (bench_fit, tests/test_fit_models.py).
EVEN_POLISH_CHI2 = 0.25
#: Odd search: evaluations of every start's first stage; runs within ``CONTINUE_CHI2`` (relative) of the best
#: staged chi2 then continue.  Measured on 130 synthetic and 11 MD profiles: no optimum lost (BENCHMARKS.md).
STAGE_NFEV = 6
CONTINUE_CHI2 = 0.5
#: Polishing rounds of :data:`POLISH_NFEV` evaluations for a best run that has not converged (while it improves).
POLISH_ROUNDS = 3
#: Staged points closer than this (relative, every component) are one run.
DISTINCT_RTOL = 1e-3
#: An optimum within this fraction of :data:`KAPPA_HAT_MAX` is flagged as pinned at the end of the searched range.
RANGE_END = 0.01
#: Evaluations per refit (a local fit from the optimum, on data that differ by one bootstrap draw).
REFIT_NFEV = 30
#: Warning text for an optimum next to a resonance.
RESONANCE_WARNING = "next to a resonance: errors unreliable"


def _nu_bound_warnings(name: str, nu: float) -> list[str]:
    if nu >= NU_BOUND * (1 - 1e-6):
        return [f"{name}: nu={nu:.6g} is at its upper bound +1"]
    if nu <= -NU_BOUND * (1 - 1e-6):
        return [f"{name}: nu={nu:.6g} is at its lower bound -1"]
    return []


def fit_elastic(problem: Problem) -> ModelFit:
    """Closed-form weighted least squares for ``a = 1 + nu`` (``d_theta`` model is 0)."""
    a, ff, f, y = fit_elastic_params(problem)
    warnings = []
    clipped = not 0 < a < 2
    if clipped:
        warnings.append(f"elastic: 1 + nu = {a:.4g} lies outside (0, 2); nu clipped to the bound")
        a = min(max(a, 1 - NU_BOUND), 1 + NU_BOUND)
        warnings += _nu_bound_warnings("elastic", a - 1)
    chi2 = float(np.sum((a * f - y) ** 2))
    dof = problem.n - 1
    scale = max(1.0, chi2 / dof) if dof > 0 else 1.0
    aic, bic = information(chi2, 1, problem.n)
    variance = math.inf if clipped else scale / ff  # at the bound the curvature is not an interval
    return ModelFit("elastic", {"nu": a - 1}, {"nu": math.sqrt(variance)}, np.ones((1, 1)), chi2, dof, aic,
                    bic, True, message="closed-form linear least squares", warnings=warnings,
                    covariance=np.array([[variance]]), covariance_names=("nu",),
                    error_method="closed form: scale/(f.f)" + ("; nu clipped to its bound: inf" if clipped else ""),
                    flags=["nu_bound"] if clipped else [])


def search_even(problem: Problem, scan: EvenScan, y=None, *, polish_branches: bool = True, local: bool = True):
    """Best even-model point: ``(x, chi2, branches)``.

    With ``polish_branches`` the best :data:`N_POLISH` branches' grid points are polished on ``X_a``; with
    ``local`` the best is refined by a local fit in ``(kappa_e, nu)``.
    """
    y = problem.y if y is None else y
    found, (y_r, y_t) = scan.branches(y)
    ranked = sorted(found.items(), key=lambda item: item[1][0])
    branches = []
    limit = ranked[0][1][0] + EVEN_POLISH_CHI2 * max(1.0, ranked[0][1][0])
    for rank, (label, (chi2, X, a, k)) in enumerate(ranked):
        polish = polish_branches and rank < N_POLISH and chi2 <= limit
        if polish:
            chi2, X, a = scan.polish(k, y_r, y_t)
        branches.append({"branch": label, "x": even_params(X, a), "chi2": chi2, "polished": polish})
    branches.sort(key=lambda b: b["chi2"])
    best = branches[0]
    if not local:
        return best["x"], best["chi2"], branches
    target = problem if y is problem.y else problem.with_data(y)
    x, chi2, _ = local_fit(target, best["x"], free=(0,))
    # keep the local fit only if it improves and stays in the searched range (it may jump branches)
    if not (chi2 <= best["chi2"] and abs(x[0]) <= KAPPA_HAT_MAX):
        x, chi2 = best["x"], best["chi2"]
    return x, chi2, branches


def _representatives(runs, rtol: float = DISTINCT_RTOL) -> list[int]:
    """For each run (``(chi2, x, res)``, sorted by chi2): the index of the first run whose point it coincides with
    (every component within ``rtol`` relative), itself if none."""
    out: list[int] = []
    for k, (_, x, _) in enumerate(runs):
        scale = 1.0 + np.abs(x)
        same = [j for j in sorted(set(out)) if np.max(np.abs(x - runs[j][1]) / scale) <= rtol]
        out.append(same[0] if same else k)
    return out


def search_odd(problem: Problem, scan: OddScan, y=None, *, starts=(), n_polish: int | None = None,
               max_nfev: int = MAX_NFEV):
    """Best odd-model point over all branches: ``(x, chi2, branches, runs)``.

    The ``n_polish`` (default :data:`N_POLISH`) best branches of the grid scan within :data:`START_CHI2` of
    the best and the given ``starts`` (the even optimum) start local fits (:func:`polish_starts`).  A
    branch's entry is replaced by a polished point that ends in it, if better.
    """
    y = problem.y if y is None else y
    target = problem if y is problem.y else problem.with_data(y)
    found = scan.branches(y)
    branches = {label: {"branch": label, "x": x, "chi2": c, "polished": False} for label, (c, x) in found.items()}
    ranked = sorted(branches.values(), key=lambda b: b["chi2"])[: N_POLISH if n_polish is None else n_polish]
    ranked = [b for b in ranked if b["chi2"] <= ranked[0]["chi2"] + START_CHI2 * max(1.0, ranked[0]["chi2"])]
    x0s = [b["x"] for b in ranked] + [np.asarray(s, dtype=float) for s in starts]
    runs, (best_chi2, best_x, best_res) = polish_starts(target, x0s, max_nfev=max_nfev)
    for chi2, x, _ in runs:
        label = pair_branch(*eigenvalues(*x))
        entry = branches.get(label)
        if entry is None or chi2 < entry["chi2"]:
            branches[label] = {"branch": label, "x": x, "chi2": chi2, "polished": True}
    return best_x, best_chi2, sorted(branches.values(), key=lambda b: b["chi2"]), (runs, best_res)


def polish_starts(target: Problem, x0s, *, free=(0, 1), max_nfev: int = MAX_NFEV):
    """Local fits from every start in two stages: ``(runs, best)``, ``runs`` = ``[(chi2, x, res)]`` sorted.

    :data:`STAGE_NFEV` evaluations from every start, then (up to ``max_nfev`` in all) only the distinct
    unfinished runs within :data:`CONTINUE_CHI2` of the best staged chi2 (a run that far behind after the
    first stage has left for a worse optimum, typically a ``nu`` bound); a best run that has not converged
    is polished further (:data:`POLISH_ROUNDS`).
    """
    stage = min(STAGE_NFEV, max_nfev)
    runs = []
    for x0 in x0s:
        x, chi2, res = local_fit(target, x0, free=free, max_nfev=stage)
        runs.append((chi2, x, res))
    runs.sort(key=lambda r: r[0])
    if max_nfev > stage:
        limit = runs[0][0] + CONTINUE_CHI2 * max(1.0, runs[0][0])
        representative = _representatives(runs)
        for k in sorted(set(representative)):
            chi2, x, res = runs[k]
            if res.status == 0 and chi2 <= limit:  # status 0: stopped by the evaluation cap
                runs[k] = _continued(target, x, max_nfev - stage, free)
        # a start whose staged point coincided with a better one's follows it: counted as reaching its end point
        runs = [runs[j] for j in representative]
        runs.sort(key=lambda r: r[0])
    best_chi2, best_x, best_res = runs[0]
    for _ in range(POLISH_ROUNDS if max_nfev >= MAX_NFEV else 0):  # a slow valley (e.g. the double root)
        if best_res.success:
            break
        x, chi2, res = local_fit(target, best_x, free=free, max_nfev=POLISH_NFEV)
        runs.append((chi2, x, res))
        if not chi2 < best_chi2:
            break
        best_chi2, best_x, best_res = chi2, x, res
    return runs, (best_chi2, best_x, best_res)


def _continued(problem: Problem, x0, max_nfev: int, free=(0, 1)):
    """``(chi2, x, res)`` of a local fit continued from ``x0``."""
    x, chi2, res = local_fit(problem, x0, free=free, max_nfev=max_nfev)
    return chi2, x, res


def _sd(variance) -> float:
    """``sqrt(max(variance, 0))``; inf for an undetermined variance (NaN or inf from :func:`covariance`)."""
    variance = float(variance)
    return math.sqrt(max(variance, 0.0)) if math.isfinite(variance) else math.inf


def _screening_params(problem: Problem, ke: float, ko: float, cov3: np.ndarray) -> tuple[dict, dict]:
    """Derived screening quantities and their errors from ``(ke, ko)`` hat values and their 2x2 covariance."""
    r2 = problem.r_out**2
    kh = math.hypot(ke, ko)
    theta = math.atan2(ko, ke)
    theta = math.pi if theta == -math.pi else theta
    if kh > 0:
        g = np.array([ke / kh, ko / kh])
        gt = np.array([-ko / kh**2, ke / kh**2])
        with np.errstate(invalid="ignore"):  # an undetermined parameter's NaN covariance: inf below
            sd_kh, sd_theta = _sd(g @ cov3 @ g), _sd(gt @ cov3 @ gt)
    else:
        sd_kh, sd_theta = _sd(cov3[0, 0] + cov3[1, 1]), math.inf
    kappa = kh / r2
    params = {"kappa": kappa, "theta": theta, "kappa_e": ke / r2, "kappa_o": ko / r2, "kappa_r_out2": kh}
    stderr = {"kappa": sd_kh / r2, "theta": sd_theta, "kappa_e": _sd(cov3[0, 0]) / r2,
              "kappa_o": _sd(cov3[1, 1]) / r2, "kappa_r_out2": sd_kh}
    length = 1 / math.sqrt(kappa) if kappa > 0 else math.inf
    params["screening_length"] = length
    stderr["screening_length"] = length * (sd_kh / kh) / 2 if kh > 0 else math.inf
    d = problem.grain_diameter
    if problem.grain_units and d:
        params["kappa_grain"] = kappa * d * d
        stderr["kappa_grain"] = stderr["kappa"] * d * d
        params["screening_length_grains"] = length / d
        stderr["screening_length_grains"] = stderr["screening_length"] / d
    return params, stderr


def _branch_params(name: str, x, r2: float) -> dict:
    """A branch's parameters in a listing (as :func:`_screening_params`, without errors)."""
    ke, ko, nu = (float(v) for v in x)
    if name == "even":
        return {"kappa_e": ke / r2, "nu": nu, "kappa_r_out2": math.hypot(ke, ko)}
    theta = math.atan2(ko, ke)
    return {"kappa_e": ke / r2, "kappa_o": ko / r2, "nu": nu, "kappa": math.hypot(ke, ko) / r2,
            "theta": math.pi if theta == -math.pi else theta, "kappa_r_out2": math.hypot(ke, ko)}


def _report(problem: Problem, name: str, x: np.ndarray, chi2: float, free: tuple, *, converged: bool,
            message: str, n_starts: int, n_agree: int, branches: list, refits: int, rng, extra_warnings=()):
    """Assemble a :class:`ModelFit`: curvature or refit errors, units, warnings, branches."""
    k = len(free) + 1
    dof = problem.n - k
    J = problem.residual_jacobian(x)[:, [*free, 2]]
    nu_at_bound = bool(_nu_bound_warnings(name, float(x[2])))
    # at an active bound of nu: nu's error inf, the screening errors those at fixed nu
    cov, sd, corr = covariance(J, chi2, dof, fixed=[False] * (k - 1) + [nu_at_bound])
    cov3 = np.zeros((2, 2))
    for a, fa in enumerate(free):
        for b, fb in enumerate(free):
            cov3[fa, fb] = cov[a, b]
    warnings = list(extra_warnings)
    if not problem.closed_form:  # resonances of the scene model (e.g. the sliding wall's): its condition alone
        condition = problem.condition(x)
        resonant = not condition <= NEAR_RESONANCE_CONDITION
    elif name == "even":  # only X_a = kappa_e (1 - nu)/2 enters d_r; the tangential eigenvalue is not excited
        X = [float(x[0]) * (1 - float(x[2])) / 2 * sc for sc in set(problem.scales)]
        condition = max(condition_of(v) for v in X)
        resonant = near_resonance(X, condition)
    else:
        pairs = [v * sc for v in eigenvalues(*x) for sc in set(problem.scales)]
        condition = problem.condition(x)
        resonant = near_resonance(pairs, condition)
    if resonant:
        warnings.append(f"{name}: {RESONANCE_WARNING} (condition {condition:.3g})")
    warnings += _nu_bound_warnings(name, float(x[2]))
    params, stderr = _screening_params(problem, float(x[0]), float(x[1]), cov3)
    params["nu"], stderr["nu"] = float(x[2]), float(sd[-1])
    flags = (["resonance"] if resonant else []) + (["nu_bound"] if nu_at_bound else [])
    k_hat = math.hypot(x[0], x[1])
    if k_hat > KAPPA_HAT_MAX * (1 + 1e-9):
        warnings.append(f"{name}: kappa r_out^2 = {k_hat:.4g} is beyond the searched range {KAPPA_HAT_MAX:g}; "
                        "errors not available (NaN)")
        flags.append("beyond_range")
    elif k_hat >= KAPPA_HAT_MAX * (1 - RANGE_END):
        warnings.append(f"{name}: kappa r_out^2 = {k_hat:.4g} is at the end of the searched range "
                        f"{KAPPA_HAT_MAX:g}: the best fit may lie beyond it (screening length below "
                        f"r_out/{math.sqrt(KAPPA_HAT_MAX):.0f}); errors not available (NaN)")
        flags.append("range_end")
    out_of_range = bool({"beyond_range", "range_end"} & set(flags))
    if name == "odd" and params["kappa_r_out2"] < 2 * stderr["kappa_r_out2"]:
        warnings.append(f"odd: kappa r_out^2 = {params['kappa_r_out2']:.3g} is within 2 standard errors of 0; "
                        "theta is poorly determined (use kappa_e, kappa_o and their errors)")
    if not converged:
        warnings.append(f"{name}: the optimiser did not converge ({message})")
        flags.append("not_converged")
    error_method = "curvature: (J^T J)^-1 max(1, chi2/dof)" + (
        "; nu at its bound: nu's error inf, the others at fixed nu" if nu_at_bound else "")
    intervals: dict = {}
    if out_of_range:  # the optimum lies at or beyond the end of the search: no interval is known, not even 0
        stderr = dict.fromkeys(stderr, math.nan)
        error_method = "none: the optimum is at or beyond the end of the searched range (errors NaN)"
    elif resonant and refits > 0:
        samples = _refit(problem, x, free, refits, rng)
        if samples:
            error_method = f"bootstrap refits ({len(samples)}, percentiles)"
            for key in params:
                values = np.array([s[key] for s in samples if math.isfinite(s[key])])
                if values.size >= 2:
                    lo, hi = np.percentile(values, [16, 84])
                    stderr[key] = float(hi - lo) / 2
                    intervals[key] = [float(v) for v in np.percentile(values, [2.5, 97.5])]
    aic, bic = information(chi2, k, problem.n)
    names = {0: "kappa_e", 1: "kappa_o"}
    cov_names = (*[names[f] for f in free], "nu")
    r2 = problem.r_out**2
    unit = np.array([1 / r2 if f in (0, 1) else 1.0 for f in [*free, 2]])
    listed = [{"branch": b["branch"], "params": _branch_params(name, b["x"], r2), "chi2": float(b["chi2"]),
               "polished": bool(b["polished"])} for b in branches]
    return ModelFit(name, params, stderr, corr, chi2, dof, aic, bic, converged, n_starts=n_starts,
                    n_agree=n_agree, message=message, warnings=warnings, covariance=cov * np.outer(unit, unit),
                    covariance_names=cov_names, branches=listed, error_method=error_method, intervals=intervals,
                    condition=condition, flags=flags)


def _refit(problem: Problem, x, free, refits: int, rng):
    """Derived parameters of local refits from ``x`` on bootstrap replicates of the data."""
    data = problem.replicate_data()
    if data is None:
        model = problem.model(*x)
        data = model[None, :] + rng.normal(size=(refits, problem.n)) / problem.w[None, :]
    out = []
    for y in data[:refits]:
        xb, _, _ = local_fit(problem.with_data(y), x, free=free, max_nfev=REFIT_NFEV)
        params, _ = _screening_params(problem, float(xb[0]), float(xb[1]), np.zeros((2, 2)))
        params["nu"] = float(xb[2])
        out.append(params)
    return out


def fit_even(problem: Problem, scan: EvenScan, *, refits: int = N_REFITS, rng=None) -> tuple[ModelFit, np.ndarray]:
    """The even model (``kappa_o = 0``): global over its branches; ``(fit, x)``."""
    x, chi2, branches = search_even(problem, scan)
    fit = _report(problem, "even", x, chi2, (0,), converged=True, message="profile scan + Brent + LM",
                  n_starts=len(branches), n_agree=1, branches=branches, refits=refits, rng=rng)
    return fit, x


def fit_odd(problem: Problem, scan: OddScan, *, starts=(), refits: int = N_REFITS, rng=None) -> ModelFit:
    """The odd model: global over its branches, polished from the best branches and ``starts``."""
    x, chi2, branches, (runs, best) = search_odd(problem, scan, starts=starts)
    n_agree = sum(c <= chi2 + AGREE_CHI2 * max(1.0, chi2) for c, _, _ in runs)
    return _report(problem, "odd", x, chi2, (0, 1), converged=bool(best.success and best.status > 0),
                   message=str(best.message), n_starts=len(runs), n_agree=int(n_agree), branches=branches,
                   refits=refits, rng=rng)


#: Scene models other than the paper's: starts polished on the scene model (the best of the paper model's search).
SCENE_EVEN_STARTS = 3
SCENE_ODD_STARTS = 12


def _even_label(x) -> str:
    """The clamped wall's even branch of ``x``: zeros of ``J1`` below ``sqrt(X_a)``, ``X_a = kappa_e (1 - nu)/2``."""
    X_a = float(x[0]) * (1 - float(x[2])) / 2
    return str(int(np.searchsorted(J1_ZEROS, math.sqrt(X_a)))) if X_a > 0 else "0"


def fit_scene(problem: Problem, search: Problem, even_scan: EvenScan, odd_scan: OddScan, *, refits: int = N_REFITS,
              rng=None):
    """``(even, x_even, odd, x_odd)`` of a scene model other than the paper's (``problem``: sliding wall and/or exact
    source), polished by local fits on it from the paper model's global search (``search``, ``even_scan``,
    ``odd_scan``: the same data under the clamped, leading-source model).

    The scene models differ from the paper's by ``O((r_out/R)^2)`` (source) or in ``d_theta`` near the wall
    (sliding), so their optima lie next to the paper model's: the even fit starts from the
    :data:`SCENE_EVEN_STARTS` best polished even branches, the odd fit from the :data:`SCENE_ODD_STARTS` best
    distinct odd optima and grid branches and the scene's even optimum (:func:`polish_starts`).  This is a
    local search around the paper model's branches, not a scan of the scene model's own branches (the sliding
    wall's resonances lie elsewhere): the fit output says so.  Jacobians by central differences.
    """
    x_e0, _, even_branches = search_even(search, even_scan)
    polished = [b["x"] for b in even_branches if b["polished"]][:SCENE_EVEN_STARTS]
    runs, (c_e, x_e, res_e) = polish_starts(problem, [x_e0, *polished], free=(0,))
    runs = [r for r in runs if abs(r[1][0]) <= KAPPA_HAT_MAX] or runs
    c_e, x_e, res_e = runs[0]
    n_agree = sum(c <= c_e + AGREE_CHI2 * max(1.0, c_e) for c, _, _ in runs)
    even_listing: dict = {}
    for c, x, _ in runs:
        label = _even_label(x)
        if label not in even_listing or c < even_listing[label]["chi2"]:
            even_listing[label] = {"branch": label, "x": x, "chi2": c, "polished": True}
    even = _report(problem, "even", x_e, c_e, (0,), converged=bool(res_e.success), message=str(res_e.message),
                   n_starts=len(runs), n_agree=int(n_agree),
                   branches=sorted(even_listing.values(), key=lambda b: b["chi2"]), refits=refits, rng=rng)
    _, _, odd_branches, (odd_runs, _) = search_odd(search, odd_scan, starts=[x_e0])
    starts = [x for _, x, _ in odd_runs] + [b["x"] for b in odd_branches]
    unique_starts: list = []
    for x in starts:
        if all(np.max(np.abs(x - u) / (1 + np.abs(u))) > DISTINCT_RTOL for u in unique_starts):
            unique_starts.append(x)
    runs, (c_o, x_o, res_o) = polish_starts(problem, [*unique_starts[:SCENE_ODD_STARTS], x_e])
    n_agree = sum(c <= c_o + AGREE_CHI2 * max(1.0, c_o) for c, _, _ in runs)
    listing: dict = {}
    for c, x, _ in runs:  # the best polished point per (clamped) branch label
        label = pair_branch(*eigenvalues(*x))
        if label not in listing or c < listing[label]["chi2"]:
            listing[label] = {"branch": label, "x": x, "chi2": c, "polished": True}
    odd = _report(problem, "odd", x_o, c_o, (0, 1), converged=bool(res_o.success and res_o.status > 0),
                  message=str(res_o.message), n_starts=len(runs), n_agree=int(n_agree),
                  branches=sorted(listing.values(), key=lambda b: b["chi2"]),
                  refits=refits, rng=rng)
    return even, x_e, odd, x_o
