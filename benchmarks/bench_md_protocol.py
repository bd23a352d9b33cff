"""Benchmark of the whole ``oddgrowth simulate`` protocol (issue 11): wall time per phase.

Run: ``python benchmarks/bench_md_protocol.py [--sizes 2000 4000 15000] [--pressures 2 0.02 0.005]
[--jobs 2] [--timeout 3600] [--relax fire] [--kernels numpy numba] [--engine lammps --np 2]``.  Every (N, P) is
one ``oddgrowth simulate --N N --pressure P --R-ratio 6 --seed 1`` with default settings (or the given
``--relax``, ``--engine``, ``--np``), run as a subprocess (at most ``--jobs`` at a time, each single-threaded),
stopped after ``--timeout`` seconds.  Reports the phases' wall times from the output NPZ (``wall_time_place``,
``..._compress``, ``..._grow``, ``..._relax``), the compression evaluations and iterations, the pressure reached
and the run's own CPU time (``os.wait4``: the machine is shared, so wall times carry the load of other runs); a
run that did not finish is reported with the last progress line.  Writes the ``bench_md_protocol`` section of
BENCHMARKS.md (rows of earlier runs of this script with other sizes are kept: the section is rebuilt from
``benchmarks/bench_md_protocol.json``).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, merged_rows, write_rows, write_section

from oddgrowth.numerics.md.engines import engine_class

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_md_protocol.json")


def _argv(n: int, pressure: float, out: str, relax: str | None, dt: float | None = None, seed: int = 1,
          fire_dt_max: float | None = None, engine: str = "numpy", ranks: int = 1) -> list[str]:
    argv = [sys.executable, "-m", "oddgrowth", "simulate", "--N", str(n), "--pressure", repr(pressure),
            "--R-ratio", "6", "--seed", str(seed), "--out", out, "--progress-interval", "60"]
    return (argv + (["--relax", relax] if relax is not None else []) + (["--dt", repr(dt)] if dt is not None else [])
            + (["--fire-dt-max", repr(fire_dt_max)] if fire_dt_max is not None else [])
            + ([] if engine == "numpy" else ["--engine", engine, "--np", str(ranks)]))


def _read_output(row: dict, out: str) -> None:
    with np.load(out) as f:
        for key in ("wall_time_place", "wall_time_compress", "wall_time_grow", "wall_time_relax",
                    "wall_time_total", "pressure_before", "pressure_after", "max_force_after",
                    "compression_evaluations", "iterations_compress", "iterations_after",
                    "packing_fraction_before", "relax_method"):
            row[key] = f[key].item()
        for key in ("compression_method", "engine_compress", "engine_relax", "mpi_ranks", "drag"):
            if key in f.files:  # outputs before the engines' seam have none of them
                row[key] = f[key].item()
        if "fire_dt_max" in f.files:  # outputs before the step rule ran FIRE with dt_max = 10 dt
            row["fire_dt_max"] = f["fire_dt_max"].item()
        row["compression"] = json.loads(str(f["parameters_json"])).get("compression", "search")
        tight = f["compress_tight"]
        row["evaluations_tight"] = int(np.sum(tight))
        row["evaluations_loose"] = int(tight.size - np.sum(tight))


def from_output(out: str) -> dict:
    """The row of an output written by this script's command (``--from-npz``; no CPU time: not measured)."""
    with np.load(out) as f:
        params = json.loads(str(f["parameters_json"]))
    engine, ranks = params.get("engine", "numpy"), params.get("mpi_ranks", 1)
    relax = None if params["relax"] == _default_relax(engine) else params["relax"]
    argv = _argv(params["N"], params["pressure"], os.path.basename(out), relax, engine=engine, ranks=ranks)
    if params.get("drag", 0.0) != engine_class(engine).capabilities.default_drag:  # options a run by hand may add
        argv += ["--drag", repr(params["drag"])]
    if (params.get("growth") or {}).get("amplitude", 1.0) != 1.0:
        argv += ["--amplitude", repr(params["growth"]["amplitude"])]
    row = {"N": params["N"], "P": params["pressure"], "relax": relax or "default", "exit": 0,
           "command": " ".join(["oddgrowth", *argv[3:]]), "last_line": "", "elapsed": None}
    if engine != "numpy":
        row.update(engine=engine, np=ranks, kernel=engine)
    _read_output(row, out)
    return row


def _default_relax(engine: str) -> str:
    """The relaxer ``oddgrowth simulate --engine ENGINE`` takes without ``--relax``."""
    return engine_class(engine).capabilities.default_relax


