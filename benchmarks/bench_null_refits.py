"""Does the chirality test's cheap refit of its null replicates bias its p-value?  (issue 9's test, real packings)

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_null_refits.py RUN.npz [RUN.npz ...]`` (MD outputs of
``oddgrowth simulate``).  Writes the ``bench_null_refits`` section of BENCHMARKS.md.

The odd-vs-even likelihood-ratio test (:mod:`oddgrowth.analysis.chirality`) refits each of its 99 null
replicates with a cheaper odd search than the data's (:data:`~oddgrowth.analysis.chirality.NULL_POLISH`
branches polished, at most :data:`~oddgrowth.analysis.chirality.NULL_NFEV` evaluations).  A replicate whose
odd optimum is under-found gets a smaller ``Lambda*``, which makes the test anti-conservative (p too small).
For each packing this fits it as ``oddgrowth fit`` does (default settings, the same seed, so the same null
replicates) twice: with the cheap null refits (the default) and with the data's odd search settings
(:data:`~oddgrowth.analysis.fit_models.N_POLISH`, :data:`~oddgrowth.analysis.fit_models.MAX_NFEV`), and
reports both p-values, the statistic and the CPU time of each fit.  The even side of each replicate stays the
unpolished grid point in both (a high ``chi2_even`` errs conservative).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, write_section

from oddgrowth.analysis import chirality, fit_models
from oddgrowth.analysis.pipeline import fit_datasets
from oddgrowth.analysis.readers import read_displacements


def log(msg):
    print(f"[bench_null_refits {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def fit_once(data, polish, nfev):
    saved = chirality.NULL_POLISH, chirality.NULL_NFEV
    chirality.NULL_POLISH, chirality.NULL_NFEV = polish, nfev
    try:
        start = time.process_time()
        fit = fit_datasets([data]).joint
        return fit.chirality, time.process_time() - start
    finally:
        chirality.NULL_POLISH, chirality.NULL_NFEV = saved


def label(path):
    with np.load(path) as f:
        return (f"N = {f['positions_before'].shape[0]}, P = {float(f['pressure_target']):g}, "
                f"a = {float(f['growth_exponent']):g}, seed {int(f['seed'])}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="oddgrowth simulate outputs (.npz)")
    args = parser.parse_args()
    full = (fit_models.N_POLISH, fit_models.MAX_NFEV)
    cheap = (chirality.NULL_POLISH, chirality.NULL_NFEV)
    rows = []
    t0 = time.perf_counter()
    for path in args.runs:
        data = read_displacements(path)
        c_cheap, t_cheap = fit_once(data, *cheap)
        c_full, t_full = fit_once(data, *full)
        rows.append((label(path), os.path.basename(path), c_cheap, t_cheap, c_full, t_full))
        log(f"{path}: p {c_cheap['p_value']:.3g} (cheap, {t_cheap:.1f} s) vs {c_full['p_value']:.3g} "
            f"(full, {t_full:.1f} s)")
    total = time.perf_counter() - t0
    lines = ["## Chirality test: cheap against full refits of the null replicates (issue 9)", "", machine_line(), "",
             "Command: `OPENBLAS_NUM_THREADS=1 python benchmarks/bench_null_refits.py RUN.npz ...` with the "
             "files named in the table: the outputs of `python benchmarks/bench_md_protocol.py --workdir DIR` (their "
             f"rows in the bench_md_protocol section; this run took {total/60:.1f} min). Each packing fitted as "
             f"`oddgrowth fit` does, twice with the same {chirality.N_NULL} null replicates: their odd refits "
             f"cheap (the default: {cheap[0]} branch polished, at most {cheap[1]} evaluations) or as the data's "
             f"({full[0]} branches, at most {full[1]}). CPU seconds of the whole fit.", "",
             "| packing | file | statistic Lambda | p (cheap) | p (full) | chiral (cheap / full) | CPU cheap [s] "
             "| CPU full [s] |",
             "|---|---|---|---|---|---|---|---|"]
    for name, base, cc, tc, cf, tf in rows:
        lines.append(f"| {name} | {base} | {cc['statistic']:.4g} | {cc['p_value']:.3g} | {cf['p_value']:.3g} | "
                     f"{'yes' if cc['likelihood_ratio_chiral'] else 'no'} / "
                     f"{'yes' if cf['likelihood_ratio_chiral'] else 'no'} | {tc:.1f} | {tf:.1f} |")
    write_section("bench_null_refits", "\n".join(lines))
    log(f"done in {total/60:.1f} min")


if __name__ == "__main__":
    main()
