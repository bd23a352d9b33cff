"""A scene: one material in one disk under one growth field.

The scene is the unit a user solves, fits or simulates.  It is immutable and
validated once, at construction; it holds data only (the solvers take it:
``oddgrowth.displacement(r, scene=scene)``).  Its growth field is placed on
its disk (``scene.growth.r_out == scene.r_out``); the domain of the response is
``[scene.r_in, scene.r_out]`` (``r_in = 0`` but for an inclusion).

Examples
--------
>>> import math
>>> scene = Scene.from_params(kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0)
>>> scene.params()["r_out"], len(scene.grid(3))
(75.0, 3)
>>> from oddgrowth.theory.growth import GaussianBump
>>> bump = Scene(Material(nu=0.35), GaussianBump(0.01, 20.0), r_out=75.0)
>>> bump.growth.r_out, bump.params()["growth"].describe()
(75.0, 'gaussian(amplitude=0.01, width=20)')
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import validate
from .growth import GrowthField, Sphere, SphereGrowth
from .material import Material

__all__ = ["Scene"]


@dataclass(frozen=True)
class Scene:
    """Material + growth field on a disk of radius ``r_out``.

    Parameters
    ----------
    material : Material
    growth : GrowthField
        Any registered field (:mod:`oddgrowth.theory.growth`); a :class:`SphereGrowth` carries its ``r_out``.
    r_out : float, optional
        Disk (container) radius; needed when ``growth`` is not placed on a disk yet.
    """

    material: Material
    growth: GrowthField
    r_out: float | None = None  # filled from the growth field when not given

    def __post_init__(self):
        if not isinstance(self.material, Material):
            raise TypeError(f"material={self.material!r} is not a Material")
        if not isinstance(self.growth, GrowthField):
            raise TypeError(f"growth={self.growth!r} is not a growth field (oddgrowth.theory.growth)")
        placed = self.growth.r_out
        if self.r_out is None and placed is None:
            raise ValueError(f"r_out is needed: the growth field {self.growth.describe()} is not placed on a disk")
        r_out = placed if self.r_out is None else validate.positive("r_out", self.r_out)
        object.__setattr__(self, "growth", self.growth.on_disk(r_out))
        object.__setattr__(self, "r_out", float(r_out))

    @classmethod
    def from_params(cls, *, kappa: float, theta: float, nu: float, R: float | None = None, r_out: float,
                    growth: GrowthField | None = None) -> Scene:
        """The scene of the functional API's keywords (``R=`` is the shorthand of the paper's sphere)."""
        material = Material(nu=nu, kappa=kappa, theta=theta)
        if growth is None:
            if R is None:
                raise TypeError("give R (the paper's sphere) or growth=")
            return cls(material, SphereGrowth(R=R, r_out=r_out))
        if R is not None:
            raise ValueError("R= and growth= given together; R= is the shorthand of growth=Sphere(R)")
        return cls(material, growth, r_out=r_out)

    @property
    def R(self) -> float:
        """Sphere radius of a :class:`Sphere` growth (``AttributeError`` for another field)."""
        if not isinstance(self.growth, Sphere):
            raise AttributeError(f"the scene's growth {self.growth.describe()} is not a sphere: it has no R")
        return self.growth.R

    @property
    def r_in(self) -> float:
        """Inner edge of the domain: 0, or the inclusion's radius."""
        return self.growth.inner_radius

    def params(self) -> dict:
        """Keyword arguments of the functional API: ``kappa, theta, nu, R, r_out`` for the paper's sphere
        (:class:`SphereGrowth`), else ``kappa, theta, nu, r_out, growth``."""
        m = self.material
        if type(self.growth) is SphereGrowth:
            return dict(kappa=m.kappa, theta=m.theta, nu=m.nu, R=self.R, r_out=self.r_out)
        return dict(kappa=m.kappa, theta=m.theta, nu=m.nu, r_out=self.r_out, growth=self.growth)

    def grid(self, n: int = 50) -> np.ndarray:
        """``n`` evenly spaced radii on ``[r_in, r_out]`` (both ends exact)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ValueError(f"n={validate.value_repr(n)} must be an integer >= 2")
        r_out = float(self.r_out)  # type: ignore[arg-type]  # set in __post_init__
        r = np.linspace(self.r_in, r_out, int(n))
        r[-1] = r_out
        return r
