"""``oddgrowth fit``: fit (kappa, theta, nu) and the elastic model to displacement data."""

from __future__ import annotations

import json

from ._data import add_input_arguments, flags_for_fields, parse_scene_options, read_inputs

#: File types ``--plot`` writes (matplotlib formats, chosen by the extension).
PLOT_SUFFIXES = (".png", ".pdf", ".svg")


def add_parser(subparsers):
    p = subparsers.add_parser("fit", help="fit the odd-screening and elastic models to displacement data",
                              description="Joint weighted least squares of the angle-averaged d_r, d_theta.")
    add_input_arguments(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plot", default=None, metavar="FILE",
                   help="write data and both model curves (.png, .pdf or .svg, by the extension)")
    p.set_defaults(run=run)
    return p


def _fmt(value, err):
    return f"{value:.6g} +- {err:.2g}"


def run(args) -> int:
    from .._files import check_output_target
    from ..analysis.pipeline import fit_datasets

    R, r_out, center, bins, bootstrap = parse_scene_options(args)
    if args.plot:
        check_output_target(args.plot, what="--plot", suffixes=PLOT_SUFFIXES)
    datasets = read_inputs(args)
    with flags_for_fields():
        fit = fit_datasets(datasets, R=R, r_out=r_out, center=center, bins=bins, bootstrap=bootstrap,
                           seed=args.seed)
    doc = fit.to_dict()
    if args.plot:
        from ..paper_figs.fit_plot import plot_fit

        doc["plot"] = plot_fit(fit, args.plot)
    if args.json:
        print(json.dumps(doc, allow_nan=True))
        return 0
    o, e = fit.joint.odd, fit.joint.elastic
    print(f"# {doc['n_samples']} sample(s), {doc['n_particles']} particles, {doc['n_bins']} bins, "
          f"R={fit.joint.R:g}, r_out={fit.joint.r_out:g}; errors: {doc['sigma_method']}")
    print(f"{'model':8s} {'kappa':>22s} {'theta':>22s} {'nu':>22s} {'chi2/dof':>9s} {'AIC':>9s} {'BIC':>9s} "
          "converged")
    print(f"{'odd':8s} {_fmt(o.params['kappa'], o.stderr['kappa']):>22s} "
          f"{_fmt(o.params['theta'], o.stderr['theta']):>22s} "
          f"{_fmt(o.params['nu'], o.stderr['nu']):>22s} {o.chi2_dof:9.3f} {o.aic:9.2f} {o.bic:9.2f} {o.converged}")
    print(f"{'elastic':8s} {'0':>22s} {'-':>22s} {_fmt(e.params['nu'], e.stderr['nu']):>22s} {e.chi2_dof:9.3f} "
          f"{e.aic:9.2f} {e.bic:9.2f} {e.converged}")
    print(f"preferred model (lower BIC): {fit.joint.model}; odd-model starts agreeing: {o.n_agree}/{o.n_starts}")
    if fit.ensemble:
        ens = fit.ensemble
        print(f"ensemble: tangential sign +{ens['n_positive']} / -{ens['n_negative']} / 0:{ens['n_unsigned']}, "
              f"sign-test p = {ens['sign_test_p']:.3g}, supports nonzero theta: {ens['supports_nonzero_theta']}")
    for w in fit.warnings:
        print(f"warning: {w}")
    if args.plot:
        print(f"plot: {doc['plot']}")
    return 0
