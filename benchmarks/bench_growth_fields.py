"""The growth fields in the MD end to end (issue 28): the same jammed packing grown by four fields, at two pressures.

Run: ``nice -n 10 python benchmarks/bench_growth_fields.py [--workdir /tmp/bench_growth_fields] [--N 2000]
[--seed 1] [--pressures 2 0.005] [--bins 10] [--reuse] [--fit]``.  For each pressure one jammed packing is made by

  (a) ``oddgrowth simulate --N N --pressure P --seed S --R-ratio 6``: the paper's sphere at R/r_out = 6,

and grown again from its relaxed packing before growth (``--initial`` of (a), within ``--pressure-rtol`` of P, so
grown as is: zero iterations before growth, the same disks and container) by

  (b) the scaled sphere, ``--amplitude 0.25`` (R/r_out = 6);
  (c) a Gaussian bump, ``--growth gaussian --width W --amplitude A`` with ``W = 0.3 r_out`` and ``A`` chosen so that
      its span of ``phi`` over the disk, ``A (1 - exp(-r_out^2/(2 W^2)))``, is the sphere's at R/r_out = 6,
      ``phi_sphere(0) - phi_sphere(r_out)``: radius changes comparable to (a)'s;
  (d) an inflated inclusion, ``--growth inclusion --r-in 0.1 r_out --delta 0.01 r_in``: the disks within ``r_in``
      of the centre grow by 1 % in radius.

Each run is one ``oddgrowth simulate`` subprocess (one at a time, single-threaded; its CPU time by
``os.wait4``); the table gives the pressure before and after growth and its relative change, the iterations and
wall time of the relaxation after growth, and the angle-averaged profile as ``oddgrowth profile RUN --json
--bins B`` gives it (each command in the JSON).  The NPZs stay in ``--workdir`` (not in the repository); their
paths are in ``benchmarks/bench_growth_fields.json`` so that the rows can be refitted once the fitter takes
every field (``--reuse``: a complete NPZ is not simulated again, its row is rebuilt from the file).  ``--fit`` fits
each run with ``oddgrowth fit NPZ --json`` (its field from the file; the command, a summary and the wall time in the
row) and adds the fit table.  Writes the ``bench_growth_fields`` section of BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import subprocess
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads: as the MD verbs run
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, merged_rows, write_rows, write_section

from oddgrowth.cli import main
from oddgrowth.theory.growth import Sphere

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_growth_fields.json")
#: R/r_out of the sphere runs (the paper's 450/75)
R_RATIO = 6.0
#: amplitude of the scaled sphere (b)
SCALED_AMPLITUDE = 0.25
#: width of the Gaussian bump (c), in units of r_out
WIDTH_OVER_R_OUT = 0.3
#: radius of the inclusion (d), in units of r_out, and its disks' radius growth (delta / r_in)
R_IN_OVER_R_OUT = 0.1
INCLUSION_GROWTH = 0.01
FIELDS = ("sphere", "scaled sphere", "gaussian", "inclusion")


def field_flags(name: str, r_out: float) -> list[str]:
    """The growth flags of field ``name`` (module docstring) for the packing of container radius ``r_out``."""
    if name == "sphere":
        return ["--R-ratio", repr(R_RATIO)]
    if name == "scaled sphere":
        return ["--R-ratio", repr(R_RATIO), "--amplitude", repr(SCALED_AMPLITUDE)]
    if name == "gaussian":
        width = WIDTH_OVER_R_OUT * r_out
        sphere = Sphere(R_RATIO * r_out, r_out=r_out)
        span = float(sphere.phi(0.0) - sphere.phi(r_out))
        amplitude = span / -math.expm1(-r_out**2 / (2 * width**2))
        return ["--growth", "gaussian", "--amplitude", repr(amplitude), "--width", repr(width)]
    r_in = R_IN_OVER_R_OUT * r_out
    return ["--growth", "inclusion", "--r-in", repr(r_in), "--delta", repr(INCLUSION_GROWTH * r_in)]


def simulate(argv: list[str]) -> tuple[int, float, float]:
    """``(exit status, wall seconds, CPU seconds)`` of ``python -m oddgrowth simulate ARGV`` (its stderr to a log)."""
    log = argv[argv.index("--out") + 1] + ".log"
    t0 = time.monotonic()
    with open(log, "w") as err:
        proc = subprocess.Popen([sys.executable, "-m", "oddgrowth", "simulate", *argv, "--progress-interval", "60"],
                                stdout=subprocess.DEVNULL, stderr=err)
        _pid, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return proc.returncode, time.monotonic() - t0, usage.ru_utime + usage.ru_stime


def complete(path: str) -> bool:
    try:
        with np.load(path) as f:
            return bool(f["converged_before"]) and bool(f["converged_after"])
    except (OSError, KeyError, ValueError):
        return False


def profile(path: str, bins: int) -> tuple[list[str], dict]:
    """The command and the sample of ``oddgrowth profile PATH --json --bins BINS`` (run in this process)."""
    argv = ["profile", path, "--json", "--bins", str(bins)]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(argv)
    if status != 0:
        raise RuntimeError(f"oddgrowth {' '.join(argv)} exited {status}")
    return argv, json.loads(out.getvalue())["samples"][0]


def fit(path: str) -> tuple[list[str], dict, float]:
    """The command, the JSON and the wall seconds of ``oddgrowth fit PATH --json`` (run in this process; defaults:
    50 bins, 200 sector-bootstrap replicates, 99 null replicates); the JSON is ``{"error": ...}`` if it fails."""
    argv = ["fit", path, "--json"]
    out, err = io.StringIO(), io.StringIO()
    t0 = time.monotonic()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    seconds = time.monotonic() - t0
    if status != 0:
        lines = err.getvalue().strip().splitlines()
        return argv, {"error": lines[-1] if lines else f"exit {status}"}, seconds
    return argv, json.loads(out.getvalue()), seconds


def fit_summary(doc: dict) -> dict:
    """What the fit table shows of one fit: the preferred model, every model's main parameters, chirality."""
    if "error" in doc:
        return {"error": doc["error"]}
    models = {}
    for name in ("elastic", "even", "odd"):
        m = doc[name]
        models[name] = {"params": {k: m["params"][k] for k in ("kappa_r_out2", "theta", "nu", "delta")
                                   if k in m["params"]},
                        "stderr": {k: m["stderr"][k] for k in ("kappa_r_out2", "theta", "nu", "delta")
                                   if k in m["stderr"]},
                        "chi2_dof": m["chi2"] / m["dof"] if m["dof"] else None}
    return {"model": doc["model"], "models": models, "p_chirality": doc["chirality"]["p_value"],
            "chirality_test": doc["chirality"]["test"], "scene_model": doc.get("scene_model"),
            "warnings": doc.get("warnings", [])}


