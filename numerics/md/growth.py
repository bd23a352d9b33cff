r"""Differential growth of the disks (paper Eq. 4, App. D step "inflate").

Every disk's radius is multiplied by ``phi(r_i) ** a``,

.. math::  R_i \to R_i\, \phi(|r_i - r_0|)^{a},

where ``r_0`` is the container centre, ``phi`` the flattened-sphere area
factor :func:`oddgrowth.theory.growth.phi_sphere` with ``c`` computed from the
actual container radius ``r_out``, and ``a`` the growth exponent.  Since
``phi`` is an area factor (reference metric ``phi * eta``), ``a = 1/2`` makes a
disk's area grow by ``phi`` (default).  ``a`` is a parameter because the paper
does not state which rule its simulations used (``a = 1`` would multiply the
radius by ``phi``).  The discrete area ratio ``sum R_i'^2 / sum R_i^2`` is
returned; for ``a = 1/2`` it is the particle average of ``phi``, close to 1
because ``c`` keeps the reference area equal to ``pi r_out^2``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...theory import validate
from ...theory.growth import phi_sphere, sphere_c

__all__ = ["DEFAULT_GROWTH_EXPONENT", "GrowthResult", "grow"]

#: ``phi`` is an area factor, so radii scale by ``sqrt(phi)``.
DEFAULT_GROWTH_EXPONENT = 0.5


@dataclass(frozen=True, eq=False)
class GrowthResult:
    """New radii ``[n]``, the factors applied ``[n]``, the discrete area ratio and ``c``."""

    radii: np.ndarray
    factors: np.ndarray
    area_ratio: float
    c: float


def grow(positions, radii, R: float, r_out: float, growth_exponent: float = DEFAULT_GROWTH_EXPONENT,
         center=(0.0, 0.0)) -> GrowthResult:
    """Multiply every radius by ``phi_sphere(|r_i - center|, R, r_out) ** growth_exponent``.

    Parameters
    ----------
    positions : array_like [n, 2]
        Disk centres (length).
    radii : array_like [n]
    R : float
        Sphere radius of the growth field, ``R > r_out/2``.
    r_out : float
        Container radius (sets ``c``).
    growth_exponent : float
        ``a`` above (finite).
    center : array_like [2]

    Examples
    --------
    >>> res = grow([[0.0, 0.0]], [0.5], R=2.0, r_out=1.0)
    >>> round(float(res.radii[0]), 12)  # 0.5 * sqrt(4/3.75)
    0.516397779494
    """
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    growth_exponent = validate.real_scalar("growth_exponent", growth_exponent)
    r_out = validate.positive("r_out", r_out)
    c = sphere_c(R, r_out)  # validates R > r_out/2
    r = np.hypot(positions[:, 0] - center[0], positions[:, 1] - center[1])
    factors = phi_sphere(r, R, r_out) ** growth_exponent
    new = radii * factors
    area_ratio = float(np.sum(new**2) / np.sum(radii**2))
    return GrowthResult(new, factors, area_ratio, c)
