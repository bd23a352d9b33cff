"""``oddgrowth fit``: the elastic, even and odd models fitted to displacement data, with handedness."""

from __future__ import annotations

import os

from .._files import same_file
from .._json import dumps as strict_dumps
from ..analysis.defaults import MAX_REPLICATES
from . import parse_int
from ._data import (
    add_input_arguments,
    check_output,
    flags_for_fields,
    parse_scene_options,
    read_inputs,
)

#: File types ``--plot`` writes (matplotlib formats, chosen by the extension).
PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def add_parser(subparsers):
    p = subparsers.add_parser("fit", help="fit the elastic, even and odd screening models to displacement data",
                              description="Joint weighted least squares of the angle-averaged d_r, d_theta: "
                                          "elastic (nu), even (kappa_e, nu), odd (kappa_e, kappa_o, nu); "
                                          "chirality only against even, with a calibrated test.")
    add_input_arguments(p)
    from ..analysis.defaults import N_NULL, N_REFITS, RATTLER_CHOICES

    p.add_argument("--null-replicates", dest="null_replicates", type=str, default=N_NULL,
                   help=f"null replicates calibrating the chirality test; 0 = uncalibrated chi2(1), which claims no "
                        f"chirality (default {N_NULL}; the smallest possible p is 1/(1 + this))")
    p.add_argument("--workers", type=str, default="1",
                   help="processes refitting the chirality test's null replicates (1 ... the cores; default 1; "
                        "the result does not depend on it)")
    p.add_argument("--refits", type=str, default=N_REFITS,
                   help=f"bootstrap refits for the errors of an optimum next to a resonance (default {N_REFITS})")
    p.add_argument("--wall", choices=("clamped", "sliding"), default="clamped",
                   help="container wall of the model: clamped d(r_out) = 0 (the paper) or sliding (frictionless: "
                        "d_r = 0, no shear traction)")
    p.add_argument("--source", choices=("leading", "exact"), default="leading",
                   help="growth source of the model: leading (-lam r/R^2, paper App. C) or exact (lam phi'(r) of "
                        "the flattened sphere)")
    p.add_argument("--rattlers", choices=RATTLER_CHOICES, default=RATTLER_CHOICES[0],
                   help="keep or drop the rattlers (disks with fewer than 3 load-bearing contacts before growth: "
                        "damped dynamics lets them coast, energy minimisation leaves them; needs the grains' radii; "
                        "default keep)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--csv", default=None, metavar="FILE",
                   help="write the fitted parameters as a flat table, one row per sample and model (cli/_fit_csv.py)")
    p.add_argument("--plot", default=None, metavar="FILE",
                   help="write data and the three model curves (.png, .pdf or .svg, by the extension)")
    p.set_defaults(run=run, on_interrupt=interrupt_advice)
    return p


def interrupt_advice(args) -> str:
    """The rest of the line of an interrupted fit: what it wrote (``args.written``: its ``--plot``/``--csv`` files
    so far, each written whole or not at all), and that a fit keeps no partial state to resume from.

    >>> import argparse
    >>> interrupt_advice(argparse.Namespace())
    ': nothing was written (a fit keeps no partial results, so there is nothing to resume); rerun the same command'
    """
    written = getattr(args, "written", [])
    if not written:
        return (": nothing was written (a fit keeps no partial results, so there is nothing to resume); "
                "rerun the same command")
    return (f": only {', '.join(written)} written (a fit keeps no partial results, so there is nothing to resume); "
            "rerun the same command to write all its outputs")


def _fmt(value, err):
    return f"{value:.6g} +- {err:.2g}"


#: The table's legend: the symbols, defined once (paper Eq. 5).
LEGEND = ("kappa_e = kappa cos theta (even screening, signed), kappa_o = kappa sin theta (odd screening); kappa >= 0 "
          "and theta in rad; even: theta = 0 (kappa_e > 0) or pi (kappa_e < 0); elastic: kappa = 0")


