r"""Bulk and shear moduli of a relaxed packing from its own linear response (issue 31).

**What is computed.**  A uniform strain ``eps`` (symmetric 2x2, no rotation) is imposed on the packing and
the change of its Cauchy stress (force per length, tension positive,
``sigma = -(1/A) sum_c f_c r_c n_c n_c^T``, so that ``P = -tr(sigma)/2`` is the contact virial of
:mod:`.observables`) is measured after the grains have relaxed to the new equilibrium.  In 2D

.. math::  d\sigma = 2 B\, \tfrac{1}{2}\mathrm{tr}(\epsilon) I + 2 G\, \mathrm{dev}(\epsilon), \qquad
           \nu = \frac{B - G}{B + G},

so ``B = (ds_xx + ds_yy)/4`` for ``eps = I``, ``G = (ds_xx - ds_yy)/4`` for the pure shear
``eps = diag(1, -1)`` and ``G = ds_xy/2`` for the simple shear ``eps_xy = eps_yx = 1``; ``G`` reported is the
mean of the two shears (equal for an isotropic material and for the triangular crystal).

**Linear response (Born minus non-affine).**  For a contact ``c`` between ``i`` and ``j``
(``r = |x_i - x_j|``, ``n = (x_i - x_j)/r``, Hertz force ``f > 0`` repulsive, stiffness ``k = df/d(delta)``:
:mod:`.hertz`), a change ``du`` of the relative position changes its term of ``A sigma`` by

.. math::  dS_c = (k r + f)(n\cdot du)\, n n^T - f\,(du\, n^T + n\, du^T),

(the derivative of ``-(f/r) r r^T``).  The affine part is ``du = eps r n``; with the area change
``dA/A = tr(eps)`` the Born (affine) stress change is ``(1/A) sum_c dS_c(eps r) - tr(eps) sigma``.  The affine
displacement leaves the force ``b = -H u_aff`` on the grains (``H`` the contact Hessian of :mod:`.hessian`,
with its pre-stress term ``-(f/r)(I - n n^T)``); they relax by the non-affine displacement ``u = H^{-1} b``,
solved sparsely (``scipy.sparse.linalg.splu``), and ``du = eps r n + u_i - u_j`` in ``dS_c`` gives the relaxed
response.  For the perfect crystal ``b = 0`` by symmetry (every grain is a centre of inversion).

**The container** is handled by clamping: the grains within :data:`CLAMP_DEPTH` mean diameters of the wall
(every grain touching it among them) follow the affine strain exactly, as if the wall deformed with the strain
and held its layer (a clamped boundary, not the frictionless wall); the wall's own contacts never enter.  The
interior grains relax.  Clamping stiffens the layer next to it, so the stress is measured only in the disk
``r < r_out - EXCLUDE_DEPTH d`` (``d`` the mean diameter); the per-annulus values in the result show the
remaining trend with the distance from the wall.

**Rattlers and floppy modes.**  Free grains with fewer than ``min_contacts`` (:data:`MIN_CONTACTS` = 2)
contacts are removed with their contacts, repeatedly until none is left (a removal can make a neighbour a
rattler); clamped grains are never removed.  A grain with no contact or one (whose force then vanishes at
balance) carries no load.  A grain with two contacts at balance sits on a straight chain and transmits the
chain's longitudinal stiffness ``k``; its transverse mode is soft (stiffness ``-2 f/r``, ~1e-4 of ``k`` at
P = 0.005).  The usual rule ``d + 1 = 3`` removes it and cuts the chain: at N = 2000, P = 0.005 (seed 3) that
changed ``G`` by 1.6 % against the finite strains below, which agree to 7e-4 with the 2-contact grains kept
(``min_contacts=3`` is still available).  The remaining interior Hessian is regularised by ``mu I`` with
``mu =`` :data:`REGULARISATION` times its mean diagonal, so that a zero mode left after the removal cannot
make the factorisation fail; the relative residual of the unregularised system is reported
(``solve_residual``).

**Errors** are over :data:`DEFAULT_SECTORS` equal angular sectors of the measured disk: the stress response of
each sector (the contacts weighted by the fraction of their two grains inside it) gives ``B``, ``G``, ``nu``
per sector; the error is their standard deviation over ``sqrt(sectors)`` (the standard error of the mean over
sub-regions of one packing, which knows nothing of the packing-to-packing scatter).

**Independent check.**  :func:`finite_strain_moduli` imposes strains ``+-e`` affinely, relaxes the interior
grains with the same clamps by Newton's method on the forces of :mod:`.forces` until ``max_i |F_i| < f_tol``,
and takes the central difference of the virial stress of the measured disk: nothing of the linear-response
algebra above enters it.

**The crystal** (:func:`triangular_crystal_moduli`): equal disks on a triangular lattice of bond length ``a``
with contact force ``f`` and stiffness ``k`` have (three bonds per grain of area ``sqrt(3) a^2/2``, the
isotropic sums ``sum n n = 3/2 I``, ``sum n n n n = 3/8 (dd + dd + dd)``)

.. math::  B = \frac{\sqrt{3}}{2}\Big(k + \frac{f}{a}\Big), \qquad
           G = \frac{\sqrt{3}}{4}\Big(k - \frac{3 f}{a}\Big), \qquad P = \frac{\sqrt{3} f}{a}.

Arrays: ``positions`` ``[n, 2]`` (centre of the container at the origin), ``radii`` ``[n]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .hertz import KN_PAPER, effective_radius, hertz_force, hertz_stiffness

__all__ = [
    "CLAMP_DEPTH",
    "DEFAULT_ANNULI",
    "DEFAULT_SECTORS",
    "EXCLUDE_DEPTH",
    "FLOPPY_FRACTION",
    "METHOD",
    "MIN_CONTACTS",
    "REGULARISATION",
    "RESIDUAL_LIMIT",
    "STRAINS",
    "ModuliResult",
    "contact_network",
    "finite_strain_moduli",
    "moduli",
    "moduli_warnings",
    "remove_rattlers",
    "triangular_crystal_moduli",
]

#: Name of the linear-response method (reported in the result).
METHOD = "born-nonaffine-hessian"
#: The unit strains: compression (B), pure shear and simple shear (G).
STRAINS = {
    "compression": np.array([[1.0, 0.0], [0.0, 1.0]]),
    "pure_shear": np.array([[1.0, 0.0], [0.0, -1.0]]),
    "simple_shear": np.array([[0.0, 1.0], [1.0, 0.0]]),
}
#: Grains whose centre is within this many mean diameters of the wall follow the strain affinely (clamped).
#: One diameter holds every grain touching the wall (its centre is within ``R_max < d`` of it) and the layer
#: they form; more clamps more of a small packing for no gain.
CLAMP_DEPTH = 1.0
#: The stress is measured in ``r < r_out - EXCLUDE_DEPTH d``: the clamped layer plus two diameters beside it,
#: where the clamp stiffens the response most (the annuli of the result show what is left).
EXCLUDE_DEPTH = 3.0
#: Fewest contacts of a free grain kept in the network (module docstring: 2 keeps the straight chains that
#: the usual ``d + 1 = 3`` would cut).
MIN_CONTACTS = 2
#: Largest ``min_contacts`` accepted (a disk of the paper's radii has at most ~7 contacts).
MAX_MIN_CONTACTS = 6
#: Tikhonov shift of the interior Hessian, relative to its mean diagonal: far below any physical eigenvalue
#: (the softest modes of the N <= 15000 packings here are >= 1e-6 of the mean diagonal) and far above the
#: round-off of a factorisation (~1e-16), so it changes the moduli by < 1e-6 relative and no zero mode
#: survives as a singular factor.
REGULARISATION = 1e-10
#: Angular sectors (the error) and equal-area annuli (the boundary diagnostic) of the measured disk.
DEFAULT_SECTORS = 8
DEFAULT_ANNULI = 4
#: Fewest sectors that give a spread, most that a packing of ~100 measured grains can fill.
MIN_SECTORS = 2
MAX_SECTORS = 64
MAX_ANNULI = 64
#: Strain of the finite-difference check: ``e d / delta`` (relative overlap change) ~ 1e-4 at P = 2 and
#: ~4e-3 at P = 0.005 (overlap 3e-4 radius); the central difference removes the first nonlinear order.  A
#: packing's weakest contacts (overlaps far below the mean) set the error: at N = 2000, P = 2, e = 1e-5 left
#: 2.4e-4 relative in G (BENCHMARKS.md, bench_moduli).  Round-off: the stress change G e ~ 1e-5 of a stress ~ 2
#: is resolved to ~1e-10 relative.
DEFAULT_FINITE_STRAIN = 1e-6
#: Force tolerance of the finite-strain relaxation: ``f_tol / (G e d)`` bounds the relative stress error;
#: Newton reaches it in a few steps (forces ~1 are resolved to ~1e-15).
DEFAULT_FINITE_F_TOL = 1e-11
#: Newton trials of the finite-strain relaxation before it is declared not converged (it takes 2-10).
MAX_NEWTON_STEPS = 100
#: Levenberg damping of a rejected / accepted trial (relative to the mean diagonal), as in :mod:`.newton`.
LEVENBERG_INCREASE = 10.0
LEVENBERG_DECREASE = 10.0


@dataclass(frozen=True)
class ContactNetwork:
    """The disk-disk contacts of a packing (overlap > 0), each array ``[m]``: grains ``i < j``, distance
    ``dist``, unit normal ``(nx, ny)`` from ``j`` to ``i``, Hertz force ``force`` (> 0 repulsive) and stiffness
    ``stiffness``."""

    i: np.ndarray
    j: np.ndarray
    dist: np.ndarray
    nx: np.ndarray
    ny: np.ndarray
    force: np.ndarray
    stiffness: np.ndarray

    def subset(self, keep) -> ContactNetwork:
        return ContactNetwork(*(getattr(self, name)[keep] for name in
                                ("i", "j", "dist", "nx", "ny", "force", "stiffness")))

    @property
    def m(self) -> int:
        return int(self.i.size)


def contact_network(positions, radii, kn: float = KN_PAPER) -> ContactNetwork:
    """The disk-disk contacts of ``positions`` ``[n, 2]`` with ``radii`` ``[n]`` under the Hertz law of ``kn``.

    Examples
    --------
    >>> net = contact_network(np.array([[-0.49, 0.0], [0.49, 0.0], [3.0, 0.0]]), np.array([0.5, 0.5, 0.5]))
    >>> net.m, float(net.nx[0]), round(float(net.force[0]), 6)
    (1, -1.0, 2.828427)
    """
    from scipy.spatial import cKDTree

    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    pairs = cKDTree(positions).query_pairs(2.0 * float(radii.max()), output_type="ndarray")
    i, j = (pairs[:, 0], pairs[:, 1]) if pairs.size else (np.zeros(0, int), np.zeros(0, int))
    order = np.lexsort((j, i))
    i, j = i[order], j[order]
    d = positions[i] - positions[j]
    dist = np.hypot(d[:, 0], d[:, 1])
    overlap = radii[i] + radii[j] - dist
    touch = overlap > 0
    i, j, d, dist, overlap = i[touch], j[touch], d[touch], dist[touch], overlap[touch]
    r_eff = effective_radius(radii[i], radii[j])
    return ContactNetwork(i, j, dist, d[:, 0] / dist, d[:, 1] / dist, hertz_force(overlap, r_eff, kn),
                          hertz_stiffness(overlap, r_eff, kn))


def remove_rattlers(n: int, net: ContactNetwork, clamped, min_contacts: int = MIN_CONTACTS):
    """Boolean ``[n]``: the grains kept, after removing free grains with fewer than ``min_contacts`` contacts
    among the kept grains, repeatedly (``clamped`` ``[n]`` bool: never removed).

    Examples
    --------
    >>> net = ContactNetwork(*(np.array(v) for v in ([0, 0, 1, 2], [1, 2, 2, 3], [1.0] * 4, [1.0] * 4,
    ...                                               [0.0] * 4, [1.0] * 4, [1.0] * 4)))
    >>> remove_rattlers(4, net, np.array([True, True, False, False]), 3).tolist()  # 3 has one contact, then 2 two
    [True, True, False, False]
    """
    keep = np.ones(n, dtype=bool)
    clamped = np.asarray(clamped, dtype=bool)
    while True:
        live = keep[net.i] & keep[net.j]
        z = np.bincount(net.i[live], minlength=n) + np.bincount(net.j[live], minlength=n)
        drop = keep & ~clamped & (z < min_contacts)
        if not drop.any():
            return keep
        keep &= ~drop


def _force_change(n: int, net: ContactNetwork, du) -> np.ndarray:
    """Force change ``[n, 2]`` on the grains from relative displacements ``du`` ``[m, 2]`` of the contacts:
    ``-(k n n^T - (f/r)(I - n n^T)) du`` on ``i``, the opposite on ``j`` (the Hessian blocks of :mod:`.hessian`)."""
    dn = net.nx * du[:, 0] + net.ny * du[:, 1]
    t = net.force / net.dist
    fx = -(net.stiffness * dn * net.nx - t * (du[:, 0] - dn * net.nx))
    fy = -(net.stiffness * dn * net.ny - t * (du[:, 1] - dn * net.ny))
    out = np.zeros((n, 2))
    np.add.at(out[:, 0], net.i, fx)
    np.add.at(out[:, 1], net.i, fy)
    np.add.at(out[:, 0], net.j, -fx)
    np.add.at(out[:, 1], net.j, -fy)
    return out


def _hessian_free(n: int, net: ContactNetwork, free_index):
    """Contact Hessian restricted to the free grains, CSR ``[2 n_free, 2 n_free]``, dofs ``(x.., y..)``.

    ``free_index`` ``[n]``: the grain's row among the free grains, -1 for a fixed grain.  The blocks are those
    of :func:`~.hessian.hessian` (``k n n^T - (f/r)(I - n n^T)``)."""
    from scipy import sparse

    nf = int(free_index.max()) + 1 if free_index.size else 0
    t = -net.force / net.dist
    hxx = net.stiffness * net.nx**2 + t * (1 - net.nx**2)
    hyy = net.stiffness * net.ny**2 + t * (1 - net.ny**2)
    hxy = (net.stiffness - t) * net.nx * net.ny
    a, b = free_index[net.i], free_index[net.j]
    rows, cols, data = [], [], []

    def add(r, c, values, mask):
        rows.append(r[mask])
        cols.append(c[mask])
        data.append(values[mask])

    for p, q, sign in ((a, a, 1.0), (b, b, 1.0), (a, b, -1.0), (b, a, -1.0)):
        mask = (p >= 0) & (q >= 0)
        add(p, q, sign * hxx, mask)
        add(p + nf, q + nf, sign * hyy, mask)
        add(p, q + nf, sign * hxy, mask)
        add(p + nf, q, sign * hxy, mask)
    return sparse.csr_matrix((np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))),
                             shape=(2 * nf, 2 * nf))


def _stress_terms(net: ContactNetwork, du) -> np.ndarray:
    """``dS_c`` ``[m, 3]`` (xx, yy, xy) of every contact for relative displacements ``du`` ``[m, 2]``."""
    dn = net.nx * du[:, 0] + net.ny * du[:, 1]
    a = (net.stiffness * net.dist + net.force) * dn
    f = net.force
    return np.column_stack((a * net.nx**2 - 2 * f * du[:, 0] * net.nx,
                            a * net.ny**2 - 2 * f * du[:, 1] * net.ny,
                            a * net.nx * net.ny - f * (du[:, 0] * net.ny + net.nx * du[:, 1])))


def _prestress_terms(net: ContactNetwork) -> np.ndarray:
    """``-f r n n^T`` ``[m, 3]`` (xx, yy, xy): each contact's term of ``A sigma``."""
    fr = net.force * net.dist
    return -np.column_stack((fr * net.nx**2, fr * net.ny**2, fr * net.nx * net.ny))


