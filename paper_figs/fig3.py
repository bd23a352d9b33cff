"""Fig. 3 of the reproduction: profiles over pressure (fixed R_curv) and over curvature (fixed P).

(a) ``d_r`` and (b) ``d_theta`` for the pressures of the sweep at R/r_out = 6; (c) ``d_r`` and (d)
``d_theta`` for the curvatures at the low pressure; one packing (seed) each, data with errors and the
odd-model fit.  Plots only (profile entries as in :mod:`.fig2`).
"""

from __future__ import annotations

from collections.abc import Sequence

from .fig1 import save
from .fig2 import draw_profile


def plot(path: str, over_pressure: Sequence[dict], over_curvature: Sequence[dict]) -> str:
    """Write Fig. 3 to ``path`` and return it.

    Examples
    --------
    >>> import os, tempfile
    >>> e = {"label": "toy", "r": [1.0, 2.0], "d_r": [0.1, 0.05], "sigma_r": [0.01, 0.01], "d_theta": [0.0, 0.01],
    ...      "sigma_theta": [0.01, 0.01]}
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig3.png"), [e], [e])) > 1000
    True
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 7), layout="constrained")
    axes = fig.subplots(2, 2)
    for row, (entries, what) in enumerate(((over_pressure, "over pressure"), (over_curvature, "over curvature"))):
        ax_r, ax_t = axes[row]
        for i, entry in enumerate(entries):
            draw_profile(ax_r, ax_t, entry, f"C{i}")
        for ax, name, tag in ((ax_r, "d_r", "ac"[row]), (ax_t, "d_theta", "bd"[row])):
            ax.axhline(0.0, color="0.7", lw=0.8)
            ax.set(xlabel="r", ylabel=name, title=f"({tag}) {name} {what}")
        if ax_r.get_legend_handles_labels()[0]:  # nothing to label when every run of the row failed
            ax_r.legend(fontsize=6)
    return save(fig, path)
