"""How good is the ETA of ``oddgrowth simulate``'s compression progress lines?  Two estimators, replayed on logs.

    python benchmarks/bench_progress_eta.py LOGDIR [LOGDIR ...]     # e.g. docs/reproduce_full/logs

Reads the ``*.simulate.log`` files of ``oddgrowth reproduce`` / ``sweep`` folders (their progress lines record
the iteration and ``max|F|`` of the barostat compression, and the last line its total iterations), leaves out
runs resumed from a checkpoint (their first line is not the start), and replays at every progress line the two
estimates of the iterations left, with iterations as the clock (within one run they are proportional to time):

* ``first line``: the mean rate of ``log max|F|`` since the first progress line (the estimate before
  ``ForceEnvelope``);
* ``envelope``: :class:`oddgrowth.numerics.md.protocol.ForceEnvelope`, the rate from the largest force to the
  least force since it (what ``simulate`` prints now).

Per estimator: progress lines, lines without an estimate ("ETA unknown"), the median factor between estimate
and truth (``exp median |ln(estimate / truth)|``) and the fraction of estimates within 2x of the truth.
Writes section ``bench_progress_eta`` of BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import glob
import math
import os
import re
import statistics

from _report import machine_line, write_section

from oddgrowth.numerics.md.protocol import ForceEnvelope, eta_seconds

LINE = re.compile(r"compress \(barostat\): iteration (\d+),.*max\|F\| ([0-9.eE+-]+) \(target ([0-9.eE+-]+)\)")
DONE = re.compile(r"compress \(barostat\): converged after (\d+) iterations")


def read_log(path: str) -> tuple[list[tuple[int, float]], float, int] | None:
    """(iteration, max|F|) of the compression's progress lines, its tolerance and total iterations; None for a
    resumed run or one without a finished compression."""
    points: list[tuple[int, float]] = []
    f_tol = math.nan
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            if "resuming from" in line:
                return None
            if m := LINE.search(line):
                points.append((int(m.group(1)), float(m.group(2))))
                f_tol = float(m.group(3))
            elif m := DONE.search(line):
                return (points, f_tol, int(m.group(1))) if points else None
    return None


def replay(points: list[tuple[int, float]], f_tol: float, total: int) -> dict[str, list[float | None]]:
    """Per progress line with iterations left: each estimator's ratio estimate / truth (None: no estimate)."""
    out: dict[str, list[float | None]] = {"first line": [], "envelope": []}
    envelope = ForceEnvelope()
    first_iteration, first_force = points[0]
    for iteration, force in points:
        env = envelope.eta(float(iteration), force, f_tol)
        left = total - iteration
        if left <= 0:
            continue
        old = eta_seconds(float(iteration - first_iteration), first_force, force, f_tol)
        for name, value in (("first line", old), ("envelope", env)):
            out[name].append(None if value is None else max(value, 1.0) / left)
    return out


def summarise(dirs: list[str]) -> tuple[list[str], int]:
    ratios: dict[str, list[float | None]] = {"first line": [], "envelope": []}
    runs = 0
    for d in dirs:
        for path in sorted(glob.glob(os.path.join(d, "*.simulate.log"))):
            found = read_log(path)
            if found is None:
                continue
            runs += 1
            for name, values in replay(*found).items():
                ratios[name] += values
    rows = ["| estimator | progress lines | no estimate | median factor off | within 2x |", "|---|---:|---:|---:|---:|"]
    for name, values in ratios.items():
        known = [abs(math.log(v)) for v in values if v is not None]
        median = math.exp(statistics.median(known)) if known else math.nan
        within = sum(x < math.log(2.0) for x in known) / len(known) if known else math.nan
        rows.append(f"| {name} | {len(values)} | {sum(v is None for v in values)} | {median:.2f}x | {within:.0%} |")
    return rows, runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dirs", nargs="+", metavar="LOGDIR", help="folders of *.simulate.log files")
    args = parser.parse_args()
    rows, runs = summarise(args.dirs)
    if not runs:
        raise SystemExit("no finished, unresumed compression in " + ", ".join(args.dirs))
    lines = ["## ETA of the compression's progress lines (issue 11)", "", machine_line(), "",
             f"Command: `python benchmarks/bench_progress_eta.py {' '.join(args.dirs)}`: {runs} barostat "
             "compressions replayed from their logs (iterations as the clock; see the script's docstring).", "",
             *rows, "",
             "FIRE's max|F| rises and falls by decades during a compression (restarts, rearrangements), so no rate "
             "of it predicts the end well; the envelope's estimate is the one `simulate` prints."]
    write_section("bench_progress_eta", "\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
