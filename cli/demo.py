"""``oddgrowth demo``: the paper's two representative scenes, summarised and plotted."""

from __future__ import annotations

import os

from .._json import dumps as strict_dumps


def add_parser(subparsers):
    p = subparsers.add_parser("demo", help="solve the paper's two representative scenes and plot them")
    p.add_argument("--out", default="oddgrowth_demo.png",
                   help="figure to write, .png or .pdf (default: ./oddgrowth_demo.png)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    import numpy as np

    from .._files import check_output_target
    from ..paper_figs.representative import FORMATS, SCENES, plot, solve_scenes

    check_output_target(args.out, what="--out", suffixes=tuple(FORMATS))  # before the work
    solutions = solve_scenes()
    rows = []
    for label, sol in solutions.items():
        i_r, i_t = int(np.argmax(np.abs(sol.d_r))), int(np.argmax(np.abs(sol.d_theta)))
        rows.append(dict(
            scene=label, **SCENES[label], regime=sol.regime, condition=float(sol.condition),
            max_abs_d_r=float(abs(sol.d_r[i_r])), r_at_max_d_r=float(sol.r[i_r]),
            max_abs_d_theta=float(abs(sol.d_theta[i_t])), r_at_max_d_theta=float(sol.r[i_t]),
        ))
    path = plot(solutions, args.out)
    # round trip: synthetic particle data of the odd-screened scene (N = 15000, seed 0), fitted back
    from ..analysis.data.synthetic import synthetic_particles
    from ..analysis.fit.datasets import fit_datasets

    truth = SCENES[list(SCENES)[1]]
    data = synthetic_particles(kappa=truth["kappa"], theta=truth["theta"], nu=truth["nu"], R=truth["R"],
                               r_out=truth["r_out"], rng=np.random.default_rng(0))
    fit = fit_datasets([data], bootstrap=200, seed=0).joint
    o = fit.odd
    recovered = {k: {"fit": float(o.params[k]), "stderr": float(o.stderr[k]), "truth": float(truth[k])}
                 for k in ("kappa", "theta", "nu")}
    if args.json:
        print(strict_dumps({"scenes": rows, "plot": os.path.abspath(path),
                          "synthetic_fit": {"model": fit.model, "params": recovered}}))
        return 0
    print("Flattened-sphere growth, R = 450, r_out = 75 (paper App. C, stable solver)")
    print(f"{'scene':60s} {'regime':9s} {'max|d_r|':>10s} {'at r':>6s} {'max|d_theta|':>12s} {'at r':>6s}")
    for row in rows:
        print(f"{row['scene']:60s} {row['regime']:9s} {row['max_abs_d_r']:10.4g} {row['r_at_max_d_r']:6.1f} "
              f"{row['max_abs_d_theta']:12.4g} {row['r_at_max_d_theta']:6.1f}")
    print("synthetic N = 15000 particles of the odd-screened scene, fitted back (oddgrowth fit):")
    for k, v in recovered.items():
        print(f"  {k:6s} = {v['fit']:.5g} +- {v['stderr']:.2g}   (truth {v['truth']:.5g})")
    print(f"  preferred model: {fit.model}")
    print(f"plot: {os.path.abspath(path)}")
    return 0
