"""The MD engines side by side: the same grown packing relaxed by each engine with the same protocol.

Run: ``python benchmarks/bench_engines_side_by_side.py RUN.npz [RUN.npz ...] [--rows ENGINE:RELAXER ...]
[--repeats K] [--max-iterations M]``, each ``RUN.npz`` an output of ``oddgrowth simulate`` (the rows of
BENCHMARKS.md: ``oddgrowth simulate --N 2000 --pressure 2 --seed 1 --R-ratio 6 --wall-convention lammps --out
n2000_p2.npz``, and ``--N 15000``).  Its compressed packing, grown (``positions_before`` with ``radii_after`` in
the container ``r_out``: the start of the run's relaxation after growth), is relaxed from rest by every row:

* engines ``numpy-numba`` (the numpy engine on the compiled kernel), ``lammps-np1`` and ``lammps-np2`` (LAMMPS on
  1 and 2 MPI ranks, ``mpiexec`` start-up included: the ``start-up`` line says what one costs);
* relaxers ``damped-0.3`` and ``damped-0`` (damped dynamics, drag 0.3 and the paper's 0) and ``fire`` (numpy only:
  LAMMPS's minimisers see no force of ``fix wall/gran/region``).

Same ``dt``, ``gamma_n``, ``Kn``, skin and ``f_tol`` (the run's) for every row, and the same stopping rule
(``damped.STOPPING_RULE``; FIRE's own, ``max_i |F_i| < f_tol``).  Reported per row: steps, wall seconds (median
of ``--repeats``, rows interleaved so the machine's load falls on all alike), ms per step, the ratio of its seconds
to the ``numpy-numba`` row of the same relaxer, converged, and the pressure after.  ``--rows lammps-np2:damped-0.3``
reruns one row (its command in the table).  Writes the ``bench_engines_side_by_side`` section of BENCHMARKS.md
(rows in benchmarks/bench_engines_side_by_side.json).
"""

from __future__ import annotations

import argparse
import logging
import os
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads: as the MD verbs run
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, merge_rows, write_section