def one_run(n: int, pressure: float, workdir: str, timeout: float, relax: str | None = None,
            kernel: str = "numpy", dt: float | None = None, seed: int = 1, fire_dt_max: float | None = None,
            engine: str = "numpy", ranks: int = 1) -> dict:
    """One ``oddgrowth simulate`` run as a subprocess, its row (CPU time from ``os.wait4``: of the run's own
    process, not of the MPI ranks an engine such as LAMMPS starts; output keys read).  ``kernel`` is the numpy
    engine's pair-force kernel; another ``engine`` computes its forces itself, and its rows name it there."""
    label = ("" if dt is None else f"_dt{dt:g}") + ("" if seed == 1 else f"_seed{seed}") + (
        "" if fire_dt_max is None else f"_dtmax{fire_dt_max:.6g}")
    kernel = kernel if engine == "numpy" else engine
    out = os.path.join(workdir, f"run_N{n}_P{pressure:g}_{relax or 'default'}_{kernel}{label}"
                                + ("" if engine == "numpy" else f"_np{ranks}") + ".npz")
    argv = _argv(n, pressure, out, relax, dt, seed, fire_dt_max, engine, ranks)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    if engine == "numpy":
        env["ODDGROWTH_KERNEL"] = kernel
    t0 = time.perf_counter()
    row: dict = {"N": n, "P": pressure, "relax": relax or "default", "compression": "barostat", "kernel": kernel,
                 "command": " ".join(([f"ODDGROWTH_KERNEL={kernel}"] if engine == "numpy" else [])
                                     + ["oddgrowth", *argv[3:]]),
                 "measured": time.strftime("%Y-%m-%d", time.gmtime())}
    if engine != "numpy":
        row.update(engine=engine, np=ranks)
    if dt is not None:
        row["dt"] = dt
    log = out + ".log"
    with open(log, "w") as err:
        proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=err, cwd=workdir, env=env)
        timer = threading.Timer(timeout, proc.kill)
        timer.start()
        # wait4: this child's own CPU time (several runs share the machine, so wall time carries their load)
        _pid, status, usage = os.wait4(proc.pid, 0)
        timer.cancel()
    proc.returncode = os.waitstatus_to_exitcode(status)
    row["exit"] = None if proc.returncode == -9 else proc.returncode
    row["cpu_seconds"] = usage.ru_utime + usage.ru_stime
    with open(log) as fh:
        lines = fh.read().strip().splitlines()
    row["elapsed"] = time.perf_counter() - t0
    row["last_line"] = lines[-1] if lines else ""
    if row["exit"] == 0:
        _read_output(row, out)
        row["out"] = out
    return row


def same_run(a: str, b: str) -> bool:
    """Whether two outputs hold bitwise the same arrays, wall times apart."""
    with np.load(a) as fa, np.load(b) as fb:
        keys = [k for k in fa.files if not k.startswith("wall_time")]
        return set(keys) == {k for k in fb.files if not k.startswith("wall_time")} and all(
            fa[k].dtype == fb[k].dtype and fa[k].tobytes() == fb[k].tobytes() for k in keys)


def _output_path(row: dict) -> str | None:
    """The ``--out`` of a row's command (the run's output, if it is still where it was written)."""
    words = row.get("command", "").split()
    return words[words.index("--out") + 1] if "--out" in words[:-1] else None


def _existing_output(row: dict) -> str | None:
    out = row.get("out") or _output_path(row)
    return out if out is not None and row.get("exit") == 0 and os.path.exists(out) else None


def _measured(row: dict) -> None:
    """``measured``: the UTC date of the run (of its output file, for a row recorded without one)."""
    out = _existing_output(row)
    if "measured" not in row and out is not None:
        row["measured"] = time.strftime("%Y-%m-%d", time.gmtime(os.path.getmtime(out)))


def _compare_kernels(rows: list[dict]) -> None:
    """``same_as_numpy`` in each finished numba row that has a finished numpy twin (same N, P, relax), when both
    outputs still exist (also across the rows of runs in other clones, merged with ``--add-rows``)."""
    numpy_runs = {(r["N"], r["P"], r["relax"], r.get("dt"), r.get("fire_dt_max")): r for r in rows
                  if r.get("kernel") == "numpy" and _existing_output(r) is not None}
    for r in rows:
        twin = numpy_runs.get((r["N"], r["P"], r.get("relax"), r.get("dt"), r.get("fire_dt_max")))
        mine = _existing_output(r)
        if r.get("kernel") == "numba" and mine is not None and twin is not None:
            r["same_as_numpy"] = same_run(mine, _existing_output(twin))


