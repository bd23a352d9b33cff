r"""The flattened-sphere growth field (paper Eq. 4 and App. A).

Growth assigns the reference metric ``g0 = phi(r) * eta`` to the flat disk:
``phi`` is an **area** factor.  A material element's area is multiplied by
``phi`` and its linear size by ``sqrt(phi)``; in the grain model a disk's
radius is multiplied by ``phi(r_i) ** 0.5``.

.. math::

    \phi(r) = \frac{4 c^2}{\left(c^2 + (r/R)^2\right)^2},
    \qquad c = \sqrt{4 - (r_\mathrm{out}/R)^2},

is the conformal factor of a sphere of radius ``R`` (Gaussian curvature
``1/R^2`` for every ``c``); this ``c`` keeps the reference area equal to
``pi r_out^2``.  It needs ``R > r_out/2``.

In the equilibrium equation ``Lap d + lam grad(div d - phi) + Gamma d = 0``
the growth enters only through the radial body force ``lam * dphi/dr``.  For
``r_out << R``

.. math::

    \phi(r) = 1 + \frac{r_\mathrm{out}^2}{4R^2} - \frac{r^2}{2R^2}
              + O\big((r_\mathrm{out}/R)^4\big),
    \qquad \frac{d\phi}{dr} = -\frac{r}{R^2}\,\big(1 + O((r_\mathrm{out}/R)^2)\big),

the leading-order source of paper App. C (Eq. C1 writes it as
``grad(div d + r^2 / (2 R^2))``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import validate

__all__ = ["SphereGrowth", "dphi_dr", "phi_sphere", "phi_sphere_leading", "sphere_c"]


def sphere_c(R: float, r_out: float) -> float:
    """``c = sqrt(4 - (r_out/R)^2)``, the area-preserving constant (paper Eq. 4).

    Examples
    --------
    >>> round(sphere_c(450.0, 75.0), 12)  # sqrt(4 - 1/36)
    1.993043457184
    """
    r_out = validate.positive("r_out", r_out)
    R = validate.curvature_radius(R, r_out)
    eps = r_out / R
    return float(np.sqrt((2.0 - eps) * (2.0 + eps)))


def phi_sphere(r, R: float, r_out: float) -> np.ndarray:
    """Exact growth (area) factor ``phi(r) = 4c^2 / (c^2 + (r/R)^2)^2``.

    Parameters
    ----------
    r : array_like
        Distance from the disk centre (any shape, same length unit as ``R``).
    R, r_out : float
        Sphere radius and disk radius, ``R > r_out/2``.

    Returns
    -------
    ndarray shaped like ``r`` (dimensionless).

    Examples
    --------
    >>> round(float(phi_sphere(0.0, 2.0, 1.0)), 12)  # 4 / c^2 = 4/3.75
    1.066666666667
    """
    c = sphere_c(R, r_out)
    x2 = (validate.real_array("r", r) / R) ** 2
    c2 = c * c
    return 4.0 * c2 / (c2 + x2) ** 2


def phi_sphere_leading(r, R: float, r_out: float) -> np.ndarray:
    """Leading-order ``phi = 1 + r_out^2/(4 R^2) - r^2/(2 R^2)`` for ``r_out << R``."""
    r_out = validate.positive("r_out", r_out)
    R = validate.curvature_radius(R, r_out)
    r = validate.real_array("r", r)
    return 1.0 + (0.25 * r_out**2 - 0.5 * r**2) / R**2


def dphi_dr(r, R: float, r_out: float, order: str = "exact") -> np.ndarray:
    """Radial derivative of ``phi``: the growth source of the equilibrium equation.

    ``order="exact"`` gives ``-16 c^2 r / (R^2 (c^2 + (r/R)^2)^3)``;
    ``order="leading"`` gives ``-r / R^2`` (paper App. C).  Units 1/length.
    """
    r_out = validate.positive("r_out", r_out)
    R = validate.curvature_radius(R, r_out)
    r = validate.real_array("r", r)
    if order == "leading":
        return -r / R**2
    if order != "exact":
        raise ValueError(f"order={order!r} is not one of 'exact', 'leading'")
    c2 = sphere_c(R, r_out) ** 2
    return -16.0 * c2 * r / (R**2 * (c2 + (r / R) ** 2) ** 3)


@dataclass(frozen=True)
class SphereGrowth:
    """Growth field of a sphere of radius ``R`` flattened onto a disk of radius ``r_out``.

    ``phi`` is an area factor (reference metric ``phi * eta``); grain radii
    scale by ``sqrt(phi)``.
    """

    R: float
    r_out: float

    def __post_init__(self):
        r_out = validate.positive("r_out", self.r_out)
        object.__setattr__(self, "r_out", r_out)
        object.__setattr__(self, "R", validate.curvature_radius(self.R, r_out))

    @property
    def c(self) -> float:
        return sphere_c(self.R, self.r_out)

    def phi(self, r, order: str = "exact") -> np.ndarray:
        if order == "leading":
            return phi_sphere_leading(r, self.R, self.r_out)
        if order != "exact":
            raise ValueError(f"order={order!r} is not one of 'exact', 'leading'")
        return phi_sphere(r, self.R, self.r_out)

    def dphi_dr(self, r, order: str = "exact") -> np.ndarray:
        return dphi_dr(r, self.R, self.r_out, order)