from oddgrowth.numerics.md import lammps_engine, neighbors, observables
from oddgrowth.numerics.md.engines import engine_for
from oddgrowth.numerics.md.parameters import SimulationParameters

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_engines_side_by_side.json")
ENGINES = {"numpy-numba": ("numpy", "numba", 1), "lammps-np1": ("lammps", None, 1), "lammps-np2": ("lammps", None, 2)}
RELAXERS = {"damped-0.3": ("damped", 0.3), "damped-0": ("damped", 0.0), "fire": ("fire", 0.0)}
REFERENCE = "numpy-numba"
#: What the table's numbers mean (measured separately: the commands are in the text).
NOTES = """**Step counts.** Both engines integrate the same velocity Verlet with the same forces and stop by one rule,
so from one start they take the same steps (8,025 for drag 0.3 at N = 2000 above). Before, LAMMPS stopped when its
total force was below f_tol / 2 and every speed below v_tol = 0.25 f_tol / (drag m + 14 gamma_n m R_max) = 2.5e-10,
tested every 100 steps. Along this LAMMPS trajectory (drag 0.3, N = 2000) the total force first falls below f_tol
at step 7,956 and the elastic force too at 8,025 (the rule); below f_tol / 2 at 8,396; the speed bound holds from
step 13,005 on, so the old test stopped at 13,100: the speed bound made the difference (the issue's 6,472 against
11,200 on another packing: about the same ratio, 1.7 against 1.6). With drag 0 the speed of a rattler moving
freely in its cage never falls, so the old test ran to the step limit.

**Trajectories** (`python benchmarks/bench_engines_side_by_side.py n2000_p2.npz --divergence 1000 6000`). From
this grown packing the two engines' positions differ by 1.6e-13 after 1,000 steps, 1.5e-11
after 6,000 (drag 0.3), and by 3.3e-12 and 3.9e-7 (drag 0): round-off amplified by the rearrangements after growth.
Two numpy runs whose starts differ by one unit in the last place differ as much (2.7e-13, 3.6e-12; 3.2e-12,
6.1e-8): the engines integrate the same equations, and a long drag-0 relaxation with rearrangements may end some
per cent of the steps apart in the two engines (N = 200 after growth: 54,469 and 50,944 steps,
tests/test_md_lammps.py). Near a minimum (N = 60, tests/test_engine_conformance.py) they agree to 1e-14 after
1,000 steps and stop at the same step with drag 0.3 and 0.

With drag 0 at N = 2000 both engines converge (the old LAMMPS test had not stopped after 600 s), in 126,704 and
139,030 steps, to the same pressure (2.00369): after growth the trajectories part by round-off as above.

**N = 60000** (the rows of `n60000_p2.npz`, measured on 2026-12-25 on a quiet machine, one row at a time; the
N <= 15000 rows on an earlier date and host): both engines take the same 41,465 steps to the same pressure, and
ours stays ahead: LAMMPS takes 6.2 times our time serially and 4.6 times with `--np 2` (23.0 and 16.9 ms per step
against 3.7). FIRE reaches f_tol in 8,234 steps and 28 s, against damped dynamics' 154 s.

**FIRE** runs in the numpy engine only (LAMMPS's minimisers see no force of fix wall/gran/region).

**MPI.** `--np 2` on this 2-core machine shared with other jobs: 0.81 of the serial time at N = 15000, 4.4 times it
at N = 2000 (two ranks spinning against the other jobs; a step is too short at N = 2000 to split). The drag-0 row
with `--np 2` at N = 2000 was not measured (estimated 139,030 steps x 8 ms = 18 min under this load).

**The paper's dynamics at paper size** (N = 15000, P = 0.005, drag 0) are measured in the section "App. D's whole
protocol and damped dynamics' time step" below: with the numpy engine and the compiled kernel, the relaxation
after growth takes 1,016,111 steps (25.0 min) at the default dt 0.01 and 358,465 steps (5.1 min) at dt 0.027, 0.2
of the stable step at that pressure as dt 0.01 is at P = 2. At that scene LAMMPS `--np 2` takes about twice our time
per step (measured over 150,000 steps of one packing, that section), not the 4.6-5.6 times of P = 2 above, so that
relaxation would take about 10-11 min there (an estimate); on a packing LAMMPS jammed by App. D's protocol itself it
took 7.2 min (314,321 steps; that section), within the 10-minute goal on 2 cores.
"""
#: Steps a row may take before it is reported as not converged (the drag-0 relaxation at N = 2000, P = 2 takes
#: ~1.6e5; at N = 15000 far more: give ``--max-iterations`` to bound a row's time).
DEFAULT_MAX_ITERATIONS = 5_000_000


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def grown(path: str):
    """``(positions, disks settings, label)`` of the run's grown packing: the start of its relaxation after growth."""
    with np.load(path) as f:
        x = np.array(f["positions_before"] - f["center"])
        settings = dict(radii=np.array(f["radii_after"]), container_radius=float(f["r_out"]), kn=float(f["Kn"]),
                        gamma_n=float(f["gamma_n"]), mass=float(f["mass"]), wall_convention=str(f["wall_convention"]))
        label = {"N": int(f["N"]), "P": float(f["pressure_target"]), "seed": int(f["seed"]),
                 "f_tol": float(f["f_tol"]), "dt": float(f["dt"]), "skin": float(f["skin"]),
                 "source": os.path.basename(path)}
    return x, settings, label


def one_row(path: str, engine_name: str, relaxer: str, max_iterations: int) -> dict:
    """Relax ``path``'s grown packing with one engine and relaxer; its measured fields."""
    x, settings, label = grown(path)
    name, kernel, ranks = ENGINES[engine_name]
    method, drag = RELAXERS[relaxer]
    engine = engine_for(name, kernel=kernel or "numpy", mpi_ranks=ranks)
    disks = engine.disks(**settings)
    dt_max = SimulationParameters(N=label["N"], pressure=label["P"]).fire_parameters().dt_max
    start = time.perf_counter()
    res = engine.relax(method, x, disks, label["f_tol"], max_iterations, dt=label["dt"], dt_max=dt_max, drag=drag,
                       skin=label["skin"])
    seconds = time.perf_counter() - start
    p_after, _wall = observables.pressures(res.positions, disks, neighbors.build(res.positions, disks.radii))
    return {"steps": int(res.iterations), "seconds": seconds, "converged": bool(res.converged),
            "max_force": float(res.max_force), "P_after": float(p_after)}


