r"""Hertzian normal contact between frictionless disks and a circular wall (paper App. D).

The force law is the one LAMMPS computes for ``pair_style granular`` with
``hertz Kn gamma_n damping viscoelastic`` and zero tangential force (also
identical to ``pair_style gran/hertz/history`` without friction).  For a
contact between bodies of radii ``R_i``, ``R_j``:

.. math::

    \delta = R_i + R_j - |r_{ij}|, \qquad
    R_\mathrm{eff} = \frac{R_i R_j}{R_i + R_j}, \qquad
    m_\mathrm{eff} = \frac{m_i m_j}{m_i + m_j},

    F_n = \sqrt{R_\mathrm{eff}\,\delta}\,\big(K_n \delta - \gamma_n m_\mathrm{eff} v_n\big),

on the unit normal ``n = r_ij/|r_ij|`` (``r_ij = r_i - r_j``, force on ``i`` is
``+F_n n``), with ``v_n = (v_i - v_j) . n`` positive when the disks separate.
``F_n`` is not clipped at zero (LAMMPS clips only with ``limit_damping``).
The conservative part derives from the elastic energy

.. math::

    U(\delta) = \tfrac{2}{5} K_n \sqrt{R_\mathrm{eff}}\,\delta^{5/2},
    \qquad K_n\sqrt{R_\mathrm{eff}}\,\delta^{3/2} = -\frac{dU}{d|r_{ij}|},

and its contact stiffness is ``dF/d(delta) = (3/2) K_n sqrt(R_eff delta)``.

**Wall.**  The container is a concave circle of radius ``Rc`` centred at the
origin.  A disk at distance ``s = |r_i|`` overlaps it by
``delta_w = s + R_i - Rc``; the normal points inwards (``n = -r_i/s``) and the
same law applies with ``m_eff = m_i`` (the wall is immobile) and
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

**Pressure.**  The contact-virial pressure of the disk-disk contacts is
``P = (1/(2A)) sum_contacts |F_ij| |r_ij|`` with ``A = pi Rc^2``; the wall
pressure is ``sum_i |F_wall,i| / (2 pi Rc)``.  Both use the elastic force (at
force balance the damping force vanishes).

Naming ladder (kernel -> system -> neighbour list): :func:`hertz_force` is the
force law, :func:`hertz_pair` sums it over explicit pairs (all pairs when
``pairs`` is ``None``, O(n^2), for tests), and :func:`hertz_neighbor_list` sums
it over a :class:`~oddgrowth.numerics.md.neighbors.NeighborList`.  Every
engine calls :func:`effective_radius` and :func:`hertz_force`.

Arrays: ``positions``, ``velocities``, forces ``[n, 2]``; ``radii`` ``[n]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...theory import validate

__all__ = [
    "KN_PAPER",
    "GAMMA_N_PAPER",
    "WALL_CONVENTIONS",
    "Disks",
    "effective_radius",
    "effective_mass",
    "hertz_force",
    "hertz_energy",
    "hertz_stiffness",
    "wall_curvature_radius",
    "hertz_pair",
    "hertz_neighbor_list",
    "wall_force",
    "total_force",
    "elastic_energy",
    "hessian",
    "pressures",
    "contact_numbers",
    "mean_contact_force",
    "max_particle_force",
]

#: Paper App. D: normal force constant and viscoelastic damping constant.
KN_PAPER = 2000.0
GAMMA_N_PAPER = 100.0
#: Signed wall curvature radius in units of ``Rc`` for each convention (see module docstring).
WALL_CONVENTIONS = {"concave": -1.0, "lammps": -2.0}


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
        Wall effective radius, see the module docstring.
    """

    radii: np.ndarray
    container_radius: float
    kn: float = KN_PAPER
    gamma_n: float = GAMMA_N_PAPER
    mass: float = 1.0
    wall_convention: str = "concave"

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
        if self.wall_convention not in WALL_CONVENTIONS:
            raise ValueError(f"wall_convention={self.wall_convention!r} is not one of {sorted(WALL_CONVENTIONS)}")

    @property
    def n(self) -> int:
        return int(self.radii.size)

    def with_container_radius(self, container_radius: float) -> "Disks":
        return Disks(self.radii, container_radius, self.kn, self.gamma_n, self.mass, self.wall_convention)

    def with_radii(self, radii) -> "Disks":
        return Disks(radii, self.container_radius, self.kn, self.gamma_n, self.mass, self.wall_convention)

    def packing_fraction(self) -> float:
        """Disk area over container area, ``sum pi R_i^2 / (pi Rc^2)``."""
        return float(np.sum(self.radii**2) / self.container_radius**2)


# ---------------------------------------------------------------- kernel


