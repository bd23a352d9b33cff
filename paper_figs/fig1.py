"""Fig. 1 of the reproduction: the growth field and the elastic (and screened) response it drives.

(a) ``phi(r)`` of the flattened sphere for the curvatures of the sweep; (b) ``d_r`` and (c)
``d_theta`` of the model at the paper's two fitted scenes (quasi-elastic ``kappa = 0, nu = -0.1``;
odd-screened ``kappa = 0.026, theta = pi/6, nu = 0.35``) at ``R/r_out = 6``.  Plots only: every
number comes from :func:`oddgrowth.theory.growth.phi_sphere` and
:func:`oddgrowth.numerics.bessel_solution.displacement`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

from .._files import atomic_write

#: The paper's two fitted scenes (main text), as (label, kappa, theta, nu).
PAPER_SCENES = (("quasi-elastic: kappa = 0, nu = -0.1", 0.0, 0.0, -0.1),
                ("odd-screened: kappa = 0.026, theta = pi/6, nu = 0.35", 0.026, math.pi / 6, 0.35))
#: Image resolution: ~60-100 kB per PNG at the figure sizes used here.
DPI = 100


def save(fig, path: str, dpi: int = DPI) -> str:
    """Write ``fig`` (a :class:`matplotlib.figure.Figure`) to ``path`` as PNG, atomically."""
    with atomic_write(os.fspath(path), "wb") as fh:
        fig.savefig(fh, format="png", dpi=dpi)
    return os.fspath(path)


def plot(path: str, *, R_ratios: Sequence[float] = (4.0, 6.0, 10.0), r_out: float = 75.0, n: int = 200) -> str:
    """Write Fig. 1 to ``path`` (PNG) and return the path.

    Examples
    --------
    >>> import os, tempfile
    >>> out = plot(os.path.join(tempfile.mkdtemp(), "fig1.png"), n=20)
    >>> os.path.getsize(out) > 1000
    True
    """
    import numpy as np
    from matplotlib.figure import Figure

    from ..numerics.bessel_solution import displacement
    from ..theory.growth import phi_sphere

    r = np.linspace(0.0, r_out, n)
    fig = Figure(figsize=(11, 3.6), layout="constrained")
    ax_phi, ax_r, ax_t = fig.subplots(1, 3)
    for q in R_ratios:
        ax_phi.plot(r / r_out, phi_sphere(r, q * r_out, r_out), label=f"R/r_out = {q:g}")
    ax_phi.axhline(1.0, color="0.7", lw=0.8)
    ax_phi.set(xlabel="r / r_out", ylabel="phi (area growth factor)", title="(a) growth field")
    ax_phi.legend(fontsize=8)
    R = 6.0 * r_out
    for label, kappa, theta, nu in PAPER_SCENES:
        d_r, d_theta = displacement(r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out)
        ax_r.plot(r / r_out, d_r, label=label)
        ax_t.plot(r / r_out, d_theta, label=label)
    for ax, name, tag in ((ax_r, "d_r", "(b)"), (ax_t, "d_theta", "(c)")):
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set(xlabel="r / r_out", ylabel=name, title=f"{tag} model response, R/r_out = 6, r_out = {r_out:g}")
    ax_r.legend(fontsize=7)
    return save(fig, path)
