"""A scene: one material in one disk under one growth field.

The scene is the unit a user solves, fits or simulates.  It is immutable and
validated once, at construction; it holds data only (the solvers take it:
``oddgrowth.displacement(r, scene=scene)``).

Examples
--------
>>> import math
>>> scene = Scene.from_params(kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0)
>>> scene.params()["r_out"], len(scene.grid(3))
(75.0, 3)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import validate
from .growth import SphereGrowth
from .material import Material

__all__ = ["Scene"]


@dataclass(frozen=True)
class Scene:
    """Material + flattened-sphere growth on a disk of radius ``growth.r_out``.

    Parameters
    ----------
    material : Material
    growth : SphereGrowth
        Holds ``R`` and ``r_out`` (``R > r_out/2``).
    """

    material: Material
    growth: SphereGrowth

    def __post_init__(self):
        if not isinstance(self.material, Material):
            raise TypeError(f"material={self.material!r} is not a Material")
        if not isinstance(self.growth, SphereGrowth):
            raise TypeError(f"growth={self.growth!r} is not a SphereGrowth")

    @classmethod
    def from_params(cls, *, kappa: float, theta: float, nu: float, R: float, r_out: float) -> Scene:
        return cls(Material(nu=nu, kappa=kappa, theta=theta), SphereGrowth(R=R, r_out=r_out))

    @property
    def r_out(self) -> float:
        return self.growth.r_out

    @property
    def R(self) -> float:
        return self.growth.R

    def params(self) -> dict:
        """Keyword arguments of the functional API: ``kappa, theta, nu, R, r_out``."""
        m = self.material
        return dict(kappa=m.kappa, theta=m.theta, nu=m.nu, R=self.R, r_out=self.r_out)

    def grid(self, n: int = 50) -> np.ndarray:
        """``n`` evenly spaced radii on ``[0, r_out]`` (both ends exact)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ValueError(f"n={validate.value_repr(n)} must be an integer >= 2")
        r = np.linspace(0.0, self.r_out, int(n))
        r[-1] = self.r_out
        return r