def row_of(path: str, field: str, command: list[str], bins: int, seconds=None, cpu=None) -> dict:
    with np.load(path) as f:
        keys = ("N", "seed", "pressure_target", "pressure_before", "pressure_after", "iterations_before",
                "iterations_after", "wall_time_compress", "wall_time_relax", "wall_time_total", "r_out", "area_ratio",
                "growth_json", "max_force_after")
        row = {k: f[k].item() for k in keys}
        factors = np.asarray(f["growth_factors"])
    row.update(field=field, npz=os.path.abspath(path), command=["oddgrowth", "simulate", *command],
               seconds=seconds, cpu_seconds=cpu, factor_min=float(factors.min()), factor_max=float(factors.max()),
               disks_grown=int(np.count_nonzero(factors != 1.0)),
               pressure_change=(row["pressure_after"] - row["pressure_before"]) / row["pressure_before"],
               measured=time.strftime("%Y-%m-%d", time.gmtime(os.path.getmtime(path))))
    argv, sample = profile(path, bins)
    row["profile_command"] = ["oddgrowth", *argv]
    row["profile"] = {k: sample[k] for k in ("r_min", "r_max", "r", "d_r", "d_theta", "sigma_r", "sigma_theta",
                                            "count")}
    return row


def add_fits(rows: list[dict]) -> None:
    """``oddgrowth fit NPZ --json`` of every row with an NPZ (``--fit``): its command, summary and wall time."""
    for r in rows:
        if "error" in r or not os.path.exists(r.get("npz", "")):
            continue
        argv, doc, seconds = fit(r["npz"])
        r["fit_command"] = ["oddgrowth", *argv]
        r["fit"] = fit_summary(doc)
        r["fit_seconds"] = seconds
        print(f"fit {r['field']} at P = {r['pressure_target']:g}: {r['fit'].get('model', r['fit'].get('error'))} "
              f"after {seconds:.0f} s", file=sys.stderr)


