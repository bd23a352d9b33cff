"""The referee's figures of REPRODUCTION.md (Figs. 6-10) from a sweep's table and from run files.

``oddgrowth reproduce`` draws Figs. 6, 7, 9 and 10 of its own folder (``fig6.png`` ...); this script draws them
from any run files and sweep tables, and Fig. 8, which compares two relaxers (two reproductions or sweeps).

    python benchmarks/referee_figures.py --sweep docs/reproduce_full/sweep.csv \\
        --runs DIR/*.npz --relaxers NEWTON.npz DAMPED.npz [...] --exponents HALF.npz QUARTER.npz [...] \\
        --paper P2.npz P0.005.npz --out docs/figures

- Fig. 6 (``referee_fig6_nu_by_exponent.png``): the elastic-model nu against P for a = 1/2 and a = 1/4 from the
  sweep's rows (mean and 95 % interval over its seeds), with the map ``nu_fit = (nu - 1)/2`` of the a = 1/2 means.
- Fig. 7 (``referee_fig7_linearity.png``): the pressure change on growth against the measured growth-to-overlap
  ratio of every run file given (``--runs``, and every other run file named).
- Fig. 8 (``referee_fig8_relaxers.png``): pairs of runs of one packing, newton then damped (``--relaxers``).
- Fig. 9 (``referee_fig9_exponents.png``): pairs of runs of one packing, a = 1/2 then a = 1/4, the latter x 2.
- Fig. 10 (``referee_fig10_paper_curves.png``): the paper's fitted curves over the data of its two scenes
  (``--paper``: a run at P = 2 and one at P = 0.005, R/r_out = 6).

Profiles by :func:`oddgrowth.analysis.fit.datasets.profile_data` (the fit's bins, 200 sector-bootstrap
replicates); pressures from the run files.  Prints one line per figure written.
"""

from __future__ import annotations

import argparse
import math
import os

import numpy as np

from oddgrowth.analysis.data.linearity import measured_growth_to_overlap
from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.datasets import profile_data, scene_of
from oddgrowth.experiments.claims import QUANTITIES, group_intervals
from oddgrowth.paper_figs import convention, linearity, overlays
from oddgrowth.paper_figs.fig1 import PAPER_SCENES

#: Bootstrap replicates of the drawn profiles' errors (the fit's default).
BOOTSTRAP = 200


def _scalar(path: str, key: str):
    with np.load(path, allow_pickle=False) as a:
        return np.asarray(a[key]).item() if key in a.files else None


def entry(path: str, label: str) -> dict:
    """A profile entry (paper_figs.fig2) of one run file, with the run's scene for model curves."""
    data = read_displacements(path)
    R, r_out, center = scene_of(data)
    p = profile_data(data, r_out=r_out, center=center, bootstrap=BOOTSTRAP, R=R)
    prof = p.profile
    return {"label": label, "r": prof.r.tolist(), "d_r": prof.d_r.tolist(), "sigma_r": p.sigma_r.tolist(),
            "d_theta": prof.d_theta.tolist(), "sigma_theta": p.sigma_theta.tolist(), "R": R, "r_out": r_out,
            "growth_to_overlap": p.growth_to_overlap}


def _pressure(path: str) -> float:
    """The run's target pressure; a run grown from a given packing (``--initial``) has none: its packing's."""
    target = _scalar(path, "pressure_target")
    return float(target) if target is not None and math.isfinite(float(target)) else float(
        f"{_scalar(path, 'pressure_before'):.2g}")


def _describe(path: str) -> str:
    a, relax, drag = (_scalar(path, k) for k in ("growth_exponent", "relax_method", "drag"))
    P = _pressure(path)
    relax = f"{relax}" + (f" drag {drag:g}" if relax == "damped" else "")
    return f"P = {P:g}, a = {a:g}, {relax}"


