"""Fig. 6 of the reproduction: the fitted nu against P under both growth exponents, with the exact map between them.

Radii grown by ``phi^a`` and fitted with the printed PDE (``a = 1/2``) give ``nu_fit = 2a(1 + nu) - 1`` in the
elastic model (``oddgrowth derive``, check "growth exponent: the printed PDE (a = 1/2) with nu_fit ..."): so the
``a = 1/4`` series should lie on ``(nu_{1/2} - 1)/2`` of the ``a = 1/2`` series of the same packings, and the
paper's ``nu = -0.1`` at ``P = 2`` is what ``nu = 0.8`` gives under ``phi^(1/4)``.  Plots only: series entries as in
:mod:`.fig4` (``x`` = the pressure, ``elastic_nu`` an interval), one list per exponent.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .fig1 import save
from .fig4 import draw_series

#: The paper's elastic-scene nu at P = 2 (main text), drawn for reference.
PAPER_NU_HIGH_PRESSURE = -0.1


def mapped(nu: float, a: float) -> float:
    """``nu_fit = 2a(1 + nu) - 1``: what data of growth exponent ``a`` and Poisson ratio ``nu`` give when fitted
    with the printed PDE (exact for the elastic model).

    >>> round(mapped(0.8, 0.25), 12), round(mapped(0.3, 0.5), 12)
    (-0.1, 0.3)
    """
    return 2.0 * a * (1.0 + nu) - 1.0


def unmapped(nu_fit: float, a: float) -> float:
    """The inverse of :func:`mapped`: the Poisson ratio ``nu = (nu_fit + 1)/(2a) - 1`` that data of growth
    exponent ``a`` fitted to ``nu_fit`` by the printed PDE have.

    >>> round(unmapped(mapped(0.8, 0.25), 0.25), 12), round(unmapped(-0.1, 0.25), 12)
    (0.8, 0.8)
    """
    return (nu_fit + 1.0) / (2.0 * a) - 1.0


def plot(path: str, half: Sequence[dict], quarter: Sequence[dict], *, R_ratio: float) -> str:
    """Write Fig. 6 (``half``: the a = 1/2 series, ``quarter``: a = 1/4, entries with ``x`` = P) to ``path``.

    Examples
    --------
    >>> import os, tempfile
    >>> iv = lambda m: {"mean": m, "lo": m - 0.05, "hi": m + 0.05, "n": 3}
    >>> h = [{"x": p, "elastic_nu": iv(0.8)} for p in (2.0, 0.005)]
    >>> q = [{"x": p, "elastic_nu": iv(-0.1)} for p in (2.0, 0.005)]
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig6.png"), h, q, R_ratio=6.0)) > 1000
    True
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig6.png"), [], [], R_ratio=6.0)) > 1000
    True
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2), layout="constrained")
    ax = fig.subplots()
    draw_series(ax, half, "elastic_nu", "C0", "printed PDE, a = 1/2 (radii x phi^(1/2))")
    draw_series(ax, quarter, "elastic_nu", "C3", "authors' script, a = 1/4 (radii x phi^(1/4))")
    xs = [e["x"] for e in half if e.get("elastic_nu") and e["elastic_nu"].get("mean") is not None]
    ys = [mapped(e["elastic_nu"]["mean"], 0.25) for e in half if e.get("elastic_nu")
          and e["elastic_nu"].get("mean") is not None]
    if xs:
        ax.plot(xs, ys, "x--", color="C3", alpha=0.7, label="(nu_{1/2} - 1)/2: the a = 1/2 means mapped")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.axhline(PAPER_NU_HIGH_PRESSURE, color="0.3", lw=0.8, ls=":", label="paper's nu = -0.1 at P = 2")
    if any(e.get("elastic_nu") and isinstance(e["elastic_nu"].get("mean"), (int, float))
           and math.isfinite(e["elastic_nu"]["mean"]) for e in (*half, *quarter)):
        ax.set_xscale("log")
    else:  # no series (every fit failed): an empty figure, not an error
        ax.text(0.5, 0.5, "no fitted nu", ha="center", transform=ax.transAxes)
    ax.set(xlabel="P", ylabel="nu of the elastic fit",
           title=f"fitted nu under both growth exponents (R/r_out = {R_ratio:g}; mean and 95 % interval)")
    ax.title.set_fontsize(9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    return save(fig, path)
