r"""An area-preserving Gaussian bump: a second probe of the same material, with no closed form.

.. math::

    \phi(r) = 1 + A\left[e^{-r^2/(2w^2)} - g_0\right], \qquad
    g_0 = \frac{2w^2}{r_\mathrm{out}^2}\left(1 - e^{-r_\mathrm{out}^2/(2w^2)}\right),

so that ``int_0^{r_out} 2 pi r phi dr = pi r_out^2``: the reference area (and so, to first order, the pressure)
is unchanged, as the paper's choice of ``c`` does for the sphere.  The body force is
``lam dphi/dr = -lam A (r/w^2) e^{-r^2/(2 w^2)}``.  The Gaussian curvature of ``phi (dr^2 + r^2 dtheta^2)`` is
``K = -Lap(ln phi)/(2 phi)``, not constant (derived in :mod:`oddgrowth.derivations.fields`).  A bump much wider
than the disk (``w >> r_out``) approaches the scaled sphere of the same central curvature.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import validate
from .base import GrowthField, register

__all__ = ["GaussianBump"]


@register
@dataclass(frozen=True, repr=False)
class GaussianBump(GrowthField):
    """``phi = 1 + amplitude [exp(-r^2/(2 width^2)) - g0]`` (see the module docstring).

    Parameters
    ----------
    amplitude : float
        ``A``, finite and non-zero (negative: a dip); ``phi > 0`` on the disk is required.
    width : float
        ``w > 0`` (length).
    r_out : float, optional
        Radius of the disk it is placed on (see :class:`~.base.GrowthField`).

    Examples
    --------
    >>> g = GaussianBump(0.01, 20.0, r_out=75.0)
    >>> bool(g.phi(0.0) > 1 > g.phi(75.0)), g.describe()
    (True, 'gaussian(amplitude=0.01, width=20)')
    """

    name = "gaussian"

    amplitude: float
    width: float

    def __post_init__(self):
        amplitude = validate.real_scalar("amplitude", self.amplitude)
        if amplitude == 0.0:
            raise ValueError("amplitude=0.0 must be non-zero (a field that does not grow has no response)")
        object.__setattr__(self, "amplitude", amplitude)
        object.__setattr__(self, "width", validate.positive("width", self.width))
        super().__post_init__()

    def mean_offset(self, r_out: float) -> float:
        """``g0``: the disk average of the Gaussian, subtracted so that the reference area is unchanged."""
        x = r_out * r_out / (2.0 * self.width * self.width)
        return float(-np.expm1(-x) / x)

    def _check(self, r_out: float) -> None:
        # phi = 1 + A (e - g0) with e = exp(-r^2/(2 w^2)) in [edge, 1] on the disk and edge < g0 < 1: phi > 0
        # everywhere exactly for -1/(1 - g0) < A < 1/(g0 - edge)
        g0 = self.mean_offset(r_out)
        edge = float(np.exp(-r_out * r_out / (2.0 * self.width * self.width)))
        low = -1.0 / (1.0 - g0) if g0 < 1.0 else -np.inf  # (a bump far wider than the disk: phi - 1 ~ 0)
        high = 1.0 / (g0 - edge) if g0 > edge else np.inf
        if not low < self.amplitude < high:
            raise ValueError(f"amplitude={self.amplitude!r} is outside ({low:.6g}, {high:.6g}), where phi > 0 on the "
                             f"disk (width={self.width!r}, r_out={r_out!r}): grains would vanish")

    def _phi(self, r: np.ndarray, r_out: float) -> np.ndarray:
        return 1.0 + self.amplitude * (np.exp(-(r * r) / (2.0 * self.width**2)) - self.mean_offset(r_out))

    def _dphi_dr(self, r: np.ndarray, r_out: float) -> np.ndarray:
        w2 = self.width * self.width
        return -self.amplitude * (r / w2) * np.exp(-(r * r) / (2.0 * w2))
