"""How thorough must the chirality test's refit of its null replicates be?  (issue 9's test, real packings)

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_null_refits.py RUN.npz [RUN.npz ...]`` (MD outputs of
``oddgrowth simulate``, or any input of ``oddgrowth fit``).  Writes the ``bench_null_refits`` section of
BENCHMARKS.md.

The odd-vs-even likelihood-ratio test (:mod:`oddgrowth.analysis.fit.chirality`) refits each of its 99 null
replicates with the odd search ``null_search = (n_polish, max_nfev)`` (grid branches polished, evaluations per
local fit).  A replicate whose odd optimum is under-found gets a smaller ``Lambda*``, which makes the test
anti-conservative (p too small).  For each packing this fits it as ``oddgrowth fit`` does (default settings,
the same seed, so the same null replicates) once per setting of :data:`SETTINGS`, the last being the data's own
search (the default, :data:`~oddgrowth.analysis.fit.chirality.NULL_SEARCH`), and reports per setting the p-value,
how many replicates' ``Lambda*`` fell more than 1 below the data-search's, and the CPU time of the whole fit; then
fits once more with the default's null refits in :data:`WORKERS` processes (wall time against the serial fit).
The even side of each replicate is the unpolished grid point in all (a high ``chi2_even`` errs conservative).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, write_section

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit import chirality
from oddgrowth.analysis.fit.datasets import fit_datasets

#: ``(n_polish, max_nfev)`` of the null refits compared; the last is the data's search (the reference).
SETTINGS = ((1, 30), (3, 60), (12, 30), chirality.NULL_SEARCH)
#: Processes of the default's second, parallel fit (its wall time against the serial one's; same result).
WORKERS = min(2, os.cpu_count() or 1)
#: A replicate counts as under-found when its ``Lambda*`` is this much below the reference's (chi2 units).
LOST = 1.0


def log(msg):
    print(f"[bench_null_refits {time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


def fit_once(data, null_search, workers=1):
    """``(chirality, CPU s of this process, wall s)`` of one fit."""
    start, wall = time.process_time(), time.perf_counter()
    fit = fit_datasets([data], null_search=null_search, workers=workers).joint
    return fit.chirality, time.process_time() - start, time.perf_counter() - wall


def label(path):
    try:
        with np.load(path) as f:
            return (f"N = {f['positions_before'].shape[0]}, P = {float(f['pressure_target']):g}, "
                    f"a = {float(f['growth_exponent']):g}, seed {int(f['seed'])}")
    except (KeyError, ValueError, OSError):
        return os.path.basename(path)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="oddgrowth simulate outputs (.npz) or other inputs of oddgrowth fit")
    args = parser.parse_args()
    rows = []
    t0 = time.perf_counter()
    for path in args.runs:
        data = read_displacements(path)
        results = [fit_once(data, s) for s in SETTINGS]
        parallel, _, parallel_wall = fit_once(data, SETTINGS[-1], workers=WORKERS)
        if parallel["null_statistics"] != results[-1][0]["null_statistics"]:
            raise SystemExit(f"{path}: the null statistics with workers={WORKERS} differ from the serial ones")
        reference = np.array(results[-1][0]["null_statistics"])
        cells = []
        for (c, t, _) in results:
            lost = int(np.count_nonzero(np.array(c["null_statistics"]) < reference - LOST))
            cells.append((c["p_value"], lost, t, c["likelihood_ratio_chiral"]))
        rows.append((label(path), os.path.basename(path), results[-1][0]["statistic"], cells,
                     (results[-1][2], parallel_wall)))
        log(f"{path}: " + "; ".join(f"{s}: p {p:.3g}, lost {n}, {t:.1f} s" for s, (p, n, t, _) in zip(SETTINGS, cells)))
    total = time.perf_counter() - t0
    names = [f"{a} x {b}" for a, b in SETTINGS]
    names[-1] += " (default)"
    head = " | ".join(f"p / lost / CPU s, {n}" for n in names)
    lines = ["## Chirality test: how thorough the refits of the null replicates must be (issue 9)", "",
             machine_line(), "",
             "Command: `OPENBLAS_NUM_THREADS=1 python benchmarks/bench_null_refits.py RUN.npz ...` with the "
             "files named in the table (MD outputs of `python benchmarks/bench_md_protocol.py --workdir DIR`, their "
             "rows in the bench_md_protocol section, and the packings in tests/data/fits/; this run took "
             f"{total/60:.1f} min). Each packing fitted as `oddgrowth fit` does, once per odd search of the "
             f"{chirality.N_NULL} null replicates (the same replicates): `n_polish x max_nfev` = grid branches "
             "polished x evaluations per local fit; the last is the data's own search, the default "
             "(`chirality.NULL_SEARCH`). *lost*: replicates whose statistic fell more than "
             f"{LOST:g} below the default's (an under-found odd optimum; it can only lower p). CPU: the whole fit. "
             f"Verdict changes are marked *. Last columns: wall time of the default fit in one process and with "
             f"the null refits in {WORKERS} processes (`workers={WORKERS}`, `oddgrowth fit --workers {WORKERS}`; "
             "the script checks that the null statistics are identical).", "",
             f"| packing | file | statistic Lambda | {head} | default wall [s], 1 process | {WORKERS} processes |",
             "|---|---|---|" + "---|" * (len(SETTINGS) + 2)]
    for name, base, stat, cells, (serial, par) in rows:
        ref = cells[-1][3]
        txt = [f"{p:.2f}{'*' if chiral != ref else ''} / {n} / {t:.1f}" for p, n, t, chiral in cells]
        lines.append(f"| {name} | {base} | {stat:.4g} | " + " | ".join(txt) + f" | {serial:.1f} | {par:.1f} |")
    write_section("bench_null_refits", "\n".join(lines))
    log(f"done in {total/60:.1f} min")


if __name__ == "__main__":
    main()