def effective_radius(radius_i, radius_j):
    """``R_eff = R_i R_j / (R_i + R_j)``; a negative radius is a concave surface.

    Examples
    --------
    >>> float(effective_radius(0.5, 0.5))
    0.25
    >>> round(float(effective_radius(0.5, -75.0)), 6)  # disk inside a circle of radius 75
    0.503356
    """
    return radius_i * radius_j / (radius_i + radius_j)


def effective_mass(mass_i, mass_j):
    """``m_eff = m_i m_j / (m_i + m_j)``; ``mass_j = inf`` (a wall) gives ``m_i``."""
    mass_j = np.asarray(mass_j, dtype=float)
    return np.where(np.isinf(mass_j), mass_i, mass_i * mass_j / (mass_i + np.where(np.isinf(mass_j), 1.0, mass_j)))


def wall_curvature_radius(container_radius: float, wall_convention: str = "concave") -> float:
    """Signed curvature radius of the wall used in :func:`effective_radius` (``-Rc`` or ``-2 Rc``)."""
    if wall_convention not in WALL_CONVENTIONS:
        raise ValueError(f"wall_convention={wall_convention!r} is not one of {sorted(WALL_CONVENTIONS)}")
    return WALL_CONVENTIONS[wall_convention] * container_radius


def hertz_force(overlap, r_eff, kn, gamma_n=0.0, m_eff=1.0, v_n=0.0):
    """Normal force magnitude ``sqrt(R_eff delta) (Kn delta - gamma_n m_eff v_n)``, 0 without contact.

    Parameters
    ----------
    overlap : array_like
        ``delta`` (length); no contact where ``delta <= 0``.
    r_eff : array_like
        Effective radius (length, > 0).
    kn, gamma_n : float
        Force constant (force / length^2) and damping (1 / (time length^(1/2)) in LAMMPS units).
    m_eff, v_n : array_like
        Effective mass and normal relative velocity (positive when separating).

    Returns
    -------
    ndarray broadcast over the inputs; positive means repulsive.

    Examples
    --------
    >>> float(hertz_force(0.01, 0.25, 2000.0))  # 2000 * sqrt(0.0025) * 0.01
    1.0
    """
    delta = np.maximum(overlap, 0.0)
    return np.sqrt(r_eff * delta) * (kn * delta - gamma_n * m_eff * v_n)


def hertz_energy(overlap, r_eff, kn):
    """Elastic energy ``(2/5) Kn sqrt(R_eff) delta^(5/2)`` = ``(2/5) delta F_el``.

    Examples
    --------
    >>> round(float(hertz_energy(0.01, 0.25, 2000.0)), 12)
    0.004
    """
    delta = np.maximum(overlap, 0.0)
    return 0.4 * delta * hertz_force(delta, r_eff, kn)


def hertz_stiffness(overlap, r_eff, kn):
    """Contact stiffness ``dF/d(delta) = (3/2) Kn sqrt(R_eff delta)`` (0 without contact)."""
    delta = np.maximum(overlap, 0.0)
    return 1.5 * kn * np.sqrt(r_eff * delta)


# ---------------------------------------------------------------- pair sum


def _all_pairs(n: int):
    i, j = np.triu_indices(n, k=1)
    return i, j


def hertz_pair(positions, radii, kn=KN_PAPER, gamma_n=0.0, mass=1.0, velocities=None, pairs=None):
    """Disk-disk forces summed over explicit pairs (all ``i < j`` pairs if ``pairs`` is None).

    The O(n^2) reference implementation (tests, small systems).

    Parameters
    ----------
    positions : array_like [n, 2]
    radii : array_like [n]
    pairs : tuple of int arrays (i, j), optional

    Returns
    -------
    forces : ndarray [n, 2]
        Force on every disk.
    energy : float
        Elastic energy of the contacts.
    """
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    n = positions.shape[0]
    i, j = _all_pairs(n) if pairs is None else (np.asarray(pairs[0]), np.asarray(pairs[1]))
    rij = positions[i] - positions[j]
    dist = np.sqrt(np.einsum("ij,ij->i", rij, rij))
    overlap = radii[i] + radii[j] - dist
    r_eff = effective_radius(radii[i], radii[j])
    normal = rij / dist[:, None]
    v_n = 0.0
    if velocities is not None and gamma_n != 0.0:
        velocities = np.asarray(velocities, dtype=float)
        v_n = np.einsum("ij,ij->i", velocities[i] - velocities[j], normal)
    f = hertz_force(overlap, r_eff, kn, gamma_n, effective_mass(mass, mass), v_n)
    fvec = f[:, None] * normal
    forces = np.zeros((n, 2))
    np.add.at(forces, i, fvec)
    np.add.at(forces, j, -fvec)
    energy = float(np.sum(hertz_energy(overlap, r_eff, kn)))
    return forces, energy


# ---------------------------------------------------------------- neighbour-list version