def startup_seconds(path: str, ranks: int) -> float:
    """Wall time of one LAMMPS call that runs no step (``mpiexec``, Python, LAMMPS set-up, ``run 0``)."""
    x, settings, _label = grown(path)
    engine = engine_for("lammps", kernel="numpy", mpi_ranks=ranks)
    start = time.perf_counter()
    lammps_engine.forces(x, engine.disks(**settings), mpi_ranks=ranks)
    return time.perf_counter() - start


def warm_up() -> None:
    """Compile the numba kernel before any timing (its first call compiles for some seconds)."""
    engine = engine_for("numpy", kernel="numba")
    disks = engine.disks(np.full(2, 0.5), 2.0, 2000.0, 100.0, 1.0, "lammps")
    for method in ("damped", "fire"):
        engine.relax(method, np.array([[-0.45, 0.0], [0.45, 0.0]]), disks, 1e-8, 100, dt=0.01, dt_max=0.1, drag=0.3,
                     skin=0.3)


def with_ratios(rows: list[dict]) -> list[dict]:
    """``rows`` with each one's ``ratio``: its seconds over the ``numpy-numba`` row of the same packing and relaxer."""
    for row in rows:
        ref = next((r for r in rows if r["source"] == row["source"] and r["engine"] == REFERENCE
                    and r["relaxer"] == row["relaxer"]), None)
        row["ratio"] = None if ref is None else row["seconds"] / ref["seconds"]
    return rows


def measure(paths, rows, repeats: int, max_iterations: int, save) -> list[dict]:
    """Measure every row on every packing; ``save(rows)`` after each row (a long run keeps what it measured)."""
    warm_up()
    out: list[dict] = []
    for path in paths:
        _x, _settings, label = grown(path)
        startup = {ranks: startup_seconds(path, ranks) for ranks in (1, 2)
                   if any(ENGINES[e][0] == "lammps" and ENGINES[e][2] == ranks for e, _r in rows)}
        runs: dict[tuple[str, str], list[dict]] = {row: [] for row in rows}
        for k in range(repeats):  # interleaved: each repeat runs every row once
            for engine_name, relaxer in rows:
                r = one_row(path, engine_name, relaxer, max_iterations)
                results = runs[(engine_name, relaxer)]
                results.append(r)
                log(f"{label['source']} {engine_name} {relaxer} repeat {k + 1}: {r}")
                assert all(x["steps"] == r["steps"] for x in results)  # deterministic: the same run each time
                seconds = statistics.median(x["seconds"] for x in results)
                lammps = ENGINES[engine_name][0] == "lammps"
                row = {**label, "engine": engine_name, "relaxer": relaxer, "repeats": len(results),
                       "max_iterations": max_iterations,
                       "seconds": seconds, "seconds_all": [x["seconds"] for x in results],
                       "startup_seconds": startup[ENGINES[engine_name][2]] if lammps else 0.0,
                       **{key: r[key] for key in ("steps", "converged", "max_force", "P_after")},
                       "ms_per_step": 1e3 * seconds / max(r["steps"], 1)}
                out = [x for x in out if (x["source"], x["engine"], x["relaxer"]) !=
                       (row["source"], engine_name, relaxer)] + [row]
                save(with_ratios(out))
    return out


def divergence(path: str, steps: list[int]) -> None:
    """Print, per drag and step count, how far the LAMMPS engine's positions lie from the numpy engine's after that
    many steps from the grown packing, and how far two numpy runs whose starts differ by one unit in the last place
    lie apart (the dynamics' own amplification of round-off)."""
    x, settings, label = grown(path)
    numpy_engine, lammps = engine_for("numpy", kernel="numba"), engine_for("lammps", kernel="numpy")
    disks = numpy_engine.disks(**settings)
    nudged = np.nextafter(x, np.inf)
    options = dict(dt=label["dt"], dt_max=None, skin=label["skin"])
    for drag in (0.3, 0.0):
        for k in steps:
            a = numpy_engine.relax("damped", x, disks, 1e-300, k, drag=drag, **options)
            b = lammps.relax("damped", x, lammps.disks(**settings), 1e-300, k, drag=drag, **options)
            c = numpy_engine.relax("damped", nudged, disks, 1e-300, k, drag=drag, **options)
            print(f"drag {drag:g}, {k} steps: |x_lammps - x_numpy| {np.abs(b.positions - a.positions).max():.2g}, "
                  f"numpy from a start 1 ulp away {np.abs(c.positions - a.positions).max():.2g}", flush=True)


