"""Time ``oddgrowth reproduce --quick`` (goal: <= 15 min on 2 cores) and tabulate where the time goes.

    python benchmarks/bench_reproduce.py [--out DIR] [--workers 2]
    python benchmarks/bench_reproduce.py --tabulate-only DIR      # an existing folder: print, write nothing

Runs the quick reproduction into DIR (a fresh temporary folder by default; an existing folder is
resumed, and then the total is not a fresh run's time: the table says so), then writes section
``bench_reproduce`` of BENCHMARKS.md: the total wall time; per run the phases of its simulation
(placement, compression, growth relaxation: from its NPZ; runs started from a shared packing skip the
first two) and the wall time of its fit (``fit_seconds`` of ``sweep.json``); the sums per phase in
core-seconds (what two workers share); the series over pressure and curvature (ensemble means and 95 %
intervals, the ensemble handedness test's p); and the verdicts.  ``--tabulate-only`` reads a finished folder
without running anything and prints the same tables (not written to BENCHMARKS.md: their times are
those of whatever machine state made the folder).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from _report import machine_line, write_section

#: NPZ keys of simulate's phases, in order (``wall_time_grow`` is ~1 ms: left out).
PHASES = (("place", "wall_time_place"), ("compress", "wall_time_compress"), ("relax", "wall_time_relax"))


def _cell(value, spec: str = ".0f") -> str:
    return "-" if value is None else format(value, spec)


def _phases(path: str) -> dict:
    try:
        with np.load(path, allow_pickle=False) as a:
            return {name: float(a[key]) for name, key in PHASES if key in a.files}
    except (OSError, ValueError):
        return {}


def tables(out: str) -> list[str]:
    """Markdown lines: per run, per phase (core-seconds), per group fit, the series over pressure and curvature
    (:func:`series_tables`), and the claims' verdicts."""
    with open(os.path.join(out, "sweep.json"), encoding="utf-8") as fh:
        sweep = json.load(fh)
    runs, groups = sweep["runs"], sweep["groups"]
    lines = ["| run | started from | place [s] | compress [s] | relax [s] | simulate total [s] | fit [s] |",
             "|---|---|---:|---:|---:|---:|---:|"]
    totals = {name: 0.0 for name, _ in PHASES}
    fits = [0.0, 0]
    for r in runs:
        phases = _phases(os.path.join(out, r["run_file"])) if r.get("run_file") else {}
        for name, value in phases.items():
            totals[name] += value
        if r.get("fit_seconds") is not None:
            fits[0] += r["fit_seconds"]
            fits[1] += 1
        lines.append(f"| {r['name']} | {r['initial_from'] or '(jammed here)'} | {_cell(phases.get('place'))} | "
                     f"{_cell(phases.get('compress'))} | {_cell(phases.get('relax'))} | {_cell(r['wall_time'])} | "
                     f"{_cell(r.get('fit_seconds'))} |")
    ensembles = [g.get("fit_seconds") for g in groups if len(g["runs"]) >= 2]
    known = [s for s in ensembles if s is not None]
    jammed = sum(1 for r in runs if not r["initial_from"])
    lines += ["", "| phase | count | core-seconds |", "|---|---:|---:|",
              f"| placement | {jammed} | {totals['place']:.0f} |",
              f"| compression | {jammed} | {totals['compress']:.0f} |",
              f"| growth relaxation | {len(runs)} | {totals['relax']:.0f} |",
              f"| single fits | {fits[1]} of {len(runs)} timed | {fits[0]:.0f} |",
              f"| ensemble fits | {len(known)} of {len(ensembles)} timed | {sum(known):.0f} |"]
    lines += series_tables(runs, groups)
    claims_path = os.path.join(out, "claims.json")
    if os.path.exists(claims_path):
        with open(claims_path, encoding="utf-8") as fh:
            doc = json.load(fh)
        lines += ["", "| claim | verdict |", "|---|---|"] + [f"| {c['id']} | {c['verdict']} |" for c in doc["claims"]]
    return lines


#: Columns of the series tables: (header, quantity of ``oddgrowth.experiments.claims.QUANTITIES``).
SERIES_COLUMNS = (("kappa", "kappa"), ("abs theta", "abs_theta"), ("nu (odd)", "nu"),
                  ("nu (elastic)", "elastic_nu"), ("dP/P", "pressure_change"),
                  ("tangential amplitude", "tangential_amplitude"))


