"""Benchmark of the numpy MD engine (issue 4): force evaluations, growth relaxation, memory.

Run: ``python benchmarks/bench_md.py`` (about 20-30 minutes on 2 cores).  Writes
the ``bench_md`` section of BENCHMARKS.md.

* Force evaluations per second at N = 2000 and 15000 on a jammed packing
  (affine compression of a random placement to packing fraction 0.86, FIRE
  to max|F| < 1e-3): elastic force, damped force, and a full damped-dynamics
  step (velocity Verlet + neighbour-list check); median of 7 repeats of 100 calls.
* Time to a converged growth response (f_tol = 1e-6) at N = 2000 for P = 2
  and P = 0.005 with each relaxation method, from the same relaxed packing
  (prepared by ``protocol.simulate``, Newton, seed 1, R/r_out = 6); median of
  repeats where affordable, otherwise one run, with a step cap for the slow
  methods at P = 0.005 (reported as not converged if the cap is hit).
* Peak memory (tracemalloc) of one force evaluation at N = 15000 and of one
  Newton growth relaxation at N = 2000.
"""

from __future__ import annotations

import os
import statistics
import sys
import tempfile
import time
import tracemalloc

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, write_section

from oddgrowth.numerics.md import damped, forces, neighbors, observables, packing, protocol, relax

LAMMPS_PARTICLE_STEPS_PER_S = 6e6  # issue 4: LAMMPS serial, N = 2000
LAMMPS_DAMPED_STEPS = {2.0: 22_000, 0.005: 440_000}
SEED = 1
#: Step caps for single runs of the slow methods (keeps the benchmark under ~30 min).
CAPS = {("damped", 2.0): 2_000_000, ("fire", 2.0): 2_000_000, ("damped", 0.005): 1_000_000,
        ("fire", 0.005): 1_000_000, ("newton", 2.0): 20_000, ("newton", 0.005): 200_000}
REPEATS = {("newton", 2.0): 3, ("fire", 2.0): 3, ("damped", 2.0): 1, ("newton", 0.005): 3, ("fire", 0.005): 3,
           ("damped", 0.005): 1}


def log(msg):
    print(f"[bench_md {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def jammed_packing(n):
    rng = np.random.default_rng(SEED)
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, packing.DEFAULT_INITIAL_PACKING_FRACTION, rng)
    disks = forces.Disks(radii, rc)
    pos, disks = packing.rescale(pos, disks, 0.86)
    res = relax.run("fire", pos, disks, 1e-3, 200_000)
    return res.positions, disks


def time_calls(fn, calls=100, repeats=7):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - t0) / calls)
    return statistics.median(times)


def bench_forces():
    rows = []
    for n in (2000, 15000):
        pos, disks = jammed_packing(n)
        nl = neighbors.build(pos, disks.radii)
        vel = np.random.default_rng(0).normal(scale=1e-3, size=pos.shape)
        z = observables.contact_numbers(pos, disks, nl).mean()
        t_el = time_calls(lambda pos=pos, disks=disks, nl=nl: forces.total_force(pos, disks, nl, damped=False))
        t_dm = time_calls(lambda pos=pos, disks=disks, nl=nl, vel=vel: forces.total_force(pos, disks, nl, vel,
                                                                                     damped=True))
        state = damped.init(pos, disks)
        holder = [state]

        def one_step(holder=holder, disks=disks):
            holder[0] = damped.step(holder[0], disks)

        t_step = time_calls(one_step)
        rows.append((n, nl.n_pairs, z, t_el, t_dm, t_step))
        log(f"forces n={n}: {t_el*1e6:.0f} us elastic, {t_dm*1e6:.0f} us damped, {t_step*1e6:.0f} us/step")
    return rows


def prepare(pressure, workdir):
    out = os.path.join(workdir, f"pack_P{pressure}.npz")
    params = protocol.SimulationParameters(N=2000, pressure=pressure, seed=SEED, relax="newton")
    t0 = time.perf_counter()
    summary = protocol.simulate(params, out, checkpoint_interval=None)
    log(f"prepared P={pressure}: {time.perf_counter()-t0:.1f} s, P_before={summary['pressure_before']:.5g}")
    with np.load(out) as f:
        data = {k: f[k] for k in f.files}
    return data, time.perf_counter() - t0


def growth_response(data, method, cap):
    disks = forces.Disks(data["radii_after"], float(data["r_out"]))
    t0 = time.perf_counter()
    res = relax.run(method, data["positions_before"], disks, 1e-6, cap)
    return time.perf_counter() - t0, res


