"""Benchmark: the fitter on real packings (numpy MD and LAMMPS) -- oracle agreement, radial range, chirality, ensembles.

Run: ``python benchmarks/bench_fit_real.py [FOLDER ...]`` (default ``tests/data/fits``; several minutes
per folder).  Writes the ``bench_fit_real`` section of BENCHMARKS.md.  The inputs are NPZ files of
``oddgrowth simulate [--engine lammps --drag 0.3] --N 2000 --pressure P --R-ratio RR --seed S
--out P{P}_R{RR}_s{S}.npz``; each row's ``engine`` is the NPZ's ``engine`` key (``numpy`` when absent:
files written before the LAMMPS engine existed).  Files of the same name in several folders are kept
apart by their folder's label (``--label``, one per folder; default the folder's name).

Per file (defaults: 50 bins on [0, r_out - d], sector bootstrap 200):

* odd-model chi2 of the fitter against the brute-force oracle
  (:func:`oddgrowth.analysis.fit.oracle.oracle_odd`, ``z_step`` 0.15, best 6 branches polished);
* elastic ``nu`` with its error, the largest shift of ``nu`` when any single bin is dropped (in
  standard errors; issue 9 asks < 1) and the difference to a plain 30-bin naive fit on [0, r_out]
  (asks < 0.1), and ``nu`` with the old default (50 bins up to the wall, bootstrap errors);
* the chirality test (calibrated, 99 null replicates) and the uncalibrated chi2(1) p-value, the
  preferred model, the tangential amplitude and handedness.

Ensembles: the seeds of each engine and pressure at R/r_out = 6 (each its own r_out and R), and the
first ``--mirrors`` files of each engine with their mirror images.

The summary line counts the files where the fitter misses the oracle's optimum (fitter chi2 above the
oracle's by more than 1e-6 relative) and names them.
"""

from __future__ import annotations

import argparse
import glob
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import machine_line, write_section

from oddgrowth.analysis.data.displacement import DisplacementData
from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.analysis.fit.models import fit_elastic
from oddgrowth.analysis.fit.oracle import oracle_odd
from oddgrowth.analysis.fit.problem import Problem, Sample

HERE = Path(__file__).resolve().parent.parent
#: The fitter "misses" the oracle's optimum when its chi2 exceeds the oracle's by more than this (relative).
MISS_RTOL = 1e-6


def drop_one_shift(fit) -> float:
    s, e = fit.samples[0].as_sample(), fit.joint.elastic
    worst = 0.0
    for k in range(s.r.size):
        keep = np.arange(s.r.size) != k
        sk = Sample(s.r[keep], s.d_r[keep], s.d_theta[keep], s.sigma_r[keep], s.sigma_theta[keep], R=s.R,
                    r_out=s.r_out, grain_diameter=s.grain_diameter)
        worst = max(worst, abs(fit_elastic(Problem([sk])).params["nu"] - e.params["nu"]) / e.stderr["nu"])
    return worst


