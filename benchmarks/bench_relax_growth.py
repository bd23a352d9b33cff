"""The relaxation after growth, method against method, on the same grown packings.

Run: ``python benchmarks/bench_relax_growth.py RUN.npz [RUN.npz ...] [--methods fire newton newton-no-stall]
[--budget 900]``, each ``RUN.npz`` an output of ``oddgrowth simulate`` (``bench_md_protocol.py --workdir DIR``
keeps them).  From each output's packing before growth (``positions_before``) with its grown radii
(``radii_after``) in its container, every method relaxes to the run's ``f_tol``:

* ``fire``: :mod:`oddgrowth.numerics.md.fire`;
* ``newton``: :mod:`oddgrowth.numerics.md.newton` as ``simulate`` runs it (FIRE until the switch, Newton, back
  to FIRE with a tighter switch when Newton stalls for ``NEWTON_PATIENCE`` trials);
* ``newton-no-stall``: the same with the stall fallback off (``patience`` beyond the budget), the
  relaxer before the fallback existed.

Each run is stopped after ``--budget`` CPU seconds (reported as not converged).  Reports CPU time,
iterations (FIRE steps + Newton trials), the pressure after relaxation and how far the relaxed
positions lie from the ``fire`` result (max and rms over disks, in units of the rms growth
displacement of the ``fire`` result), i.e. whether the methods find the same minimum.  Writes the
``bench_relax_growth`` section of BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads: as the MD verbs run
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, merge_rows, write_section

from oddgrowth.numerics.md import observables, relax
from oddgrowth.numerics.md.forces import Disks

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_relax_growth.json")
METHODS = ("fire", "newton", "newton-no-stall")


class _OutOfBudget(Exception):
    pass


def grown_packing(path: str):
    """``(positions, disks, f_tol, label)``: the run's packing before growth in its container, grown radii."""
    with np.load(path) as f:
        params = json.loads(str(f["parameters_json"]))
        positions = np.array(f["positions_before"]) - np.array(f["center"])
        disks = Disks(np.array(f["radii_after"]), float(f["r_out"]), float(f["Kn"]), float(f["gamma_n"]),
                      float(f["mass"]), str(f["wall_convention"]))
        label = {"N": int(f["N"]), "P": float(f["pressure_target"]), "seed": int(f["seed"]),
                 "a": float(f["growth_exponent"]), "P_before": float(f["pressure_before"]),
                 "source": os.path.basename(path)}
    return positions, disks, float(params["f_tol"]), label


def relax_once(method: str, positions, disks: Disks, f_tol: float, budget: float) -> tuple[dict, np.ndarray | None]:
    start = time.process_time()

    def callback(_state):
        if time.process_time() - start > budget:
            raise _OutOfBudget

    options = {"patience": 2**62} if method == "newton-no-stall" else {}
    try:
        res = relax.run("newton" if method.startswith("newton") else method, positions, disks, f_tol,
                        callback=callback, **options)
        outcome: dict = {"converged": bool(res.converged), "iterations": int(res.iterations),
                   "max_force": float(res.max_force)}
        final = res.positions
        pressure = observables.pressures(final, disks, res.state.nlist)[0]
    except _OutOfBudget:
        outcome, final, pressure = {"converged": False, "iterations": None, "max_force": None}, None, None
    outcome.update(method=method, cpu_seconds=time.process_time() - start, P_after=pressure)
    return outcome, final


def compare(path: str, methods, budget: float) -> list[dict]:
    positions, disks, f_tol, label = grown_packing(path)
    rows, finals = [], {}
    for method in methods:
        row, final = relax_once(method, positions, disks, f_tol, budget)
        finals[method] = final
        rows.append({**label, "f_tol": f_tol, "budget": budget, **row})
        print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    reference = finals.get("fire")
    if reference is not None:
        scale = float(np.sqrt(np.mean(np.sum((reference - positions) ** 2, axis=1))))
        for row in rows:
            final = finals[row["method"]]
            if final is not None:
                gap = np.sqrt(np.sum((final - reference) ** 2, axis=1))
                row["max_gap"] = float(gap.max() / scale)
                row["rms_gap"] = float(np.sqrt(np.mean(gap**2)) / scale)
    return rows


def _fmt(value, spec):
    return "-" if value is None else format(value, spec)


def table(rows: list[dict]) -> str:
    lines = ["| N | P | a | seed | method | CPU [s] | iterations | converged | P before -> after | "
             "positions vs fire: max / rms (growth rms) |", "|---|---|---|---|---|---:|---:|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["N"], -r["P"], -r["a"], r["seed"], METHODS.index(r["method"]))):
        gap = "-" if "max_gap" not in r else f"{r['max_gap']:.2g} / {r['rms_gap']:.2g}"
        stopped = "" if r["converged"] or r["iterations"] is not None else f" (stopped at the {r['budget']:g} s budget)"
        lines.append(f"| {r['N']} | {r['P']:g} | {r['a']:g} | {r['seed']} | {r['method']} | {r['cpu_seconds']:.1f} | "
                     f"{_fmt(r['iterations'], 'd')} | {'yes' if r['converged'] else 'no'}{stopped} | "
                     f"{r['P_before']:.4g} -> {_fmt(r['P_after'], '.4g')} | {gap} |")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", metavar="RUN.npz")
    parser.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    parser.add_argument("--budget", type=float, default=900.0, help="CPU seconds per relaxation")
    args = parser.parse_args(argv)
    rows = [row for path in args.runs for row in compare(path, args.methods, args.budget)]
    # rows written before the growth exponent was recorded all had the default a = 0.5
    merged = merge_rows(RESULTS, rows, lambda r: (r["N"], r["P"], r["seed"], r["source"], r["method"]),
                        defaults={"a": 0.5})
    body = "\n\n".join([
        "## Relaxation after growth: FIRE, Newton, Newton without its stall fallback (issue 11)",
        machine_line(),
        "Command: `python benchmarks/bench_relax_growth.py RUN.npz ...` on outputs of "
        "`python benchmarks/bench_md_protocol.py --workdir DIR` (rows in benchmarks/bench_relax_growth.json; one "
        "relaxation at a time, single-threaded BLAS as the MD verbs set it; CPU time of this process). Every method "
        "starts from the same packing: the run's compressed packing with its grown radii. 'positions vs fire': "
        "distance of each disk's relaxed position from FIRE's, max and rms over the disks, in units of the rms "
        "displacement of FIRE's relaxation (the growth response); near 0: the same minimum.",
        table(merged),
    ])
    write_section("bench_relax_growth", body)


if __name__ == "__main__":
    main()
