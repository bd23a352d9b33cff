"""How many evaluations must the chirality test's local refits of its null replicates take?  (scene models)

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_null_refits_local.py [--wall sliding] [--source exact]
RUN.npz [RUN.npz ...]`` (MD outputs of ``oddgrowth simulate``, or any input of ``oddgrowth fit``).  Writes the
``bench_null_refits_local`` section of BENCHMARKS.md.

A scene model other than the paper's (sliding wall, exact growth source) has no search grids, so
:func:`oddgrowth.analysis.fit.chirality.chirality_test_local` refits each of the 99 null replicates by local fits from
the data's optima, ``local_null_nfev`` evaluations each (default
:data:`~oddgrowth.analysis.fit.chirality.LOCAL_NULL_NFEV`).  Too few evaluations leave some replicates' odd optima
under-found, which lowers their ``Lambda*`` and makes the test anti-conservative (p too small).  For each packing
this fits it as ``oddgrowth fit --wall W --source S`` does (default settings, the same seed, so the same null
replicates) once per setting of :data:`SETTINGS`, the last, most thorough one being the reference, and reports
per setting the p-value, how many replicates' ``Lambda*`` fell more than ``LOST`` below the reference's, and the
CPU time of the whole fit (bench_null_refits does the same for the paper's model and its grid search).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, write_section
from bench_null_refits import LOST, label, log

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit import chirality
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.analysis.fit.problem import SOURCES, WALLS

#: ``local_null_nfev`` of the null refits compared: the default first, the reference (most thorough) last.
SETTINGS = (chirality.LOCAL_NULL_NFEV, 100, 300)


def fit_once(data, wall: str, source: str, nfev: int):
    """``(chirality, CPU s)`` of one fit with ``nfev`` evaluations per local null refit."""
    start = time.process_time()
    fit = fit_datasets([data], wall=wall, source=source, local_null_nfev=nfev).joint
    return fit.chirality, time.process_time() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="oddgrowth simulate outputs (.npz) or other inputs of oddgrowth fit")
    parser.add_argument("--wall", choices=WALLS, default="sliding")
    parser.add_argument("--source", choices=SOURCES, default="leading")
    args = parser.parse_args()
    if (args.wall, args.source) == ("clamped", "leading"):
        parser.error("--wall clamped --source leading is the paper's model, refitted by its grid search: "
                     "use bench_null_refits.py")
    rows = []
    t0 = time.perf_counter()
    for path in args.runs:
        data = read_displacements(path)
        results = [fit_once(data, args.wall, args.source, n) for n in SETTINGS]
        reference = np.array(results[-1][0]["null_statistics"])
        cells = []
        for c, t in results:
            lost = int(np.count_nonzero(np.array(c["null_statistics"]) < reference - LOST))
            cells.append((c["p_value"], lost, t, c["likelihood_ratio_chiral"]))
        rows.append((label(path), os.path.basename(path), results[-1][0]["statistic"], cells))
        log(f"{path}: " + "; ".join(f"{n}: p {p:.3g}, lost {k}, {t:.1f} s" for n, (p, k, t, _) in zip(SETTINGS, cells)))
    total = time.perf_counter() - t0
    names = [f"{n} evaluations" for n in SETTINGS]
    names[0] += " (default)"
    names[-1] += " (reference)"
    head = " | ".join(f"p / lost / CPU s, {n}" for n in names)
    lines = [f"## Chirality test of a scene model ({args.wall} wall, {args.source} source): evaluations of the "
             "local null refits", "", machine_line(), "",
             "Command: `OPENBLAS_NUM_THREADS=1 python benchmarks/bench_null_refits_local.py --wall "
             f"{args.wall} --source {args.source} RUN.npz ...` with the files named in the table (MD outputs of "
             "`python benchmarks/bench_md_protocol.py --workdir DIR`, their rows in the bench_md_protocol section; "
             f"this run took {total/60:.1f} min). Each packing fitted as `oddgrowth fit --wall {args.wall} --source "
             f"{args.source}` does, once per number of evaluations of each local refit of the {chirality.N_NULL} "
             "null replicates (the same replicates; `local_null_nfev`, default `chirality.LOCAL_NULL_NFEV`). "
             f"*lost*: replicates whose statistic fell more than {LOST:g} below the reference's (an under-found "
             "odd optimum; it lowers p). CPU: the whole fit. Verdict changes against the reference are marked *.",
             "", f"| packing | file | statistic Lambda | {head} |", "|---|---|---|" + "---|" * len(SETTINGS)]
    for name, base, stat, cells in rows:
        ref = cells[-1][3]
        txt = [f"{p:.2f}{'*' if chiral != ref else ''} / {k} / {t:.1f}" for p, k, t, chiral in cells]
        lines.append(f"| {name} | {base} | {stat:.4g} | " + " | ".join(txt) + " |")
    write_section(f"bench_null_refits_local_{args.wall}_{args.source}", "\n".join(lines))
    log(f"done in {total/60:.1f} min")


if __name__ == "__main__":
    main()
