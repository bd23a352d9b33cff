"""Paper Fig. 2 (theory curves): the two representative scenes, quasi-elastic and odd-screened.

Run ``python -m oddgrowth.paper_figs.representative out.png`` or ``oddgrowth demo``.
This module only plots: every number comes from :func:`oddgrowth.numerics.bessel_solution.solve`.
"""

from __future__ import annotations

from ._save import save_png_atomically

import math
import sys

#: The paper's two fitted scenes (main text): R_curv = 450, r_out = 75.
SCENES = {
    "quasi-elastic (P = 2): kappa=0, nu=-0.1": dict(kappa=0.0, theta=0.0, nu=-0.1, R=450.0, r_out=75.0),
    "odd-screened (P = 0.005): kappa=0.026, theta=pi/6, nu=0.35": dict(
        kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0
    ),
}


def solve_scenes(n: int = 301):
    """``{label: Solution}`` for :data:`SCENES` on ``n`` radii."""
    from ..theory.scene import Scene

    out = {}
    for label, params in SCENES.items():
        scene = Scene.from_params(**params)
        out[label] = scene.solve(scene.grid(n))
    return out


def plot(solutions, path: str) -> str:
    """Write a two-panel PNG (``d_r``, ``d_theta`` against ``r``) atomically; return the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9, 4.0), constrained_layout=True)
    for label, sol in solutions.items():
        axes[0].plot(sol.r, sol.d_r, label=label)
        axes[1].plot(sol.r, sol.d_theta, label=label)
    for ax, name in zip(axes, ("d_r", "d_theta")):
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set_xlabel("r")
        ax.set_ylabel(name)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=8)
    fig.suptitle("Flattened-sphere growth, R = 450, r_out = 75 (theory)")
    return save_png_atomically(fig, path, dpi=120)


if __name__ == "__main__":
    print(plot(solve_scenes(), sys.argv[1] if len(sys.argv) > 1 else "representative.png"))