@dataclass(frozen=True)
class _Regions:
    """Membership ``[regions, n]`` (float: 1 inside) and areas ``[regions]`` of the measured disk, its
    sectors and its annuli (row 0: the whole disk)."""

    weights: np.ndarray
    areas: np.ndarray
    sectors: int
    annuli: int
    radius: float


def _cell_areas(positions, inside) -> np.ndarray:
    """Voronoi cell area ``[n]`` of every grain with ``inside`` (0 elsewhere): the area a grain stands for.

    A cell is convex and holds its grain, so its area is the sum over its edges (the ridges of
    :class:`scipy.spatial.Voronoi`) of the triangles they span with the grain.  Cells of grains far from the
    container are bounded; the measured disk keeps more than a diameter away from it."""
    from scipy.spatial import Voronoi

    n = positions.shape[0]
    vor = Voronoi(positions)
    pairs = np.asarray(vor.ridge_points)
    ends = np.array([v for v in vor.ridge_vertices], dtype=int)
    open_ridge = (ends < 0).any(axis=1)
    unbounded = np.zeros(n, dtype=bool)
    unbounded[pairs[open_ridge].ravel()] = True
    bad = np.flatnonzero(unbounded & inside)
    if bad.size:
        raise ValueError(f"grain {int(bad[0])} inside the measured disk has an unbounded Voronoi cell; give a "
                         "larger exclude_depth")
    pairs, ends = pairs[~open_ridge], ends[~open_ridge]
    a, b = vor.vertices[ends[:, 0]], vor.vertices[ends[:, 1]]
    areas = np.zeros(n)
    for side in (0, 1):
        p = positions[pairs[:, side]]
        twice = np.abs((a[:, 0] - p[:, 0]) * (b[:, 1] - p[:, 1]) - (a[:, 1] - p[:, 1]) * (b[:, 0] - p[:, 0]))
        areas += np.bincount(pairs[:, side], weights=0.5 * twice, minlength=n)
    return np.where(inside, areas, 0.0)


