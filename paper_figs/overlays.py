"""Figs. 8-10 of the reproduction: profiles of one packing drawn over each other.

- Fig. 8, relaxers: the same jammed packing grown once and relaxed by ``newton`` and by damped dynamics.
- Fig. 9, exponents: the same packing grown with ``a = 1/2`` and with ``a = 1/4``, the latter times 2 (linear
  response predicts ``d(1/2) = 2 d(1/4)``).
- Fig. 10, the paper's curves: the paper's fitted parameters (``kappa = 0.026, theta = pi/6, nu = 0.35`` at
  ``P = 0.005``; ``kappa = 0, nu = -0.1`` at ``P = 2``) drawn over the data of its scenes.

Plots only.  A panel is a dict with ``title`` and ``curves``: profile entries as in :mod:`.fig2` (``label``,
``r``, ``d_r``, ``sigma_r``, ``d_theta``, ``sigma_theta``), each with an optional ``scale`` (data and errors
multiplied by it) and an optional ``model`` (drawn as a line: ``kappa``, ``theta``, ``nu``, ``R``, ``r_out``,
``label``).
"""

from __future__ import annotations

from collections.abc import Sequence

from .fig1 import save
from .fig2 import model_curve


def _draw(ax_r, ax_t, curve: dict, color: str) -> None:
    scale = float(curve.get("scale", 1.0))
    label = curve["label"] + (f" (x {scale:g})" if scale != 1.0 else "")
    for ax, key in ((ax_r, "r"), (ax_t, "theta")):
        ax.errorbar(curve["r"], [scale * v for v in curve[f"d_{key}"]],
                    yerr=[abs(scale) * v for v in curve[f"sigma_{key}"]], fmt="o", ms=3, lw=0.8, color=color,
                    alpha=0.8, label=label)
    if curve.get("model"):
        line = model_curve({"model": curve["model"]})
        if line is not None:
            ax_r.plot(line[0], line[1], "-", color=color, label=curve["model"].get("label", "model"))
            ax_t.plot(line[0], line[2], "-", color=color)


def plot(path: str, panels: Sequence[dict], *, title: str) -> str:
    """Write one figure (a row of ``d_r``, ``d_theta`` per panel) to ``path`` and return it.

    Examples
    --------
    >>> import os, tempfile
    >>> e = {"label": "newton", "r": [1.0, 2.0], "d_r": [0.1, 0.05], "sigma_r": [0.01, 0.01],
    ...      "d_theta": [0.0, 0.01], "sigma_theta": [0.01, 0.01]}
    >>> m = {"kappa": 0.0, "theta": 0.0, "nu": -0.1, "R": 18.0, "r_out": 3.0, "label": "paper"}
    >>> panels = [{"title": "P = 2", "curves": [e, {**e, "label": "damped", "scale": 2.0, "model": m}]}]
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig8.png"), panels, title="relaxers")) > 1000
    True
    """
    from matplotlib.figure import Figure

    rows = max(1, len(panels))
    fig = Figure(figsize=(10, 3.4 * rows), layout="constrained")
    axes = fig.subplots(rows, 2, squeeze=False)
    for i, panel in enumerate(panels):
        ax_r, ax_t = axes[i]
        for j, curve in enumerate(panel["curves"]):
            _draw(ax_r, ax_t, curve, f"C{j}")
        for ax, name in ((ax_r, "d_r"), (ax_t, "d_theta")):
            ax.axhline(0.0, color="0.7", lw=0.8)
            ax.set(xlabel="r", ylabel=name, title=f"({'abcdefghijkl'[2 * i + (ax is ax_t)]}) {panel['title']}")
        if ax_r.get_legend_handles_labels()[0]:
            ax_r.legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    return save(fig, path)
