"""Fig. 7 of the reproduction: the pressure change on growth against the growth-to-overlap ratio, every run.

A linear theory of the response needs the imposed change of the radii small against the contact overlaps
(ratio << 1); the pressure change ``(P_after - P_before)/P_before`` at unchanged total area says how far the
packing rearranged instead.  Plots only: one point per run (dicts with ``growth_to_overlap``, ``pressure_change``,
``pressure`` and ``growth_exponent``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .fig1 import save

#: Marker per growth exponent.
MARKERS = {0.5: "o", 0.25: "s"}


def plot(path: str, points: Sequence[dict]) -> str:
    """Write Fig. 7 to ``path`` (log ratio on x, the relative pressure change on y, colour by pressure).

    Examples
    --------
    >>> import os, tempfile
    >>> pts = [{"growth_to_overlap": g, "pressure_change": -0.1 * g, "pressure": p, "growth_exponent": 0.5}
    ...        for g, p in ((0.1, 2.0), (6.0, 0.005))]
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig7.png"), pts)) > 1000
    True
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig7.png"), [])) > 1000  # no runs: empty axes
    True
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.subplots()
    usable = [p for p in points if all(isinstance(p.get(k), (int, float)) and math.isfinite(p[k])
                                       for k in ("growth_to_overlap", "pressure_change", "pressure"))
              and p["growth_to_overlap"] > 0]
    pressures = sorted({float(p["pressure"]) for p in usable}, reverse=True)
    for i, pressure in enumerate(pressures):
        for a, marker in MARKERS.items():
            group = [p for p in usable if float(p["pressure"]) == pressure and p.get("growth_exponent") == a]
            if group:
                ax.plot([p["growth_to_overlap"] for p in group], [100 * p["pressure_change"] for p in group], marker,
                        color=f"C{i}", alpha=0.75, ms=5, ls="none", label=f"P = {pressure:g}, a = {a:g}")
    ax.axvline(1.0, color="0.5", lw=0.8, ls=":")
    ax.axhline(0.0, color="0.6", lw=0.8)
    if usable:
        ax.set_xscale("log")
    else:  # a sweep whose runs give no ratio (failed or without contacts): an empty figure, not an error
        ax.text(0.5, 0.5, "no run with a growth-to-overlap ratio", ha="center", transform=ax.transAxes)
    ax.set(xlabel="growth-to-overlap ratio (imposed radius change / mean contact overlap)",
           ylabel="pressure change on growth (%)", title="linear response needs ratio << 1")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    return save(fig, path)