def table(rows: list[dict]) -> str:
    lines = ["| N | P | compression, relax, kernel | place [s] | compress [s] | grow [s] | relax [s] | total [s] | "
             "CPU [s] | "
             "compression evaluations (loose + tight) | iterations compress / relax | P before | P after | "
             "max\\|F\\| after | phi before | measured |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["N"], -r["P"], r.get("compression", "search"), r.get("relax", "default"),
                                         r.get("kernel", ""), r.get("dt", 0.0))):
        # rows without "relax" were measured before the jamming-law compression (default newton)
        method = r.get("relax_method") or r.get("relax", "newton, old compression")
        kernel = r.get("kernel", "numpy (np.abs)")
        if "same_as_numpy" in r:
            same = r["same_as_numpy"]
            kernel += " (output bitwise the numpy run's)" if same else " (output DIFFERS from the numpy run's)"
        if r.get("engine", "numpy") != "numpy":  # its compression is the engine's own (compression_method)
            kernel = f"{r['engine']} --np {r['np']}"
            if "drag" in r:
                method += f" (drag {r['drag']:g})"
        method = f"{r.get('compression_method', r.get('compression', 'search'))}, {method}, {kernel}"
        if "dt" in r:
            method += f", --dt {r['dt']:g}"
        if r.get("engine", "numpy") != "numpy":
            pass  # it runs no FIRE (its fire_dt_max is NaN)
        elif r.get("fire_dt_max") is not None:
            method += f", FIRE dt_max {r['fire_dt_max']:.3g}" + (" (--fire-dt-max)" if "fire_dt_max_option" in r
                                                                  else " (from P)")
        elif r.get("compression") == "barostat":
            method += ", FIRE dt_max 10 dt"
        cpu = f"{r['cpu_seconds']:.0f}" if "cpu_seconds" in r else "-"
        if r.get("exit") == 0:
            evaluations = (f"{r['compression_evaluations']} ({r['evaluations_loose']} + {r['evaluations_tight']})"
                           if "evaluations_tight" in r else f"{r['compression_evaluations']}")
            lines.append(f"| {r['N']} | {r['P']:g} | {method} | {r['wall_time_place']:.1f} | "
                         f"{r['wall_time_compress']:.1f} | "
                         f"{r['wall_time_grow']:.2f} | {r['wall_time_relax']:.1f} | {r['wall_time_total']:.1f} | "
                         f"{cpu} | {evaluations} | {r['iterations_compress']} / {r['iterations_after']} | "
                         f"{r['pressure_before']:.4g} | {r['pressure_after']:.4g} | {r['max_force_after']:.2e} | "
                         f"{r['packing_fraction_before']:.5f} | {r.get('measured', '-')} |")
        else:
            status = "stopped at the time limit" if r.get("exit") is None else f"exit {r.get('exit')}"
            last = r["last_line"].replace("|", "\\|")[:160]
            lines.append(f"| {r['N']} | {r['P']:g} | {method} | {status} after {r['elapsed']:.0f} s: `{last}` "
                         f"| | | | | {cpu} | | | | | | | {r.get('measured', '-')} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[2000, 4000])
    parser.add_argument("--pressures", type=float, nargs="+", default=[2.0, 0.02, 0.005])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=3600.0)
    parser.add_argument("--relax", default=None, help="pass --relax to simulate (default: its default method)")
    parser.add_argument("--kernels", nargs="+", default=["numba"], choices=["numpy", "numba"],
                        help="pair-force kernels (ODDGROWTH_KERNEL of each run; numba needs the extra fast); the runs "
                             "of one (N, P) with both kernels are bitwise the same trajectory, so their times compare "
                             "the kernels")
    parser.add_argument("--engine", default="numpy",
                        help="pass --engine to simulate (default numpy; another engine ignores --kernels)")
    parser.add_argument("--np", type=int, default=1, help="pass --np to simulate with an --engine other than numpy")
    parser.add_argument("--from-npz", nargs="+", default=None, metavar="OUT",
                        help="no runs: add the rows of these outputs of this script's simulate command "
                             "(written by an interrupted benchmark or by hand; their CPU time is not known)")
    parser.add_argument("--add-rows", nargs="+", default=None, metavar="JSON",
                        help="no runs: merge the rows of these results files (bench_md_protocol.json of a run of this "
                             "script in another clone of the repository; a row replaces the one of the same N, P, "
                             "relax, compression and kernel)")
    parser.add_argument("--dt", type=float, default=None,
                        help="pass --dt to simulate (FIRE's first step; default: simulate's 0.01)")
    parser.add_argument("--fire-dt-max", type=float, default=None,
                        help="pass --fire-dt-max to simulate (FIRE's largest step; default: simulate's, from the "
                             "pressure)")
    parser.add_argument("--workdir", default=None,
                        help="keep the runs' outputs and logs here (default: a temporary directory), so that an "
                             "interrupted benchmark's finished runs can be added with --from-npz")
    parser.add_argument("--keep-only-current", action="store_true",
                        help="drop earlier rows measured with an older compression (rows without 'relax')")
    args = parser.parse_args(argv)
    cases = [(n, p, k) for n in args.sizes for p in args.pressures for k in args.kernels]
    if args.from_npz is not None:
        rows = [from_output(path) for path in args.from_npz]
    elif args.add_rows is not None:
        rows = []
        for path in args.add_rows:
            with open(path) as fh:
                rows += json.load(fh)
    else:
        with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(max_workers=args.jobs) as pool:
            workdir = tmp if args.workdir is None else args.workdir
            os.makedirs(workdir, exist_ok=True)
            rows = list(pool.map(lambda case: one_run(case[0], case[1], workdir, args.timeout, args.relax, case[2],
                                                      args.dt, fire_dt_max=args.fire_dt_max,
                                                      engine=args.engine, ranks=args.np),
                                 cases))
            for row in rows:
                if args.fire_dt_max is not None:
                    row["fire_dt_max_option"] = args.fire_dt_max
            _compare_kernels(rows)  # while the outputs exist
    for row in rows:
        row.pop("out", None)
        print(json.dumps(row), file=sys.stderr, flush=True)
    def key(r):
        # rows before the compiled kernel have no "kernel": they ran numpy's (with np.abs distances, see table())
        # rows before the step rule have no "fire_dt_max" (FIRE's largest step was 10 dt)
        return (r["N"], r["P"], r.get("relax", "old compression"), r.get("compression", "search"),
                r.get("kernel", ""), r.get("np", 1),
                r.get("dt"), None if r.get("fire_dt_max") is None or math.isnan(r["fire_dt_max"])  # NaN: no FIRE
                else round(r["fire_dt_max"], 6))

    # --keep-only-current: drop the rows measured with an older compression (rows without "relax")
    merged = merged_rows(RESULTS, rows, key, keep=(lambda r: "relax" in r) if args.keep_only_current else None)
    for r in merged:
        _measured(r)
    _compare_kernels(merged)  # numba and numpy rows of runs made in different clones, too
    write_rows(RESULTS, merged)
    body = "\n".join([
        "## `oddgrowth simulate` end to end: wall time per phase (issue 11)", "", machine_line(), "",
        "Command: `python benchmarks/bench_md_protocol.py --sizes ... --pressures ... --jobs 2` (each row is the "
        "`oddgrowth simulate` command in its `command` field of benchmarks/bench_md_protocol.json, default settings, "
        "single-threaded; runs share the 2-core machine with other jobs, so wall times carry load noise; CPU is the "
        "run's own CPU time, '-' where not measured: rows added with `--from-npz` from the outputs of an "
        "interrupted benchmark, and rows before CPU times were recorded). compression `search`: the root search "
        "on the packing fraction (`--compression search`; 'old compression' the one before the jamming law); "
        "`barostat`: the default. P after: the pressure after growth and relaxation in the same container. "
        "kernel: the pair-force kernel (`--kernels`, ODDGROWTH_KERNEL): `numba` (extra `fast`) and `numpy` give "
        "bitwise the same run, so equal iterations and pressures; `numpy (np.abs)`: rows from before this version, "
        "whose numpy kernel took pair distances from `np.abs` of complex numbers (rounded differently by one ulp in "
        "places, hence other trajectories). measured: the run's UTC date (for a row merged without one, its output "
        "file's; '-': not recorded). The host behind this workplace's 2-core machine has changed between dates (a "
        "barostat step at N = 15000 took 4.1 ms in the bench_md_kernel row of commit ebe55b4, 1.0 ms in that of "
        "2026-12-17), and the dot products can round differently on another CPU (OpenBLAS picks its kernels by "
        "CPU), so runs of one command on two dates can follow different trajectories: compare rows of one date. "
        "FIRE dt_max: FIRE's largest step, by default from the target pressure (`(from P)`: 0.6 of the estimated "
        "stability limit, numerics/md/fire.py, bench_fire_step) or given by `--fire-dt-max`; `10 dt`: rows from "
        "before that rule, when it was always 10 x `--dt` (0.1 by default). Rows of another engine "
        "(`--engine lammps --np 2`): the whole protocol in that engine (`lammps search`: the paper's stepwise "
        "compression with a damped relaxation at each container radius, then growth and a damped relaxation, at the "
        "drag given in brackets); their CPU is the command's own process, not its MPI ranks'.",
        "",
        table(merged),
    ])
    write_section("bench_md_protocol", body)


if __name__ == "__main__":
    main()