def _regions(positions, radius: float, sectors: int, annuli: int) -> _Regions:
    """The measured disk ``r < radius``, its ``sectors`` and its equal-area ``annuli``; each region's area is
    the sum of its grains' Voronoi cells (so that the contacts it counts and the area it divides by belong to
    the same grains: exact for the crystal, where a geometric area would count lattice points)."""
    rho = np.hypot(positions[:, 0], positions[:, 1])
    angle = np.mod(np.arctan2(positions[:, 1], positions[:, 0]), 2 * np.pi)
    inside = rho < radius
    rows = [inside]
    sector = np.minimum((angle / (2 * np.pi / sectors)).astype(int), sectors - 1)
    rows.extend(inside & (sector == s) for s in range(sectors))
    edges = radius * np.sqrt(np.arange(annuli + 1) / annuli)  # equal geometric areas
    rows.extend((rho >= edges[a]) & (rho < edges[a + 1]) for a in range(annuli))
    weights = np.array(rows, dtype=float)
    cells = _cell_areas(positions, inside)
    return _Regions(weights, weights @ cells, sectors, annuli, radius)


def _region_stress(regions: _Regions, net: ContactNetwork, terms) -> np.ndarray:
    """``(1/A_region) sum_c w_c terms_c`` ``[regions, 3]``, ``w_c`` the mean membership of the two grains."""
    w = 0.5 * (regions.weights[:, net.i] + regions.weights[:, net.j])
    return (w @ terms) / regions.areas[:, None]


