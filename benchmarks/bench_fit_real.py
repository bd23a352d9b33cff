"""Benchmark: the fitter on real packings (our numpy MD) -- oracle agreement, radial range, chirality, ensembles.

Run: ``python benchmarks/bench_fit_real.py [FOLDER]`` (default ``tests/data/fits``; several minutes).
Writes the ``bench_fit_real`` section of BENCHMARKS.md.  The inputs are NPZ files of
``oddgrowth simulate --N 2000 --pressure P --R-ratio RR --seed S --out P{P}_R{RR}_s{S}.npz``.

Per file (defaults: 50 bins on [0, r_out - d], sector bootstrap 200):

* odd-model chi2 of the fitter against the brute-force oracle
  (:func:`oddgrowth.analysis.oracle.oracle_odd`, ``z_step`` 0.15, best 6 branches polished);
* elastic ``nu`` with its error, the largest shift of ``nu`` when any single bin is dropped (in
  standard errors; issue 9 asks < 1) and the difference to a plain 30-bin naive fit on [0, r_out]
  (asks < 0.1), and ``nu`` with the old default (50 bins up to the wall, bootstrap errors);
* the chirality test (calibrated, 99 null replicates) and the uncalibrated chi2(1) p-value, the
  preferred model, the tangential amplitude and handedness.

Ensembles: the seeds of each pressure at R/r_out = 6 (each its own r_out and R), and each file with
its mirror image.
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

from oddgrowth.analysis.displacement_data import DisplacementData
from oddgrowth.analysis.fit_model import Problem, Sample
from oddgrowth.analysis.fit_models import fit_elastic
from oddgrowth.analysis.oracle import oracle_odd
from oddgrowth.analysis.pipeline import fit_datasets
from oddgrowth.analysis.readers import read_displacements

HERE = Path(__file__).resolve().parent.parent


def mirror(d: DisplacementData) -> DisplacementData:
    flip = np.array([1.0, -1.0])
    return DisplacementData(f"{d.source} (mirror)", d.positions_before * flip, d.positions_after * flip,
                            center=None if d.center is None else d.center * flip, r_out=d.r_out, R=d.R,
                            meta=dict(d.meta))


def drop_one_shift(fit) -> float:
    s, e = fit.samples[0].as_sample(), fit.joint.elastic
    worst = 0.0
    for k in range(s.r.size):
        keep = np.arange(s.r.size) != k
        sk = Sample(s.r[keep], s.d_r[keep], s.d_theta[keep], s.sigma_r[keep], s.sigma_theta[keep], R=s.R,
                    r_out=s.r_out, grain_diameter=s.grain_diameter)
        worst = max(worst, abs(fit_elastic(Problem([sk])).params["nu"] - e.params["nu"]) / e.stderr["nu"])
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", default=str(HERE / "tests" / "data" / "fits"))
    ap.add_argument("--z-step", type=float, default=0.15, help="oracle grid step in omega r_out")
    args = ap.parse_args(argv)
    files = sorted(f for f in glob.glob(os.path.join(args.folder, "*.npz")) if not f.endswith(".checkpoint.npz"))
    rows, datasets = [], {}
    for path in files:
        d = read_displacements(path)
        name = os.path.basename(path)
        datasets[name] = d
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
        rows.append(f"| {name} | {o.chi2:.3f} | {oracle['chi2']:.3f} | {o.branches[0]['branch']} | "
                    f"{o.params['kappa_r_out2']:.3g} | {e.params['nu']:.3f} +- {e.stderr['nu']:.3f} | "
                    f"{drop_one_shift(fit):.2f} | {abs(naive.params['nu'] - e.params['nu']):.3f} | "
                    f"{old.params['nu']:.3f} | {c['p_value']:.3g} | {quick.joint.chirality['p_value']:.3g} | "
                    f"{fit.joint.model} | {t['amplitude']:.3g} +- {t['stderr']:.2g} ({t['handedness']:+d}) | "
                    f"{1e3 * dt_quick:.0f} / {dt:.1f} s |")
        print(rows[-1], flush=True)
    ens_rows = []
    by_pressure: dict = {}
    for name, d in datasets.items():
        m = re.match(r".*P([0-9.]+)_R6_s\d+\.npz$", name)
        if m:
            by_pressure.setdefault(m.group(1), []).append(d)
    groups = [(f"P = {p}, R/r_out = 6, {len(ds)} seeds", ds) for p, ds in sorted(by_pressure.items()) if len(ds) > 1]
    groups += [(f"{name} + mirror", [d, mirror(d)]) for name, d in list(datasets.items())[:3]]
    for label, ds in groups:
        fit = fit_datasets(ds, per_sample=False)
        ens, j = fit.ensemble, fit.joint
        r_outs = ", ".join(f"{s.r_out:.3f}" for s in fit.samples)
        ens_rows.append(f"| {label} | {r_outs} | +{ens['n_plus']} / -{ens['n_minus']} / 0:{ens['n_zero']} | "
                        f"{ens['p_value']:.3g} | {ens['chiral']} | {j.chirality['likelihood_ratio_chiral']} | "
                        f"{j.model} | {j.even.params['kappa_r_out2']:.3g} | {j.elastic.params['nu']:.3f} |")
        print(ens_rows[-1], flush=True)
    body = [
        "## Fitting real packings: numpy MD growth responses (issue 9)",
        "",
        f"Command: `python benchmarks/bench_fit_real.py {args.folder}`. " + machine_line()
        + f" Load average at the end: {os.getloadavg()[0]:.1f}.",
        "",
        "Defaults: 50 bins on [0, r_out - d] (d the mean grain diameter), sector bootstrap 200. Oracle: dense "
        f"grid over eigenvalue pairs (step {args.z_step} in omega r_out) + Nelder-Mead on the solver. "
        "drop-one: largest |Delta nu| / stderr(nu) of the elastic fit when one bin is left out (< 1 asked). "
        "naive30: |nu - nu(30 bins on [0, r_out], naive errors)| (< 0.1 asked). old: elastic nu with bins up "
        "to the wall (the previous default). p: chirality (odd vs even) calibrated by 99 null sector-bootstrap "
        "replicates; p(chi2): the uncalibrated chi2(1) reference. Time: without / with calibration and refits.",
        "",
        "| file | odd chi2 | oracle chi2 | branch | kappa r_out^2 | elastic nu | drop-one | naive30 | old | p | "
        "p(chi2) | model | tangential amplitude (handedness) | time |",
        "|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---|---:|",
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