def _pair_geometry(positions, nlist):
    x = positions[:, 0]
    y = positions[:, 1]
    dx = x[nlist.i] - x[nlist.j]
    dy = y[nlist.i] - y[nlist.j]
    dist = np.sqrt(dx * dx + dy * dy)
    return dx, dy, dist, nlist.radius_sum - dist


def hertz_neighbor_list(positions, disks: Disks, nlist, velocities=None, *, damped=True, energy=False):
    """Disk-disk forces over the candidate pairs of a neighbour list.

    Parameters
    ----------
    positions : ndarray [n, 2]
    disks : Disks
    nlist : NeighborList
        Built for ``disks.radii`` and still valid for ``positions``.
    velocities : ndarray [n, 2], optional
        Needed for the damping term; ignored when ``damped`` is False.
    damped : bool
        Include ``-gamma_n m_eff v_n`` (dynamics) or not (energy minimisers).
    energy : bool
        Also return the elastic energy.

    Returns
    -------
    forces : ndarray [n, 2]; and ``energy`` (float) if requested.
    """
    n = disks.n
    dx, dy, dist, overlap = _pair_geometry(positions, nlist)
    inv = 1.0 / dist
    v_n = 0.0
    gamma_n = 0.0
    if damped and velocities is not None and disks.gamma_n != 0.0:
        vx = velocities[:, 0]
        vy = velocities[:, 1]
        v_n = ((vx[nlist.i] - vx[nlist.j]) * dx + (vy[nlist.i] - vy[nlist.j]) * dy) * inv
        gamma_n = disks.gamma_n
    f = hertz_force(overlap, nlist.r_eff, disks.kn, gamma_n, effective_mass(disks.mass, disks.mass), v_n)
    fr = f * inv
    fx = fr * dx
    fy = fr * dy
    flat = np.bincount(nlist.scatter, weights=np.concatenate((fx, -fx, fy, -fy)), minlength=2 * n)
    forces = np.empty((n, 2))
    forces[:, 0] = flat[:n]
    forces[:, 1] = flat[n:]
    if energy:
        return forces, float(np.sum(hertz_energy(overlap, nlist.r_eff, disks.kn)))
    return forces


def _wall_geometry(positions, disks: Disks):
    s = np.sqrt(positions[:, 0] ** 2 + positions[:, 1] ** 2)
    overlap = s + disks.radii - disks.container_radius
    r_eff = effective_radius(disks.radii, wall_curvature_radius(disks.container_radius, disks.wall_convention))
    return s, overlap, r_eff


def wall_force(positions, disks: Disks, velocities=None, *, damped=True, energy=False):
    """Force of the circular wall on every disk, ``[n, 2]`` (and its elastic energy if asked).

    The normal is ``n = -r_i/|r_i|``; ``v_n = v_i . n``; ``m_eff = m_i``.
    A disk exactly at the centre cannot touch the wall (``Rc > R_i``).
    """
    positions = np.asarray(positions, dtype=float)
    s, overlap, r_eff = _wall_geometry(positions, disks)
    touching = overlap > 0
    forces = np.zeros_like(positions)
    e = 0.0
    if np.any(touching):
        idx = np.flatnonzero(touching)
        normal = -positions[idx] / s[idx, None]
        v_n = 0.0
        gamma_n = 0.0
        if damped and velocities is not None and disks.gamma_n != 0.0:
            v_n = np.einsum("ij,ij->i", np.asarray(velocities)[idx], normal)
            gamma_n = disks.gamma_n
        f = hertz_force(overlap[idx], r_eff[idx], disks.kn, gamma_n, disks.mass, v_n)
        forces[idx] = f[:, None] * normal
        if energy:
            e = float(np.sum(hertz_energy(overlap[idx], r_eff[idx], disks.kn)))
    if energy:
        return forces, e
    return forces


def total_force(positions, disks: Disks, nlist, velocities=None, *, damped=True, energy=False):
    """Disk-disk plus wall force ``[n, 2]`` (and total elastic energy if ``energy``)."""
    if energy:
        fp, ep = hertz_neighbor_list(positions, disks, nlist, velocities, damped=damped, energy=True)
        fw, ew = wall_force(positions, disks, velocities, damped=damped, energy=True)
        return fp + fw, ep + ew
    return hertz_neighbor_list(positions, disks, nlist, velocities, damped=damped) + wall_force(
        positions, disks, velocities, damped=damped
    )


def elastic_energy(positions, disks: Disks, nlist) -> float:
    """Total elastic energy (disk-disk and wall)."""
    return total_force(positions, disks, nlist, damped=False, energy=True)[1]


def max_particle_force(forces) -> float:
    """The convergence measure: ``max_i |F_i|`` (not RMS, not mean)."""
    forces = np.asarray(forces)
    return float(np.sqrt(np.max(forces[:, 0] ** 2 + forces[:, 1] ** 2))) if forces.size else 0.0