def _pm(m: dict, key: str, spec: str = ".3g") -> str:
    if key not in m["params"]:
        return "-"
    value, err = m["params"][key], m["stderr"].get(key)
    return f"{value:{spec}}" + ("" if err is None else f" +- {err:{spec}}")


def fit_table(rows: list[dict]) -> list[str]:
    """The fit table (``--fit``): per row the preferred model and the odd model's (kappa r_out^2, theta, nu)."""
    done = [r for r in rows if "fit" in r]
    if not done:
        return []
    lines = ["", "Fits: `oddgrowth fit NPZ --json` of each run (`--fit`; defaults: 50 bins on [r_min, r_max], 200 "
             "sector-bootstrap replicates, 99 null replicates, clamped wall; each run's field read from its NPZ; the "
             "command of each row is `fit_command` in the JSON). Preferred: the model chosen (odd only when the "
             "calibrated chirality test gives p < 0.05 and the odd optimum is unflagged). Parameters of the odd "
             "model, and the preferred model's "
             "(kappa r_out^2, nu) when it is not odd, +- the fit's standard errors (inf: nu at its bound 1). "
             "chi2/dof of the preferred model. Fit time: wall seconds on the shared 2-core machine (other jobs "
             "ran beside these fits: compare the columns, not the absolute times).", "",
             "| P | field | preferred | kappa r_out^2 (odd) | theta (odd) | nu (odd) | preferred: kappa r_out^2, nu | "
             "chi2/dof | p (chirality) | fit [s] |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in done:
        f = r["fit"]
        if "error" in f:
            lines.append(f"| {r['pressure_target']:g} | {r['field']} | {f['error']} | | | | | | | |")
            continue
        odd, best = f["models"]["odd"], f["models"][f["model"]]
        preferred = "" if f["model"] == "odd" else f"{_pm(best, 'kappa_r_out2')}, {_pm(best, 'nu')}"
        lines.append(f"| {r['pressure_target']:g} | {r['field']} | {f['model']} | {_pm(odd, 'kappa_r_out2')} | "
                     f"{_pm(odd, 'theta')} | {_pm(odd, 'nu')} | {preferred} | {_g(best['chi2_dof'], '.3f')} | "
                     f"{f['p_chirality']:.2f} | {r['fit_seconds']:.0f} |")
    inclusion = [r for r in done if "error" not in r["fit"] and "delta" in r["fit"]["models"]["odd"]["params"]]
    if inclusion:
        parts = []
        for r in inclusion:
            imposed = float(json.loads(r["growth_json"])["delta"])
            models = r["fit"]["models"]
            parts.append(f"P {r['pressure_target']:g}, imposed {imposed:.4g}: " + ", ".join(
                f"{name} {_pm(models[name], 'delta', '.4g')} (x {models[name]['params']['delta'] / imposed:.3f})"
                for name in ("elastic", "even", "odd")))
        lines += ["", "Inclusion: the fitted (effective) displacement at r_in, delta, of each model against the "
                  "imposed one (x: their ratio; the elastic model is delta alone, no nu; the even model's nu is not "
                  "determined, reported at 0): " + "; ".join(parts) + "."]
    probes: dict = {}
    for r in done:
        if "error" not in r["fit"] and "nu" in r["fit"]["models"]["elastic"]["params"]:  # (the inclusion's: no nu)
            e = r["fit"]["models"]["elastic"]
            probes.setdefault(r["pressure_target"], []).append(f"{r['field']} {_pm(e, 'nu')}")
    if probes:
        lines += ["", "Probes of one packing compared (the elastic model's nu: the material constant every "
                  "field with a body force fits): "
                  + "; ".join(f"P {p:g}: " + ", ".join(v) for p, v in probes.items()) + "."]
    return lines


def run(workdir: str, n: int, seed: int, pressures, bins: int, reuse: bool) -> list[dict]:
    os.makedirs(workdir, exist_ok=True)
    rows = []
    for pressure in pressures:
        stem = os.path.join(workdir, f"N{n}_P{pressure:g}_s{seed}")
        base = f"{stem}_sphere.npz"
        common = ["--N", str(n), "--pressure", repr(float(pressure)), "--seed", str(seed), "--quiet"]
        for field in FIELDS:
            out = base if field == "sphere" else f"{stem}_{field.replace(' ', '_')}.npz"
            if field == "sphere":
                argv = [*common, *field_flags(field, math.nan), "--out", out]
            else:
                with np.load(base) as f:
                    r_out = float(f["r_out"])
                argv = [*common, "--initial", base, *field_flags(field, r_out), "--out", out]
            seconds = cpu = None
            if not (reuse and complete(out)):
                for stale in (out, out + ".checkpoint.npz"):
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(stale)
                status, seconds, cpu = simulate(argv)
                print(f"{field} at P = {pressure:g}: exit {status} after {seconds:.0f} s", file=sys.stderr)
                if status != 0:
                    with open(out + ".log") as fh:
                        last = [line for line in fh if line.strip()][-1:]
                    rows.append({"field": field, "pressure_target": pressure, "N": n, "seed": seed,
                                 "error": f"exit {status}: {''.join(last).strip()}",
                                 "command": ["oddgrowth", "simulate", *argv]})
                    if field == "sphere":
                        break  # no packing to grow the others from
                    continue
            rows.append(row_of(out, field, argv, bins, seconds, cpu))
    return rows


def _g(x, spec=".4g") -> str:
    return "-" if x is None else format(x, spec)


def report(rows: list[dict]) -> str:
    lines = [
        "## Growth fields in the MD end to end (issue 28)",
        "",
        machine_line(),
        "",
        "Command: `nice -n 10 python benchmarks/bench_growth_fields.py --workdir /tmp/bench_growth_fields` (each row: "
        "its `command` and `profile_command` in benchmarks/bench_growth_fields.json, with the NPZ path; the NPZs are "
        "not in the repository). One jammed packing per pressure (N, seed 1; the paper's radii; default settings, "
        "numba kernel), made by run (a) and grown again from its relaxed state before growth by the other fields "
        "(`--initial`: zero iterations before growth, the same disks and container): (a) the paper's sphere at "
        "R/r_out = 6; (b) the scaled sphere, amplitude 0.25; (c) a Gaussian bump of width 0.3 r_out whose span of "
        "phi over the disk equals the sphere's (so radius changes are comparable: factors below); (d) an inflated "
        "inclusion, r_in = 0.1 r_out, delta = 0.01 r_in (its disks grow by 1 % in radius). Pressure change: "
        "(P after - P before) / P before, both contact-virial at force balance in the same container. Relax: "
        "iterations and wall time of the relaxation after growth (the machine is shared: wall times carry load). "
        "Fits: the table after the profiles (`--fit`).",
        "",
        "| N | P | field | factors phi^a (min, max; disks grown) | area ratio | P before | P after | P change | "
        "relax iterations | relax [s] | total [s] | CPU [s] | measured |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    ordered = sorted(rows, key=lambda r: (r.get("N", 0), -r.get("pressure_target", 0), FIELDS.index(r["field"])))
    for r in ordered:
        if "error" in r:
            lines.append(f"| {r['N']} | {r['pressure_target']:g} | {r['field']} | {r['error']} | | | | | | | | | |")
            continue
        field = json.loads(r["growth_json"])
        label = r["field"] + " (" + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                              for k, v in field.items() if k != "name") + ")"
        lines.append(
            f"| {r['N']} | {r['pressure_target']:g} | {label} | {r['factor_min']:.5f}, {r['factor_max']:.5f}; "
            f"{r['disks_grown']} | {r['area_ratio']:.6f} | {_g(r['pressure_before'])} | {_g(r['pressure_after'])} | "
            f"{r['pressure_change']:+.3g} | {r['iterations_after']} | {r['wall_time_relax']:.1f} | "
            f"{r['wall_time_total']:.1f} | {_g(r.get('cpu_seconds'), '.1f')} | {r['measured']} |")
    lines += ["", "Angle-averaged radial displacement `d_r` (in units of 1e-3 of the grain-radius length unit) per bin "
              "of `oddgrowth profile --bins 10` (bins on [r_min, r_max]: r_max = r_out minus one mean diameter; "
              "r_min = 0, r_in for the inclusion); errors are the sector bootstrap's (200 replicates) in the JSON.",
              ""]
    for r in ordered:
        if "error" in r:
            continue
        p = r["profile"]
        cells = " ".join(f"{1e3 * d:+.2f}" for d in p["d_r"])
        lines.append(f"- N {r['N']}, P {r['pressure_target']:g}, {r['field']} (r from {p['r_min']:.3g} to "
                     f"{p['r_max']:.3g}): {cells}")
    lines += fit_table(ordered)
    ratios = linearity(ordered)
    if ratios:
        lines += ["", f"Linear response: the scaled sphere's profile over the sphere's (least squares over the bins, "
                  f"sum d_r(b) d_r(a) / sum d_r(a)^2, the same bins; {SCALED_AMPLITUDE:g} if the response were "
                  "linear in the amplitude, as the theory assumes): "
                  + "; ".join(f"N {n}, P {p:g}: {q:.3f}" for (n, p), q in ratios.items()) + "."]
    return "\n".join(lines)


def linearity(rows: list[dict]) -> dict:
    """``{(N, P): ratio}`` of the scaled sphere's d_r profile to the sphere's (least squares, same bins)."""
    by = {(r.get("N"), r.get("pressure_target"), r["field"]): r for r in rows if "error" not in r}
    out = {}
    for (n, p, field), r in by.items():
        other = by.get((n, p, "scaled sphere"))
        if field != "sphere" or other is None or r["profile"]["r"] != other["profile"]["r"]:
            continue
        a, b = np.asarray(r["profile"]["d_r"]), np.asarray(other["profile"]["d_r"])
        out[(n, p)] = float(np.dot(a, b) / np.dot(a, a))
    return out


def key(row: dict) -> tuple:
    return (row.get("N"), row.get("pressure_target"), row.get("seed"), row["field"])


def main_cli() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workdir", default="/tmp/bench_growth_fields")
    p.add_argument("--N", type=int, default=2000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--pressures", type=float, nargs="+", default=[2.0, 0.005])
    p.add_argument("--bins", type=int, default=10)
    p.add_argument("--reuse", action="store_true", help="rebuild the rows of complete NPZs instead of simulating")
    p.add_argument("--fit", action="store_true", help="also fit every run (oddgrowth fit NPZ --json): the fit table")
    args = p.parse_args()
    new = run(args.workdir, args.N, args.seed, args.pressures, args.bins, args.reuse)
    if args.fit:
        add_fits(new)
    earlier = {key(r): r for r in merged_rows(RESULTS, [], key)}
    for r in new:  # a reused NPZ keeps the times its simulation was measured with
        if r.get("seconds") is None and key(r) in earlier and earlier[key(r)].get("npz") == r.get("npz"):
            r["seconds"], r["cpu_seconds"] = earlier[key(r)].get("seconds"), earlier[key(r)].get("cpu_seconds")
    rows = merged_rows(RESULTS, new, key)
    write_rows(RESULTS, rows)
    write_section("bench_growth_fields", report(rows))


if __name__ == "__main__":
    main_cli()
