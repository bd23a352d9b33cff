"""Figs. 1-5 of :func:`oddgrowth.experiments.reproduce` (the experiment layer below cannot import the figures)."""

from __future__ import annotations

import os

from ..experiments.reproduction import FIGURE_FILES, LOW_PRESSURE, REFERENCE_R_RATIO

__all__ = ["write_figures"]


def write_figures(out: str, inputs: dict, R_ratios) -> list[str]:
    """Figs. 1-5 into ``out`` (:data:`FIGURE_FILES`) from :func:`figure_inputs`; their paths."""
    from . import fig1, fig2, fig3, fig4, fig5

    path = [os.path.join(out, name) for name in FIGURE_FILES]
    return [fig1.plot(path[0], R_ratios=R_ratios),
            fig2.plot(path[1], inputs["fig2"]),
            fig3.plot(path[2], *inputs["fig3"]),
            fig4.plot(path[3], inputs["fig4"], pressure=LOW_PRESSURE),
            fig5.plot(path[4], inputs["fig5"], R_ratio=REFERENCE_R_RATIO)]
