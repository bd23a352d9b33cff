"""Benchmark: the fitter on >= 200 synthetic scenes vs a curve_fit baseline on the paper's formula.

Run: ``python benchmarks/bench_fit.py [--n 200] [--seed 0]`` (about a minute).  Writes the
``bench_fit`` section of BENCHMARKS.md.

Each case draws ``(kappa, theta, nu)`` over the admissible box (``kappa r_out^2`` = 0 in 10 % of the
cases, else log-uniform on [0.1, 1000]; ``theta`` uniform on (-pi, pi]; ``nu`` uniform on [-0.9, 0.9])
plus hard cases (within 1e-3 of the double root, tiny ``kappa``, within 1-3 % of a resonance), makes
N = 15000 particles of the paper's scene (R = 450, r_out = 75) with per-particle noise of half the
largest displacement (``oddgrowth.analysis.data.synthetic``), bins them into 50 bins with naive errors
(the noise is independent here, so naive errors are the right ones) and fits:

* ``oddgrowth``: :func:`oddgrowth.analysis.fit.fit_profiles.fit_samples` (global search + analytic Jacobians);
* baseline: ``scipy.optimize.curve_fit`` of the paper's printed formula
  (:func:`oddgrowth.paper_formula`) with finite-difference derivatives from one default start
  ``(kappa, theta, nu) = (0.01, 0.3, 0.3)``, bounds ``kappa >= 0``, ``|nu| < 1``.

Reported per method: median and 90th-percentile wall time per fit (the fit only, not the data
generation; every case has new radii, so no cache helps), the *global success* rate (the fit's chi2 is
at most the chi2 of the true parameters plus 1e-6 relative: it found the best fit the data allow),
and the *2-sigma recovery* rates: the fraction of single parameters, and of fits with all three of
``kappa_e = kappa cos theta``, ``kappa_o = kappa sin theta``, ``nu``, within 2 reported standard errors
of the truth (the baseline's errors from curve_fit's
covariance, propagated to the same variables).  For honest errors the expected per-parameter
coverage is 95.4 % and the joint coverage of three parameters about 87-95 % depending on their
correlation; the joint Mahalanobis coverage (``chi2_3 <= 8.02``) is expected at 95.4 %.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy import optimize

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import machine_line, write_section

from oddgrowth.analysis.data.profiles import radial_components, radial_profile
from oddgrowth.analysis.data.synthetic import R_OUT_PAPER, R_PAPER, synthetic_particles
from oddgrowth.analysis.defaults import N_NULL, N_REFITS
from oddgrowth.analysis.fit.fit_profiles import Sample, fit_samples
from oddgrowth.numerics.bessel_solution import displacement
from oddgrowth.numerics.paper_formula import paper_formula
from oddgrowth.theory.errors import ResonanceError
from oddgrowth.theory.material import double_root_theta

R, RO = R_PAPER, R_OUT_PAPER
CHI2_3_954 = 8.0249  # 95.45 % quantile of chi-square with 3 degrees of freedom
BASELINE_START = (0.01, 0.3, 0.3)


def cases(n, rng):
    out = []
    while len(out) < n:
        kh = 0.0 if rng.random() < 0.1 else 10 ** rng.uniform(-1, 3)
        out.append(("box", kh / RO**2, rng.uniform(-math.pi, math.pi), rng.uniform(-0.9, 0.9)))
    for _ in range(10):
        nu = rng.uniform(-0.5, 0.8)
        theta = double_root_theta(nu) * (1 + rng.choice([-1, 1]) * 1e-3)
        out.append(("double root", 10 ** rng.uniform(-2.5, -1), theta, nu))
    out += [("tiny kappa", 10 ** rng.uniform(-4, -2) / RO**2, rng.uniform(-math.pi, math.pi), rng.uniform(-0.9, 0.9))
            for _ in range(10)]
    k_res = 3.8317059702075125**2 / RO**2  # theta = 0: omega^2 = kappa for the d_theta mode
    out += [("near resonance", k_res * (1 + rng.choice([-1, 1]) * 10 ** rng.uniform(-2, -1.5)),
             rng.uniform(-0.05, 0.05), rng.uniform(-0.5, 0.8)) for _ in range(10)]
    return out


def make_sample(kappa, theta, nu, seed):
    data = synthetic_particles(kappa=kappa, theta=theta, nu=nu, rng=np.random.default_rng(seed))
    parts = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
    prof = radial_profile(parts, data.r_out, bins=50)
    return Sample(prof.r, prof.d_r, prof.d_theta, prof.se_r, prof.se_theta)


def chi2_at(sample, kappa, theta, nu, model=displacement):
    try:
        d_r, d_t = model(sample.r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=RO)
    except (ResonanceError, ValueError):
        return math.inf
    if not (np.all(np.isfinite(d_r)) and np.all(np.isfinite(d_t))):
        return math.inf
    return float(np.sum(((d_r - sample.d_r) / sample.sigma_r) ** 2
                        + ((d_t - sample.d_theta) / sample.sigma_theta) ** 2))


def cartesian(kappa, theta, nu):
    return np.array([kappa * math.cos(theta), kappa * math.sin(theta), nu])


def fit_ours(sample):
    """All three models (elastic, even, odd) without bootstrap refits or null replicates."""
    t0 = time.perf_counter()
    res = fit_samples([sample], R=R, r_out=RO, null_replicates=0, refits=0)
    dt = time.perf_counter() - t0
    o = res.odd
    x = np.array([o.params["kappa_e"], o.params["kappa_o"], o.params["nu"]])
    return dt, (o.params["kappa"], o.params["theta"], o.params["nu"]), x, o.covariance


def fit_baseline(sample):
    xdata = np.concatenate([sample.r, sample.r])
    ydata = np.concatenate([sample.d_r, sample.d_theta])
    sigma = np.concatenate([sample.sigma_r, sample.sigma_theta])
    m = sample.r.size

    def f(_x, kappa, theta, nu):
        d_r, d_t = paper_formula(sample.r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=RO)
        out = np.concatenate([d_r, d_t])
        return np.where(np.isfinite(out), out, 1e6)

    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            p, cov = optimize.curve_fit(f, xdata, ydata, p0=BASELINE_START, sigma=sigma, absolute_sigma=True,
                                        bounds=([0.0, -np.inf, -0.999999], [np.inf, np.inf, 0.999999]), max_nfev=2000)
    except (RuntimeError, ValueError):
        p, cov = np.array(BASELINE_START), np.full((3, 3), np.inf)
    dt = time.perf_counter() - t0
    kappa, theta, nu = p
    J = np.array([[math.cos(theta), -kappa * math.sin(theta), 0.0], [math.sin(theta), kappa * math.cos(theta), 0.0],
                  [0.0, 0.0, 1.0]])
    cov_c = J @ cov @ J.T if np.all(np.isfinite(cov)) else np.full((3, 3), np.inf)
    del m
    return dt, (kappa, theta, nu), cartesian(kappa, theta, nu), cov_c


#: Search settings compared in "speed against global success" (module constants of the fitter, set for the run).
VARIANTS = (
    ("default: staged starts from branches within 6x the best grid chi2", {}),
    ("branches within 2x the best grid chi2", {"START_CHI2": 1.0}),
    ("every start run to convergence, 5 branches (the previous search)",
     {"START_CHI2": math.inf, "STAGE_NFEV": 60, "CONTINUE_CHI2": math.inf}),
    ("best grid branch + even optimum only", {"N_POLISH": 1}),
    ("5 branches", {"N_POLISH": 5}),
)


def speed_against_success(samples, truths):
    """Rows: median / 90th-percentile time and global success of the fitter under each :data:`VARIANTS` setting."""
    from oddgrowth.analysis.fit import models as fit_models

    rows = []
    for label, settings in VARIANTS:
        saved = {k: getattr(fit_models, k) for k in settings}
        for k, v in settings.items():
            setattr(fit_models, k, v)
        try:
            times, success = [], []
            for sample, (kappa, theta, nu) in zip(samples, truths):
                dt, (fk, ft, fn), _, _ = fit_ours(sample)
                times.append(dt)
                success.append(chi2_at(sample, fk, ft, fn) <= chi2_at(sample, kappa, theta, nu) * (1 + 1e-6) + 1e-9)
        finally:
            for k, v in saved.items():
                setattr(fit_models, k, v)
        rows.append(f"| {label} | {len(times)} | {1e3 * statistics.median(times):.1f} | "
                    f"{1e3 * float(np.percentile(times, 90)):.1f} | {100 * np.mean(success):.1f} % |")
    return rows


def summarise(name, times, success, within, joint, single):
    n = len(times)
    return (f"| {name} | {n} | {1e3 * statistics.median(times):.1f} | {1e3 * float(np.percentile(times, 90)):.1f} | "
            f"{100 * np.mean(success):.1f} % | {100 * np.mean(single):.1f} % | {100 * np.mean(within):.1f} % | "
            f"{100 * np.mean(joint):.1f} % |")


def bootstrap_calibration(n_real=12, bins=20):
    """Rows: how much of the true scatter of the bin means (d_theta) naive and sector-bootstrap errors capture.

    Synthetic particles with correlated swirls (``synthetic_particles(swirl=1.5)``: Gaussian vortices of
    radius 6); the true scatter is the standard deviation of the bin means over ``n_real`` independent
    realisations; bins near r = 0 and r_out (where the swirls vanish) are left out.
    """
    from oddgrowth.analysis.data.profiles import sector_bootstrap

    rows = []
    for n_sectors in (8, 16):
        means, boot, naive = [], [], []
        for seed in range(n_real):
            data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, swirl=1.5,
                                       rng=np.random.default_rng(100 + seed))
            parts = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
            prof = radial_profile(parts, data.r_out, bins=bins)
            reps = sector_bootstrap(parts, prof, n_boot=200, n_sectors=n_sectors, rng=np.random.default_rng(seed))
            means.append(prof.d_theta)
            boot.append(reps.std(axis=0, ddof=1)[1])
            naive.append(prof.se_theta)
        true_sd = np.std(means, axis=0, ddof=1)[3:-3]
        rows.append(f"| {n_sectors} | {np.median(np.mean(naive, axis=0)[3:-3] / true_sd):.2f} | "
                    f"{np.median(np.mean(boot, axis=0)[3:-3] / true_sd):.2f} |")
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="cases drawn over the box (hard cases are added)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--n-calibrated", type=int, default=12,
                    help="cases also timed with the chirality calibration and bootstrap refits")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    rows = {"oddgrowth": [[], [], [], [], []], "baseline": [[], [], [], [], []]}
    by_group = {}
    failures = []
    all_cases = cases(args.n, rng)
    for k, (group, kappa, theta, nu) in enumerate(all_cases):
        sample = make_sample(kappa, theta, nu, seed=args.seed * 100003 + k)
        chi2_true = chi2_at(sample, kappa, theta, nu)
        truth = cartesian(kappa, theta, nu)
        for name, fitter in (("oddgrowth", fit_ours), ("baseline", fit_baseline)):
            dt, (fk, ft, fn), x, cov = fitter(sample)
            chi2 = chi2_at(sample, fk, ft, fn)  # judged with the stable model for both
            success = chi2 <= chi2_true * (1 + 1e-6) + 1e-9
            sd = np.sqrt(np.clip(np.diag(cov), 0, None)) if np.all(np.isfinite(cov)) else np.full(3, np.inf)
            within_each = (np.abs(x - truth) <= 2 * sd) & np.isfinite(sd)
            within = bool(np.all(within_each))
            try:
                d = x - truth
                maha = float(d @ np.linalg.solve(cov, d)) if np.all(np.isfinite(cov)) else math.inf
            except np.linalg.LinAlgError:
                maha = math.inf
            joint = maha <= CHI2_3_954
            for lst, v in zip(rows[name], (dt, success, within, joint, float(np.mean(within_each)))):
                lst.append(v)
            g = by_group.setdefault((name, group), [[], [], [], [], []])
            for lst, v in zip(g, (dt, success, within, joint, float(np.mean(within_each)))):
                lst.append(v)
            if name == "oddgrowth" and not success:
                failures.append(f"| {group} | {kappa * RO**2:.4g} | {theta:.4f} | {nu:.3f} | {chi2:.1f} | "
                                f"{chi2_true:.1f} |")
    samples = [make_sample(kappa, theta, nu, seed=args.seed * 100003 + k)
               for k, (_group, kappa, theta, nu) in enumerate(all_cases)]
    variants = speed_against_success(samples, [c[1:] for c in all_cases])
    calibrated, flagged = [], 0
    for k, (_group, kappa, theta, nu) in enumerate(all_cases[: args.n_calibrated]):
        sample = make_sample(kappa, theta, nu, seed=args.seed * 100003 + k)
        t0 = time.perf_counter()
        res = fit_samples([sample], R=R, r_out=RO, null_replicates=N_NULL, refits=N_REFITS)
        calibrated.append(time.perf_counter() - t0)
        flagged += any("next to a resonance" in w for w in res.warnings)
    header = ["| method | fits | median time (ms) | 90th pct (ms) | global success | a parameter within 2 sigma "
              "(expected 95.4 %) | all three within 2 sigma | joint Mahalanobis within 2 sigma (expected 95.4 %) |",
              "|---|---:|---:|---:|---:|---:|---:|---:|"]
    body = [
        "## Fitting synthetic data (issues 5, 9)",
        "",
        f"Command: `python benchmarks/bench_fit.py --n {args.n} --seed {args.seed}`. " + machine_line()
        + f" Load average at the end: {os.getloadavg()[0]:.1f} (other jobs share the machine; times scale with it).",
        "",
        f"{len(all_cases)} cases ({args.n} over the box, 30 hard); N = 15000 particles, 50 bins, naive errors "
        "(independent noise). Definitions in the script's docstring. oddgrowth times are for all three "
        "models (elastic, even, odd: branch-by-branch search up to kappa r_out^2 = 2000) without "
        "bootstrap refits or null replicates.",
        "",
        f"With the chirality calibration ({N_NULL} null replicates) and bootstrap refits ({N_REFITS}, only "
        f"for optima next to a resonance; {flagged} of {len(calibrated)} cases): median "
        f"{statistics.median(calibrated):.2f} s, max {max(calibrated):.2f} s over the first {len(calibrated)} "
        "cases.",
        "",
        *header,
        summarise("oddgrowth fit_samples", *rows["oddgrowth"]),
        summarise("curve_fit on paper formula, one start", *rows["baseline"]),
        "",
        "Speed against global success: the same cases, fitted with other settings of the search (module "
        "constants of `oddgrowth.analysis.fit.models`, set by the script for the run):",
        "",
        "| search | fits | median time (ms) | 90th pct (ms) | global success |",
        "|---|---:|---:|---:|---:|",
        *variants,
        "",
        "By group:",
        "",
        *header,
        *[summarise(f"{name}: {group}", *v) for (name, group), v in sorted(by_group.items())],
        "",
        f"oddgrowth cases without global success: {len(failures)}",
    ]
    if failures:
        body += ["", "| group | kappa r_out^2 | theta | nu | chi2 of fit | chi2 at truth |",
                 "|---|---:|---:|---:|---:|---:|", *failures]
    body += [
        "",
        "### Errors under correlated noise (sector bootstrap calibration)",
        "",
        "Synthetic particles with swirls (Gaussian vortices of radius 6, `synthetic_particles(swirl=1.5)`), 12 "
        "realisations, 20 bins: the fraction of the true scatter of the bin means of d_theta that each error "
        "estimate captures (median over interior bins; 1 is exact).",
        "",
        "| sectors | naive error / true scatter | sector bootstrap / true scatter |",
        "|---:|---:|---:|",
        *bootstrap_calibration(),
    ]
    text = "\n".join(body)
    write_section("bench_fit", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
