"""Time ``oddgrowth reproduce --quick`` (goal: <= 15 min on 2 cores) and tabulate where the time goes.

    python benchmarks/bench_reproduce.py [--out DIR] [--workers 2]

Runs the quick reproduction into DIR (a fresh temporary folder by default; an existing folder is
resumed, and then the total is not a fresh run's time: the table says so), then writes section
``bench_reproduce`` of BENCHMARKS.md: the total wall time, the simulate time of every run (from
its NPZ; runs started from a shared packing skip the compression), and the verdicts.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from _report import machine_line, write_section


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=None, help="output folder (default: a fresh temporary folder)")
    parser.add_argument("--workers", default="2")
    args = parser.parse_args()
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
    with open(os.path.join(out, "sweep.json")) as fh:
        runs = json.load(fh)["runs"]
    lines = ["## `oddgrowth reproduce --quick`", "", machine_line(), "",
             f"Command: `python benchmarks/bench_reproduce.py --workers {args.workers}`.  Total wall time "
             f"{total / 60:.1f} min ({'fresh run' if fresh else 'resumed an existing folder: not a fresh run'}); "
             f"{doc['runs']['total']} runs, {len(doc['runs']['failed'])} failed.", "",
             "| run | started from | simulate wall time [s] | P before | P after |", "|---|---|---:|---:|---:|"]
    def cell(value, spec):
        return "-" if value is None else format(value, spec)

    lines.extend(f"| {r['name']} | {r['initial_from'] or '(jammed here)'} | {cell(r['wall_time'], '.0f')} | "
                 f"{cell(r['pressure_before'], '.4g')} | {cell(r['pressure_after'], '.4g')} |" for r in runs)
    lines += ["", "| claim | verdict |", "|---|---|"] + [f"| {c['id']} | {c['verdict']} |" for c in doc["claims"]]
    write_section("bench_reproduce", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
