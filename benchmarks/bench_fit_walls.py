"""Benchmark: which scene model describes our MD growth responses? Clamped vs sliding wall, leading vs exact source.

Run: ``python benchmarks/bench_fit_walls.py [FOLDER ...]`` (default ``tests/data/fits``; about a minute per
file).  Writes the ``bench_fit_walls`` section of BENCHMARKS.md.  The inputs are NPZ outputs of
``oddgrowth simulate`` (numpy or LAMMPS engine: the ``engine`` column), whose container is frictionless:
grains slide along it, so the sliding wall is the scene's wall (issue 10 asks whether its fit is better).

Per file, at the fit's defaults (50 bins on ``[0, r_out - d]``, sector bootstrap 200, no null replicates),
the chi2 of the three models (elastic, even, odd) under each scene model
(``oddgrowth fit --wall clamped|sliding --source leading|exact``), the odd model's ``kappa r_out^2``,
``theta`` and ``nu``, and the fit's time.  The paper's model (clamped, leading) is searched globally; the
others by local fits from that search (:func:`oddgrowth.analysis.fit.models.fit_scene`), so the sliding
wall's odd fit is checked against :func:`oddgrowth.analysis.fit.oracle.oracle_scene` (a 31 x 24 x 10 grid in
``kappa r_out^2``, ``theta``, ``nu`` evaluated by the solver, the best 4 polished by Nelder-Mead): the
``oracle`` column (``--no-oracle`` skips it).
"""

from __future__ import annotations

import argparse
import glob
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import machine_line, write_section

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.datasets import profile_data, scene_of
from oddgrowth.analysis.fit.fit_profiles import fit_samples
from oddgrowth.analysis.fit.oracle import oracle_scene
from oddgrowth.analysis.fit.problem import Problem

HERE = Path(__file__).resolve().parent.parent
SCENES = (("clamped", "leading"), ("sliding", "leading"), ("clamped", "exact"), ("sliding", "exact"))


def sample_of(path: str):
    data = read_displacements(path)
    data = data[0] if isinstance(data, (list, tuple)) else data
    R, r_out, center = scene_of(data)
    engine = str(data.meta.get("engine", "numpy")) if getattr(data, "meta", None) else "numpy"
    return profile_data(data, r_out=r_out, center=center, R=R).as_sample(), engine, R / r_out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="*", default=[str(HERE / "tests" / "data" / "fits")])
    ap.add_argument("--no-oracle", dest="oracle", action="store_false", help="skip the brute-force check")
    args = ap.parse_args(argv)
    files = sorted(f for folder in args.folders for f in glob.glob(os.path.join(folder, "*.npz"))
                   if not f.endswith(".checkpoint.npz"))
    rows, lower, total, beaten = [], 0, 0, 0
    for path in files:
        sample, engine, ratio = sample_of(path)
        chi2 = {}
        for wall, source in SCENES:
            t0 = time.perf_counter()
            fit = fit_samples([sample], null_replicates=0, refits=0, wall=wall, source=source)
            dt = time.perf_counter() - t0
            chi2[wall, source] = fit.odd.chi2
            o = fit.odd.params
            check = "-"
            if args.oracle and (wall, source) == ("sliding", "leading"):
                oracle = oracle_scene(Problem([sample], wall=wall), n_kappa=30, n_theta=24, n_nu=10, polish=4)
                check = f"{oracle['chi2']:.3f}"
                beaten += oracle["chi2"] < fit.odd.chi2 * (1 - 1e-6)
            rows.append(f"| {Path(path).name} | {engine} | {ratio:.3g} | {wall} | {source} | {fit.elastic.chi2:.3f} | "
                        f"{fit.even.chi2:.3f} | {fit.odd.chi2:.3f} | {o['kappa_r_out2']:.4g} | {o['theta']:.3f} | "
                        f"{o['nu']:.3f} | {check} | {fit.model} | {dt:.2f} |")
        total += 1
        lower += chi2["sliding", "leading"] < chi2["clamped", "leading"]
    body = [
        "## Which scene model fits our MD? Clamped vs sliding wall, leading vs exact source (issue 10)",
        "",
        f"Command: `python benchmarks/bench_fit_walls.py {' '.join(args.folders)}`. " + machine_line()
        + f" Load average at the end: {os.getloadavg()[0]:.1f}.",
        "",
        "Definitions in the script's docstring (defaults of `oddgrowth fit`, no null replicates). chi2 over "
        "2 x bins values; the models are nested (elastic ⊂ even ⊂ odd). The sliding wall changes only the odd "
        "model (with kappa_o = 0 there is no torque and d_theta = 0 for both walls); the exact source changes all "
        "three by O((r_out/R)^2).",
        "",
        f"Odd-model chi2 lower with the sliding wall than with the clamped one (leading source): {lower} of "
        f"{total} files." + (f" The brute-force oracle found a lower sliding odd chi2 than the fitter in {beaten} "
                             f"of {total}." if args.oracle else ""),
        "",
        "| file | engine | R/r_out | wall | source | elastic chi2 | even chi2 | odd chi2 | odd kappa r_out^2 "
        "| odd theta | odd nu | oracle odd chi2 | model | time (s) |",
        "|---|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|",
        *rows,
    ]
    text = "\n".join(body)
    write_section("bench_fit_walls", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