# ---------------------------------------------------------------- Hessian, pressure, contacts


def hessian(positions, disks: Disks, nlist):
    """Sparse Hessian of the elastic energy, ``[2n, 2n]`` CSR, dof order ``(x_0..x_{n-1}, y_0..y_{n-1})``.

    For a pair potential ``U(r)`` with ``U' = -F`` and ``U'' = k`` (the contact
    stiffness) the diagonal block is ``k n n^T - (F/r)(I - n n^T)`` and the
    off-diagonal block its negative; for the wall ``U(s)`` with ``U' = +F_w`` the
    block is ``k_w n n^T + (F_w/s)(I - n n^T)``.
    """
    from scipy import sparse

    n = disks.n
    dx, dy, dist, overlap = _pair_geometry(positions, nlist)
    contact = overlap > 0
    i = nlist.i[contact]
    j = nlist.j[contact]
    nx = dx[contact] / dist[contact]
    ny = dy[contact] / dist[contact]
    f = hertz_force(overlap[contact], nlist.r_eff[contact], disks.kn)
    k = hertz_stiffness(overlap[contact], nlist.r_eff[contact], disks.kn)
    t = -f / dist[contact]
    hxx = k * nx * nx + t * (1 - nx * nx)
    hyy = k * ny * ny + t * (1 - ny * ny)
    hxy = (k - t) * nx * ny

    s, w_overlap, w_reff = _wall_geometry(positions, disks)
    wall = np.flatnonzero(w_overlap > 0)
    wnx = positions[wall, 0] / s[wall]
    wny = positions[wall, 1] / s[wall]
    fw = hertz_force(w_overlap[wall], w_reff[wall], disks.kn)
    kw = hertz_stiffness(w_overlap[wall], w_reff[wall], disks.kn)
    tw = fw / s[wall]
    wxx = kw * wnx * wnx + tw * (1 - wnx * wnx)
    wyy = kw * wny * wny + tw * (1 - wny * wny)
    wxy = (kw - tw) * wnx * wny

    ix, iy, jx, jy = i, i + n, j, j + n
    rows = np.concatenate([ix, iy, ix, iy, jx, jy, jx, jy, ix, iy, ix, iy, jx, jy, jx, jy, wall, wall + n, wall, wall + n])
    cols = np.concatenate([ix, iy, iy, ix, jx, jy, jy, jx, jx, jy, jy, jx, ix, iy, iy, ix, wall, wall + n, wall + n, wall])
    data = np.concatenate([hxx, hyy, hxy, hxy, hxx, hyy, hxy, hxy, -hxx, -hyy, -hxy, -hxy, -hxx, -hyy, -hxy, -hxy,
                           wxx, wyy, wxy, wxy])
    return sparse.csr_matrix((data, (rows, cols)), shape=(2 * n, 2 * n))


def pressures(positions, disks: Disks, nlist):
    """Contact-virial pressure and wall pressure (elastic forces).

    Returns
    -------
    (P, P_wall) : tuple of float
        ``P = (1/(2 A)) sum_contacts |F_ij| |r_ij|``, ``A = pi Rc^2``;
        ``P_wall = sum_i |F_wall,i| / (2 pi Rc)``.
    """
    _dx, _dy, dist, overlap = _pair_geometry(positions, nlist)
    f = hertz_force(overlap, nlist.r_eff, disks.kn)
    area = np.pi * disks.container_radius**2
    p_virial = float(np.sum(np.abs(f) * dist) / (2.0 * area))
    _s, w_overlap, w_reff = _wall_geometry(positions, disks)
    p_wall = float(np.sum(hertz_force(w_overlap, w_reff, disks.kn)) / (2.0 * np.pi * disks.container_radius))
    return p_virial, p_wall


def mean_contact_force(positions, disks: Disks, nlist) -> float:
    """Mean elastic force magnitude over the disk-disk contacts (0 if there are none)."""
    _dx, _dy, _dist, overlap = _pair_geometry(positions, nlist)
    contact = overlap > 0
    if not np.any(contact):
        return 0.0
    return float(np.mean(hertz_force(overlap[contact], nlist.r_eff[contact], disks.kn)))


def contact_numbers(positions, disks: Disks, nlist, include_wall: bool = True) -> np.ndarray:
    """Number of contacts (overlap > 0) of every disk, ``[n]`` int."""
    _dx, _dy, _dist, overlap = _pair_geometry(positions, nlist)
    contact = overlap > 0
    z = np.bincount(nlist.i[contact], minlength=disks.n) + np.bincount(nlist.j[contact], minlength=disks.n)
    if include_wall:
        z = z + (_wall_geometry(positions, disks)[1] > 0)
    return z.astype(int)
