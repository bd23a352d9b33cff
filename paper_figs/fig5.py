"""Fig. 5 of the reproduction: kappa and |theta| against ln(1/P), and nu against P, at fixed R_curv.

Ensemble means with 95 % t-intervals over independent packings and the single packings (series
entries as in :mod:`.fig4`, ``x`` = the pressure P).  Plots only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .fig1 import save
from .fig4 import draw_series


def plot(path: str, entries: Sequence[dict], *, R_ratio: float) -> str:
    """Write Fig. 5 to ``path`` and return it.

    Examples
    --------
    >>> import os, tempfile
    >>> iv = {"mean": 0.3, "lo": 0.2, "hi": 0.4, "n": 3}
    >>> e = [{"x": p, "kappa": iv, "abs_theta": iv, "nu": iv} for p in (2.0, 0.005)]
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig5.png"), e, R_ratio=6.0)) > 1000
    True
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 3.6), layout="constrained")
    ax_k, ax_nu = fig.subplots(1, 2)
    log_entries = [{**e, "x": math.log(1.0 / e["x"]),
                    "points": e.get("points", {})} for e in entries]
    draw_series(ax_k, log_entries, "kappa", "C0", "kappa")
    ax_k.set(xlabel="Phi = ln(1/P)", ylabel="kappa (grain units^-2)", title="(a) screening and odd phase")
    ax_k.tick_params(axis="y", colors="C0")
    ax_theta = ax_k.twinx()
    draw_series(ax_theta, log_entries, "abs_theta", "C1", "|theta|")
    ax_theta.set_ylabel("|theta|", color="C1")
    ax_theta.tick_params(axis="y", colors="C1")
    handles = ax_k.get_legend_handles_labels()[0] + ax_theta.get_legend_handles_labels()[0]
    if handles:  # nothing to label when every run failed
        ax_k.legend(handles, [h.get_label() for h in handles], fontsize=7, loc="upper left")
    draw_series(ax_nu, entries, "nu", "C2", "nu (odd fit)")
    draw_series(ax_nu, entries, "elastic_nu", "C7", "nu (elastic fit)")
    ax_nu.axhline(0.0, color="0.6", lw=0.8)
    ax_nu.set_xscale("log")
    ax_nu.set(xlabel="P", ylabel="nu", title="(b) Poisson ratio")
    if ax_nu.get_legend_handles_labels()[0]:
        ax_nu.legend(fontsize=7)
    fig.suptitle(f"fitted parameters vs pressure at R_curv / r_out = {R_ratio:g} (mean and 95 % interval)",
                 fontsize=10)
    return save(fig, path)