def command(row) -> str:
    cap = row.get("max_iterations", DEFAULT_MAX_ITERATIONS)
    return (f"`python benchmarks/bench_engines_side_by_side.py {row['source']} --rows {row['engine']}:"
            f"{row['relaxer']}" + (f" --max-iterations {cap}" if cap != DEFAULT_MAX_ITERATIONS else "") + "`")


def table(rows: list[dict]) -> str:
    header = ["N", "P", "engine", "relaxer", "steps", "seconds", "ms/step", "vs numpy-numba", "converged",
              "P after", "command"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    order_e, order_r = list(ENGINES), list(RELAXERS)
    for r in sorted(rows, key=lambda r: (r["N"], -r["P"], order_r.index(r["relaxer"]), order_e.index(r["engine"]))):
        ratio = "-" if r.get("ratio") is None else f"{r['ratio']:.2f}"
        lines.append(f"| {r['N']} | {r['P']:g} | {r['engine']} | {r['relaxer']} | {r['steps']} | {r['seconds']:.1f} "
                     f"| {r['ms_per_step']:.3f} | {ratio} | {'yes' if r['converged'] else 'no'} | "
                     f"{r['P_after']:.4g} | {command(r)} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="oddgrowth simulate outputs (NPZ)")
    ap.add_argument("--rows", nargs="+", default=None,
                    help="ENGINE:RELAXER pairs (default: every engine with every relaxer it runs)")
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--max-iterations", type=int, default=DEFAULT_MAX_ITERATIONS)
    ap.add_argument("--divergence", type=int, nargs="+", metavar="STEPS",
                    help="only print the trajectories' distance after these step counts (the section's notes)")
    args = ap.parse_args(argv)
    if args.divergence:
        logging.basicConfig(level=logging.ERROR)
        for path in args.runs:
            divergence(path, args.divergence)
        return 0
    if args.rows is None:
        rows = [(e, r) for r in RELAXERS for e in ENGINES if not (e.startswith("lammps") and r == "fire")]
    else:
        rows = [tuple(row.split(":", 1)) for row in args.rows]
        bad = [row for row in rows if len(row) != 2 or row[0] not in ENGINES or row[1] not in RELAXERS]
        if bad:
            ap.error(f"--rows: {bad[0]!r} is not ENGINE:RELAXER with ENGINE in {list(ENGINES)} and RELAXER in "
                     f"{list(RELAXERS)}")
    logging.basicConfig(level=logging.ERROR)
    def save(measured):
        merged = with_ratios(merge_rows(RESULTS, measured, key=lambda r: (r["source"], r["engine"], r["relaxer"])))
        write_section("bench_engines_side_by_side", report(merged))
        return merged

    measured = measure(args.runs, rows, args.repeats, args.max_iterations, save)
    print(table(measured))
    return 0


def report(merged: list[dict]) -> str:
    """The BENCHMARKS.md section of the rows ``merged``."""
    startups = sorted({(r["N"], r["engine"], r["startup_seconds"]) for r in merged if r["engine"].startswith("lammps")})
    return "\n".join([
        "## MD engines side by side: the same grown packing, the same protocol (issue 29)",
        "",
        machine_line(),
        "",
        "`oddgrowth simulate --N N --pressure 2 --seed 1 --R-ratio 6 --wall-convention lammps --out nN_p2.npz` "
        "(numpy, Newton), its packing grown at R/r_out = 6 and relaxed from rest by each engine: dt 0.01, "
        "gamma_n 100, Kn 2000, f_tol 1e-6, skin 0.3, the same stopping rule (`damped.STOPPING_RULE`; the engines "
        "integrate the same trajectory, tests/test_engine_conformance.py). Seconds are wall time, LAMMPS's "
        "`mpiexec` start-up included; median of the repeats in one run of the script, rows interleaved. The machine "
        "has 2 cores shared with other jobs: the ratios are the robust part.",
        "",
        table(merged),
        "",
        "LAMMPS start-up (one call that runs no step): " + ", ".join(
            f"N = {n} {e}: {s:.1f} s" for n, e, s in startups if s) + ".",
        "",
        NOTES,
    ])


if __name__ == "__main__":
    sys.exit(main())