def _row(name, m) -> str:
    p, e = m.params, m.stderr
    r2 = p["kappa_r_out2"] / p["kappa"] if p.get("kappa") else None  # r_out^2 of the first sample
    ke = _fmt(p["kappa_e"] * r2, e["kappa_e"] * r2) if r2 else ("0" if "kappa_e" in p or name == "elastic" else "-")
    ko = _fmt(p["kappa_o"] * r2, e["kappa_o"] * r2) if (r2 and name == "odd") else ("0" if name != "odd" else "-")
    if name == "odd":
        theta = _fmt(p["theta"], e["theta"])
    elif name == "even":
        theta = "pi" if p.get("kappa_e", 0.0) < 0 else "0"
    else:
        theta = "-"
    length = "-"
    if "screening_length_grains" in p:
        length = f"{p['screening_length_grains']:.3g} d"
    elif "screening_length" in p:
        length = f"{p['screening_length']:.3g}"
    flags = ", ".join(m.flags) if m.flags else "-"
    nu = _fmt(p["nu"], e["nu"]) if "nu" in p else "-"  # the inclusion's elastic model has no nu
    return (f"{name:8s} {ke:>22s} {ko:>22s} {theta:>22s} {nu:>22s} {length:>10s} "
            f"{m.chi2_dof:9.3f} {m.aic:9.2f} {m.bic:9.2f} {m.converged!s:>9s}  {flags}")


def check_options(args):
    """Check every option of ``args`` (not the inputs) as :func:`run` does, before any work; return the scene.

    ``oddgrowth sweep --fit-args`` checks its fits' options with it before the sweep starts.
    """
    scene = parse_scene_options(args)
    from ..analysis.fit.datasets import check_fittable_override

    check_fittable_override(scene.growth)  # "fitting the inclusion field: not available yet", before any file is read
    args.null_replicates = parse_int("null-replicates", str(args.null_replicates), minimum=0, maximum=MAX_REPLICATES)
    args.refits = parse_int("refits", str(args.refits), minimum=0, maximum=MAX_REPLICATES)
    args.workers = parse_int("workers", str(args.workers), minimum=1, maximum=os.cpu_count() or 1)
    if args.plot is not None:  # an empty --plot is refused, not taken for "no plot"
        check_output(args, args.plot, "--plot", PLOT_SUFFIXES)
    if getattr(args, "csv", None) is not None:  # (sweep's --fit-args parse without it: getattr)
        check_output(args, args.csv, "--csv")
        if args.plot is not None and same_file(args.csv, args.plot):
            raise ValueError(f"--csv={args.csv!r} is the --plot file too; give two file names")
    return scene


