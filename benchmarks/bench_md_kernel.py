"""The pair-force kernel: complex coordinates and two bincounts against the previous real-coordinate kernel.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_md_kernel.py`` (about 5 minutes).  Writes the
``bench_md_kernel`` section of BENCHMARKS.md.

On the jammed packings of ``bench_md`` (phi = 0.86, FIRE to max|F| < 1e-3, N = 2000 and 15000) it
times, interleaved in one process (median of 7 repeats of 100 calls each):

* ``previous``: the kernel before this version, kept below as the baseline (four real gathers, one
  bincount over the concatenated ``(f_x, -f_x, f_y, -f_y)``, a copy into ``forces [n, 2]``);
* ``current``: :func:`oddgrowth.numerics.md.forces.hertz_neighbor_list` (complex coordinates);
* one barostat step (:func:`oddgrowth.numerics.md.barostat.step`, the compression's unit of work).

It checks that both kernels agree (max force difference relative to the largest force, and the energy).
"""

from __future__ import annotations

import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, write_section
from bench_md import jammed_packing

from oddgrowth.numerics.md import barostat, forces, hertz, neighbors

SIZES = (2000, 15000)
CALLS, REPEATS = 100, 7


def log(msg):
    print(f"[bench_md_kernel {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def previous_kernel(positions, disks, nlist, scatter):
    """The elastic pair force and energy as computed before complex coordinates (the baseline)."""
    n = disks.n
    x = positions[:, 0]
    y = positions[:, 1]
    dx = x[nlist.i] - x[nlist.j]
    dy = y[nlist.i] - y[nlist.j]
    dist = np.sqrt(dx * dx + dy * dy)
    overlap = nlist.radius_sum - dist
    inv = 1.0 / dist
    f = hertz.hertz_force(overlap, nlist.r_eff, disks.kn)
    fr = f * inv
    fx = fr * dx
    fy = fr * dy
    flat = np.bincount(scatter, weights=np.concatenate((fx, -fx, fy, -fy)), minlength=2 * n)
    out = np.empty((n, 2))
    out[:, 0] = flat[:n]
    out[:, 1] = flat[n:]
    return out, float(np.sum(0.4 * np.maximum(overlap, 0.0) * f))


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


def bench(n):
    pos, disks = jammed_packing(n)
    nl = neighbors.build(pos, disks.radii)
    scatter = np.concatenate((nl.i, nl.j, nl.i + n, nl.j + n))
    f_old, e_old = previous_kernel(pos, disks, nl, scatter)
    f_new, e_new = forces.hertz_neighbor_list(pos, disks, nl, damped=False, energy=True)
    force_diff = float(np.abs(f_new - f_old).max() / np.abs(f_old).max())
    energy_diff = abs(e_new - e_old) / e_old
    state = [barostat.init(pos, disks, 0.1)]

    def one_step():
        state[0] = barostat.step(state[0], disks)

    med = interleaved_medians({
        "previous": lambda: previous_kernel(pos, disks, nl, scatter),
        "current": lambda: forces.hertz_neighbor_list(pos, disks, nl, damped=False, energy=True),
        "step": one_step,
    })
    log(f"N={n}: previous {med['previous']*1e6:.0f} us, current {med['current']*1e6:.0f} us, "
        f"barostat step {med['step']*1e6:.0f} us")
    return n, nl.n_pairs, med, force_diff, energy_diff


def main():
    t_start = time.perf_counter()
    rows = [bench(n) for n in SIZES]
    total = time.perf_counter() - t_start
    lines = ["## Pair-force kernel: complex coordinates (issue 11)", "", machine_line(), "",
             "Command: `OPENBLAS_NUM_THREADS=1 python benchmarks/bench_md_kernel.py` (from the repository root; "
             f"this run took {total/60:.1f} min). Jammed packings of bench_md (phi = 0.86); elastic pair forces "
             f"and energy as the barostat asks for them; median of {REPEATS} x {CALLS} calls, the kernels "
             "interleaved in one process.", "",
             "| N | candidate pairs | previous kernel [us] | current kernel [us] | ratio | barostat step [us] "
             "| max force difference / max force | energy difference (relative) |",
             "|---|---|---|---|---|---|---|---|"]
    for n, pairs, med, fd, ed in rows:
        lines.append(f"| {n} | {pairs} | {med['previous']*1e6:.0f} | {med['current']*1e6:.0f} | "
                     f"{med['previous']/med['current']:.2f}x | {med['step']*1e6:.0f} | {fd:.1e} | {ed:.1e} |")
    lines += ["", "previous: real coordinates, four gathers, one bincount over the concatenated components and a "
              "copy into forces [n, 2] (the kernel until this version, kept in the script as the baseline); "
              "current: `forces.hertz_neighbor_list` (the positions viewed as complex numbers, two gathers, "
              "two bincounts straight into the [n, 2] memory)."]
    write_section("bench_md_kernel", "\n".join(lines))
    log(f"done in {total/60:.1f} min")


if __name__ == "__main__":
    main()
