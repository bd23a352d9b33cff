r"""The flattened-sphere growth field (paper Eq. 4 and App. A), and its scaled form ``Sphere(R, amplitude)``.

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

The scaled sphere
-----------------
``Sphere(R, amplitude=E)`` is ``phi = 1 + E (phi_sphere - 1)``: the paper's field at ``E = 1``, the direct
control of linear response otherwise (the response is linear in ``E``; its reference area is ``pi r_out^2``
for every ``E``, since that of ``phi_sphere`` is).  Its leading part ``dphi/dr = -E r/R^2`` has the closed form
of paper App. C.  :class:`SphereGrowth` ``(R, r_out)`` is ``Sphere(R, r_out=r_out)``, the paper's field placed on
its disk (the name every earlier call uses).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import validate
from .base import GrowthField, register

__all__ = ["Sphere", "SphereGrowth", "dphi_dr", "leading_order_error_bound", "phi_sphere", "phi_sphere_leading",
           "sphere_c"]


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


def leading_order_error_bound(R: float, r_out: float) -> float:
    """Model error of the leading source against the exact one (normwise relative), ``~ 0.5 (r_out/R)^2``.

    The largest relative difference of the two sources on the disk,
    ``max_t |16 c^2/(c^2 + eps^2 t)^3 - 1| = max(16/c^4 - 1, eps^2/4)`` (``eps = r_out/R``, ``t = (r/r_out)^2``;
    ``= eps^2/2 + O(eps^4)``), which the displacement error approaches where the response is local
    (``kappa r_out^2 >> 1``).  Measured ratios of displacement error to this bound: 0.3-0.7 (the paper's scene:
    ``0.22 eps^2``, i.e. 0.6 %, bound ``0.505 eps^2``; ``tests/test_exact_source.py``).  The rule of thumb
    ``0.2 eps^2`` is exceeded (up to ``0.34 eps^2`` at ``kappa r_out^2 ~ 3e3``), so it is not the bound.
    The same for every amplitude of :class:`Sphere` (both sources scale with it).

    Examples
    --------
    >>> round(leading_order_error_bound(450.0, 75.0) * 36, 3)
    0.505
    """
    eps2 = (r_out / R) ** 2
    c2 = 4.0 - eps2
    return max(16.0 / (c2 * c2) - 1.0, eps2 / 4.0)


@register
@dataclass(frozen=True, repr=False)
class Sphere(GrowthField):
    """Growth of a sphere of radius ``R`` flattened onto the disk, scaled: ``phi = 1 + amplitude (phi_sphere - 1)``.

    Parameters
    ----------
    R : float
        Sphere radius (length), ``R > r_out/2``.
    amplitude : float
        ``E`` above, finite and non-zero (negative: the mirror field, shrinking at the centre); ``phi > 0`` on the
        disk is required (grain radii scale by a power of it).  1: the paper's field.
    r_out : float, optional
        Radius of the disk it is placed on (see :class:`~.base.GrowthField`).

    Examples
    --------
    >>> g = Sphere(450.0, amplitude=0.5, r_out=75.0)
    >>> round(float(g.phi(0.0) - 1), 12) == round(0.5 * float(phi_sphere(0.0, 450.0, 75.0) - 1), 12)
    True
    """

    name = "sphere"

    R: float
    amplitude: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "R", validate.real_scalar("R", self.R))
        amplitude = validate.real_scalar("amplitude", self.amplitude)
        if amplitude == 0.0:
            raise ValueError("amplitude=0.0 must be non-zero (a field that does not grow has no response)")
        object.__setattr__(self, "amplitude", amplitude)
        super().__post_init__()

    def _check(self, r_out: float) -> None:
        validate.curvature_radius(self.R, r_out)
        if self.amplitude != 1.0:  # phi - 1 = E (phi_sphere - 1), phi_sphere - 1 in [m, M], m < 0 < M (monotone in r)
            m, M = (float(v) for v in phi_sphere(np.array([r_out, 0.0]), self.R, r_out) - 1.0)
            low, high = -1.0 / M, -1.0 / m
            if not low < self.amplitude < high:
                raise ValueError(f"amplitude={self.amplitude!r} is outside ({low:.6g}, {high:.6g}), where phi > 0 on "
                                 f"the disk (R={self.R!r}, r_out={r_out!r}): grains would vanish")

    @property
    def c(self) -> float:
        """``c = sqrt(4 - (r_out/R)^2)`` of the disk the field is placed on."""
        return sphere_c(self.R, self._placed())

    def phi(self, r, order: str = "exact") -> np.ndarray:
        """``phi(r)``; ``order="leading"``: ``1 + E (r_out^2/4 - r^2/2)/R^2``."""
        r_out = self._placed()
        if order == "leading":
            return 1.0 + self.amplitude * (phi_sphere_leading(r, self.R, r_out) - 1.0) if self.amplitude != 1.0 \
                else phi_sphere_leading(r, self.R, r_out)
        if order != "exact":
            raise ValueError(f"order={order!r} is not one of 'exact', 'leading'")
        return self._phi(validate.real_array("r", r), r_out)

    def dphi_dr(self, r, order: str = "exact") -> np.ndarray:
        """``dphi/dr``; ``order="leading"``: ``-E r/R^2`` (paper App. C at ``E = 1``)."""
        d = dphi_dr(r, self.R, self._placed(), order)
        return d if self.amplitude == 1.0 else self.amplitude * d

    def _phi(self, r: np.ndarray, r_out: float) -> np.ndarray:
        phi = phi_sphere(r, self.R, r_out)
        return phi if self.amplitude == 1.0 else 1.0 + self.amplitude * (phi - 1.0)

    def _dphi_dr(self, r: np.ndarray, r_out: float) -> np.ndarray:
        d = dphi_dr(r, self.R, r_out)
        return d if self.amplitude == 1.0 else self.amplitude * d

    def leading_source(self) -> float:
        """``s`` of the closed-form leading part ``dphi/dr = s r``: ``-amplitude / R^2``."""
        return -self.amplitude / self.R**2

    def leading_error_bound(self) -> float:
        """Relative model error of the leading part (:func:`leading_order_error_bound`)."""
        return leading_order_error_bound(self.R, self._placed())


class SphereGrowth(Sphere):
    """The paper's field on its disk: ``SphereGrowth(R, r_out) == Sphere(R, r_out=r_out)`` in all but the class.

    ``phi`` is an area factor (reference metric ``phi * eta``); grain radii scale by ``sqrt(phi)``.
    """

    def __init__(self, R: float, r_out: float):
        r_out = validate.positive("r_out", r_out)  # checked first: the messages name r_out before R
        super().__init__(R=R, amplitude=1.0, r_out=r_out)

    def __repr__(self) -> str:
        return f"SphereGrowth(R={self.R!r}, r_out={self.r_out!r})"

    def __reduce__(self):  # pickling (worker processes) calls the two-argument constructor
        return (SphereGrowth, (self.R, self.r_out))