def _moduli_of(response: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(B, G, nu)`` per region from the stress changes ``[regions, 3]`` of the three unit strains."""
    c, p, s = response["compression"], response["pure_shear"], response["simple_shear"]
    bulk = (c[:, 0] + c[:, 1]) / 4.0
    shear = 0.5 * ((p[:, 0] - p[:, 1]) / 4.0 + s[:, 2] / 2.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        nu = (bulk - shear) / (bulk + shear)
    return bulk, shear, nu


@dataclass(frozen=True)
class ModuliResult:
    """Moduli of one packing (force per length; ``Kn`` units of the run).

    Attributes
    ----------
    B, G, nu : float
        Bulk and shear modulus and ``nu = (B - G)/(B + G)`` of the measured disk.
    B_err, G_err, nu_err : float
        Standard error over the angular sectors (module docstring).
    B_affine, G_affine : float
        The Born (affine) values, before the non-affine relaxation.
    G_pure_shear, G_simple_shear : float
        The two shears whose mean is ``G`` (their difference measures anisotropy).
    pressure : float
        Contact-virial pressure of the measured disk, ``-tr(sigma)/2``.
    method : str
        :data:`METHOD` or ``"finite-strain"``.
    n_grains, n_clamped, n_free, n_rattlers, n_measured : int
        Grains of the packing, clamped at the wall, relaxing, removed as rattlers, in the measured disk.
    measure_radius, clamp_radius : float
        Radius of the measured disk and inner radius of the clamped layer (length).
    sectors, annuli : dict
        Per region ``{"B": [...], "G": [...], "nu": [...]}``; annuli also ``"r_inner"``, ``"r_outer"``.
    solve_residual : float
        ``|H u - b| / |b|`` of the non-affine solve without the regularisation (NaN for finite strain).
    negative_modes : int
        Negative eigenvalues of the regularised interior Hessian (its inertia; -1: not known, finite strain).
    warnings : tuple of str
        One line per reason not to read the numbers as a solid's moduli (:func:`moduli_warnings`).
    """

    B: float
    G: float
    nu: float
    B_err: float
    G_err: float
    nu_err: float
    B_affine: float
    G_affine: float
    G_pure_shear: float
    G_simple_shear: float
    pressure: float
    method: str
    n_grains: int
    n_clamped: int
    n_free: int
    n_rattlers: int
    n_measured: int
    n_contacts: int
    measure_radius: float
    clamp_radius: float
    sectors: dict = field(repr=False)
    annuli: dict = field(repr=False)
    solve_residual: float = float("nan")
    negative_modes: int = -1
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        """JSON-ready dict: the attributes, ``B``/``G``/``nu`` first and their errors beside them."""
        keys = ("B", "B_err", "G", "G_err", "nu", "nu_err", "B_affine", "G_affine", "G_pure_shear",
                "G_simple_shear", "pressure", "method", "n_grains", "n_clamped", "n_free", "n_rattlers",
                "n_measured", "n_contacts", "measure_radius", "clamp_radius", "solve_residual", "negative_modes",
                "warnings", "sectors", "annuli")
        out = {key: getattr(self, key) for key in keys}
        out["warnings"] = list(self.warnings)
        return out


#: A relaxed modulus below this fraction of the affine bulk modulus: the packing is (nearly) floppy, e.g.
#: unjammed by growth (measured: N = 2000, P = 0.005 seed 2 grown to P = 2e-6 gave B, G = -4e-3, -4e-5 of it;
#: the jammed packings give G >= 0.02 of it at P = 0.005).
FLOPPY_FRACTION = 1e-3
#: A non-affine solve whose residual exceeds this (relative) is not trusted (jammed packings: 9e-10 to 4e-9;
#: the unjammed one above: 3e-8).
RESIDUAL_LIMIT = 1e-6


def moduli_warnings(bulk: float, shear: float, bulk_affine: float, residual: float,
                    negative_modes: int = 0) -> tuple[str, ...]:
    """Warnings for moduli ``bulk``, ``shear`` (affine bulk ``bulk_affine``), the solve's ``residual`` and the
    interior Hessian's ``negative_modes``.

    A few negative modes are common near jamming (1-2 at P = 0.005 in N = 2000 and 15000: single grains whose
    pre-stress term ``-f/r`` outweighs their stiffness sideways, ~1e-6 of the mean diagonal) and harmless when
    the strain does not drive them (the finite strains agree there); they are named when the moduli are not
    positive, where they are the likely cause.

    Examples
    --------
    >>> moduli_warnings(100.0, 10.0, 115.0, 1e-10)
    ()
    >>> moduli_warnings(-1e-4, -1e-5, 0.9, 1e-9)[0][:45]
    'B=-0.0001, G=-1e-05: not both > 0.001 x the a'
    """
    out = []
    if not (bulk > FLOPPY_FRACTION * bulk_affine and shear > FLOPPY_FRACTION * bulk_affine):
        out.append(f"B={bulk:.3g}, G={shear:.3g}: not both > {FLOPPY_FRACTION:g} x the affine B={bulk_affine:.3g}; "
                   "the packing is not rigid (unjammed or floppy: see its pressure and rattlers), so these are not "
                   "a solid's moduli")
        if negative_modes > 0:
            out.append(f"the interior Hessian has {negative_modes} negative eigenvalues: the relaxed state is a "
                       "saddle, not a minimum, along them (relax it further, or it is about to rearrange)")
    if residual > RESIDUAL_LIMIT:
        out.append(f"the non-affine solve has a relative residual {residual:.2g} > {RESIDUAL_LIMIT:g}: floppy modes "
                   "are driven by the strain; the moduli are unreliable")
    return tuple(out)


def _check_packing(positions, radii, container_radius):
    from ...theory import validate

    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    if positions.ndim != 2 or positions.shape[1] != 2:
        raise ValueError(f"positions has shape {positions.shape}; it must be [n, 2]")
    if radii.shape != (positions.shape[0],):
        raise ValueError(f"radii has shape {radii.shape}; it must be [n] = [{positions.shape[0]}]")
    if not np.all(np.isfinite(positions)):
        raise ValueError("positions contain NaN or inf")
    if not (np.all(np.isfinite(radii)) and radii.size and radii.min() > 0):
        raise ValueError("radii must be finite and > 0")
    container_radius = validate.positive("r_out", container_radius)
    return positions, radii, container_radius


def _check_count(name: str, value, minimum: int, maximum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not minimum <= value <= maximum:
        raise ValueError(f"{name}={value!r} must be an integer in [{minimum}, {maximum}]")
    return int(value)


def _setup(positions, radii, container_radius, kn, clamp_depth, exclude_depth, sectors, annuli):
    from ...theory import validate

    positions, radii, container_radius = _check_packing(positions, radii, container_radius)
    kn = validate.positive("Kn", kn)
    clamp_depth = validate.positive("clamp_depth", clamp_depth)
    exclude_depth = validate.positive("exclude_depth", exclude_depth)
    if exclude_depth < clamp_depth:
        raise ValueError(f"exclude_depth={exclude_depth!r} must be >= clamp_depth={clamp_depth!r} (the measured "
                         "disk must not reach into the clamped layer)")
    sectors = _check_count("sectors", sectors, MIN_SECTORS, MAX_SECTORS)
    annuli = _check_count("annuli", annuli, 1, MAX_ANNULI)
    n = radii.size
    diameter = 2.0 * float(np.mean(radii))
    rho = np.hypot(positions[:, 0], positions[:, 1])
    clamp_radius = container_radius - clamp_depth * diameter
    measure_radius = container_radius - exclude_depth * diameter
    if measure_radius <= diameter:
        raise ValueError(f"r_out={container_radius!r} leaves no interior to measure: the measured disk "
                         f"r < r_out - {exclude_depth:g} d = {measure_radius:.3g} is less than one mean diameter "
                         f"d = {diameter:.3g}; give a larger packing or a smaller exclude_depth")
    clamped = (rho > clamp_radius) | (rho + radii > container_radius)
    regions = _regions(positions, measure_radius, sectors, annuli)
    if np.any(regions.weights[1:].sum(axis=1) == 0):
        raise ValueError(f"sectors={sectors}, annuli={annuli} leave a region of the measured disk (radius "
                         f"{measure_radius:.3g}) without grains; give fewer")
    net = contact_network(positions, radii, kn)
    return positions, radii, container_radius, n, clamped, clamp_radius, regions, net


def _result(method, response, affine, pressure, regions, n, clamped, kept, net, clamp_radius,
            residual=float("nan"), negative=-1) -> ModuliResult:
    bulk, shear, nu = _moduli_of(response)
    b_aff, g_aff, _ = _moduli_of(affine)
    s = slice(1, 1 + regions.sectors)
    a = slice(1 + regions.sectors, 1 + regions.sectors + regions.annuli)
    root = math.sqrt(regions.sectors)

    def err(values):
        return float(np.std(values[s], ddof=1) / root)

    pure = (response["pure_shear"][0, 0] - response["pure_shear"][0, 1]) / 4.0
    simple = response["simple_shear"][0, 2] / 2.0
    edges = regions.radius * np.sqrt(np.arange(regions.annuli + 1) / regions.annuli)
    return ModuliResult(
        B=float(bulk[0]), G=float(shear[0]), nu=float(nu[0]), B_err=err(bulk), G_err=err(shear), nu_err=err(nu),
        B_affine=float(b_aff[0]), G_affine=float(g_aff[0]), G_pure_shear=float(pure), G_simple_shear=float(simple),
        pressure=float(pressure), method=method, n_grains=n, n_clamped=int(clamped.sum()),
        n_free=int((kept & ~clamped).sum()), n_rattlers=int((~kept).sum()),
        n_measured=int(regions.weights[0].sum()), n_contacts=net.m, measure_radius=float(regions.radius),
        clamp_radius=float(clamp_radius),
        sectors={"B": bulk[s].tolist(), "G": shear[s].tolist(), "nu": nu[s].tolist()},
        annuli={"r_inner": edges[:-1].tolist(), "r_outer": edges[1:].tolist(), "B": bulk[a].tolist(),
                "G": shear[a].tolist(), "nu": nu[a].tolist()},
        solve_residual=float(residual),
        negative_modes=int(negative),
        warnings=moduli_warnings(float(bulk[0]), float(shear[0]), float(b_aff[0]), float(residual), int(negative)))


def moduli(positions, radii, r_out: float, *, kn: float = KN_PAPER, clamp_depth: float = CLAMP_DEPTH,
           exclude_depth: float = EXCLUDE_DEPTH, sectors: int = DEFAULT_SECTORS,
           annuli: int = DEFAULT_ANNULI, min_contacts: int = MIN_CONTACTS) -> ModuliResult:
    """Bulk and shear moduli and Poisson ratio of a relaxed packing: Born minus non-affine (module docstring).

    Parameters
    ----------
    positions : array_like [n, 2]
        Relaxed centres, the container's centre at the origin.
    radii : array_like [n]
    r_out : float
        Container radius.
    kn : float
        Hertz constant (:data:`~.hertz.KN_PAPER`).
    clamp_depth, exclude_depth : float
        Depth of the clamped layer and of the unmeasured rim, in mean diameters (:data:`CLAMP_DEPTH`,
        :data:`EXCLUDE_DEPTH`; ``exclude_depth >= clamp_depth``).
    sectors, annuli : int
        Angular sectors (the errors) and equal-area annuli (the profile) of the measured disk.
    min_contacts : int
        Free grains with fewer contacts are removed as rattlers (:data:`MIN_CONTACTS`; 0 removes none).

    Returns
    -------
    ModuliResult

    Examples
    --------
    >>> from oddgrowth.numerics.md.moduli import _crystal
    >>> pos, radii, rc = _crystal(12, overlap=0.01)
    >>> res = moduli(pos, radii, rc, clamp_depth=2.0, sectors=4)  # two layers: the patch's edge is unbalanced
    >>> bulk, shear, _ = triangular_crystal_moduli(1.5 * 2000 * np.sqrt(0.25 * 0.01), 2000 * 0.05 * 0.01, 0.99)
    >>> round(float(res.B / bulk), 6), round(float(res.G / shear), 6), res.n_rattlers
    (1.0, 1.0, 0)
    """
    from scipy import sparse
    from scipy.sparse.linalg import splu

    positions, radii, _r_out, n, clamped, clamp_radius, regions, net = _setup(
        positions, radii, r_out, kn, clamp_depth, exclude_depth, sectors, annuli)
    min_contacts = _check_count("min_contacts", min_contacts, 0, MAX_MIN_CONTACTS)
    kept = remove_rattlers(n, net, clamped, min_contacts)
    net = net.subset(kept[net.i] & kept[net.j])
    free = kept & ~clamped
    free_index = np.full(n, -1)
    free_index[free] = np.arange(int(free.sum()))
    nf = int(free.sum())
    h = _hessian_free(n, net, free_index)
    lu = None
    if nf:
        mu = REGULARISATION * float(np.mean(np.abs(h.diagonal()))) if h.nnz else 1.0
        lu = splu((h + mu * sparse.identity(2 * nf, format="csr")).tocsc(), permc_spec="MMD_AT_PLUS_A",
                  diag_pivot_thresh=0.0, options={"SymmetricMode": True})
        negative = _negative_modes(lu)
    else:
        negative = 0
    prestress = _region_stress(regions, net, _prestress_terms(net))
    rvec = np.column_stack((net.nx * net.dist, net.ny * net.dist))
    response, affine, residuals = {}, {}, []
    for name, eps in STRAINS.items():
        du = rvec @ eps.T
        area_term = np.trace(eps) * prestress
        affine[name] = _region_stress(regions, net, _stress_terms(net, du)) - area_term
        if lu is not None:
            b = _force_change(n, net, du)[free]
            rhs = np.concatenate((b[:, 0], b[:, 1]))
            sol = lu.solve(rhs)
            norm = float(np.linalg.norm(rhs))
            residuals.append(float(np.linalg.norm(h @ sol - rhs)) / norm if norm > 0 else 0.0)
            u = np.zeros((n, 2))
            u[free, 0], u[free, 1] = sol[:nf], sol[nf:]
            du = du + u[net.i] - u[net.j]
        response[name] = _region_stress(regions, net, _stress_terms(net, du)) - area_term
    pressure = -0.5 * (prestress[0, 0] + prestress[0, 1])
    return _result(METHOD, response, affine, pressure, regions, n, clamped, kept, net, clamp_radius,
                   max(residuals) if residuals else 0.0, negative)


def _negative_modes(lu) -> int:
    """Eigenvalues of the factorised symmetric matrix below zero, from the signs of the pivots (Sylvester's law of
    inertia: a symmetric factorisation ``P A P^T = L D L^T`` without pivoting has ``U = D L^T``); -1 when SuperLU
    permuted rows and columns differently (then the pivots do not give the inertia)."""
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return -1
    return int(np.count_nonzero(lu.U.diagonal() < 0))


class FiniteStrainError(ArithmeticError):
    """The relaxation of :func:`finite_strain_moduli` did not reach ``f_tol``."""


def _virial(positions, radii, kn, regions) -> tuple[ContactNetwork, np.ndarray]:
    net = contact_network(positions, radii, kn)
    return net, _region_stress(regions, net, _prestress_terms(net))


def _relax_clamped(positions, radii, kn, free, f_tol: float) -> np.ndarray:
    """Minimise the elastic energy over the free grains, the others held, until ``max_i |F_i| < f_tol`` over the
    free ones: Levenberg-damped Newton steps ``(H + mu I) p = F`` accepted when the energy does not rise beyond
    round-off (:data:`~.fire.ENERGY_RTOL`), ``mu`` divided by :data:`LEVENBERG_DECREASE` on success and
    multiplied by :data:`LEVENBERG_INCREASE` on rejection (so a contact that opens or closes within a step cannot
    make the iteration oscillate, as plain Newton did at P = 0.005).

    Forces, energy and Hessian from :mod:`.forces` and :mod:`.hessian` (no wall: the free grains do not reach it)."""
    from scipy import sparse
    from scipy.sparse.linalg import spsolve

    from . import neighbors
    from .fire import ENERGY_RTOL
    from .forces import Disks, hertz_neighbor_list
    from .hessian import hessian
    from .kernel import NUMPY

    rho = np.hypot(positions[:, 0], positions[:, 1])
    disks = Disks(radii, container_radius=2.0 * float(rho.max() + radii.max()) + 1.0, kn=kn, gamma_n=0.0,
                  kernel=NUMPY)
    index = np.flatnonzero(free)
    dof = np.concatenate((index, index + radii.size))
    k = index.size

    def evaluate(x):
        nlist = neighbors.build(x, radii)
        force, energy = hertz_neighbor_list(x, disks, nlist, damped=False, energy=True)
        worst = float(np.sqrt(np.max(np.sum(force[free] ** 2, axis=1)))) if k else 0.0
        return nlist, force, energy, worst

    x = np.array(positions, dtype=float)
    nlist, force, energy, worst = evaluate(x)
    mu_scale = REGULARISATION
    for _step in range(MAX_NEWTON_STEPS):
        if worst < f_tol:
            return x
        h = hessian(x, disks, nlist)[dof][:, dof]
        mu = mu_scale * float(np.mean(np.abs(h.diagonal())))
        g = np.concatenate((force[:, 0], force[:, 1]))[dof]
        step = spsolve((h + mu * sparse.identity(h.shape[0], format="csr")).tocsc(), g)
        trial = x.copy()
        trial[index, 0] += step[:k]
        trial[index, 1] += step[k:]
        t_nlist, t_force, t_energy, t_worst = evaluate(trial)
        if np.all(np.isfinite(step)) and t_energy <= energy + ENERGY_RTOL * abs(energy):
            x, nlist, force, energy, worst = trial, t_nlist, t_force, t_energy, t_worst
            mu_scale = max(mu_scale / LEVENBERG_DECREASE, REGULARISATION)
        else:
            mu_scale *= LEVENBERG_INCREASE
    raise FiniteStrainError(f"the clamped relaxation did not reach f_tol={f_tol:g} in {MAX_NEWTON_STEPS} Newton "
                            f"steps (max |F| = {worst:.3g})")


def finite_strain_moduli(positions, radii, r_out: float, *, kn: float = KN_PAPER,
                         strain: float = DEFAULT_FINITE_STRAIN, f_tol: float = DEFAULT_FINITE_F_TOL,
                         clamp_depth: float = CLAMP_DEPTH, exclude_depth: float = EXCLUDE_DEPTH,
                         sectors: int = DEFAULT_SECTORS, annuli: int = DEFAULT_ANNULI) -> ModuliResult:
    """The moduli of :func:`moduli` by finite strains ``+-strain``, each relaxed to ``f_tol`` (module docstring).

    The same clamped layer and measured disk as :func:`moduli`; the reference state is relaxed with the clamps
    first.  Rattlers are not removed (they relax with the rest and carry no force); ``n_rattlers`` is 0.
    Costs a few sparse factorisations per strain: for small packings (tests, checks).
    """
    from ...theory import validate

    positions, radii, _r_out, n, clamped, clamp_radius, regions, _net = _setup(
        positions, radii, r_out, kn, clamp_depth, exclude_depth, sectors, annuli)
    strain = validate.positive("strain", strain)
    f_tol = validate.positive("f_tol", f_tol)
    free = ~clamped
    reference = _relax_clamped(positions, radii, kn, free, f_tol)
    net0, sigma0 = _virial(reference, radii, kn, regions)
    response, affine = {}, {}
    for name, eps in STRAINS.items():
        sides, sides_affine = [], []
        for sign in (1.0, -1.0):
            deform = np.eye(2) + sign * strain * eps
            moved = reference @ deform.T
            area = abs(float(np.linalg.det(deform)))
            sides_affine.append(_virial(moved, radii, kn, regions)[1] / area)
            relaxed = _relax_clamped(moved, radii, kn, free, f_tol)
            sides.append(_virial(relaxed, radii, kn, regions)[1] / area)
        response[name] = (sides[0] - sides[1]) / (2.0 * strain)
        affine[name] = (sides_affine[0] - sides_affine[1]) / (2.0 * strain)
    pressure = -0.5 * (sigma0[0, 0] + sigma0[0, 1])
    return _result("finite-strain", response, affine, pressure, regions, n, clamped, np.ones(n, dtype=bool),
                   net0, clamp_radius)


def triangular_crystal_moduli(stiffness: float, force: float, bond: float) -> tuple[float, float, float]:
    """``(B, G, P)`` of a triangular crystal of bond length ``bond`` whose contacts carry ``force`` (> 0
    repulsive) with stiffness ``stiffness`` (module docstring): ``B = sqrt(3)/2 (k + f/a)``,
    ``G = sqrt(3)/4 (k - 3 f/a)``, ``P = sqrt(3) f/a``.

    Examples
    --------
    >>> [round(v, 6) for v in triangular_crystal_moduli(4.0, 0.0, 1.0)]  # a spring network: lambda = mu
    [3.464102, 1.732051, 0.0]
    """
    root3 = math.sqrt(3.0)
    return (root3 / 2.0 * (stiffness + force / bond), root3 / 4.0 * (stiffness - 3.0 * force / bond),
            root3 * force / bond)


def _crystal(rows: int, overlap: float, radius: float = 0.5):
    """A hexagonal patch of a triangular crystal of equal disks (bond ``2 radius - overlap``) centred at a grain,
    ``rows`` lattice spacings across its radius, in a container touching its outermost grains: ``(positions,
    radii, r_out)``.  For tests and examples."""
    bond = 2.0 * radius - overlap
    k = np.arange(-2 * rows, 2 * rows + 1)
    a, b = np.meshgrid(k, k)
    x = bond * (a + 0.5 * b)
    y = bond * (math.sqrt(3.0) / 2.0) * b
    pos = np.column_stack((x.ravel(), y.ravel()))
    pos = pos[np.hypot(pos[:, 0], pos[:, 1]) <= rows * bond + 1e-9]
    r_out = float(np.hypot(pos[:, 0], pos[:, 1]).max()) + radius
    return pos, np.full(len(pos), radius), r_out
