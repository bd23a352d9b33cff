"""Benchmark: speed against achieved error of every evaluator of the growth problem (issue 10).

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_speed_error.py`` (a few minutes).  Writes the
``bench_speed_error`` section of BENCHMARKS.md and ``benchmarks/speed_vs_error.png``; with ``--inclusion`` only the
inflated-inclusion scene's section ``bench_speed_error_inclusion`` and ``benchmarks/speed_vs_error_inclusion.png``
(:func:`inclusion_benchmark`, below; the default runs both).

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

Growth fields (issue 28): for the scaled sphere ``Sphere(R, amplitude)`` and the Gaussian bump
``GaussianBump(amplitude, width)`` (width ``r_out/3`` and ``r_out/10``), at the paper's fit and a strongly screened
scene, both walls: the time per 1e5 radii and per call on 17 radii, the error against the 30-digit field oracle
(``reference_displacement_walls(..., growth=...)``) and the reported ``error_bound``; beside each bump row the sphere's
closed form at the same radii (the cost of a scene with a closed form), and the general evaluator on the sphere
itself.  Each row names the ``oddgrowth solve`` command that evaluates it.  ``--fields-only`` runs these rows alone.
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
from oddgrowth.numerics.smooth_field import solve_smooth_field
from oddgrowth.theory.growth import GaussianBump, Sphere
from oddgrowth.theory.material import Material, eigenvalues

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
#: the growth-field rows: two scenes (the paper's fit; strongly screened, complex frequencies), each field, both walls
FIELD_SCENES = {
    "paper fit (kappa r_out^2=146.25, theta=pi/6)": dict(kappa=0.026, theta=math.pi / 6, nu=0.35, r_out=75.0),
    "kappa r_out^2=2000, theta=1.2": dict(kappa=2000.0 / 75.0**2, theta=1.2, nu=0.3, r_out=75.0),
}
FIELDS_ROWS = {
    "Sphere(450, amplitude=0.05)": Sphere(450.0, amplitude=0.05),
    "GaussianBump(0.01, width=25)": GaussianBump(0.01, 25.0),
    "GaussianBump(0.01, width=7.5)": GaussianBump(0.01, 7.5),
}
N_SMALL = 17
FIELD_REPEATS = 11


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


def _command(p, field, wall, source):
    """The ``oddgrowth solve`` command that evaluates a row (on ``N_POINTS`` radii)."""
    args = [f"--kappa {p['kappa']!r}", f"--theta {p['theta']!r}", f"--nu {p['nu']!r}", f"--r-out {p['r_out']!r}"]
    if isinstance(field, Sphere):
        args.append(f"--R {field.R!r}" + ("" if field.amplitude == 1.0 else f" --growth sphere --amplitude "
                                                                             f"{field.amplitude!r}"))
    else:
        args.append(f"--growth gaussian --amplitude {field.amplitude!r} --width {field.width!r}")
    if wall != "clamped":
        args.append(f"--wall {wall}")
    if source is not None:
        args.append(f"--source {source}")
    return "`oddgrowth solve " + " ".join(args) + f" --n {N_POINTS}`"


def field_rows(rng):
    """The growth-field table: rows and plot points (see the module docstring)."""
    r_big = np.linspace(0.0, 75.0, N_POINTS)
    r_small = np.linspace(0.0, 75.0, N_ORACLE)
    r_call = np.linspace(0.0, 75.0, N_SMALL)
    rows, points = [], []
    for scene, p in FIELD_SCENES.items():
        for label, field in FIELDS_ROWS.items():
            for wall in ("clamped", "sliding"):
                oracle = _oracle_field(p, field, wall, r_small)
                ev = {}
                if isinstance(field, Sphere):
                    ev["closed form x amplitude (leading)"] = (
                        "leading", lambda r, f=field, w=wall, q=p: solve(r, **q, growth=f, wall=w), None)
                    ev["closed form + spectral remainder (exact)"] = (
                        "exact", lambda r, f=field, w=wall, q=p: solve(r, **q, growth=f, wall=w, source="exact"),
                        "exact")
                    ev["general spectral evaluator (exact)"] = (
                        "exact", lambda r, f=field, w=wall, q=p: solve_smooth_field(
                            r, Material(nu=q["nu"], kappa=q["kappa"], theta=q["theta"]), f.on_disk(q["r_out"]),
                            wall=w, source=None, tol=None), "exact")
                else:
                    ev["general spectral evaluator"] = (
                        "exact", lambda r, f=field, w=wall, q=p: solve(r, **q, growth=f, wall=w), None)
                    ev["beside it: sphere R=450 closed form, same radii"] = (
                        None, lambda r, w=wall, q=p: solve(r, **q, R=450.0, wall=w), None)
                times = {name: [] for name in ev}
                calls = {name: [] for name in ev}
                names = list(ev)
                for _ in range(FIELD_REPEATS):
                    for k in rng.permutation(len(names)):
                        f = ev[names[k]][1]
                        c0 = time.process_time()
                        f(r_big)
                        times[names[k]].append(time.process_time() - c0)
                        c0 = time.process_time()
                        f(r_call)
                        calls[names[k]].append(time.process_time() - c0)
                for name, (model, f, source) in ev.items():
                    ms = 1e3 * statistics.median(times[name])
                    ms_call = 1e3 * statistics.median(calls[name])
                    sol = f(r_small)
                    if name.startswith("general") and isinstance(field, Sphere):  # no flag picks it for a sphere
                        command = (f"`solve_smooth_field(r, Material(nu={p['nu']!r}, kappa={p['kappa']!r}, "
                                   f"theta={p['theta']!r}), {field!r}.on_disk(75.0), wall='{wall}', source=None, "
                                   "tol=None)`")
                    else:
                        command = _command(p, field if model is not None else Sphere(450.0), wall, source)
                    if model is None:
                        rows.append(f"| {scene} | {label} | {wall} | {name} | {ms:.2f} | {ms_call:.3f} | - | - | "
                                    f"{command} |")
                        continue
                    own = oracle if model == "exact" else _oracle_field(p, field, wall, r_small, source="leading")
                    err = _error((sol.d_r, sol.d_theta), own)
                    vs_exact = _error((sol.d_r, sol.d_theta), oracle)
                    rows.append(f"| {scene} | {label} | {wall} | {name} ({sol.evaluator}) | {ms:.2f} | "
                                f"{ms_call:.3f} | {err:.1e} / {vs_exact:.1e} | {sol.error_bound:.1e} | {command} |")
                    points.append((scene, f"{label}, {wall}: {name}", ms, vs_exact, err))
        print(f"done fields {scene}", file=sys.stderr)
    return rows, points


def _oracle_field(p, field, wall, r, source="exact"):
    d_r, d_t = reference_displacement_walls(r, **p, wall=wall, source=source, growth=field, digits=30)
    return np.array([float(x) for x in d_r]), np.array([float(x) for x in d_t])


def fields_section(rows) -> str:
    return "\n".join([
        "### Growth fields (issue 28)",
        "",
        "The scaled sphere and the Gaussian bump (width r_out/3 and r_out/10), r_out = 75, both walls. CPU time: "
        f"median of {FIELD_REPEATS} interleaved calls, on {N_POINTS} radii and on {N_SMALL} radii (one call: the "
        "spectral solve dominates); error: normwise relative against the 30-digit field oracle on "
        f"{N_ORACLE} radii, of the row's own model / of the exact source (the same for a bump, which has no other); "
        "`error_bound`: what the evaluator reports. The rows `beside it` time the paper's sphere (closed form) at the "
        "same radii and the same material. Each row's command evaluates it (the general evaluator on a sphere has no "
        "command-line flag: its Python call, `oddgrowth.numerics.smooth_field`).",
        "",
        "| scene | field | wall | evaluator | CPU ms / 1e5 radii | CPU ms / call (17 radii) | error (own / vs exact) | "
        "error_bound | command |",
        "|---|---|---|---|---:|---:|---:|---:|---|",
        *rows,
    ])


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fields-only", action="store_true", help="only the growth-field rows (the section keeps "
                        "the other rows of its last full run)")
    parser.add_argument("--inclusion", action="store_true", help="only the inflated-inclusion section")
    args = parser.parse_args(argv)
    if args.inclusion:
        inclusion_benchmark()
        return 0
    if args.fields_only:
        frows, _ = field_rows(np.random.default_rng(SEED))
        body = _replace_fields(fields_section(frows))
        write_section("bench_speed_error", body)
        print(fields_section(frows))
        return 0
    return _main_full()


def _replace_fields(section: str) -> str:
    """The current section of BENCHMARKS.md with its growth-field part replaced by ``section``."""
    from _report import BENCHMARKS_MD

    text = BENCHMARKS_MD.read_text()
    begin, end = "<!-- BEGIN bench_speed_error -->\n", "<!-- END bench_speed_error -->"
    body = text[text.index(begin) + len(begin):text.index(end)]
    marker = "### Growth fields (issue 28)"
    head = body[:body.index(marker)] if marker in body else body.rstrip() + "\n\n"
    return head + section


def _main_full() -> int:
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
    frows, fpoints = field_rows(rng)
    _plot(points, fpoints)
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
        f"Plot: `benchmarks/{PNG.name}` (time vs error against the exact source, log-log; the growth fields' rows "
        "below as crosses).",
        "",
        fields_section(frows),
    ])
    write_section("bench_speed_error", body)
    print(body)
    inclusion_benchmark()
    return 0


def _plot(points, field_points=()):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 7), layout="constrained")
    ax = fig.subplots()
    markers = {scene: m for scene, m in zip(SCENES, ("o", "s", "^"))}
    markers.update({scene: m for scene, m in zip(FIELD_SCENES, ("x", "+"))})
    for scene, name, ms, err, _ in [*points, *field_points]:
        ax.loglog(max(err, 1e-17), ms, markers[scene], label=f"{name} [{scene.split(',')[0]}]")
    ax.set_xlabel("normwise relative error vs exact-source oracle")
    ax.set_ylabel("ms per 1e5 radii")
    ax.legend(fontsize=6, ncols=1, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    import io

    from PIL import Image

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    buffer.seek(0)
    # 256 colours (the plot has about 40): a quarter of the RGBA file's size, under the repository's 100 kB
    image = Image.open(buffer).convert("RGB").quantize(colors=256, method=Image.Quantize.FASTOCTREE)
    with atomic_write(PNG, "wb") as fh:
        image.save(fh, format="png", optimize=True)


# ---------------------------------------------------------------------------------------------------------------
# The inflated-inclusion scene (issue 28): its own section (bench_speed_error_inclusion) and plot
# ---------------------------------------------------------------------------------------------------------------
INCLUSION_RO = 75.0
INCLUSION_DELTA = 0.75
INCLUSION_REPEATS = 11
#: radii of the oracle comparison (fractions of [r_in, r_out], denser near r_in) and of a fit-sized call
INCLUSION_FRACTIONS = (0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99, 1.0)
INCLUSION_FIT_RADII = 50
INCLUSION_PNG = Path(__file__).resolve().parent / "speed_vs_error_inclusion.png"
INCLUSION_COMBOS = (("clamped", "clamped"), ("clamped", "sliding"), ("sliding", "clamped"), ("sliding", "sliding"))


def _inclusion_scenes():
    from oddgrowth.theory.material import double_root_theta

    ro2 = INCLUSION_RO**2
    return {
        "paper-like, real omega (kappa=0.026, theta=pi/6), r_in/r_out=0.05":
            dict(kappa=0.026, theta=math.pi / 6, nu=0.35, u_in=0.05),
        "complex omega, kappa r_out^2=3000, theta=1.2, r_in/r_out=0.05":
            dict(kappa=3000.0 / ro2, theta=1.2, nu=0.35, u_in=0.05),
        "negative real omega^2, kappa r_out^2=3000, theta=-3.1, r_in/r_out=0.02":
            dict(kappa=3000.0 / ro2, theta=-3.1, nu=-0.6, u_in=0.02),
        "small kappa (series), kappa r_out^2=0.5, theta=pi/6, r_in/r_out=0.01":
            dict(kappa=0.5 / ro2, theta=math.pi / 6, nu=0.35, u_in=0.01),
        "double root (confluent), kappa r_out^2=100, r_in/r_out=0.05":
            dict(kappa=100.0 / ro2, theta=double_root_theta(0.35), nu=0.35, u_in=0.05),
    }


def _inclusion_floor(p):
    """The Bessel content of the evaluation: two real functions per mode (``j1, y1`` or ``i1e, k1e``), or one
    complex ``jve`` and one ``hankel1e`` for a conjugate pair, on ``r/r_out``."""
    wm, wp = eigenvalues(p["kappa"] * INCLUSION_RO**2, p["theta"], p["nu"])
    if wm.imag != 0.0:
        z = complex(1j * np.sqrt(-complex(wm)))
        return lambda u: (special.jve(1, z * u), special.hankel1e(1, z * u))
    funcs = []
    for w in (wm.real, wp.real):
        k = math.sqrt(abs(w))
        funcs.append((special.j1, special.y1, k) if w > 0 else (special.i1e, special.k1e, k))
    return lambda u: [f(k * u) for f1, f2, k in funcs for f in (f1, f2)]


def _inclusion_radii(u_in, fractions):
    r_in = u_in * INCLUSION_RO
    r = r_in + (INCLUSION_RO - r_in) * np.asarray(fractions, dtype=float)
    r[0], r[-1] = r_in, INCLUSION_RO
    return r


def _cpu_median(f, repeats):
    times = []
    for _ in range(repeats):
        c0 = time.process_time()
        f()
        times.append(time.process_time() - c0)
    return 1e3 * statistics.median(times)


def inclusion_benchmark() -> None:
    """Rows for the inclusion scene: time per call (1e5 radii; a fit-sized call of 50 radii, where the set-up and
    the condition estimate dominate) and the normwise error against the 30-digit shooting oracle
    (:mod:`oddgrowth.numerics.reference_inclusion`), with the reported error bound beside it."""
    from oddgrowth.numerics.inclusion import evaluate_inclusion
    from oddgrowth.numerics.reference_inclusion import reference_inclusion

    rows, points = [], []
    for scene, p in _inclusion_scenes().items():
        r_big = _inclusion_radii(p["u_in"], np.linspace(0.0, 1.0, N_POINTS))
        r_fit = _inclusion_radii(p["u_in"], np.linspace(0.0, 1.0, INCLUSION_FIT_RADII))
        r_small = _inclusion_radii(p["u_in"], INCLUSION_FRACTIONS)
        floor_f = _inclusion_floor(p)
        u_big = r_big / INCLUSION_RO
        floor = _cpu_median(lambda f=floor_f, u=u_big: f(u), INCLUSION_REPEATS)
        rows.append(f"| {scene} | floor: the modes' Bessel content | - | {floor:.2f} | 1.00 | - | - | - | - | - |")
        for inner, wall in INCLUSION_COMBOS:
            args = (p["kappa"], p["theta"], p["nu"], p["u_in"] * INCLUSION_RO, INCLUSION_DELTA, INCLUSION_RO)

            def run(r, a=args, i=inner, w=wall):
                return evaluate_inclusion(r, *a, inner=i, wall=w)

            big = _cpu_median(lambda f=run, r=r_big: f(r), INCLUSION_REPEATS)
            fit = _cpu_median(lambda f=run, r=r_fit: f(r), INCLUSION_REPEATS)
            sol = run(r_small)
            ref = reference_inclusion(r_small, kappa=p["kappa"], theta=p["theta"], nu=p["nu"],
                                      r_in=p["u_in"] * INCLUSION_RO, delta=INCLUSION_DELTA, r_out=INCLUSION_RO,
                                      inner=inner, wall=wall, digits=30)
            err = _error((sol.d_r, sol.d_theta), tuple(np.array([float(x) for x in v]) for v in ref))
            combo = f"{inner[0].upper()}{wall[0].upper()}"
            rows.append(f"| {scene} | closed form, inner {inner}, wall {wall} | {sol.regime} | {big:.2f} | "
                        f"{big / floor:.2f} | {fit:.2f} | {err:.1e} | {sol.error_bound:.1e} | {sol.condition:.3g} "
                        f"| {'yes' if err <= sol.error_bound else 'NO'} |")
            points.append((scene, combo, big, err))
        print(f"done {scene}", file=sys.stderr)
    _inclusion_plot(points)
    body = "\n".join([
        "## Speed against error: the inflated inclusion (issue 28)",
        "",
        "`OPENBLAS_NUM_THREADS=1 python benchmarks/bench_speed_error.py --inclusion`; " + machine_line(),
        f"Time: median of {INCLUSION_REPEATS} calls (ms of process CPU time) of `numerics.inclusion."
        f"evaluate_inclusion` on {N_POINTS} radii in `[r_in, r_out]` (`/ floor`: against the modes' Bessel content "
        f"alone, two real or one complex pair of calls per mode and radius) and on {INCLUSION_FIT_RADII} radii (a "
        "fit's call: the set-up, the 4x4 wall system and the finite-difference condition estimate, ~5 solves of the "
        "wall system, dominate). Errors: normwise relative, against the 30-digit Taylor-shooting oracle on "
        f"{len(INCLUSION_FRACTIONS)} radii; `bound` is the reported `error_bound`, `condition` the problem's own. "
        f"Load average at the end: {os.getloadavg()[0]:.1f}.",
        "",
        "| scene | evaluator | regime | CPU ms / 1e5 radii | / floor | CPU ms / 50 radii | error | bound | "
        "condition | error <= bound |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---|",
        *rows,
        "",
        f"Plot: `benchmarks/{INCLUSION_PNG.name}` (time per 1e5 radii vs error against the oracle, log-log).",
    ])
    write_section("bench_speed_error_inclusion", body)
    print(body)


def _inclusion_plot(points):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 5), layout="constrained")
    ax = fig.subplots()
    scenes = list(dict.fromkeys(s for s, *_ in points))
    markers = dict(zip(scenes, ("o", "s", "^", "v", "D")))
    colors = dict(zip(("CC", "CS", "SC", "SS"), ("C0", "C1", "C2", "C3")))
    for scene, combo, ms, err in points:
        ax.loglog(max(err, 1e-18), ms, markers[scene], color=colors[combo], label=f"{combo} [{scene.split(',')[0]}]")
    ax.set_xlabel("normwise relative error vs the 30-digit oracle")
    ax.set_ylabel("CPU ms per 1e5 radii")
    ax.set_title("inflated inclusion: inner/outer wall CC, CS, SC, SS")
    ax.legend(fontsize=6, ncols=1, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    with atomic_write(INCLUSION_PNG, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)


if __name__ == "__main__":
    sys.exit(main())
