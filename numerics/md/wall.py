r"""The circular container wall: its curvature conventions and its force on the disks (paper App. D).

The container is a concave circle of radius ``Rc`` centred at the origin.  A
disk at distance ``s = |r_i|`` overlaps it by ``delta_w = s + R_i - Rc``; the
normal points inwards (``n = -r_i/s``) and the Hertz law of :mod:`.hertz`
applies with ``m_eff = m_i`` (the wall is immobile) and
``R_eff,w = effective_radius(R_i, rho_w)`` for a signed wall curvature radius
``rho_w``:

* ``"concave"`` (default): ``rho_w = -Rc``, so ``R_eff,w = Rc R_i/(Rc - R_i)``.
  This is the Hertz effective radius of a convex disk inside a concave circle
  of radius ``Rc`` (curvatures subtract), the geometrically correct value and
  the one for which the wall is the limit of a disk-disk contact.
* ``"lammps"``: ``rho_w = -2 Rc``, so ``R_eff,w = 2 Rc R_i/(2 Rc - R_i)``.  This
  is what ``fix wall/gran/region`` with a cylinder region computes (the region
  reports contact radius ``-2 Rc`` for its inside); use it to compare with
  LAMMPS runs exactly.

For ``Rc = 75`` and ``R_i <= 0.7`` the two differ by < 0.5 % in ``R_eff,w``.
"""

from __future__ import annotations

import numpy as np

from . import jit
from .hertz import effective_radius, hertz_energy, hertz_force
from .system import WALL_CONVENTIONS, Disks, check_wall_convention  # the conventions are part of the system

__all__ = ["WALL_CONVENTIONS", "check_wall_convention", "wall_contacts", "wall_curvature_radius", "wall_force",
           "wall_geometry"]

def wall_curvature_radius(container_radius: float, wall_convention: str = "concave") -> float:
    """Signed curvature radius of the wall used in :func:`~.hertz.effective_radius` (``-Rc`` or ``-2 Rc``).

    Examples
    --------
    >>> wall_curvature_radius(75.0), wall_curvature_radius(75.0, "lammps")
    (-75.0, -150.0)
    """
    return WALL_CONVENTIONS[check_wall_convention(wall_convention)] * container_radius


def wall_geometry(positions, disks: Disks):
    """``(s, overlap, r_eff)``: distance from the centre, wall overlap and wall effective radius, each ``[n]``."""
    s = np.sqrt(positions[:, 0] ** 2 + positions[:, 1] ** 2)
    overlap = s + disks.radii - disks.container_radius
    r_eff = effective_radius(disks.radii, wall_curvature_radius(disks.container_radius, disks.wall_convention))
    return s, overlap, r_eff


def wall_contacts(positions, disks: Disks):
    """``(index, s, overlap, r_eff)`` of the disks touching the wall (``overlap > 0``), each ``[k]``, in index order.

    The values are those of :func:`wall_geometry` at ``index``; the pass over all the disks is compiled when
    ``disks.kernel`` is the compiled one (:mod:`.jit`, bitwise the same values).

    Examples
    --------
    >>> from oddgrowth.numerics.md.system import Disks
    >>> index, s, overlap, r_eff = wall_contacts(np.array([[1.52, 0.0], [-1.0, 0.0]]), Disks([0.5, 0.5], 2.0))
    >>> index.tolist(), [round(float(x), 12) for x in overlap]
    ([0], [0.02])
    """
    positions = np.asarray(positions, dtype=float)
    if disks.kernel.compiled:
        index, s, overlap = jit.wall_overlaps(positions, disks.radii, disks.container_radius)
    else:
        s = np.sqrt(positions[:, 0] ** 2 + positions[:, 1] ** 2)
        overlap = s + disks.radii - disks.container_radius
        index = np.flatnonzero(overlap > 0)
        s, overlap = s[index], overlap[index]
    rho = wall_curvature_radius(disks.container_radius, disks.wall_convention)
    return index, s, overlap, effective_radius(disks.radii[index], rho)


def wall_force(positions, disks: Disks, velocities=None, *, damped=True, energy=False, contacts=None):
    """Force of the circular wall on every disk, ``[n, 2]`` (and its elastic energy if asked).

    The normal is ``n = -r_i/|r_i|``; ``v_n = v_i . n``; ``m_eff = m_i``.  ``contacts``: the
    :func:`wall_contacts` of these positions, if the caller has them already.
    A disk exactly at the centre cannot touch the wall (``Rc > R_i``).

    Examples
    --------
    >>> from oddgrowth.numerics.md.system import Disks
    >>> f = wall_force([[1.52, 0.0], [-1.0, 0.0]], Disks([0.5, 0.5], container_radius=2.0))
    >>> f[0, 0] < 0 and f[0, 1] == 0 and bool((f[1] == 0).all())  # pushes the first disk inwards
    True
    """
    positions = np.asarray(positions, dtype=float)
    idx, s, overlap, r_eff = wall_contacts(positions, disks) if contacts is None else contacts
    forces = np.zeros_like(positions)
    e = 0.0
    if idx.size:
        normal = -positions[idx] / s[:, None]
        v_n = 0.0
        gamma_n = 0.0
        if damped and velocities is not None and disks.gamma_n != 0.0:
            v_n = np.einsum("ij,ij->i", np.asarray(velocities)[idx], normal)
            gamma_n = disks.gamma_n
        f = hertz_force(overlap, r_eff, disks.kn, gamma_n, disks.mass, v_n)
        forces[idx] = f[:, None] * normal
        if energy:
            e = float(np.sum(hertz_energy(overlap, r_eff, disks.kn)))
    if energy:
        return forces, e
    return forces
