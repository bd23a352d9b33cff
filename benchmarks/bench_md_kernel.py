"""The pair-force kernel: numpy against the compiled (numba) loop of numerics/md/jit.py, per call and per step.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_md_kernel.py`` (about 5 minutes; needs the extra
``fast``: ``pip install ".[fast]"``).  Writes the ``bench_md_kernel`` section of BENCHMARKS.md.

On the jammed packings of ``bench_md`` (phi = 0.86, FIRE to max|F| < 1e-3, N = 2000 and 15000) it
times, interleaved in one process (median of 7 repeats of 100 calls each), with each kernel
(each call on the disks of its kernel, ``Disks(..., kernel=Kernel(k))``, as ``ODDGROWTH_KERNEL`` chooses for a run):

* :func:`oddgrowth.numerics.md.forces.hertz_neighbor_list`, elastic forces and energy as the barostat asks;
* one barostat step (:func:`oddgrowth.numerics.md.barostat.step`, the compression's unit of work), each kernel
  stepping its own copy of the same state.

It checks that the two kernels give bitwise identical forces and energy, and that the two barostat
trajectories are still bitwise identical after all the timed steps.
"""

from __future__ import annotations

import dataclasses
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, write_section
from bench_md import jammed_packing

from oddgrowth.numerics.md import barostat, forces, jit, neighbors
from oddgrowth.numerics.md.kernel import Kernel

SIZES = (2000, 15000)
CALLS, REPEATS = 100, 7
KERNELS = ("numpy", "numba")


def log(msg):
    print(f"[bench_md_kernel {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def interleaved_medians(fns):
    """Median seconds per call of each function, the repeats of all functions interleaved."""
    times: dict[str, list[float]] = {name: [] for name in fns}
    for _ in range(REPEATS):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            for _ in range(CALLS):
                fn()
            times[name].append((time.perf_counter() - t0) / CALLS)
    return {name: statistics.median(t) for name, t in times.items()}


def on_kernel(disks, kernel):
    """The same disks computed with the kernel named ``kernel``."""
    return dataclasses.replace(disks, kernel=Kernel(kernel))


def identical(a, b) -> bool:
    return bool(np.array_equal(np.asarray(a).view(np.int64), np.asarray(b).view(np.int64)))


def bench(n):
    pos, disks = jammed_packing(n)
    nl = neighbors.build(pos, disks.radii)
    systems = {k: on_kernel(disks, k) for k in KERNELS}
    results = {k: forces.hertz_neighbor_list(pos, systems[k], nl, damped=False, energy=True) for k in KERNELS}
    same_forces = identical(results["numpy"][0], results["numba"][0]) and results["numpy"][1] == results["numba"][1]
    states = {k: barostat.init(pos, systems[k], 0.1) for k in KERNELS}

    def stepper(kernel):
        def one_step():
            states[kernel] = barostat.step(states[kernel], systems[kernel])
        return one_step

    fns = {}
    for k in KERNELS:
        fns[f"kernel {k}"] = lambda on=systems[k]: forces.hertz_neighbor_list(pos, on, nl, damped=False, energy=True)
        fns[f"step {k}"] = stepper(k)
    med = interleaved_medians(fns)
    a, b = states["numpy"], states["numba"]
    same_run = a.iteration == b.iteration and identical(a.positions, b.positions) and a.enthalpy == b.enthalpy
    log(f"N={n}: " + ", ".join(f"{name} {t*1e6:.0f} us" for name, t in med.items()) +
        f"; identical forces {same_forces}, identical run {same_run} after {a.iteration} steps")
    return n, nl.n_pairs, med, same_forces, same_run, a.iteration


def main():
    if not jit.AVAILABLE:
        raise SystemExit("bench_md_kernel: numba is not installed (pip install \".[fast]\")")
    t_start = time.perf_counter()
    rows = [bench(n) for n in SIZES]
    total = time.perf_counter() - t_start
    lines = ["## Pair-force kernel: numpy and compiled (issue 11)", "", machine_line(), "",
             "Command: `OPENBLAS_NUM_THREADS=1 python benchmarks/bench_md_kernel.py` (from the repository root, "
             f"with the extra `fast`; this run took {total/60:.1f} min). Jammed packings of bench_md (phi = 0.86); "
             f"elastic pair forces and energy as the barostat asks for them; median of {REPEATS} x {CALLS} calls, "
             "the kernels interleaved in one process; a barostat step with each kernel, each stepping its own copy "
             "of one state.", "",
             "| N | candidate pairs | numpy kernel [us] | numba kernel [us] | ratio | barostat step, numpy [us] "
             "| barostat step, numba [us] | ratio | forces and energy bitwise equal | barostat runs bitwise equal |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for n, pairs, med, same_forces, same_run, steps in rows:
        kn, kb, sn, sb = (med[k] * 1e6 for k in ("kernel numpy", "kernel numba", "step numpy", "step numba"))
        lines.append(f"| {n} | {pairs} | {kn:.0f} | {kb:.0f} | {kn/kb:.2f}x | {sn:.0f} | {sb:.0f} | {sn/sb:.2f}x | "
                     f"{'yes' if same_forces else 'NO'} | {'yes' if same_run else 'NO'} (after {steps} steps) |")
    lines += ["", "numpy: `forces.hertz_neighbor_list` in array passes (complex coordinates, two gathers, two "
              "bincounts); numba: the same arithmetic in one compiled loop over the pairs and one for the two "
              "sums (`numerics/md/jit.py`, installed by the extra `fast`; `ODDGROWTH_KERNEL` chooses). In the "
              "barostat step the numba column also runs the compiled wall-contact pass, FIRE update and "
              "neighbour-list check (each bitwise its numpy twin); the dot products are numpy's in both. The "
              "machine's speed drifts by up to 2x within an hour (shared host): compare the columns of one row, "
              "not rows of different runs."]
    write_section("bench_md_kernel", "\n".join(lines))
    log(f"done in {total/60:.1f} min")


if __name__ == "__main__":
    main()
