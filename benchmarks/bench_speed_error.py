"""Benchmark: speed against achieved error of every evaluator of the growth problem (issue 10).

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_speed_error.py`` (a few minutes).  Writes the
``bench_speed_error`` section of BENCHMARKS.md and ``benchmarks/speed_vs_error.png``.

For each scene (the paper's odd-screened fit with real frequencies, a complex-frequency scene, and a strongly
screened one where the spectral remainder needs more points) and each
evaluator -- the clamped and sliding closed forms (leading source), the exact-source evaluators (closed form +
Chebyshev remainder) at several tolerances, the paper's printed formula -- the time per 1e5 radii (median of
``REPEATS`` interleaved runs, one call each; CPU time, with the wall-clock ratio beside it) and the normwise
relative error against the mpmath oracle of the
exact-source model of the same wall (65 radii, 30 digits: :mod:`oddgrowth.numerics.reference_walls`), and
against the oracle of the evaluator's own model (leading or exact).

The floor is the fastest honest float64 evaluation of the printed formula's Bessel content: two
``scipy.special.j1`` calls per point for real frequencies, one complex ``scipy.special.jv`` call per point for a
conjugate pair (``J1(conj z) = conj J1(z)``).
"""

from __future__ import annotations

import math
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from scipy import special

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import machine_line, write_section

from oddgrowth._files import atomic_write
from oddgrowth.numerics.bessel_solution import solve
from oddgrowth.numerics.paper_formula import paper_formula
from oddgrowth.numerics.reference_walls import reference_displacement_walls
from oddgrowth.theory.material import eigenvalues

N_POINTS = 100_000
REPEATS = 21
SEED = 0  # of the per-round shuffle of the evaluators' order
N_ORACLE = 65
SCENES = {
    "paper fit, real omega (theta=pi/6)": dict(kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0),
    "complex omega (theta=1.2), R/r_out=4": dict(kappa=0.026, theta=1.2, nu=0.35, R=300.0, r_out=75.0),
    "kappa r_out^2=2000, theta=0.7, R/r_out=2": dict(kappa=2000.0 / 75.0**2, theta=0.7, nu=0.3, R=150.0, r_out=75.0),
}
TOLERANCES = (1e-4, 1e-8, 1e-13)
PNG = Path(__file__).resolve().parent / "speed_vs_error.png"


def _evaluators(p):
    ev = {
        "floor: 2 j1 (real) / 1 complex jv (pair) per point": None,
        "paper formula (clamped, leading)": ("clamped", "leading", lambda r: paper_formula(r, **p)),
        "closed form, clamped (leading)": ("clamped", "leading", lambda r: solve(r, **p)),
        "closed form, sliding (leading)": ("sliding", "leading", lambda r: solve(r, **p, wall="sliding")),
    }
    for wall in ("clamped", "sliding"):
        for tol in TOLERANCES:
            ev[f"exact source, {wall}, tol={tol:g}"] = (
                wall, "exact", lambda r, w=wall, t=tol: solve(r, **p, wall=w, source="exact", tol=t))
    return ev


def _floor(p):
    wm, wp = eigenvalues(p["kappa"], p["theta"], p["nu"])
    if wm.imag == 0.0:
        om, op = math.sqrt(wm.real), math.sqrt(wp.real)
        return lambda r: (special.j1(om * r), special.j1(op * r))
    om = complex(np.sqrt(wm))
    return lambda r: special.jv(1, om * r)


def _oracle(p, wall, source, r):
    d_r, d_t = reference_displacement_walls(r, **p, wall=wall, source=source, digits=30)
    return np.array([float(x) for x in d_r]), np.array([float(x) for x in d_t])


def _error(values, ref):
    d_r, d_t = (np.asarray(v) for v in values)
    return float(np.max(np.hypot(d_r - ref[0], d_t - ref[1])) / np.max(np.hypot(*ref)))


