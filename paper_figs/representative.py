"""Paper Fig. 2 (theory curves): the two representative scenes, quasi-elastic and odd-screened.

Run ``python -m oddgrowth.paper_figs.representative out.png`` or ``oddgrowth demo``.
This module only plots: every number comes from :func:`oddgrowth.numerics.bessel_solution.solve`.
The figure is a :class:`matplotlib.figure.Figure` (no pyplot state, no backend switch), written atomically.
"""

from __future__ import annotations

import math
import os
import sys

__all__ = ["FORMATS", "SCENES", "file_format", "plot", "solve_scenes"]

#: The paper's two fitted scenes (main text): R_curv = 450, r_out = 75.
SCENES = {
    "quasi-elastic (P = 2): kappa=0, nu=-0.1": dict(kappa=0.0, theta=0.0, nu=-0.1, R=450.0, r_out=75.0),
    "odd-screened (P = 0.005): kappa=0.026, theta=pi/6, nu=0.35": dict(
        kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0
    ),
}

#: file extension -> matplotlib format
FORMATS = {".png": "png", ".pdf": "pdf"}
DPI = 120


def solve_scenes(n: int = 301):
    """``{label: Solution}`` for :data:`SCENES` on ``n`` radii."""
    from ..numerics.bessel_solution import solve
    from ..theory.scene import Scene

    out = {}
    for label, params in SCENES.items():
        scene = Scene.from_params(**params)
        out[label] = solve(scene.grid(n), scene=scene)
    return out


def file_format(path: str | os.PathLike[str]) -> str:
    """``"png"`` or ``"pdf"`` from the extension of ``path``; ``ValueError`` naming the path otherwise.

    Examples
    --------
    >>> file_format("fig.PDF")
    'pdf'
    >>> file_format("fig.jpg")
    Traceback (most recent call last):
    ...
    ValueError: path='fig.jpg': the file type must be one of .png, .pdf
    """
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in FORMATS:
        raise ValueError(f"path={os.fspath(path)!r}: the file type must be one of {', '.join(FORMATS)}")
    return FORMATS[ext]


def plot(solutions, path: str | os.PathLike[str]) -> str:
    """Write a two-panel figure (``d_r``, ``d_theta`` against ``r``) atomically; return the path.

    The file type follows the extension (``.png`` or ``.pdf``).
    """
    from matplotlib.figure import Figure

    from .._files import atomic_write, check_output_target

    fmt = file_format(path)
    target = check_output_target(path, what="path")
    fig = Figure(figsize=(9, 4.0), layout="constrained")
    axes = fig.subplots(1, 2)
    for label, sol in solutions.items():
        axes[0].plot(sol.r, sol.d_r, label=label)
        axes[1].plot(sol.r, sol.d_theta, label=label)
    for ax, name in zip(axes, ("d_r", "d_theta")):
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set_xlabel("r")
        ax.set_ylabel(name)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=2, fontsize=8)
    fig.suptitle("Flattened-sphere growth, R = 450, r_out = 75 (theory)")
    with atomic_write(target, "wb") as fh:
        fig.savefig(fh, format=fmt, dpi=DPI)
    return target


if __name__ == "__main__":
    print(plot(solve_scenes(), sys.argv[1] if len(sys.argv) > 1 else "representative.png"))
