"""Fig. 4 of the reproduction: fitted kappa, |theta|, nu and |theta|/nu against R_curv at fixed pressure.

Each point is the ensemble mean over independent packings with its 95 % t-interval as error bar
(see :mod:`oddgrowth.experiments.claims`); small dots are the single packings.  The paper's values
(theta/nu = 1.1 in (d)) are drawn as lines.  Plots only.

A *series entry* is a dict with the abscissa under ``x`` and, for each quantity, an interval dict
``{"mean", "lo", "hi", "n"}`` (as :func:`oddgrowth.experiments.claims.group_intervals` gives it) and
the single values under ``points`` = ``{quantity: [values]}``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .fig1 import save


def draw_series(ax, entries: Sequence[dict], quantity: str, color: str = "C0", label: str | None = None) -> None:
    """Ensemble means with 95 % error bars and the single packings of one quantity."""
    xs, means, lows, highs = [], [], [], []
    for e in entries:
        iv = e.get(quantity)
        if not iv or iv.get("n", 0) == 0 or iv.get("mean") is None or not math.isfinite(iv["mean"]):
            continue
        xs.append(e["x"])
        means.append(iv["mean"])
        lo = iv["lo"] if math.isfinite(iv["lo"]) else iv["mean"]
        hi = iv["hi"] if math.isfinite(iv["hi"]) else iv["mean"]
        lows.append(iv["mean"] - lo)
        highs.append(hi - iv["mean"])
        points = [p for p in e.get("points", {}).get(quantity, []) if p is not None]
        ax.plot([e["x"]] * len(points), points, ".", color=color, alpha=0.4, ms=4)
    if xs:
        ax.errorbar(xs, means, yerr=[lows, highs], fmt="o-", color=color, capsize=3, label=label)


def plot(path: str, entries: Sequence[dict], *, pressure: float) -> str:
    """Write Fig. 4 (series entries over R_curv, ``x`` = R_curv in grain units) to ``path``.

    Examples
    --------
    >>> import os, tempfile
    >>> iv = {"mean": 0.3, "lo": 0.2, "hi": 0.4, "n": 3}
    >>> e = [{"x": 100.0, "kappa": iv, "abs_theta": iv, "nu": iv, "theta_over_nu": iv, "points": {"nu": [0.3]}}]
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig4.png"), e, pressure=0.005)) > 1000
    True
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 3.3), layout="constrained")
    axes = fig.subplots(1, 4)
    panels = (("kappa", "kappa (grain units^-2)", 0.026), ("abs_theta", "|theta|", math.pi / 6),
              ("nu", "nu", 0.35), ("theta_over_nu", "|theta| / nu", 1.1))
    for ax, (quantity, name, paper) in zip(axes, panels):
        draw_series(ax, entries, quantity)
        ax.axhline(paper, color="C3", lw=0.8, ls=":", label=f"paper (R_curv = 450): {paper:.3g}")
        ax.set(xlabel="R_curv", ylabel=name)
        ax.legend(fontsize=7)
    fig.suptitle(f"fitted parameters vs R_curv at P = {pressure:g} (mean and 95 % interval over packings)", fontsize=10)
    return save(fig, path)
