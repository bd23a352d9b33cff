"""Plot a fit: binned data with error bars and the three model curves, for d_r and d_theta.

Only plots; the curves come from :func:`oddgrowth.analysis.fit.datasets.model_curves`.  The figure is a
:class:`matplotlib.figure.Figure` (no pyplot state, no backend switch) written through
:func:`oddgrowth._files.atomic_write` in the format the file name's extension names.
"""

from __future__ import annotations

import os

from .._files import atomic_write

#: Extension -> matplotlib format.
FORMATS = {".png": "png", ".pdf": "pdf", ".svg": "svg"}
DPI = 110


def figure_format(path: str) -> str:
    """The matplotlib format for ``path`` from its extension; ``ValueError`` for any other.

    Examples
    --------
    >>> figure_format("fit.PDF")
    'pdf'
    >>> figure_format("fit.jpg")
    Traceback (most recent call last):
    ...
    ValueError: path='fit.jpg': the file type must be one of .png, .pdf, .svg
    """
    suffix = os.path.splitext(os.fspath(path))[1].lower()
    if suffix not in FORMATS:
        raise ValueError(f"path={os.fspath(path)!r}: the file type must be one of {', '.join(FORMATS)}")
    return FORMATS[suffix]


def plot_fit(fit, path: str) -> str:
    """Write a two-panel figure for ``fit`` (a :class:`~oddgrowth.analysis.fit.datasets.DataFit`) atomically."""
    from matplotlib.figure import Figure

    from ..analysis.fit.datasets import model_curves

    fmt = figure_format(path)
    curves = model_curves(fit)
    fig = Figure(figsize=(9, 4.0), layout="constrained")
    axes = fig.subplots(1, 2)
    for sample in fit.samples:
        p = sample.profile
        label = os.path.splitext(os.path.basename(sample.source))[0] if len(fit.samples) > 1 else "data"
        for ax, y, err in ((axes[0], p.d_r, sample.sigma_r), (axes[1], p.d_theta, sample.sigma_theta)):
            ax.errorbar(p.r, y, yerr=err, fmt="o", ms=3, lw=0.8, alpha=0.8, label=label if ax is axes[0] else None)
    j = fit.joint
    o, v, e = j.odd.params, j.even.params, j.elastic.params
    r2 = j.r_out**2
    labels = {"odd": f"odd: kappa_e r_out^2={o['kappa_e'] * r2:.3g}, kappa_o r_out^2={o['kappa_o'] * r2:.3g}, "
                     f"nu={o['nu']:.3g}",
              "even": f"even: kappa_e r_out^2={v['kappa_e'] * r2:.3g}, nu={v['nu']:.3g}",
              "elastic": f"elastic: nu={e['nu']:.3g}"}
    for name in ("elastic", "even", "odd"):
        if getattr(j, name).flags:
            labels[name] += " (flagged: " + ", ".join(getattr(j, name).flags) + ")"
    styles = {"odd": "C3-", "even": "C2-.", "elastic": "k--"}
    for i, ax in enumerate(axes):
        for name in ("odd", "even", "elastic"):
            ax.plot(curves["r"], curves[name][i], styles[name], label=labels[name] if i == 0 else None)
        ax.axhline(0.0, color="0.8", lw=0.8)
        ax.set_xlabel("r (input length unit)")
        ax.set_ylabel(("d_r", "d_theta")[i] + " (input length unit)")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=8)
    c = j.chirality
    p_text = (f"chirality p = {c['p_value']:.2g} (smallest possible {c['min_possible_p']:.2g})" if c.get("calibrated")
              else f"chirality p = {c['p_value']:.2g} (uncalibrated)")
    errors = fit.samples[0].sigma_method.split(" (")[0]
    fig.suptitle(f"preferred model: {j.model}; {p_text}; errors: {errors}; r_out = {j.r_out:.4g}", fontsize=9)
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, dpi=DPI, format=fmt, bbox_inches="tight")  # nothing clipped: the legend below the axes
    return path
