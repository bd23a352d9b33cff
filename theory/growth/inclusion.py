r"""The inflated inclusion: growth at one central region, the paper's reference protocol in the continuum.

The paper calls its growth "a continuum generalization of the particle-inflation protocol" (Mondal et al.
2022, Fu et al. 2024; Lemaitre et al. 2021 inflate a central disk).  In the continuum the inclusion is a
boundary condition, not a body force: the scene is the annulus ``r_in <= r <= r_out`` with

* at ``r_in``: ``d_r = delta`` and ``d_theta = 0`` (``inner="clamped"``) or zero shear strain
  ``d_theta' - d_theta/r = 0`` (``inner="sliding"``);
* at ``r_out``: the scene's wall (clamped ``d = 0``, or sliding).

No body force acts in the annulus (``phi = 1`` there).  In the grain model the disks whose centres lie within
``r_in`` of the centre form the inclusion: its area factor is ``phi = (1 + delta/r_in)^2`` there, so that with
the default exponent ``a = 1/2`` their radii are multiplied by ``1 + delta/r_in`` (a free cluster would grow by
``delta`` in radius); no disk is moved, the relaxation does the rest.  The grains rearrange, so the effective
displacement at ``r_in`` is not the imposed one: fits take ``delta`` as a free amplitude.

At ``kappa = 0`` the response ``d_r = delta r_in (r_out^2/r - r)/(r_out^2 - r_in^2)`` depends on the geometry only
(clamped and sliding outer walls alike: both have ``d_r(r_out) = 0``), as the paper says of single-particle
inflation: no ``nu`` to fit.  ``d_theta = 0`` there for every pair of walls but both sliding, where a rigid
rotation is free; the solver returns the limit ``kappa -> 0+``, ``d_theta = B r`` with
``B = -delta r_in tan(theta)/(r_out^2 + r_in^2)`` (still no ``nu``; derived in
:mod:`oddgrowth.derivations.inclusion`, evaluated by :mod:`oddgrowth.numerics.inclusion`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import validate
from .base import GrowthField, register

__all__ = ["INNER_CONDITIONS", "Inclusion"]

#: the conditions on the tangential displacement at the inclusion's edge
INNER_CONDITIONS = ("clamped", "sliding")


@register
@dataclass(frozen=True, repr=False)
class Inclusion(GrowthField):
    """A central inclusion of radius ``r_in`` whose edge moves out by ``delta`` (see the module docstring).

    Parameters
    ----------
    r_in : float
        Inclusion radius, ``0 < r_in < r_out``.
    delta : float
        Radial displacement of its edge (length), finite, non-zero, ``> -r_in``.
    inner : {"clamped", "sliding"}
        Tangential condition at ``r_in``: ``d_theta = 0``, or zero shear strain.
    r_out : float, optional
        Radius of the disk it is placed on (see :class:`~.base.GrowthField`).

    Examples
    --------
    >>> g = Inclusion(5.0, 0.1, r_out=75.0)
    >>> g.inner_radius, float(g.phi(1.0)), float(g.phi(10.0))
    (5.0, 1.0404, 1.0)
    """

    name = "inclusion"
    has_source = False

    r_in: float
    delta: float
    inner: str = "clamped"

    def __post_init__(self):
        r_in = validate.positive("r_in", self.r_in)
        delta = validate.real_scalar("delta", self.delta)
        if delta == 0.0 or not delta > -r_in:
            raise ValueError(f"delta={delta!r} must be non-zero and > -r_in = {-r_in!r}")
        if self.inner not in INNER_CONDITIONS:
            raise ValueError(f"inner={self.inner!r} is not one of {', '.join(INNER_CONDITIONS)}")
        object.__setattr__(self, "r_in", r_in)
        object.__setattr__(self, "delta", delta)
        super().__post_init__()

    @property
    def inner_radius(self) -> float:
        return self.r_in

    def _check(self, r_out: float) -> None:
        if not self.r_in < r_out:
            raise ValueError(f"r_in={self.r_in!r} must be < r_out={r_out!r}")

    def _phi(self, r: np.ndarray, r_out: float) -> np.ndarray:
        inside = (1.0 + self.delta / self.r_in) ** 2
        return np.where(r <= self.r_in, inside, 1.0)

    def _dphi_dr(self, r: np.ndarray, r_out: float) -> np.ndarray:
        """Zero: ``phi`` is constant on either side of ``r_in``; the step itself is the inner boundary condition."""
        return np.zeros_like(r)
