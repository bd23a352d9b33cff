r"""Hertzian normal contact law between frictionless disks (paper App. D): the kernel.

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

Naming ladder (kernel -> system -> neighbour list): :func:`hertz_force` is the
force law, :func:`hertz_pair` sums it over explicit pairs (all pairs when
``pairs`` is ``None``, O(n^2), the reference for tests), and
:func:`oddgrowth.numerics.md.forces.hertz_neighbor_list` sums it over a
neighbour list.  Every engine (disk-disk and wall, numpy and LAMMPS) calls
:func:`effective_radius` and :func:`hertz_force`.

Arrays: ``positions``, ``velocities``, forces ``[n, 2]``; ``radii`` ``[n]``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "GAMMA_N_PAPER",
    "KN_PAPER",
    "effective_mass",
    "effective_radius",
    "hertz_energy",
    "hertz_force",
    "hertz_force_rooted",
    "hertz_pair",
    "hertz_stiffness",
]

#: Paper App. D: normal force constant and viscoelastic damping constant.
KN_PAPER = 2000.0
GAMMA_N_PAPER = 100.0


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
    """``m_eff = m_i m_j / (m_i + m_j)``; ``mass_j = inf`` (a wall) gives ``m_i``.

    Examples
    --------
    >>> float(effective_mass(1.0, 1.0)), float(effective_mass(2.0, float("inf")))
    (0.5, 2.0)
    """
    mass_j = np.asarray(mass_j, dtype=float)
    return np.where(np.isinf(mass_j), mass_i, mass_i * mass_j / (mass_i + np.where(np.isinf(mass_j), 1.0, mass_j)))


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


def hertz_force_rooted(delta, sqrt_r_eff, kn):
    """``(sqrt(R_eff delta), Kn delta sqrt(R_eff delta))``: the contact factor and elastic force of
    :func:`hertz_force` for ``delta >= 0`` (clipped already), from a precomputed ``sqrt(R_eff)``; the
    damping term of :func:`hertz_force` is ``-factor * gamma_n m_eff v_n``.  For the pair-force kernel.

    Examples
    --------
    >>> root, f = hertz_force_rooted(np.array([0.01]), np.sqrt([0.25]), 2000.0)
    >>> float(root[0]), float(f[0]) == float(hertz_force(0.01, 0.25, 2000.0))
    (0.05, True)
    """
    root = np.sqrt(delta)
    root *= sqrt_r_eff
    force = kn * delta
    force *= root
    return root, force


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
    """Contact stiffness ``dF/d(delta) = (3/2) Kn sqrt(R_eff delta)`` (0 without contact).

    Examples
    --------
    >>> float(hertz_stiffness(0.01, 0.25, 2000.0))  # 1.5 * 2000 * 0.05
    150.0
    """
    delta = np.maximum(overlap, 0.0)
    return 1.5 * kn * np.sqrt(r_eff * delta)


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

    Examples
    --------
    >>> f, e = hertz_pair([[-0.49, 0.0], [0.49, 0.0]], [0.5, 0.5])
    >>> [round(float(x), 6) for x in f[:, 0]], round(e, 9)
    ([-2.828427, 2.828427], 0.022627417)
    """
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    n = positions.shape[0]
    i, j = np.triu_indices(n, k=1) if pairs is None else (np.asarray(pairs[0]), np.asarray(pairs[1]))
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