def _interval(iv: dict) -> str:
    if iv["n"] < 2:
        return "-" if not iv["n"] else f"{iv['mean']:.3g}"
    return f"{iv['mean']:.3g} [{iv['lo']:.3g}, {iv['hi']:.3g}]"


def _counts(members: list[dict], key: str) -> str:
    values = [str(r.get(key)) for r in members]
    return ", ".join(f"{v}: {values.count(v)}" for v in sorted(set(values)))


def _ensemble_p(groups: list[dict], a: float, by: str, value: float, where: dict) -> str:
    """The p-value of the group's ensemble handedness test (``sweep.json``), or '-'."""
    fields = {"growth_exponent": a, by: value, **where}
    for g in groups:
        if all(g.get(k) is not None and abs(float(g[k]) - v) <= 1e-9 for k, v in fields.items()):
            p = (g.get("ensemble") or {}).get("p_value")
            return "-" if p is None else f"{p:.3g}"
    return "-"


def series_tables(runs: list[dict], groups: list[dict]) -> list[str]:
    """Markdown lines: ensemble means and 95 % t-intervals over seeds along the pressure series (at the
    reference R/r_out) and the curvature series (at the low pressure), per growth exponent: what Figs. 4
    and 5 draw, as numbers, with the ensemble fit's sign-flip test of the handedness (``groups`` of
    ``sweep.json``)."""
    from oddgrowth.experiments.claims import QUANTITIES, group_intervals, select
    from oddgrowth.experiments.reproduction import LOW_PRESSURE, REFERENCE_R_RATIO

    lines: list[str] = []
    head = " | ".join(h for h, _ in SERIES_COLUMNS)
    for a in sorted({float(r["growth_exponent"]) for r in runs if r.get("growth_exponent") is not None},
                    reverse=True):
        for by, where, title in (("pressure", {"R_ratio": REFERENCE_R_RATIO}, f"R/r_out = {REFERENCE_R_RATIO:g}"),
                                 ("R_ratio", {"pressure": LOW_PRESSURE}, f"P = {LOW_PRESSURE:g}")):
            series = group_intervals(runs, by, QUANTITIES, growth_exponent=a, **where)
            if len(series) < 2:
                continue
            lines += ["", f"Series over {by} at {title}, growth exponent a = {a:g} (mean [95 % t-interval] over "
                      "seeds; odd fit unless named)", "",
                      f"| {by} | n | {head} | preferred model | handedness | sign-flip p |",
                      "|---|---:|" + "---|" * (len(SERIES_COLUMNS) + 3)]
            for g in sorted(series, key=lambda g: -g[by] if by == "pressure" else g[by]):
                members = [r for r in select(runs, growth_exponent=a, **where) if r.get("name") in g["runs"]]
                cells = " | ".join(_interval(g[q]) for _, q in SERIES_COLUMNS)
                lines.append(f"| {g[by]:g} | {len(members)} | {cells} | {_counts(members, 'model')} | "
                             f"{_counts(members, 'handedness')} | {_ensemble_p(groups, a, by, g[by], where)} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="output folder (default: a fresh temporary folder)")
    parser.add_argument("--workers", default="2")
    parser.add_argument("--tabulate-only", dest="tabulate", default=None, metavar="DIR",
                        help="print the tables of an existing reproduce folder; run nothing, write nothing")
    args = parser.parse_args()
    if args.tabulate:
        print("\n".join(tables(args.tabulate)))
        return
    out = args.out or os.path.join(tempfile.mkdtemp(prefix="bench_reproduce_"), "out")
    fresh = not os.path.exists(os.path.join(out, "sweep.json"))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "oddgrowth", "reproduce", "--quick", "--out", out, "--json",
                           "--workers", args.workers], capture_output=True, text=True, check=False)
    total = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        last = proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else f"exit {proc.returncode}"
        sys.exit(f"reproduce failed: {last}")
    doc = json.loads(proc.stdout)
    lines = ["## `oddgrowth reproduce --quick`", "", machine_line(), "",
             f"Command: `python benchmarks/bench_reproduce.py --workers {args.workers}`.  Total wall time "
             f"{total / 60:.1f} min ({'fresh run' if fresh else 'resumed an existing folder: not a fresh run'}); "
             f"{doc['runs']['total']} runs, {len(doc['runs']['failed'])} failed.  Phase times are per process "
             "(core-seconds); with two workers the wall time is at least half their sum.", "", *tables(out)]
    write_section("bench_reproduce", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