def bench_growth(workdir):
    rows = []
    prep = {}
    for pressure in (2.0, 0.005):
        data, t_prep = prepare(pressure, workdir)
        prep[pressure] = (t_prep, float(data["pressure_before"]), int(data["iterations_compress"]))
        for method in ("newton", "fire", "damped"):
            key = (method, pressure)
            times, res = [], None
            for _ in range(REPEATS[key]):
                t, res = growth_response(data, method, CAPS[key])
                times.append(t)
            rows.append((pressure, method, statistics.median(times), len(times), res.converged, res.iterations,
                         res.force_evaluations, res.max_force, CAPS[key]))
            log(f"growth P={pressure} {method}: {statistics.median(times):.1f} s, converged={res.converged}, "
                f"iterations={res.iterations}, max|F|={res.max_force:.2e}")
    return rows, prep


def bench_memory(workdir):
    pos, disks = jammed_packing(15000)
    nl = neighbors.build(pos, disks.radii)
    tracemalloc.start()
    forces.total_force(pos, disks, nl, damped=False)
    _cur, peak_force = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    with np.load(os.path.join(workdir, "pack_P2.0.npz")) as f:
        data = {k: f[k] for k in f.files}
    tracemalloc.start()
    growth_response(data, "newton", 20_000)
    _cur, peak_newton = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak_force, peak_newton


def main():
    t_start = time.perf_counter()
    with tempfile.TemporaryDirectory() as workdir:
        force_rows = bench_forces()
        growth_rows, prep = bench_growth(workdir)
        peak_force, peak_newton = bench_memory(workdir)
    total = time.perf_counter() - t_start

    lines = ["## numpy MD engine (issue 4)", "", machine_line(), "",
             "Command: `OMP_NUM_THREADS=1 python benchmarks/bench_md.py` (from the repository root; "
             f"this run took {total/60:.1f} min; the 2-core machine was shared with other jobs, so single "
             "timings carry some load noise).", "",
             "### Force evaluations (jammed packing, phi = 0.86; median of 7 x 100 calls)", "",
             "| N | candidate pairs | mean contacts | elastic force [ms] | damped force [ms] | damped MD step [ms] "
             "| particle-steps/s | vs LAMMPS 6e6 |",
             "|---|---|---|---|---|---|---|---|"]
    for n, pairs, z, t_el, t_dm, t_step in force_rows:
        rate = n / t_step
        lines.append(f"| {n} | {pairs} | {z:.2f} | {t_el*1e3:.3f} | {t_dm*1e3:.3f} | {t_step*1e3:.3f} | "
                     f"{rate:.2e} | {rate/LAMMPS_PARTICLE_STEPS_PER_S:.2f}x |")
    lines += ["", "### Time to a converged growth response, N = 2000, f_tol = 1e-6 (R/r_out = 6, seed 1)", "",
              "Same relaxed packing for every method (prepared with `protocol.simulate`, Newton): "
              + "; ".join(f"P = {p:g}: P_before = {pb:.4g}, preparation {tp:.0f} s ({it} compression iterations)"
                          for p, (tp, pb, it) in prep.items()) + ".", "",
              "| P | method | wall time [s] | runs (median) | converged | iterations | force evals | final max\\|F\\| "
              "| cap | LAMMPS damped steps | LAMMPS time est. [s] |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for pressure, method, t, runs, conv, its, evals, fmax, cap in growth_rows:
        steps = LAMMPS_DAMPED_STEPS[pressure]
        lammps_t = steps * 2000 / LAMMPS_PARTICLE_STEPS_PER_S
        lines.append(f"| {pressure:g} | {method} | {t:.1f} | {runs} | {'yes' if conv else '**no (cap hit)**'} | "
                     f"{its} | {evals} | {fmax:.2e} | {cap} | {steps} | {lammps_t:.1f} |")
    lines += ["", "Iterations: MD steps (damped, dt = 0.01), FIRE steps, or FIRE pre-relaxation steps plus Newton "
              "trials (newton). LAMMPS time estimate = LAMMPS damped steps x 2000 / 6e6 particle-steps/s "
              "(its time step is not stated in the issue, so step counts are not directly comparable).", "",
              "### Peak memory (tracemalloc, numpy allocations)", "",
              f"- one elastic force evaluation, N = 15000: {peak_force/2**20:.1f} MiB",
              f"- Newton growth relaxation, N = 2000, P = 2: {peak_newton/2**20:.1f} MiB (numpy/scipy Python-level "
              "allocations; SuperLU's internal factor storage is malloc'd in C and not traced)",
              f"- process peak RSS: {_peak_rss_mib():.0f} MiB"]
    write_section("bench_md", "\n".join(lines))
    log(f"done in {total/60:.1f} min")


def _peak_rss_mib():
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


if __name__ == "__main__":
    main()
