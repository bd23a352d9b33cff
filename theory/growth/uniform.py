r"""Uniform growth: the null probe, whose continuum response is zero for every material.

.. math::  \phi(r) = 1 + A \quad\text{on the disk}, \qquad \phi'(r) = 0.

With no gradient there is no body force (``lam phi' = 0``), and the clamped disk's only solution of
``Lap d + lam grad(div d) + kappa Rot(theta) d = 0``, ``d(r_out) = 0``, is ``d = 0``, whatever ``kappa``, ``theta``
and ``nu``: no material, odd or not, responds coherently.  The grains do respond (every radius grows by
``(1 + A)^a`` inside a fixed wall, the pressure rises and the contacts rearrange), and that response is disorder
alone.  A statistic of the grains' displacements that claims a coherent response, such as the chirality by
magnitude (:mod:`oddgrowth.analysis.fit.tangential`), must therefore reject at its nominal rate on packings grown
uniformly: the null of real packings, with their own swirls and correlations, where synthetic noise has none
(``benchmarks/tangential_null_real.py``).  The Gaussian curvature of ``phi (dr^2 + r^2 dtheta^2)`` is 0: a scaled
flat metric.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import validate
from .base import GrowthField, register

__all__ = ["Uniform"]


@register
@dataclass(frozen=True, repr=False)
class Uniform(GrowthField):
    """``phi = 1 + amplitude`` everywhere on the disk (see the module docstring).

    Parameters
    ----------
    amplitude : float
        ``A``, finite, non-zero and ``> -1`` (``phi > 0``; negative: every grain shrinks).
    r_out : float, optional
        Radius of the disk it is placed on (see :class:`~.base.GrowthField`).

    Examples
    --------
    >>> u = Uniform(0.01, r_out=75.0)
    >>> float(u.phi(30.0)), float(u.dphi_dr(30.0)), u.describe()
    (1.01, 0.0, 'uniform(amplitude=0.01)')
    """

    name = "uniform"
    coherent_response = False

    amplitude: float

    def __post_init__(self):
        amplitude = validate.real_scalar("amplitude", self.amplitude)
        if amplitude == 0.0:
            raise ValueError("amplitude=0.0 must be non-zero (a field that does not grow has no response)")
        if not amplitude > -1.0:
            raise ValueError(f"amplitude={amplitude!r} must be > -1 (phi = 1 + amplitude > 0: grains would vanish)")
        object.__setattr__(self, "amplitude", amplitude)
        super().__post_init__()

    def _check(self, r_out: float) -> None:
        """Valid on every disk (``phi`` does not depend on ``r`` or ``r_out``)."""

    def _phi(self, r: np.ndarray, r_out: float) -> np.ndarray:
        return np.full_like(r, 1.0 + self.amplitude, dtype=float)

    def _dphi_dr(self, r: np.ndarray, r_out: float) -> np.ndarray:
        return np.zeros_like(r, dtype=float)