def engine_of(d: DisplacementData) -> str:
    """The NPZ's ``engine`` key (``numpy`` for outputs written before the LAMMPS engine existed)."""
    return str(d.meta.get("engine", "numpy"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="*", default=[str(HERE / "tests" / "data" / "fits")],
                    help="folders of simulate outputs (*.npz)")
    ap.add_argument("--label", action="append", default=None,
                    help="label of each folder, in order (default: the folder's name)")
    ap.add_argument("--z-step", type=float, default=0.15, help="oracle grid step in omega r_out")
    ap.add_argument("--mirrors", type=int, default=2, help="file + mirror ensembles per engine")
    args = ap.parse_args(argv)
    command = sys.argv[1:] if argv is None else list(argv)
    labels = args.label or [os.path.basename(os.path.normpath(f)) for f in args.folders]
    if len(labels) != len(args.folders):
        ap.error(f"{len(labels)} labels for {len(args.folders)} folders")
    start = time.perf_counter()
    files = [(label, f) for label, folder in zip(labels, args.folders)
             for f in sorted(glob.glob(os.path.join(folder, "*.npz"))) if not f.endswith(".checkpoint.npz")]
    rows, datasets, misses, worst = [], {}, [], -np.inf
    for label, path in files:
        d = read_displacements(path)
        name, engine = os.path.basename(path), engine_of(d)
        datasets[(engine, label, name)] = d
        t0 = time.perf_counter()
        fit = fit_datasets([d])
        dt = time.perf_counter() - t0
        t0 = time.perf_counter()
        quick = fit_datasets([d], null_replicates=0, refits=0)
        dt_quick = time.perf_counter() - t0
        oracle = oracle_odd(Problem([fit.samples[0].as_sample()]), z_step=args.z_step)
        e = fit.joint.elastic
        naive = fit_datasets([d], bins=30, bootstrap=0, r_max=d.r_out, null_replicates=0, refits=0).joint.elastic
        old = fit_datasets([d], bins=50, r_max=d.r_out, null_replicates=0, refits=0).joint.elastic
        o, c, t = fit.joint.odd, fit.joint.chirality, fit.samples[0].tangential
        excess = (o.chi2 - oracle["chi2"]) / oracle["chi2"]
        worst = max(worst, excess)
        if excess > MISS_RTOL:
            misses.append(f"{label}/{name} ({o.chi2:.4f} vs {oracle['chi2']:.4f}, oracle branch "
                          f"{oracle['branches'][0]['branch']})")
        rows.append(f"| {label}/{name} | {engine} | {o.chi2:.3f} | {oracle['chi2']:.3f} | {o.branches[0]['branch']} | "
                    f"{o.params['kappa_r_out2']:.3g} | {e.params['nu']:.3f} +- {e.stderr['nu']:.3f} | "
                    f"{drop_one_shift(fit):.2f} | {abs(naive.params['nu'] - e.params['nu']):.3f} | "
                    f"{old.params['nu']:.3f} | {c['p_value']:.3g} | {quick.joint.chirality['p_value']:.3g} | "
                    f"{fit.joint.model} | {t['amplitude']:.3g} +- {t['stderr']:.2g} ({t['handedness']:+d}) | "
                    f"{1e3 * dt_quick:.0f} ms / {dt:.1f} s |")
        print(rows[-1], flush=True)
    ens_rows = []
    by_pressure: dict = {}
    for (engine, _label, name), d in datasets.items():
        m = re.match(r".*P([0-9.]+)_R6_s\d+\.npz$", name)
        if m:
            by_pressure.setdefault((engine, m.group(1)), []).append(d)
    groups = [(f"{engine}: P = {p}, R/r_out = 6, {len(ds)} seeds", ds)
              for (engine, p), ds in sorted(by_pressure.items()) if len(ds) > 1]
    for engine in sorted({key[0] for key in datasets}):
        mine = [(key, d) for key, d in datasets.items() if key[0] == engine][:args.mirrors]
        groups += [(f"{engine}: {label}/{name} + mirror", [d, d.mirrored()]) for (_e, label, name), d in mine]
    for label, ds in groups:
        fit = fit_datasets(ds, per_sample=False)
        ens, j = fit.ensemble, fit.joint
        r_outs = ", ".join(f"{s.r_out:.3f}" for s in fit.samples)
        ens_rows.append(f"| {label} | {r_outs} | +{ens['n_plus']} / -{ens['n_minus']} / 0:{ens['n_zero']} | "
                        f"{ens['p_value']:.3g} | {ens['chiral']} | {j.chirality['likelihood_ratio_chiral']} | "
                        f"{j.model} | {j.even.params['kappa_r_out2']:.3g} | {j.elastic.params['nu']:.3f} |")
        print(ens_rows[-1], flush=True)
    body = [
        "## Fitting real packings: numpy MD and LAMMPS growth responses (issue 9)",
        "",
        f"Command: `nice -n 19 python benchmarks/bench_fit_real.py {' '.join(command)}`. " + machine_line()
        + f" This run took {(time.perf_counter() - start) / 60:.1f} min; load average at the end: "
        f"{os.getloadavg()[0]:.1f}.",
        "",
        f"Oracle agreement: the fitter misses the oracle's optimum (odd chi2 above the oracle's by more than "
        f"{MISS_RTOL:g} relative) in {len(misses)} of {len(rows)} files"
        + (": " + "; ".join(misses) if misses else "")
        + f". Largest (fitter - oracle) / oracle: {worst:.2g} (negative: the fitter is lower).",
        "",
        "Defaults: 50 bins on [0, r_out - d] (d the mean grain diameter), sector bootstrap 200. Oracle: dense "
        f"grid over eigenvalue pairs (step {args.z_step} in omega r_out) + Nelder-Mead on the solver. "
        "drop-one: largest |Delta nu| / stderr(nu) of the elastic fit when one bin is left out (< 1 asked). "
        "naive30: |nu - nu(30 bins on [0, r_out], naive errors)| (< 0.1 asked). old: elastic nu with bins up "
        "to the wall (the previous default). p: chirality (odd vs even) calibrated by 99 null sector-bootstrap "
        "replicates; p(chi2): the uncalibrated chi2(1) reference. Time: without / with calibration and refits.",
        "",
        "| file | engine | odd chi2 | oracle chi2 | branch | kappa r_out^2 | elastic nu | drop-one | naive30 | old | "
        "p | p(chi2) | model | tangential amplitude (handedness) | time |",
        "|---|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---|---:|",
        *rows,
        "",
        "Ensembles (each sample its own R, r_out, centre; handedness by the exact sign-flip test):",
        "",
        "| ensemble | r_out | handedness | sign-flip p | ensemble chiral | LR chiral | model | even kappa r_out^2 | "
        "elastic nu |",
        "|---|---|---|---:|---|---|---|---:|---:|",
        *ens_rows,
    ]
    text = "\n".join(body)
    write_section("bench_fit_real", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
