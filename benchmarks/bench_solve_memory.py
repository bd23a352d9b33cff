"""Peak memory of ``oddgrowth solve --n 1e7`` (the largest grid it takes), table and ``--json``.

Run: ``python benchmarks/bench_solve_memory.py [--python PYTHON] [--label LABEL] [--n 10000000]``.  Each command runs
in its own process, output to /dev/null; its peak resident memory is its own ``ru_maxrss`` (``os.wait4``), and the
floor is the same command at ``--n 2`` (interpreter, numpy, scipy).  Scenes: the paper's (real frequencies, the
two-``j1`` branch), a small ``kappa`` (the series branch, the heaviest work arrays) and a complex pair.  Rows are
kept in ``benchmarks/bench_solve_memory.json`` by label, so that another install (``--python`` of a venv with an
older commit, ``--label``) can be measured beside this one; writes the ``bench_solve_memory`` section of
BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, merge_rows, write_section

from oddgrowth.cli.solve import WRITE_BLOCK
from oddgrowth.numerics.blocks import BLOCK_SIZE

HERE = os.path.dirname(os.path.abspath(__file__))
ROWS = os.path.join(HERE, "bench_solve_memory.json")
SCENES = {
    "paper (bessel, real pair)": ["--kappa", "0.026", "--theta", "0.5235987755982988"],
    "small kappa (series)": ["--kappa", "0.0001", "--theta", "0.5"],
    "complex pair (bessel)": ["--kappa", "0.026", "--theta", "2.5"],
}
COMMON = ["--nu", "0.35", "--R", "450", "--r-out", "75"]


def _peak(python: str, args: list[str]) -> tuple[float, float]:
    """(peak RSS in MB, wall seconds) of ``python -m oddgrowth solve ARGS``."""
    start = time.perf_counter()
    proc = subprocess.Popen([python, "-m", "oddgrowth", "solve", *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, cwd=HERE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"solve {' '.join(args)} failed: {proc.stderr.read().decode() if proc.stderr else ''}")
    return usage.ru_maxrss / 1024.0, wall  # kB on Linux


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", default=sys.executable, help="interpreter whose install is measured")
    parser.add_argument("--label", default="this version", help="name of the install in the table")
    parser.add_argument("--n", type=int, default=10_000_000, help="radii (default 1e7, solve's largest)")
    parser.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    parser.add_argument("--report-only", action="store_true", help="rewrite the section from the stored rows")
    args = parser.parse_args()
    rows = []
    for scene in [] if args.report_only else args.scenes:
        for fmt in ([], ["--json"]):
            base = SCENES[scene] + COMMON + fmt
            floor, _ = _peak(args.python, [*base, "--n", "2"])
            peak, wall = _peak(args.python, [*base, "--n", str(args.n)])
            rows.append({"label": args.label, "scene": scene, "output": "json" if fmt else "table", "n": args.n,
                         "peak_mb": round(peak, 1), "floor_mb": round(floor, 1),
                         "bytes_per_radius": round((peak - floor) * 2**20 / args.n, 1), "wall_s": round(wall, 1)})
            print(rows[-1], flush=True)
    merged = merge_rows(ROWS, rows, key=lambda r: (r["label"], r["scene"], r["output"], r["n"]))
    table = ["| install | scene | output | radii | peak RSS [MB] | floor (`--n 2`) [MB] | bytes per radius above "
             "the floor | wall [s] |", "|---|---|---|---:|---:|---:|---:|---:|"]
    table += [f"| {r['label']} | {r['scene']} | {r['output']} | {r['n']:.0e} | {r['peak_mb']:.0f} | "
              f"{r['floor_mb']:.0f} | {r['bytes_per_radius']:.0f} | {r['wall_s']:.0f} |" for r in merged]
    body = "\n".join([
        "## `oddgrowth solve --n 1e7`: peak memory (issue 27)",
        "",
        f"Command: `python benchmarks/bench_solve_memory.py [--python VENV/bin/python --label LABEL]` "
        f"(rows in benchmarks/bench_solve_memory.json). {machine_line()} Each command in its own process, "
        "output to /dev/null, peak RSS from its own `ru_maxrss`; wall time on a shared machine.",
        "",
        *table,
        "",
        f"The library evaluates at most `numerics.blocks.BLOCK_SIZE` = {BLOCK_SIZE} radii at a time and `solve` "
        f"writes {WRITE_BLOCK} rows at a time, so the peak is the radii and the two displacements (24 bytes per "
        "radius, 229 MB at 1e7) plus one block's work; before, `--json` held the lists of Python floats and the "
        "whole text at once, and the series branch ~400 bytes per radius of work arrays (and kept 192 of them in "
        "its cache after the call).",
    ])
    write_section("bench_solve_memory", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
