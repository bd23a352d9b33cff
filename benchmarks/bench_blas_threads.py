"""Why the MD verbs run with one BLAS thread: time per barostat step at N = 15000 with and without it.

Run: ``python benchmarks/bench_blas_threads.py [--n 15000] [--steps 300]``.  Each setting runs in its
own subprocess (the thread count is fixed when numpy loads): once with ``OPENBLAS_NUM_THREADS``,
``OMP_NUM_THREADS`` and ``MKL_NUM_THREADS`` removed (numpy's default: a thread per core) and once
with all three set to 1 (what ``oddgrowth simulate`` / ``sweep`` / ``reproduce`` set unless the user
did).  Both time the same steps of :func:`oddgrowth.numerics.md.barostat.step` from the same packing
(placement at phi 0.35 rescaled to 0.84, 100 warm-up steps), wall and CPU time per step.  Writes the
``bench_blas_threads`` section of BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, write_section

VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

TIMER = """
import json, sys, time
import numpy as np
from oddgrowth.numerics.md import barostat, packing
from oddgrowth.numerics.md.forces import Disks
n, steps = int(sys.argv[1]), int(sys.argv[2])
radii = packing.radii_cycle(n)
pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(1))
pos, disks = packing.rescale(pos, Disks(radii, rc), 0.84)
state = barostat.init(pos, disks, 0.005)
for _ in range(100):
    state = barostat.step(state, disks)
wall, cpu = time.perf_counter(), time.process_time()
for _ in range(steps):
    state = barostat.step(state, disks)
print(json.dumps({"wall_ms": (time.perf_counter() - wall) / steps * 1e3,
                  "cpu_ms": (time.process_time() - cpu) / steps * 1e3}))
"""


def one(n: int, steps: int, single: bool) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in VARIABLES}
    if single:
        env.update({k: "1" for k in VARIABLES})
    out = subprocess.run([sys.executable, "-c", TIMER, str(n), str(steps)], env=env, capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=15000)
    parser.add_argument("--steps", type=int, default=300)
    args = parser.parse_args(argv)
    default, single = one(args.n, args.steps, False), one(args.n, args.steps, True)
    rows = ["| BLAS threads | wall per step [ms] | CPU per step [ms] |", "|---|---:|---:|",
            f"| numpy's default | {default['wall_ms']:.2f} | {default['cpu_ms']:.2f} |",
            f"| 1 | {single['wall_ms']:.2f} | {single['cpu_ms']:.2f} |"]
    body = "\n".join([
        "## One BLAS thread for MD (`oddgrowth simulate`, `sweep`, `reproduce`)", "",
        f"Command: `python benchmarks/bench_blas_threads.py --n {args.n} --steps {args.steps}`. {machine_line()} "
        f"Barostat steps at N = {args.n} (one subprocess per setting, run one after the other).", "",
        *rows, "",
        f"Ratio default / one thread: wall {default['wall_ms'] / single['wall_ms']:.2f}x, "
        f"CPU {default['cpu_ms'] / single['cpu_ms']:.2f}x.",
    ])
    print(body)
    write_section("bench_blas_threads", body)


if __name__ == "__main__":
    main()
