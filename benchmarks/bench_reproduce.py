"""Time ``oddgrowth reproduce --quick`` (goal: <= 15 min on 2 cores) and tabulate where the time goes.

    python benchmarks/bench_reproduce.py [--out DIR] [--workers 2]
    python benchmarks/bench_reproduce.py --tabulate-only DIR      # an existing folder: print, write nothing

Runs the quick reproduction into DIR (a fresh temporary folder by default; an existing folder is
resumed, and then the total is not a fresh run's time: the table says so), then writes section
``bench_reproduce`` of BENCHMARKS.md: the total wall time; per run the phases of its simulation
(placement, compression, growth relaxation: from its NPZ; runs started from a shared packing skip the
first two) and the wall time of its fit (``fit_seconds`` of ``sweep.json``); the sums per phase in
core-seconds (what two workers share); and the verdicts.  ``--tabulate-only`` reads a finished folder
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
    """Markdown lines: per run, per phase (core-seconds), per group fit, and the claims' verdicts."""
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
    claims_path = os.path.join(out, "claims.json")
    if os.path.exists(claims_path):
        with open(claims_path, encoding="utf-8") as fh:
            doc = json.load(fh)
        lines += ["", "| claim | verdict |", "|---|---|"] + [f"| {c['id']} | {c['verdict']} |" for c in doc["claims"]]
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
