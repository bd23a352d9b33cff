"""Fig. 2 of the reproduction: representative ``d_r``, ``d_theta`` of single packings with their fits.

One row per packing (the paper: P = 2 and P = 0.005 at R_curv/r_out = 6): the binned data with
their (sector-bootstrap) errors and the fitted odd-screening and elastic model curves.  Plots only:
the curves come from :func:`oddgrowth.numerics.bessel_solution.displacement` at the fitted values.

A *profile entry* (also used by Fig. 3) is a dict with ``label``, ``r``, ``d_r``, ``sigma_r``,
``d_theta``, ``sigma_theta`` (lists, one value per bin) and optionally ``model`` =
``{"kappa", "theta", "nu", "R", "r_out"}`` (the odd fit) and ``elastic_nu``.
"""

from __future__ import annotations

from collections.abc import Sequence

from .fig1 import save


def model_curve(entry: dict, n: int = 200, *, elastic: bool = False):
    """``(r, d_r, d_theta)`` of the entry's fitted model (``elastic``: kappa = 0 and ``elastic_nu``), or None.

    None when the entry has no fit or the fitted parameters sit on a resonance of the solution.
    """
    import numpy as np

    from ..numerics.bessel_solution import displacement

    m = entry.get("model")
    if not m or any(m.get(k) is None for k in ("kappa", "theta", "nu", "R", "r_out")):
        return None
    kappa, theta, nu = m["kappa"], m["theta"], m["nu"]
    if elastic:
        if entry.get("elastic_nu") is None:
            return None
        kappa, theta, nu = 0.0, 0.0, entry["elastic_nu"]
    r = np.linspace(0.0, m["r_out"], n)
    try:
        d_r, d_theta = displacement(r, kappa=kappa, theta=theta, nu=nu, R=m["R"], r_out=m["r_out"])
    except (ValueError, ArithmeticError):  # a resonance (ResonanceError is an ArithmeticError) or a bad value
        return None
    return r, d_r, d_theta


def draw_profile(ax_r, ax_t, entry: dict, color: str, *, elastic: bool = False, label: str | None = None) -> None:
    """Data with error bars and the fitted curve(s) of one profile entry on two axes."""
    label = entry["label"] if label is None else label
    for ax, key in ((ax_r, "r"), (ax_t, "theta")):
        ax.errorbar(entry["r"], entry[f"d_{key}"], yerr=entry[f"sigma_{key}"], fmt="o", ms=3, lw=0.8,
                    color=color, alpha=0.8, label=f"{label}: data")
    curve = model_curve(entry)
    if curve is not None:
        m = entry["model"]
        fit = f"odd fit: kappa={m['kappa']:.3g}, theta={m['theta']:.2f}, nu={m['nu']:.2f}"
        ax_r.plot(curve[0], curve[1], "-", color=color, label=fit)
        ax_t.plot(curve[0], curve[2], "-", color=color)
    if elastic:
        curve = model_curve(entry, elastic=True)
        if curve is not None:
            ax_r.plot(curve[0], curve[1], "--", color=color, alpha=0.7,
                      label=f"elastic fit: nu={entry['elastic_nu']:.2f}")
            ax_t.plot(curve[0], curve[2], "--", color=color, alpha=0.7)


def plot(path: str, entries: Sequence[dict]) -> str:
    """Write Fig. 2 (one row per profile entry: d_r and d_theta) to ``path`` and return it.

    Examples
    --------
    >>> import os, tempfile
    >>> e = {"label": "toy", "r": [1.0, 2.0], "d_r": [0.1, 0.05], "sigma_r": [0.01, 0.01], "d_theta": [0.0, 0.01],
    ...      "sigma_theta": [0.01, 0.01], "model": {"kappa": 0.0, "theta": 0.0, "nu": 0.2, "R": 18.0, "r_out": 3.0},
    ...      "elastic_nu": 0.2}
    >>> os.path.getsize(plot(os.path.join(tempfile.mkdtemp(), "fig2.png"), [e])) > 1000
    True
    """
    from matplotlib.figure import Figure

    rows = max(1, len(entries))
    fig = Figure(figsize=(10, 3.4 * rows), layout="constrained")
    axes = fig.subplots(rows, 2, squeeze=False)
    for i, entry in enumerate(entries):
        ax_r, ax_t = axes[i]
        draw_profile(ax_r, ax_t, entry, f"C{i}", elastic=True)
        for ax, name in ((ax_r, "d_r"), (ax_t, "d_theta")):
            ax.axhline(0.0, color="0.7", lw=0.8)
            ax.set(xlabel="r", ylabel=name, title=f"({'abcdefgh'[2 * i + (ax is ax_t)]}) {entry['label']}")
        ax_r.legend(fontsize=7)
    return save(fig, path)