def linearity_point(path: str) -> dict | None:
    with np.load(path, allow_pickle=False) as a:
        if "radii_after" not in a.files:
            return None
        g = measured_growth_to_overlap(a["positions_before"], a["radii_before"], a["radii_after"],
                                       float(a["r_out"]), a["center"])
        pb, pa = float(a["pressure_before"]), float(a["pressure_after"])
        return {"growth_to_overlap": g["ratio_max"], "pressure_change": (pa - pb) / pb,
                "pressure": _pressure(path), "growth_exponent": float(a["growth_exponent"])}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", help="sweep.csv for Fig. 6")
    parser.add_argument("--runs", nargs="*", default=[], help="run files for Fig. 7")
    parser.add_argument("--relaxers", nargs="*", default=[], help="pairs: newton run, damped run (Fig. 8)")
    parser.add_argument("--exponents", nargs="*", default=[], help="pairs: a = 1/2 run, a = 1/4 run (Fig. 9)")
    parser.add_argument("--paper", nargs="*", default=[], help="the runs of the paper's scenes (Fig. 10)")
    parser.add_argument("--out", default="docs/figures")
    args = parser.parse_args()
    for name in ("relaxers", "exponents"):
        if len(getattr(args, name)) % 2:
            parser.error(f"--{name} takes pairs of run files")
    if args.sweep:
        from judge_claims import read_rows

        rows = read_rows(args.sweep)
        half = [{**g, "x": g["pressure"]} for g in group_intervals(rows, "pressure", QUANTITIES,
                                                                   growth_exponent=0.5, R_ratio=6.0)]
        quarter = [{**g, "x": g["pressure"]} for g in group_intervals(rows, "pressure", QUANTITIES,
                                                                      growth_exponent=0.25, R_ratio=6.0)]
        print(convention.plot(os.path.join(args.out, "referee_fig6_nu_by_exponent.png"), half, quarter,
                              R_ratio=6.0))
    named = sorted(set(args.runs + args.relaxers + args.exponents + args.paper))
    points = [p for p in (linearity_point(f) for f in named) if p is not None]
    if points:
        print(linearity.plot(os.path.join(args.out, "referee_fig7_linearity.png"), points))
        for f, p in zip(named, points):
            print(f"  {os.path.basename(f)}: growth/overlap {p['growth_to_overlap']:.3g}, dP/P "
                  f"{100 * p['pressure_change']:+.1f} %")
    if args.relaxers:
        panels = []
        for newton, damped in zip(args.relaxers[::2], args.relaxers[1::2]):
            panels.append({"title": f"one packing, P = {_pressure(newton):g}",
                           "curves": [entry(newton, _describe(newton)), entry(damped, _describe(damped))]})
        print(overlays.plot(os.path.join(args.out, "referee_fig8_relaxers.png"), panels,
                            title="the same grown packing relaxed by newton and by the paper's damped dynamics"))
    if args.exponents:
        panels = []
        for half_run, quarter_run in zip(args.exponents[::2], args.exponents[1::2]):
            panels.append({"title": f"one packing, P = {_pressure(half_run):g}",
                           "curves": [entry(half_run, _describe(half_run)),
                                      {**entry(quarter_run, _describe(quarter_run)), "scale": 2.0}]})
        print(overlays.plot(os.path.join(args.out, "referee_fig9_exponents.png"), panels,
                            title="d(a = 1/2) against 2 d(a = 1/4) on the same packing (linear response: equal)"))
    if args.paper:
        panels = []
        scenes = {2.0: PAPER_SCENES[0], 0.005: PAPER_SCENES[1]}
        for run in args.paper:
            P = _pressure(run)
            label, kappa, theta, nu = min(scenes.items(), key=lambda kv: abs(math.log(kv[0] / P)))[1]
            e = entry(run, _describe(run))
            e["model"] = {"kappa": kappa, "theta": theta, "nu": nu, "R": e["R"], "r_out": e["r_out"],
                          "label": f"paper: {label}"}
            panels.append({"title": f"P = {P:g}, a = {_scalar(run, 'growth_exponent'):g}", "curves": [e]})
        print(overlays.plot(os.path.join(args.out, "referee_fig10_paper_curves.png"), panels,
                            title="the paper's fitted curves over the data of its scenes"))


if __name__ == "__main__":
    main()