def run(args) -> int:
    from ..analysis.fit.datasets import MIN_BIN_COUNT, fit_datasets

    scene = check_options(args)
    datasets = read_inputs(args)
    with flags_for_fields():
        fit = fit_datasets(datasets, R=scene.R, r_out=scene.r_out, center=scene.center, bins=scene.bins,
                           bootstrap=scene.bootstrap, seed=args.seed, r_min=scene.r_min, r_max=scene.r_max,
                           refits=args.refits, null_replicates=args.null_replicates, wall=args.wall,
                           source=args.source, workers=args.workers, growth=scene.growth, rattlers=args.rattlers)
    doc = fit.to_dict()
    if args.plot is not None:
        from ..paper_figs.fit_plot import plot_fit

        doc["plot"] = plot_fit(fit, args.plot)
        args.written = [args.plot]
    if args.csv is not None:
        from ._fit_csv import write_fit_csv

        doc["csv"] = {"path": args.csv, "rows": write_fit_csv(args.csv, doc)}
    if args.json:
        print(strict_dumps(doc))
        return 0
    j = fit.joint
    first = fit.samples[0]
    in_range = sum(x.profile.n_in_range for x in fit.samples)
    merged = sum(x.profile.n_merged_bins for x in fit.samples)
    print(f"# {doc['n_samples']} sample(s), {doc['n_particles']} grains inside r_out, {in_range} of them in the fitted "
          f"range [{first.r_min:g}, {first.r_max:g}] (beyond r_max: the layer at the wall); {doc['n_bins']} bins"
          + (f" ({merged} sparse bins merged into their neighbours, >= {MIN_BIN_COUNT} grains each)" if merged else "")
          + f"; grains dropped: {in_range - doc['n_used']} ({doc['dropped_fraction']:.0%})")
    print(f"# R={j.R:g}, r_out={j.r_out:g}; errors: {doc['sigma_method']}")
    print(f"# scene model: {j.scene['wall']} wall, {j.scene['source']} growth source; search: {j.scene['search']}")
    length_unit = ("d = grain diameters, from the file's grain radii" if first.grain_diameter is not None
                   else "in the input's length unit: the file gives no grain radii (a radius or diameter column)")
    print(f"# {LEGEND}")
    print(f"# {j.units}; kappa_e, kappa_o as kappa_e r_out^2, kappa_o r_out^2 (dimensionless, r_out of the first "
          f"sample); screening length 1/sqrt(kappa) ({length_unit}); lengths, d_r, d_theta and amplitudes in "
          "the input's length unit")
    print(f"{'model':8s} {'kappa_e r_out^2':>22s} {'kappa_o r_out^2':>22s} {'theta [rad]':>22s} {'nu':>22s} "
          f"{'length':>10s} {'chi2/dof':>9s} {'AIC':>9s} {'BIC':>9s} converged  flags")
    for name in ("elastic", "even", "odd"):
        print(_row(name, getattr(j, name)))
    if "delta" in j.odd.params:  # the inclusion: the fitted (effective) displacement at r_in against the imposed one
        models = [(name, getattr(j, name)) for name in ("elastic", "even", "odd")]
        print(f"delta (effective displacement at r_in, imposed {j.odd.params['delta_imposed']:.6g}): "
              + "; ".join(f"{name} {_fmt(m.params['delta'], m.stderr['delta'])} (ratio {m.params['delta_ratio']:.4g})"
                          for name, m in models))
    c = j.chirality
    smallest = (f"smallest possible p with {c['n_null']} null replicates: {c['min_possible_p']:.2g}"
                if c.get("calibrated") else "uncalibrated: claims nothing")
    print(f"chirality (odd vs even): p = {c['p_value']:.3g} ({smallest}; {c['test']}); chiral: {c['chiral']}")
    print(f"preferred model: {j.model}; odd search: {j.odd.n_agree} of {j.odd.n_starts} starts reached the best "
          + ("optimum; best odd local optima: " if "delta" in j.odd.params else
             "optimum; best odd solutions by resonance order (zeros of J1 below each eigenvalue): ")
          + ", ".join(f"{b['branch']} (chi2 {b['chi2']:.4g})" for b in j.odd.branches[:3]))
    for s in fit.samples:
        t = s.tangential
        m = s.tangential_magnitude
        print(f"sample {s.source}: tangential amplitude {_fmt(t['amplitude'], t['stderr'])} (input length unit), "
              f"handedness {t['handedness']:+d} (|A|/s > {t['cut']:.3g}, false-positive rate "
              f"{t['false_positive_rate']:.0%}); tangential magnitude T = {m['statistic']:.3g} (dof {m['dof']}, "
              f"null mean {m['null_mean']:.3g}), p = {m['p_value']:.3g} (smallest possible {m['min_possible_p']:.2g}; "
              f"sector sign-flip null, liberal on real packings)")
        g = s.growth_to_overlap
        if g is not None:
            print(f"sample {s.source}: growth / contact overlap: max {g['ratio_max']:.3g}, rms {g['ratio_rms']:.3g} "
                  f"(radius change over the mean overlap {g['mean_overlap']:.3g} of {g['n_contacts']} contacts; "
                  + ("below the linear-regime bound; whether the response is linear, oddgrowth regime-map measures)"
                     if g["linear"] else "beyond the linear regime: contacts open and close)"))
    if fit.ensemble:
        ens = fit.ensemble
        print(f"ensemble: handedness {ens['n_plus']} positive, {ens['n_minus']} negative, {ens['n_zero']} "
              f"undetermined; mean amplitude {_fmt(ens['mean_amplitude'], ens['stderr'])}, "
              f"p = {ens['p_value']:.3g} (smallest possible with {ens['n_samples']} samples: "
              f"{ens['min_possible_p']:.2g}; {ens['test']}); chiral: {ens['chiral']} (a preferred handedness, which "
              "mirror symmetry forbids)")
        from ..analysis.fit.tangential import REAL_PACKING_NULL  # here: `--help` loads no numpy

        m = ens["tangential_magnitude"]
        print(f"ensemble: tangential magnitude X = {m['statistic']:.3g} (dof {m['dof']}), p = {m['p_value']:.3g}; "
              f"{m['n_significant']} of {m['n_samples']} packings significant alone; {m['method']}; beyond the "
              f"sector null: {m['significant']} (that null is liberal on real packings, {REAL_PACKING_NULL}: a "
              "response beyond disorder needs packings of the scene grown uniformly, --growth uniform, to "
              "compare with)")
    for w in fit.warnings:
        print(f"warning: {w}")
    if args.plot is not None:
        print(f"plot: {doc['plot']}")
    if args.csv is not None:
        print(f"table: {args.csv} ({doc['csv']['rows']} rows, one per sample and model)")
    return 0
