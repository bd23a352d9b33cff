"""FIRE's largest step against the pressure (issue 11): the stability estimate and the step rule, measured.

Run: ``python benchmarks/bench_fire_step.py [--N 2000] [--pressures 2 0.2 0.02 0.005] [--seeds 1 2 3]
[--fractions 0.45 0.75 0.9] [--jobs 2]``.  For every (P, seed) it runs ``oddgrowth simulate --N N --pressure P
--R-ratio 6 --seed S`` (as :mod:`bench_md_protocol` does: a subprocess, single-threaded, its own CPU time) with

- the default step rule (``--fire-dt-max`` not given: :func:`oddgrowth.numerics.md.fire.dt_max_for_pressure`,
  :data:`~oddgrowth.numerics.md.fire.DT_MAX_FRACTION` of the estimated stability limit ``2 / omega_max``),
- each ``--fractions`` multiple of the estimate (``--fire-dt-max f * stable_step(P)``),
- Bitzek et al.'s ``dt_max = 10 dt = 0.1`` (the rule before this one),

and, on the jammed packing of each default run, the largest eigenvalue of the Hessian
(:func:`~oddgrowth.numerics.md.hessian.hessian`, ARPACK) as the measured ``2 / omega_max``.  ``--packings OUT...``
adds that measurement for existing outputs of ``oddgrowth simulate`` (e.g. paper-size runs of bench_md_protocol)
without running anything.  Writes the ``bench_fire_step`` section of BENCHMARKS.md from
``benchmarks/bench_fire_step.json`` (rows of earlier runs of other cases are kept).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, merged_rows, write_rows, write_section
from bench_md_protocol import one_run

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_fire_step.json")
BITZEK_DT_MAX = 0.1


def measured_stable_step(out: str) -> dict:
    """``2 / omega_max`` of the jammed packing (``positions_before``) of an ``oddgrowth simulate`` output."""
    from scipy.sparse.linalg import eigsh

    from oddgrowth.numerics.md import fire, neighbors
    from oddgrowth.numerics.md.forces import Disks
    from oddgrowth.numerics.md.hessian import hessian
    from oddgrowth.numerics.md.observables import contact_numbers

    with np.load(out) as f:
        positions = f["positions_before"] - f["center"]
        radii = f["radii_before"]
        disks = Disks(radii, float(f["r_out"]), float(f["Kn"]), 0.0, float(f["mass"]), str(f["wall_convention"]))
        pressure, target, n, seed = (float(f["pressure_before"]), float(f["pressure_target"]), int(f["N"]),
                                     int(f["seed"]))
        run = {key: f[key].item() for key in ("iterations_compress", "iterations_after", "wall_time_total",
                                              "fire_dt_max") if key in f.files}
        run["from_initial"] = bool(str(f["initial_file"]))
    t0 = time.perf_counter()
    nlist = neighbors.build(positions, radii)
    lam = float(eigsh(hessian(positions, disks, nlist), k=1, which="LA", return_eigenvectors=False)[0])
    run["contacts_per_disk"] = float(np.mean(contact_numbers(positions, disks, nlist)))
    return {"kind": "eigen", "N": n, "P": target, "seed": seed, "pressure_before": pressure,
            "lambda_max": lam, "measured": 2.0 / np.sqrt(lam / disks.mass),
            "estimate": fire.stable_step(target, radii, disks.kn, disks.mass),
            "eigsh_seconds": time.perf_counter() - t0, "measured_on": time.strftime("%Y-%m-%d", time.gmtime()),
            **run}


def run_case(n: int, pressure: float, seed: int, rule: str, fire_dt_max: float | None, workdir: str,
             timeout: float) -> dict:
    row = one_run(n, pressure, workdir, timeout, kernel=os.environ.get("ODDGROWTH_KERNEL", "numba"), seed=seed,
                  fire_dt_max=fire_dt_max)
    row.update(kind="run", seed=seed, rule=rule)
    if row.get("exit") == 0 and rule == "default":
        row["eigen"] = measured_stable_step(row["out"])
    row.pop("out", None)
    return row


def _rules(pressure: float, fractions) -> list[tuple[str, float | None]]:
    from oddgrowth.numerics.md import fire
    from oddgrowth.numerics.md.parameters import SimulationParameters

    p = SimulationParameters(N=2, pressure=pressure)  # simulate's defaults: the paper's radii, Kn and mass
    limit = fire.stable_step(pressure, p.radius_values, p.Kn, p.mass)
    return ([("default", None), ("bitzek", BITZEK_DT_MAX)]
            + [(f"{f:g} x estimate", round(f * limit, 6)) for f in fractions])


def _key(r: dict):
    return (r["kind"], r["N"], r["P"], r["seed"], r.get("rule"), r.get("out_file"))


def _contacts_cell(group: list[dict]) -> str:
    values = [r["contacts_per_disk"] for r in group if "contacts_per_disk" in r]
    return f"{min(values):.2f} - {max(values):.2f}" if values else "-"


def _dt_max_cell(group: list[dict]) -> str:
    values = sorted({round(r["fire_dt_max"], 4) for r in group if r.get("fire_dt_max") is not None})
    return ", ".join(f"{v:g}" for v in values) or "-"


def _iterations_cell(group: list[dict]) -> str:
    runs = sorted((r for r in group if "iterations_compress" in r and not r.get("from_initial")),
                  key=lambda r: r["seed"])
    return " / ".join(f"{r['iterations_compress']:,} + {r['iterations_after']:,}" for r in runs) or "-"


def tables(rows: list[dict]) -> str:
    eigen = [r for r in rows if r["kind"] == "eigen"] + [{**r, **r["eigen"]} for r in rows if "eigen" in r]
    lines = ["Stability limit `2 / omega_max` of jammed packings: the estimate of `fire.stable_step` (from the target "
             "pressure, before any packing exists) against the largest Hessian eigenvalue of the packing "
             "(`positions_before`). Iterations: the simulate run's compression + relaxation after growth, per seed "
             "(a run started from another's packing, `--initial`, has no compression and is not counted). Contacts "
             "per disk: the mean contact number, wall contacts and rattlers included (the estimate assumes 4; '-': "
             "not recorded for these rows).", "",
             "| N | P | seeds | estimate | measured (median; min - max) | estimate / measured (median) | "
             "contacts per disk (min - max) | FIRE dt_max | iterations per seed |",
             "|---|---|---|---|---|---|---|---|---|"]
    for n, p in sorted({(r["N"], r["P"]) for r in eigen}, key=lambda k: (k[0], -k[1])):
        group = [r for r in eigen if (r["N"], r["P"]) == (n, p)]
        measured = [r["measured"] for r in group]
        lines.append(f"| {n} | {p:g} | {', '.join(str(r['seed']) for r in sorted(group, key=lambda r: r['seed']))} "
                     f"| {group[0]['estimate']:.4f} | {statistics.median(measured):.4f}; {min(measured):.4f} - "
                     f"{max(measured):.4f} | {statistics.median(r['estimate'] / r['measured'] for r in group):.3f} | "
                     f"{_contacts_cell(group)} | {_dt_max_cell(group)} | {_iterations_cell(group)} |")
    runs = [r for r in rows if r["kind"] == "run"]
    lines += ["", "End-to-end `oddgrowth simulate` (jam, grow, relax to 1e-6) by FIRE's largest step: CPU seconds of "
              "each seed (in seed order) and their median; iterations compression + relaxation after growth "
              "(median). A run that did not finish is shown as `>T` (killed at the time limit) or `exit K`.", "",
              "| N | P | FIRE dt_max rule | dt_max | CPU [s] per seed | median CPU [s] | median iterations | "
              "median ratio to default | measured |", "|---|---|---|---|---|---|---|---|---|"]
    order = {"default": 0, "bitzek": 1}
    for n, p in sorted({(r["N"], r["P"]) for r in runs}, key=lambda k: (k[0], -k[1])):
        here = [r for r in runs if (r["N"], r["P"]) == (n, p)]
        default = {r["seed"]: r for r in here if r["rule"] == "default" and r.get("exit") == 0}
        for rule in sorted({r["rule"] for r in here}, key=lambda x: (order.get(x, 2), x)):
            group = sorted((r for r in here if r["rule"] == rule), key=lambda r: r["seed"])
            done = [r for r in group if r.get("exit") == 0]
            cells = [f"{r['cpu_seconds']:.0f}" if r.get("exit") == 0 else
                     (f">{r['cpu_seconds']:.0f}" if r.get("exit") is None else f"exit {r.get('exit')}") for r in group]
            dt_max = done[0].get("fire_dt_max") if done else None
            cpu = statistics.median(r["cpu_seconds"] for r in done) if done else float("nan")
            iters = (statistics.median(r["iterations_compress"] + r["iterations_after"] for r in done)
                     if done else float("nan"))
            ratios = [r["cpu_seconds"] / default[r["seed"]]["cpu_seconds"] for r in done if r["seed"] in default]
            label = {"default": "default (from P)", "bitzek": "Bitzek 10 dt"}.get(rule, rule)
            ratio = f"{statistics.median(ratios):.2f}" if ratios else "-"
            lines.append(f"| {n} | {p:g} | {label} | {'-' if dt_max is None else f'{dt_max:.4f}'} | "
                         f"{' / '.join(cells)} | {cpu:.0f} | {iters:,.0f} | {ratio} | "
                         f"{group[0].get('measured', '-')} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=2000)
    parser.add_argument("--pressures", type=float, nargs="+", default=[2.0, 0.2, 0.02, 0.005])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    parser.add_argument("--fractions", type=float, nargs="*", default=[0.45, 0.75, 0.9],
                        help="also run with --fire-dt-max = fraction x the estimated stability limit")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--timeout", type=float, default=1800.0)
    parser.add_argument("--packings", nargs="+", default=None, metavar="OUT",
                        help="no runs: measure the stability limit of these simulate outputs' jammed packings")
    args = parser.parse_args(argv)
    if args.packings is not None:
        rows = []
        for path in args.packings:
            row = measured_stable_step(path)
            row["out_file"] = os.path.basename(path)
            rows.append(row)
    else:
        cases = [(p, s, rule, dt_max) for p in args.pressures for s in args.seeds
                 for rule, dt_max in _rules(p, args.fractions)]
        with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(max_workers=args.jobs) as pool:
            rows = list(pool.map(lambda c: run_case(args.N, c[0], c[1], c[2], c[3], tmp, args.timeout), cases))
    for row in rows:
        print(row, file=sys.stderr, flush=True)
    merged = merged_rows(RESULTS, rows, _key)
    write_rows(RESULTS, merged)
    body = "\n".join([
        "## FIRE's largest step against the pressure (issue 11)", "", machine_line(), "",
        "Command: `python benchmarks/bench_fire_step.py --N 2000 --seeds 1 2 3 4 --jobs 2` (runs: the `command` field "
        "of each row of benchmarks/bench_fire_step.json; numba kernel, single-threaded, 2 at a time; CPU is each "
        "run's own, so it carries the other core's load and the host's drift, BENCHMARKS bench_md_kernel) and "
        "`python benchmarks/bench_fire_step.py --packings OUT...` (the stability limit of existing outputs, named "
        "by `out_file` in the json; the N = 15000 rows: the runs `DIR/runs/N15000_P*_Rr6_a0.5_s*.npz` of "
        "`oddgrowth reproduce --full --out DIR`, and for P = 0.005 the output of `bench_md_protocol.py --sizes "
        "15000 --pressures 0.005`). The rule (numerics/md/fire.py): FIRE's largest step is `DT_MAX_FRACTION` "
        "(0.6) of the estimated limit `2 / omega_max` of a jammed packing at the target pressure.", "",
        tables(merged),
    ])
    write_section("bench_fire_step", body)


if __name__ == "__main__":
    main()
