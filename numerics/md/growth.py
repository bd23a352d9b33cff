r"""Differential growth of the disks (paper Eq. 4, App. D step "inflate"), for any growth field.

Every disk's radius is multiplied by ``phi(r_i) ** a``,

.. math::  R_i \to R_i\, \phi(|r_i - r_0|)^{a},

where ``r_0`` is the container centre, ``phi`` the area factor of a growth field
(:class:`~oddgrowth.theory.growth.GrowthField`) placed on the actual container radius
(``field.on_disk(r_out)``: the sphere's ``c``, the Gaussian's offset ``g0`` follow from it), and ``a`` the
growth exponent.  Since ``phi`` is an area factor (reference metric ``phi * eta``), ``a = 1/2`` makes a
disk's area grow by ``phi`` (default).  ``a`` is a parameter because the paper does not state which rule
its simulations used (``a = 1`` would multiply the radius by ``phi``).  No disk is moved: the relaxation
after growth does the rest.  The discrete area ratio ``sum R_i'^2 / sum R_i^2`` is returned; for
``a = 1/2`` it is the particle average of ``phi``, close to 1 for the area-preserving fields (the
sphere's ``c``, the Gaussian's ``g0`` keep the reference area ``pi r_out^2``).

The fields
----------
* :class:`~oddgrowth.theory.growth.Sphere` ``(R, amplitude=E)``: ``phi = 1 + E (phi_sphere - 1)``; at
  ``E = 1`` the paper's flattened sphere (bitwise the factors of the earlier ``grow(positions, radii, R,
  r_out)``, now :func:`grow_sphere`).
* :class:`~oddgrowth.theory.growth.GaussianBump` ``(A, w)``: ``phi = 1 + A (exp(-r^2/(2 w^2)) - g0)``.
* :class:`~oddgrowth.theory.growth.Inclusion` ``(r_in, delta)``: the inflated inclusion.  Its disks are
  exactly those whose centres lie within ``r_in`` of the container centre (``|r_i - r_0| <= r_in``, the edge
  included); each of their radii is multiplied by ``((1 + delta/r_in)^2)^a``, i.e. by ``1 + delta/r_in`` at
  ``a = 1/2`` (to the rounding of the square and its root), so that a free cluster of them would grow by
  ``delta`` in radius.  Every other disk keeps its radius exactly (factor ``1.0``).  The inclusion's
  ``inner`` condition (clamped or sliding) has no meaning here: frictionless grains decide what happens at
  the inclusion's edge; it is a choice of the continuum model the data are fitted with.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...theory import validate
from ...theory.growth import GrowthField, SphereGrowth

__all__ = ["DEFAULT_GROWTH_EXPONENT", "GrowthResult", "grow", "grow_sphere"]

#: ``phi`` is an area factor, so radii scale by ``sqrt(phi)``.
DEFAULT_GROWTH_EXPONENT = 0.5


@dataclass(frozen=True, eq=False)
class GrowthResult:
    """New radii ``[n]``, the factors applied ``[n]``, the discrete area ratio, ``c`` and the placed field.

    ``c`` is the sphere's ``sqrt(4 - (r_out/R)^2)`` (what the earlier sphere-only result held), NaN for a field
    without one.
    """

    radii: np.ndarray
    factors: np.ndarray
    area_ratio: float
    c: float
    field: GrowthField | None = None


def grow(positions, radii, field: GrowthField, growth_exponent: float = DEFAULT_GROWTH_EXPONENT,
         center=(0.0, 0.0)) -> GrowthResult:
    """Multiply every radius by ``field.phi(|r_i - center|) ** growth_exponent``.

    Parameters
    ----------
    positions : array_like [n, 2]
        Disk centres (length).
    radii : array_like [n]
    field : GrowthField
        The growth field placed on the container (``field.on_disk(r_out)``, ``r_out`` the container radius).
    growth_exponent : float
        ``a`` above (finite).
    center : array_like [2]
        Container centre.

    Examples
    --------
    >>> from oddgrowth.theory.growth import Inclusion, Sphere
    >>> res = grow([[0.0, 0.0]], [0.5], Sphere(2.0, r_out=1.0))
    >>> round(float(res.radii[0]), 12)  # 0.5 * sqrt(4/3.75)
    0.516397779494
    >>> res = grow([[0.0, 0.0], [3.0, 0.0]], [0.5, 0.5], Inclusion(1.0, 0.01, r_out=10.0))
    >>> res.factors.round(12).tolist()  # the disk within r_in grows by 1 + delta/r_in, the other not at all
    [1.01, 1.0]
    """
    if not isinstance(field, GrowthField):
        raise TypeError(f"field={field!r} is not a GrowthField (oddgrowth.theory.growth); for the sphere by R and "
                        "r_out use grow_sphere")
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    growth_exponent = validate.real_scalar("growth_exponent", growth_exponent)
    r = np.hypot(positions[:, 0] - center[0], positions[:, 1] - center[1])
    factors = field.phi(r) ** growth_exponent  # refuses a field not placed on a disk
    new = radii * factors
    area_ratio = float(np.sum(new**2) / np.sum(radii**2))
    c = getattr(field, "c", math.nan)  # the sphere's c (a property of its placed field); others have none
    return GrowthResult(new, factors, area_ratio, float(c), field)


def grow_sphere(positions, radii, R: float, r_out: float, growth_exponent: float = DEFAULT_GROWTH_EXPONENT,
                center=(0.0, 0.0)) -> GrowthResult:
    """The paper's field by its sphere radius: ``grow(positions, radii, SphereGrowth(R, r_out), ...)``.

    Parameters
    ----------
    R : float
        Sphere radius of the growth field, ``R > r_out/2``.
    r_out : float
        Container radius (sets ``c``).

    Examples
    --------
    >>> res = grow_sphere([[0.0, 0.0]], [0.5], R=2.0, r_out=1.0)
    >>> round(float(res.radii[0]), 12), round(res.c, 12)
    (0.516397779494, 1.936491673104)
    """
    return grow(positions, radii, SphereGrowth(R, r_out), growth_exponent, center)
