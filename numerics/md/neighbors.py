r"""Verlet neighbour list with a skin, built with :class:`scipy.spatial.cKDTree`.

A pair ``(i, j)``, ``i < j``, is a candidate when, at build time,

.. math::  |r_i - r_j| < R_i + R_j + \mathrm{skin}.

**Rebuild criterion (exact).**  A pair missing from the list had
``d_0 >= R_i^0 + R_j^0 + skin``.  After displacements ``u_i`` and radius
changes ``g_i = R_i - R_i^0`` its distance is ``d >= d_0 - |u_i| - |u_j|`` and
it touches only if ``d < R_i + R_j``.  Hence no contact is missed while

.. math::  \max_i |u_i| + \max(0, \max_i g_i) \le \mathrm{skin}/2,

and :func:`needs_rebuild` returns True as soon as this fails.

**Affine rescaling** (the barostat of :mod:`.barostat` rescales all centres with the container
radius).  With ``s`` the ratio of the current length scale (container radius) to the one at build
time, write ``r_i = s (r_i^0 + w_i)``.  A missing pair has ``d >= s (d_0 - |w_i| - |w_j|) >=
s (R_i^0 + R_j^0 + skin) - 2 max_i |r_i - s r_i^0|``, and touches only if ``d < R_i^0 + R_j^0 + 2 max g``.
Since ``(1 - s)(R_i^0 + R_j^0) <= max(0, 1 - s) 2 R_max``, no contact is missed while

.. math::  2 \max_i |r_i - s\, r_i^0| + 2 \max(0, \max_i g_i) + \max(0, 1 - s)\, 2 R_\mathrm{max}
           \le s\, \mathrm{skin},

which is the criterion above for ``s = 1``.  Without it, a compression counts the affine motion
``(1 - s) |r_i|`` of the outer disks (up to ``(1 - s) R_c``) as displacement and rebuilds every few
steps.  The pair list
is sorted by ``(i, j)`` so that its content, and therefore the order of every
force sum, depends only on the positions and radii at build time (this is
what makes a resumed run bitwise identical to an uninterrupted one).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...theory import validate
from . import jit
from .hertz import effective_radius
from .kernel import NUMPY, Kernel
from .result import NonFiniteForceError

__all__ = ["DEFAULT_SKIN", "NeighborList", "brute_force_pairs", "build", "needs_rebuild", "update"]

#: Default skin (length units; ~0.27 of the mean paper radius 0.55): many MD steps between rebuilds
#: in a relaxing packing while the candidate list stays ~1.2 times the contact list (BENCHMARKS.md).
DEFAULT_SKIN = 0.15
#: Centres beyond this are refused by :func:`build` as a diverged relaxation: their squared distances overflow
#: float64 (1e154 squared), where cKDTree fails with an overflow of its own; a disk in a container of the
#: largest N is within about 1e3 of its centre.
MAX_COORDINATE = 1e150


@dataclass(frozen=True, eq=False)
class NeighborList:
    """Candidate pairs plus the per-pair constants the force loop needs.

    Attributes
    ----------
    i, j : int ndarray [m]
        Pair indices, ``i < j``, sorted lexicographically.
    radius_sum, r_eff, sqrt_r_eff : float ndarray [m]
        ``R_i + R_j``, ``R_i R_j/(R_i + R_j)`` and its square root at build time.
    scatter_i, scatter_j : int ndarray [2m]
        ``(2 i, 2 i + 1)`` and ``(2 j, 2 j + 1)`` pair by pair: indices into the flat, interleaved
        ``(x_0, y_0, x_1, ...)`` force array (the memory order of ``forces [n, 2]``).
    reference_positions : ndarray [n, 2]; reference_radii : ndarray [n]
        State at build time (for the rebuild criterion).
    skin : float
    builds : int
        Number of builds so far (diagnostics).
    reference_scale : float
        Length scale (the container radius, for :mod:`.barostat`) at build time; the affine
        criterion of the module docstring compares the current scale with it.  1.0 when unused.
    """

    i: np.ndarray
    j: np.ndarray
    radius_sum: np.ndarray
    r_eff: np.ndarray
    sqrt_r_eff: np.ndarray
    scatter_i: np.ndarray
    scatter_j: np.ndarray
    reference_positions: np.ndarray
    reference_radii: np.ndarray
    skin: float
    builds: int = 1
    reference_scale: float = 1.0

    @property
    def n_pairs(self) -> int:
        return int(self.i.size)

    def to_arrays(self, prefix: str = "nlist_") -> dict:
        """Arrays that reconstruct this list exactly (see :func:`from_arrays`)."""
        return {
            prefix + "i": self.i,
            prefix + "j": self.j,
            prefix + "reference_positions": self.reference_positions,
            prefix + "reference_radii": self.reference_radii,
            prefix + "skin": np.float64(self.skin),
            prefix + "builds": np.int64(self.builds),
            prefix + "reference_scale": np.float64(self.reference_scale),
        }

    @classmethod
    def from_arrays(cls, arrays, prefix: str = "nlist_") -> NeighborList:
        return _assemble(
            np.asarray(arrays[prefix + "i"], dtype=np.int64),
            np.asarray(arrays[prefix + "j"], dtype=np.int64),
            np.array(arrays[prefix + "reference_positions"], dtype=float),
            np.array(arrays[prefix + "reference_radii"], dtype=float),
            float(arrays[prefix + "skin"]),
            int(arrays[prefix + "builds"]),
            # lists saved before the field existed: unknown scale, so an affine check rebuilds once
            float(arrays[prefix + "reference_scale"]) if prefix + "reference_scale" in arrays else float("nan"),
        )


def _interleaved(k):
    """``(2 k_0, 2 k_0 + 1, 2 k_1, 2 k_1 + 1, ...)``."""
    return (2 * k[:, None] + np.arange(2)).ravel()


def _assemble(i, j, positions, radii, skin, builds, reference_scale=1.0):
    positions = positions.copy()
    radii = radii.copy()
    positions.setflags(write=False)
    radii.setflags(write=False)
    r_eff = effective_radius(radii[i], radii[j])
    return NeighborList(
        i=i,
        j=j,
        radius_sum=radii[i] + radii[j],
        r_eff=r_eff,
        sqrt_r_eff=np.sqrt(r_eff),
        scatter_i=_interleaved(i),
        scatter_j=_interleaved(j),
        reference_positions=positions,
        reference_radii=radii,
        skin=skin,
        builds=builds,
        reference_scale=reference_scale,
    )


def build(positions, radii, skin: float = DEFAULT_SKIN, builds: int = 1, *, scale: float = 1.0) -> NeighborList:
    """Build the list for ``positions`` ``[n, 2]`` and ``radii`` ``[n]``; ``scale``: the current length
    scale for the affine criterion (module docstring; 1.0 when unused).

    Examples
    --------
    >>> nl = build([[0.0, 0.0], [1.05, 0.0], [5.0, 0.0]], [0.5, 0.5, 0.5], skin=0.1)
    >>> nl.i.tolist(), nl.j.tolist()
    ([0], [1])
    """
    from scipy.spatial import cKDTree

    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    skin = validate.non_negative("skin", skin)
    if positions.size and not np.abs(positions).max() < MAX_COORDINATE:  # NaN fails the test too
        far = int(np.count_nonzero(~(np.abs(positions) < MAX_COORDINATE).all(axis=1)))
        raise NonFiniteForceError(f"the centres of {far} disks are not finite or beyond {MAX_COORDINATE:g} (the "
                                  "relaxation diverged: a time step above the stability limit?)")
    cutoff = 2.0 * radii.max() + skin
    pairs = cKDTree(positions).query_pairs(cutoff, output_type="ndarray").astype(np.int64)
    if pairs.size:
        i = np.minimum(pairs[:, 0], pairs[:, 1])
        j = np.maximum(pairs[:, 0], pairs[:, 1])
        d = positions[i] - positions[j]
        keep = np.einsum("ij,ij->i", d, d) < (radii[i] + radii[j] + skin) ** 2
        i, j = i[keep], j[keep]
        order = np.lexsort((j, i))
        i, j = i[order], j[order]
    else:
        i = j = np.zeros(0, dtype=np.int64)
    return _assemble(i, j, positions, radii, skin, builds, float(scale))


def needs_rebuild(nlist: NeighborList, positions, radii=None, *, scale: float | None = None,
                  kernel: Kernel = NUMPY) -> bool:
    """True when the exact criterion of the module docstring fails (or n changed).

    ``scale``: the current length scale (container radius) for the affine criterion, compared with
    ``nlist.reference_scale``; None for the plain criterion (``s = 1``).  ``kernel``: the one to compute the
    largest displacement with (the relaxers pass their disks'; the same answer either way).

    Examples
    --------
    >>> nl = build([[0.0, 0.0], [3.0, 0.0]], [0.5, 0.5], skin=0.2, scale=10.0)
    >>> needs_rebuild(nl, [[0.0, 0.0], [2.7, 0.0]])  # a displacement of 0.3 > skin/2
    True
    >>> needs_rebuild(nl, [[0.0, 0.0], [2.97, 0.0]], scale=9.9)  # the same 1 % affine squeeze
    False
    """
    positions = np.asarray(positions)
    if positions.shape != nlist.reference_positions.shape:
        return True
    s = 1.0 if scale is None else float(scale) / nlist.reference_scale
    if not np.isfinite(s):
        return True
    if kernel.compiled:  # the same maximum in one compiled pass
        max_disp = float(np.sqrt(jit.max_norm_squared(positions, s, nlist.reference_positions)))
    else:
        u = positions - s * nlist.reference_positions  # s = 1.0 without a scale: 1.0 * r is r exactly
        max_disp = float(np.sqrt(np.max(u[:, 0] ** 2 + u[:, 1] ** 2))) if u.size else 0.0
    growth = 0.0
    if radii is not None and radii is not nlist.reference_radii:
        growth = max(0.0, float(np.max(np.asarray(radii) - nlist.reference_radii)))
    squeeze = (1.0 - s) * float(np.max(nlist.reference_radii)) if s < 1.0 else 0.0
    return max_disp + growth + squeeze > 0.5 * s * nlist.skin


def update(nlist: NeighborList, positions, radii=None, *, scale: float | None = None,
           kernel: Kernel = NUMPY) -> NeighborList:
    """Return ``nlist`` if still valid, else a fresh list (radii: new ones, or the reference ones).

    ``scale``: the current length scale for the affine criterion (see :func:`needs_rebuild`).
    """
    ref_scale = 1.0 if scale is None else float(scale)
    if radii is not None and radii is not nlist.reference_radii and not np.array_equal(radii, nlist.reference_radii):
        return build(positions, radii, nlist.skin, nlist.builds + 1, scale=ref_scale)
    if needs_rebuild(nlist, positions, scale=scale, kernel=kernel):
        return build(positions, nlist.reference_radii, nlist.skin, nlist.builds + 1, scale=ref_scale)
    return nlist


def brute_force_pairs(positions, radii, skin: float = 0.0):
    """All pairs with ``|r_ij| < R_i + R_j + skin`` by O(n^2) search (test oracle); sorted ``(i, j)``."""
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    i, j = np.triu_indices(positions.shape[0], k=1)
    d = positions[i] - positions[j]
    keep = np.einsum("ij,ij->i", d, d) < (radii[i] + radii[j] + skin) ** 2
    return i[keep].astype(np.int64), j[keep].astype(np.int64)
