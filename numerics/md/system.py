r"""The frozen physical system of the MD engines: :class:`Disks`, disks in a circular container.

The lowest module of the MD package after the contact law (:mod:`.hertz`) and the kernel (:mod:`.kernel`):
the wall (:mod:`.wall`), the total force (:mod:`.forces`, which re-exports :class:`Disks`) and every relaxer
import it, and it imports none of them.  The wall conventions it validates are listed here
(:data:`WALL_CONVENTIONS`, re-exported by :mod:`.wall`, whose docstring explains them).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from ...theory import validate
from .hertz import GAMMA_N_PAPER, KN_PAPER
from .kernel import Kernel, default_kernel

__all__ = ["WALL_CONVENTIONS", "Disks", "check_wall_convention"]

#: Signed wall curvature radius in units of ``Rc`` for each convention (see :mod:`.wall`).
WALL_CONVENTIONS = {"concave": -1.0, "lammps": -2.0}


def check_wall_convention(wall_convention: str) -> str:
    """Return ``wall_convention`` if it is one of :data:`WALL_CONVENTIONS`, else raise ``ValueError``."""
    if wall_convention not in WALL_CONVENTIONS:
        raise ValueError(f"wall_convention={wall_convention!r} is not one of {sorted(WALL_CONVENTIONS)}")
    return wall_convention



@dataclass(frozen=True, eq=False)
class Disks:
    """The frozen physical system: disk radii, container and contact law.

    Parameters
    ----------
    radii : array_like, shape [n]
        Disk radii (> 0).
    container_radius : float
        Radius ``Rc`` of the circular wall centred at the origin.
    kn, gamma_n : float
        Hertz constant ``K_n`` (> 0) and viscoelastic damping ``gamma_n`` (>= 0).
    mass : float
        Mass of every disk (> 0).
    wall_convention : {"concave", "lammps"}
        Wall effective radius, see :mod:`.wall`.
    kernel : Kernel, optional
        The pair-force kernel every force of these disks is computed with (:mod:`.kernel`: ``NUMPY`` or
        ``NUMBA``, bitwise the same results); default :func:`~.kernel.default_kernel` (numba when installed).

    Examples
    --------
    >>> disks = Disks([0.5, 0.5], container_radius=2.0)
    >>> disks.n, disks.packing_fraction()
    (2, 0.125)
    """

    radii: np.ndarray
    container_radius: float
    kn: float = KN_PAPER
    gamma_n: float = GAMMA_N_PAPER
    mass: float = 1.0
    wall_convention: str = "concave"
    kernel: Kernel = None  # type: ignore[assignment]  # None: default_kernel(), set in __post_init__

    def __post_init__(self):
        radii = np.array(self.radii, dtype=float)
        if radii.ndim != 1 or radii.size < 2:
            raise ValueError(f"radii has shape {radii.shape}; it must be one-dimensional with n >= 2 entries")
        if not np.all(np.isfinite(radii)) or radii.min() <= 0:
            raise ValueError(f"radii min={float(radii.min())!r} must be finite and > 0")
        radii.setflags(write=False)
        object.__setattr__(self, "radii", radii)
        rc = validate.positive("container_radius", self.container_radius)
        if not rc > radii.max():
            raise ValueError(f"container_radius={rc!r} must exceed the largest radius {float(radii.max())!r}")
        object.__setattr__(self, "container_radius", rc)
        object.__setattr__(self, "kn", validate.positive("Kn", self.kn))
        object.__setattr__(self, "gamma_n", validate.non_negative("gamma_n", self.gamma_n))
        object.__setattr__(self, "mass", validate.positive("mass", self.mass))
        check_wall_convention(self.wall_convention)
        kernel = default_kernel() if self.kernel is None else self.kernel
        if not isinstance(kernel, Kernel):
            raise TypeError(f"kernel={kernel!r} must be a Kernel (oddgrowth.numerics.md.kernel.NUMPY or NUMBA)")
        object.__setattr__(self, "kernel", kernel)

    @property
    def n(self) -> int:
        return int(self.radii.size)

    def with_container_radius(self, container_radius: float) -> Disks:
        """The same disks in another container; only the new radius is checked (the radii were checked at
        construction; the barostat calls this every step)."""
        rc = validate.positive("container_radius", container_radius)
        if not rc > self.radii.max():
            raise ValueError(f"container_radius={rc!r} must exceed the largest radius {float(self.radii.max())!r}")
        moved = copy.copy(self)
        object.__setattr__(moved, "container_radius", rc)
        return moved

    def with_radii(self, radii) -> Disks:
        return Disks(radii, self.container_radius, self.kn, self.gamma_n, self.mass, self.wall_convention, self.kernel)

    def packing_fraction(self) -> float:
        """Disk area over container area, ``sum pi R_i^2 / (pi Rc^2)``."""
        return float(np.sum(self.radii**2) / self.container_radius**2)