def main() -> int:
    r_big = np.linspace(0.0, 75.0, N_POINTS)
    r_small = np.linspace(0.0, 75.0, N_ORACLE)
    rows, points = [], []
    rng = np.random.default_rng(SEED)
    for scene, p in SCENES.items():
        oracles = {(w, s): _oracle(p, w, s, r_small) for w in ("clamped", "sliding") for s in ("leading", "exact")}
        ev = _evaluators(p)
        funcs = {name: (_floor(p) if spec is None else spec[2]) for name, spec in ev.items()}
        times = {name: [] for name in funcs}
        walls = {name: [] for name in funcs}
        names = list(funcs)
        for _ in range(REPEATS):
            # a fresh order every round: no evaluator always runs after the same one (the heap state an
            # evaluator leaves -- freed pages, a trimmed arena -- otherwise biases whoever comes next)
            for k in rng.permutation(len(names)):
                name = names[k]
                c0, t0 = time.process_time(), time.perf_counter()
                funcs[name](r_big)
                walls[name].append(time.perf_counter() - t0)
                times[name].append(time.process_time() - c0)
        med = {name: 1e3 * statistics.median(t) for name, t in times.items()}
        med_wall = {name: 1e3 * statistics.median(t) for name, t in walls.items()}
        floor = med[next(iter(med))]
        floor_wall = med_wall[next(iter(med_wall))]
        for name, spec in ev.items():
            wall_ratio = med_wall[name] / floor_wall
            if spec is None:
                rows.append(f"| {scene} | {name} | {med[name]:.2f} | 1.00 | 1.00 | - | - |")
                continue
            wall, source, f = spec
            values = f(r_small)
            if hasattr(values, "d_r"):
                values = (values.d_r, values.d_theta)
            own = _error(values, oracles[(wall, source)])
            vs_exact = _error(values, oracles[(wall, "exact")])
            rows.append(f"| {scene} | {name} | {med[name]:.2f} | {med[name] / floor:.2f} | {wall_ratio:.2f} | "
                        f"{own:.1e} | {vs_exact:.1e} |")
            points.append((scene, name, med[name], vs_exact, own))
        closed = med["closed form, sliding (leading)"]
        exact = med["exact source, sliding, tol=1e-13"]
        rows.append(f"| {scene} | ratio exact-source sliding (tol 1e-13) / sliding closed form | "
                    f"{exact / closed:.2f} | | | | |")
        print(f"done {scene}", file=sys.stderr)
    _plot(points)
    body = "\n".join([
        "## Speed against error (issue 10)",
        "",
        "`OPENBLAS_NUM_THREADS=1 python benchmarks/bench_speed_error.py`; " + machine_line(),
        f"Time: median of {REPEATS} interleaved calls on {N_POINTS} radii (ms of process CPU time, the cost; the "
        "evaluators' order shuffled every round); `/ floor` in CPU time and in wall-clock time (on a loaded "
        f"machine the wall ratio carries the scheduler's noise). Load average at the end: {os.getloadavg()[0]:.1f}. "
        f"Errors: normwise relative, against "
        f"the 30-digit mpmath oracle on {N_ORACLE} radii, of the evaluator's own model (`own`) and of the "
        "exact-source model of the same wall (`vs exact`: the error a user of that wall actually makes).",
        "",
        "| scene | evaluator | CPU ms / 1e5 radii | / floor (CPU) | / floor (wall) | error (own model) | "
        "error vs exact source |",
        "|---|---|---:|---:|---:|---:|---:|",
        *rows,
        "",
        f"Plot: `benchmarks/{PNG.name}` (time vs error against the exact source, log-log).",
    ])
    write_section("bench_speed_error", body)
    print(body)
    return 0


def _plot(points):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    markers = {scene: m for scene, m in zip(SCENES, ("o", "s", "^"))}
    for scene, name, ms, err, _ in points:
        ax.loglog(max(err, 1e-17), ms, markers[scene], label=f"{name} [{scene.split(',')[0]}]")
    ax.set_xlabel("normwise relative error vs exact-source oracle")
    ax.set_ylabel("ms per 1e5 radii")
    ax.legend(fontsize=6, ncols=1, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    with atomic_write(PNG, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)


if __name__ == "__main__":
    sys.exit(main())
