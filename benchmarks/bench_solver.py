"""Benchmark: stable solver vs the paper's printed formula, speed and accuracy.

Run: ``python benchmarks/bench_solver.py`` (about 30 s).  Writes the
``bench_solver`` section of BENCHMARKS.md:

1. time per 1e5 radii of :func:`oddgrowth.displacement` and of
   :func:`oddgrowth.paper_formula` on generic parameters, medians of
   ``REPEATS`` interleaved timings measured in this one run, and their ratio;
2. the normwise relative error of both against the 40-digit reference for
   every case of ``tests/data/solver_reference.json``.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import machine_line, write_section

from oddgrowth.numerics.bessel_solution import solve
from oddgrowth.numerics.paper_formula import paper_formula
from oddgrowth.theory.errors import ResonanceError

N_POINTS = 100_000
REPEATS = 21
GENERIC = {
    "paper odd fit (real omega, near double root)": dict(kappa=0.026, theta=math.pi / 6, nu=0.35),
    "real omega, theta=0.3": dict(kappa=0.05, theta=0.3, nu=0.2),
    "complex omega, theta=1.2": dict(kappa=0.026, theta=1.2, nu=0.35),
    "theta=2.5 (beyond pi/2)": dict(kappa=0.01, theta=2.5, nu=-0.5),
}
SCENE = dict(R=450.0, r_out=75.0)
TABLE = Path(__file__).resolve().parent.parent / "tests" / "data" / "solver_reference.json"


def timing_rows():
    r = np.linspace(0.0, SCENE["r_out"], N_POINTS)
    rows = []
    for label, p in GENERIC.items():
        stable, paper = [], []
        for _ in range(REPEATS):  # interleaved so that machine noise hits both alike
            t0 = time.perf_counter()
            solve(r, **p, **SCENE)
            t1 = time.perf_counter()
            paper_formula(r, **p, **SCENE)
            t2 = time.perf_counter()
            stable.append(t1 - t0)
            paper.append(t2 - t1)
        ms_s, ms_p = 1e3 * statistics.median(stable), 1e3 * statistics.median(paper)
        regime = solve(r[:2], **p, **SCENE).regime
        rows.append(f"| {label} | {regime} | {ms_s:.2f} | {ms_p:.2f} | {ms_s / ms_p:.2f} |")
    return rows


def _err(d_r, d_t, ref_r, ref_t):
    if not (np.all(np.isfinite(d_r)) and np.all(np.isfinite(d_t))):
        return math.inf
    return float(np.max(np.hypot(d_r - ref_r, d_t - ref_t)) / np.max(np.hypot(ref_r, ref_t)))


def accuracy_rows():
    eps = np.finfo(float).eps
    rows, groups = [], {}
    for case in json.loads(TABLE.read_text())["cases"]:
        params = {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}
        if case["expect"] == "resonance":
            try:
                solve(case["r"], **params)
                verdict = "returned a value (wrong)"
            except ResonanceError as exc:
                verdict = f"ResonanceError ({exc.mode})"
            with np.errstate(all="ignore"):
                p_r, p_t = paper_formula(case["r"], **params)
            paper = "finite garbage" if np.all(np.isfinite(p_r)) else "inf/nan"
            rows.append(f"| {case['group']} | {case['name']} | - | - | {verdict} | {paper} | - |")
            continue
        ref_r = np.array([float(x) for x in case["d_r"]])
        ref_t = np.array([float(x) for x in case["d_theta"]])
        sol = solve(case["r"], **params)
        with np.errstate(all="ignore"):
            p_r, p_t = paper_formula(case["r"], **params)
        e_s, e_p = _err(sol.d_r, sol.d_theta, ref_r, ref_t), _err(p_r, p_t, ref_r, ref_t)
        tol = max(1e-10, 10 * sol.condition * eps)
        ok = "yes" if e_s <= tol else "NO"
        rows.append(f"| {case['group']} | {case['name']} | {sol.regime} | {sol.condition:.2g} | {e_s:.1e} | "
                    f"{e_p:.1e} | {ok} |")
        g = groups.setdefault(case["group"], [0, 0.0, 0.0, 0])
        g[0] += 1
        g[1] = max(g[1], e_s / tol)
        g[2] = max(g[2], e_p)
        g[3] += e_s <= tol
    summary = [f"| {name} | {n} | {passed}/{n} | {worst:.2g} | {paper:.1e} |"
               for name, (n, worst, paper, passed) in groups.items()]
    return summary, rows


def main() -> int:
    timing = timing_rows()
    summary, rows = accuracy_rows()
    body = "\n".join([
        "## Stable solver vs the paper's printed formula (issue 2)",
        "",
        "Command: `python benchmarks/bench_solver.py`. " + machine_line(),
        "",
        f"### Time per {N_POINTS:.0e} radii (median of {REPEATS} interleaved runs, R = 450, r_out = 75)",
        "",
        "| parameters | regime | stable (ms) | paper formula (ms) | ratio stable/paper |",
        "|---|---|---:|---:|---:|",
        *timing,
        "",
        "### Accuracy against the 40-digit reference (tests/data/solver_reference.json), by group",
        "",
        "Error: `max_r |d - d_ref| / max_r |d_ref|` (normwise over both components). Target: <= 1e-10, or",
        "<= 10 x condition x eps where the problem itself is ill-conditioned. `worst error/target` < 1 passes.",
        "",
        "| group | cases | stable meets target | worst error/target (stable) | worst error (paper formula) |",
        "|---|---:|---:|---:|---:|",
        *summary,
        "",
        "### Every case",
        "",
        "| group | case | regime | condition | stable error | paper-formula error | meets target |",
        "|---|---|---|---:|---:|---:|---|",
        *rows,
    ])
    write_section("bench_solver", body)
    print(body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
