"""Angle-averaged displacement profiles from particle data (paper App. D, last paragraph).

Each particle's displacement ``d = x_after - x_before`` is decomposed at its
position *before* growth, relative to the growth centre ``c``:
``d_r = d . e_r``, ``d_theta = d . e_theta`` with ``e_r = (x_before - c)/|x_before - c|``
and ``e_theta = (-e_r_y, e_r_x)``.  Particles with ``|x_before - c| > r_out``
are dropped (and counted).  Radial bins of equal width on ``[0, r_out]`` (the
default) or given edges; each bin reports the mean ``d_r``, ``d_theta``, their
naive standard errors (grains treated as independent), the particle count and
the mean radius of its particles (where the model is evaluated: ``d`` varies
across a bin, and the mean radius is where a linear variation averages to the
bin mean).

**Every grain is kept.**  A bin with fewer than :data:`MIN_BIN_COUNT` particles is merged with its
outer neighbours until the merged bin holds at least that many (:func:`merge_sparse_bins`; a sparse
last bin joins the one inside it), instead of being dropped (``sparse="drop"``, the rule before issue
32, is still available).  Equal-width bins hold ``N (2k + 1) (w / r_out)^2`` grains, so the inner bins
are always the sparse ones: 50 bins on ``[0, r_out - d]`` dropped 6 bins at N = 2000 (1.5 % of the grains,
no data at ``r < 2.1``: tests/data/fits/md_P2_R6_s1.npz) and 28 of 50 at N = 500 (31 % of the grains, no
data at ``r < 5.5`` of ``r_out = 13.6``: md_N500_P2_R6_s1.npz).  On 30 synthetic N = 500 packings with swirls
(elastic, nu = 0.35) the rms error of the fitted nu fell from 0.060 (dropped) to 0.041 (merged; a minimum
of 20 or 40 grains instead of 10: 0.041, 0.043), of the even model's nu from 0.55 to 0.43.  Merging changes
nothing where every bin is populated (the same edges, the same numbers, bit for bit), and elsewhere only the
inner bins, which become wider.

Naive errors are too small: non-affine displacements of jammed packings are
correlated over many grains (swirls), so :func:`sector_bootstrap` resamples
whole angular sectors (with replacement) and recomputes the bin means; the
spread of the replicates is the error the fitter uses for model selection.

**The sector grid does not depend on the frame.**  Sectors fixed in the lab frame made the errors
depend on how the data happen to be oriented (md_P0.005_R6_s1 of tests/data/fits, rotated about its
centre through 0, 1, ..., 44 degrees: tangential amplitude/error from 0.91 to 1.67, a bin's bootstrap
error of ``d_theta`` moving by up to 62 %, of ``d_r`` by up to 75 %).  So the grid is tied to the
particles and averaged over its rotations (:func:`sector_grids`):

- *anchor*: the phase ``phi_0 = arg(sum_j exp(i n theta_j)) / n`` of the ``n``-fold angular moment
  of the positions before growth (``n`` sectors).  A rotation of the data by ``alpha`` moves it by
  ``alpha`` and a mirror image negates it (both exactly, by construction), so the sectors turn and
  flip with the data.  It is computed from the positions alone, never from the displacements, so
  it cannot steer sector boundaries towards or away from features of the response; for a
  disordered packing it is the phase of a random walk of ``N`` unit steps.
- *rotations*: :data:`SECTOR_ROTATIONS` grids, offset from the anchor by ``k w / M``
  (``w = 2 pi / n``, ``k = 0 ... M - 1``).  Which offset is "the" grid is arbitrary; averaging over
  them removes that arbitrariness instead of freezing one choice (the jackknife variance is the mean
  over the grids; bootstrap replicate ``b`` uses grid ``b mod M``), without changing what the errors
  estimate: each grid's estimate has the same expectation.

Particles are assigned to ``n M`` fine wedges of width ``w / M`` from the anchor; grid ``k``'s sector
of a particle is ``floor((wedge - k) / M) mod n``, integer arithmetic, so that a mirror image
(``theta -> -theta``, wedge ``q -> -1 - q``) maps the partition of grid ``k`` exactly onto that of grid
``-k mod M``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..defaults import DEFAULT_BINS, DEFAULT_BOOTSTRAP, MIN_BIN_COUNT

__all__ = [
    "DEFAULT_BINS",
    "DEFAULT_BOOTSTRAP",
    "DEFAULT_SECTORS",
    "MIN_BIN_COUNT",
    "SECTOR_ROTATIONS",
    "SPARSE_BINS",
    "ParticleDisplacements",
    "Profile",
    "merge_sparse_bins",
    "radial_components",
    "radial_profile",
    "sector_anchor",
    "sector_bootstrap",
    "sector_grids",
    "sector_sums",
    "wedge_sums",
]


#: What :func:`radial_profile` does with a bin of fewer than ``min_count`` particles: ``"merge"`` it with its
#: outer neighbours (the default: every grain is used) or ``"drop"`` it (its grains unused; the rule before
#: issue 32).
SPARSE_BINS = ("merge", "drop")

#: Default number of angular sectors for the bootstrap: wide enough (45 deg, ~60 grain diameters at
#: r_out = 75, ~8 at r = 10) to contain a swirl, many enough to resample.  On the synthetic swirl model
#: of the tests (Gaussian vortices of radius 6) the bootstrap recovers ~70 % of the true scatter of the
#: bin means (16 sectors: ~63 %), against ~15 % for the naive errors: a known, documented underestimate.
DEFAULT_SECTORS = 8

#: Rotations of the sector grid averaged over (module docstring).  Measured on the four packings of
#: tests/data/fits: as the anchor is moved through 72 offsets in one sector width, the jackknife error of
#: the tangential amplitude spans 12-56 % of its rms value with one grid, 1.0-4.2 % with the mean over 8
#: (2 grids: 3-19 %, 4: 1.4-8 %, 16: 0.7-1.4 %).  So with 8 it hardly matters where the anchor falls, and
#: that residual is far below the error's own uncertainty for 8 sectors (~25 %, the scatter of the error
#: over synthetic swirl realisations), at 8 times the negligible cost of the sector sums.
SECTOR_ROTATIONS = 8



@dataclass(frozen=True)
class ParticleDisplacements:
    """Per-particle polar components, shape ``[n]`` each (particles inside ``r_out``)."""

    r: np.ndarray
    angle: np.ndarray
    d_r: np.ndarray
    d_theta: np.ndarray
    n_outside: int = 0


@dataclass(frozen=True)
class Profile:
    """Binned angle averages.

    Attributes
    ----------
    r : ndarray [m]
        Mean radius of the particles in each kept bin.
    d_r, d_theta : ndarray [m]
        Bin means.
    se_r, se_theta : ndarray [m]
        Naive standard errors of the means (``std / sqrt(count)``).
    count : ndarray [m] of int
    edges : ndarray [m, 2]
        Lower and upper edge of each kept bin.
    n_particles : int
        Particles inside ``r_out`` (before dropping sparse bins).
    n_outside : int
        Particles beyond ``r_out``, dropped.
    n_dropped_bins : int
        Bins with fewer than ``min_count`` particles, dropped (``sparse="drop"``; 0 when merged).
    n_in_range : int
        Particles within the bin edges (all of them in a kept bin unless bins were dropped).
    n_merged_bins : int
        Bins of the requested binning merged into a neighbour (``sparse="merge"``): the requested count
        minus the kept count.
    """

    r: np.ndarray
    d_r: np.ndarray
    d_theta: np.ndarray
    se_r: np.ndarray
    se_theta: np.ndarray
    count: np.ndarray
    edges: np.ndarray
    n_particles: int
    n_outside: int
    n_dropped_bins: int
    n_in_range: int = -1
    n_merged_bins: int = 0

    @property
    def n_bins(self) -> int:
        return int(self.r.size)

    @property
    def n_used(self) -> int:
        """Particles in the kept bins."""
        return int(np.sum(self.count))

    @property
    def dropped_fraction(self) -> float:
        """Fraction of the particles within the bin edges that no kept bin uses (0 unless bins were dropped)."""
        n = self.n_in_range if self.n_in_range >= 0 else self.n_used
        return 1.0 - self.n_used / n if n > 0 else 0.0


def radial_components(positions_before, positions_after, center, r_out: float) -> ParticleDisplacements:
    """Polar components of the displacements, at the positions before growth.

    Parameters
    ----------
    positions_before, positions_after : array_like [n, 2]
    center : array_like [2]
    r_out : float
        Particles farther than ``r_out`` from ``center`` are dropped and counted.
    """
    before = np.asarray(positions_before, dtype=float)
    rel = before - np.asarray(center, dtype=float)
    d = np.asarray(positions_after, dtype=float) - before
    r = np.hypot(rel[:, 0], rel[:, 1])
    inside = r <= r_out
    rel, d, r = rel[inside], d[inside], r[inside]
    safe = np.where(r > 0, r, 1.0)
    e_x = np.where(r > 0, rel[:, 0] / safe, 1.0)  # a particle exactly at the centre: e_r = x
    e_y = np.where(r > 0, rel[:, 1] / safe, 0.0)
    return ParticleDisplacements(
        r=r,
        angle=np.arctan2(e_y, e_x),
        d_r=d[:, 0] * e_x + d[:, 1] * e_y,
        d_theta=-d[:, 0] * e_y + d[:, 1] * e_x,
        n_outside=int(np.count_nonzero(~inside)),
    )


def _edges(r_out: float, bins) -> np.ndarray:
    if np.ndim(bins) == 0:
        if isinstance(bins, bool) or int(bins) != bins or int(bins) < 1:
            raise ValueError(f"bins={bins!r} must be an integer >= 1 or an increasing list of edges")
        return np.linspace(0.0, r_out, int(bins) + 1)
    edges = np.asarray(bins, dtype=float)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0) or not np.all(np.isfinite(edges)):
        raise ValueError(f"bins={bins!r} must be an increasing list of at least two finite edges")
    return edges


def _bin_index(r: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Index of the bin of each radius; -1 outside.  The last bin includes its upper edge."""
    idx = np.searchsorted(edges, r, side="right") - 1
    idx[r == edges[-1]] = edges.size - 2
    idx[(r < edges[0]) | (r > edges[-1])] = -1
    return idx


def merge_sparse_bins(edges, count, min_count: int) -> np.ndarray:
    """The edges left when every bin of fewer than ``min_count`` particles is merged with its outer neighbours.

    From the inside out, bins are joined until the joined bin holds ``min_count`` particles; a last joined bin
    that still holds fewer joins the one inside it.  Where every bin holds ``min_count``, the edges are
    returned unchanged.

    Parameters
    ----------
    edges : ndarray [m + 1]
        Increasing bin edges.
    count : ndarray [m] of int
        Particles in each bin.
    min_count : int

    Examples
    --------
    >>> merge_sparse_bins(np.arange(6.0), np.array([1, 3, 9, 12, 4]), 10).tolist()
    [0.0, 3.0, 5.0]
    >>> merge_sparse_bins(np.arange(4.0), np.array([10, 11, 12]), 10).tolist()
    [0.0, 1.0, 2.0, 3.0]
    """
    edges = np.asarray(edges, dtype=float)
    count = np.asarray(count)
    keep = [0]  # indices into edges of the merged bins' edges
    held = 0
    for k, c in enumerate(count):
        held += int(c)
        if held >= min_count:
            keep.append(k + 1)
            held = 0
    if keep[-1] != count.size:  # a sparse remainder at the outside
        if len(keep) > 1:
            keep[-1] = count.size
        else:
            keep.append(count.size)
    return edges[keep]


def radial_profile(particles: ParticleDisplacements, r_out: float, *, bins=DEFAULT_BINS,
                   min_count: int = MIN_BIN_COUNT, sparse: str = "merge") -> Profile:
    """Bin ``particles`` radially: equal-width ``bins`` on ``[0, r_out]`` or explicit edges.

    ``sparse``: a bin of fewer than ``min_count`` particles is merged with its neighbours (``"merge"``,
    :func:`merge_sparse_bins`) or dropped (``"drop"``).

    Raises
    ------
    ValueError
        When fewer than 2 bins keep ``min_count`` particles (nothing to fit), or ``sparse`` is not one of
        :data:`SPARSE_BINS`.
    """
    if sparse not in SPARSE_BINS:
        raise ValueError(f"sparse={sparse!r} must be one of {', '.join(SPARSE_BINS)}")
    edges = _edges(r_out, bins)
    idx = _bin_index(particles.r, edges)
    n_requested = edges.size - 1
    if sparse == "merge":
        edges = merge_sparse_bins(edges, np.bincount(idx[idx >= 0], minlength=n_requested), min_count)
        idx = _bin_index(particles.r, edges)
    ok = idx >= 0
    nb = edges.size - 1
    idx_ok = idx[ok]
    count = np.bincount(idx_ok, minlength=nb)

    def moments(values):
        v = values[ok]
        s1 = np.bincount(idx_ok, weights=v, minlength=nb)
        mean = s1 / np.maximum(count, 1)
        dev = v - mean[idx_ok]
        var = np.bincount(idx_ok, weights=dev * dev, minlength=nb) / np.maximum(count - 1, 1)
        return mean, np.sqrt(var / np.maximum(count, 1))

    mean_r = np.bincount(idx_ok, weights=particles.r[ok], minlength=nb) / np.maximum(count, 1)
    d_r, se_r = moments(particles.d_r)
    d_t, se_t = moments(particles.d_theta)
    keep = count >= min_count
    if np.count_nonzero(keep) < 2:
        raise ValueError(
            f"profile has {np.count_nonzero(keep)} bin(s) with >= {min_count} particles "
            f"({particles.r.size} particles inside r_out={r_out!r}); need at least 2"
        )
    pairs = np.stack([edges[:-1], edges[1:]], axis=1)
    return Profile(
        r=mean_r[keep], d_r=d_r[keep], d_theta=d_t[keep], se_r=se_r[keep], se_theta=se_t[keep],
        count=count[keep], edges=pairs[keep], n_particles=int(particles.r.size),
        n_outside=particles.n_outside, n_dropped_bins=int(nb - np.count_nonzero(keep)),
        n_in_range=int(idx_ok.size), n_merged_bins=int(n_requested - nb),
    )


def sector_anchor(angle, n_sectors: int = DEFAULT_SECTORS) -> float:
    """The sector grid's anchor ``phi_0 = arg(sum_j exp(i n theta_j)) / n`` in ``(-pi/n, pi/n]`` (module docstring).

    ``angle``: the particles' polar angles ``theta_j`` (``[n]``, radians).  Odd under ``theta -> -theta``
    exactly (the sines are summed as ``sign(theta) sin(n |theta|)``, the phase taken of ``|sum|``), and
    moved by ``alpha`` when every angle is (up to rounding); 0 when the moment vanishes.

    Examples
    --------
    >>> import numpy as np
    >>> theta = np.random.default_rng(0).uniform(-np.pi, np.pi, 500)
    >>> a = sector_anchor(theta, 8)
    >>> sector_anchor(-theta, 8) == -a
    True
    >>> turned = np.angle(np.exp(1j * (theta + 0.3)))  # every particle turned by 0.3 rad
    >>> bool(np.isclose(sector_anchor(turned, 8), a + 0.3))
    True
    """
    theta = np.asarray(angle, dtype=float)
    scaled = np.abs(theta) * n_sectors
    sine = math.fsum(np.where(theta < 0, -np.sin(scaled), np.sin(scaled)))
    cosine = math.fsum(np.cos(scaled))
    return math.copysign(math.atan2(abs(sine), cosine), sine) / n_sectors


def _kept_bin(particles: ParticleDisplacements, profile: Profile) -> np.ndarray:
    """Each particle's position among the kept bins of ``profile`` (-1: outside them)."""
    edges = np.append(profile.edges[:, 0], profile.edges[-1, 1])
    idx = _bin_index(particles.r, edges)
    keep_lower = profile.edges[:, 0]
    all_lower = edges[:-1]
    position = -np.ones(all_lower.size, dtype=int)
    for k, lo in enumerate(keep_lower):
        position[np.searchsorted(all_lower, lo)] = k
    return np.where(idx >= 0, position[np.clip(idx, 0, None)], -1)


def sector_grids(particles: ParticleDisplacements, n_sectors: int = DEFAULT_SECTORS,
                 rotations: int = SECTOR_ROTATIONS) -> np.ndarray:
    """Each particle's sector in each rotation of the anchored grid: ``[rotations, n]`` integers in ``[0, n_sectors)``.

    Grid ``k`` is offset from :func:`sector_anchor` by ``k`` fine wedges of ``2 pi / (n_sectors rotations)``
    (module docstring); a rotation of the data leaves every row unchanged up to a cyclic relabelling of
    the sectors, a mirror image maps row ``k`` onto row ``-k mod rotations`` (with the sectors relabelled).
    """
    for name, value in (("n_sectors", n_sectors), ("rotations", rotations)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{name}={value!r} must be an integer >= 1")
    fine = _fine_wedges(particles, n_sectors, rotations)
    offsets = np.arange(rotations, dtype=np.int64)[:, None]
    return ((fine[None, :] - offsets) // rotations) % n_sectors


def _fine_wedges(particles: ParticleDisplacements, n_sectors: int, rotations: int) -> np.ndarray:
    """Each particle's fine wedge ``floor((theta - phi_0) n M / (2 pi))`` (not reduced mod ``n M``), ``[n]``."""
    anchor = sector_anchor(particles.angle, n_sectors)
    return np.floor((particles.angle - anchor) * (n_sectors * rotations / (2 * np.pi))).astype(np.int64)


def wedge_sums(particles: ParticleDisplacements, profile: Profile, n_sectors: int = DEFAULT_SECTORS,
               rotations: int = SECTOR_ROTATIONS) -> np.ndarray:
    """Per fine wedge, per bin sums of ``d_theta``: ``[n_sectors rotations, m]`` (module docstring).

    Wedge ``q`` (``0 <= q < n M``) starts ``q`` wedge widths after the anchor; sector ``k`` of grid ``g``
    (:func:`sector_sums`) is the union of the wedges ``q`` with ``((q - g) // M) mod n = k``, so every grid's sector
    sums are sums of these rows.  A mirror image maps wedge ``q`` onto wedge ``-1 - q mod n M``.
    """
    for name, value in (("n_sectors", n_sectors), ("rotations", rotations)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise ValueError(f"{name}={value!r} must be an integer >= 1")
    kb = _kept_bin(particles, profile)
    ok = kb >= 0
    m = profile.n_bins
    wedges = n_sectors * rotations
    fine = _fine_wedges(particles, n_sectors, rotations) % wedges
    flat = fine[ok] * m + kb[ok]
    return np.bincount(flat, weights=particles.d_theta[ok], minlength=wedges * m).reshape(wedges, m)


def sector_sums(particles: ParticleDisplacements, profile: Profile, n_sectors: int = DEFAULT_SECTORS,
                rotations: int = SECTOR_ROTATIONS):
    """Per-grid, per-sector, per-bin particle counts and sums of ``d_r``, ``d_theta``: three
    ``[rotations, n_sectors, m]`` arrays.

    Grids as in :func:`sector_grids`; bins are those of ``profile``.  Each sum adds the particles in
    their input order, so a mirror image (the same particles, ``d_theta`` negated) gives exactly the
    negated ``d_theta`` sums on the mirrored grid.
    """
    kb = _kept_bin(particles, profile)
    ok = kb >= 0
    m = profile.n_bins
    size = n_sectors * m
    grids = sector_grids(particles, n_sectors, rotations)
    counts = np.empty((rotations, n_sectors, m))
    sums_r = np.empty((rotations, n_sectors, m))
    sums_t = np.empty((rotations, n_sectors, m))
    for k in range(rotations):
        flat = grids[k, ok] * m + kb[ok]
        counts[k] = np.bincount(flat, minlength=size).reshape(n_sectors, m)
        sums_r[k] = np.bincount(flat, weights=particles.d_r[ok], minlength=size).reshape(n_sectors, m)
        sums_t[k] = np.bincount(flat, weights=particles.d_theta[ok], minlength=size).reshape(n_sectors, m)
    return counts, sums_r, sums_t


def _canonical_sectors(counts: np.ndarray, sums_r: np.ndarray) -> np.ndarray:
    """The order of one grid's sectors by their per-bin counts, then sums of ``d_r`` (``[n_sectors]`` indices).

    Both keys are unchanged by a mirror image and by a rotation of the data, which only relabel the
    sectors, so the sorted sectors are the same sectors whatever the labels.
    """
    return np.lexsort(tuple(sums_r.T[::-1]) + tuple(counts.T[::-1]))


def sector_bootstrap(particles: ParticleDisplacements, profile: Profile, *, n_boot: int = DEFAULT_BOOTSTRAP,
                     n_sectors: int = DEFAULT_SECTORS, rotations: int = SECTOR_ROTATIONS, rng=None) -> np.ndarray:
    """Bin means recomputed from angular sectors resampled with replacement.

    Returns
    -------
    ndarray [n_boot, 2, m]
        Replicates of ``(d_r, d_theta)`` for the ``m`` bins of ``profile``.  A
        replicate whose draw leaves a bin empty reuses the bin's full-sample mean
        there (rare at the default sizes).

    Notes
    -----
    Per-sector, per-bin sums are formed once for each of the ``rotations`` grids
    (:func:`sector_sums`); replicate ``b`` is a multinomial weight vector over the
    sectors of grid ``b mod rotations``, so the cost is one ``[n_boot, n_sectors] @
    [n_sectors, m]`` product.  The weights are drawn over the sectors in a canonical
    order (sorted by their particle counts per bin, then their sums of ``d_r``), and
    the grids are taken in a canonical order too (sorted by their canonically ordered
    counts and sums of ``d_r``); neither order changes under a mirror image or a
    rotation of the data.  So a rotated copy of the data gets the same replicates
    (up to rounding), and a mirror image gets those of the data with ``d_theta``
    negated: its errors and fits are the same.
    """
    if rng is None:
        raise ValueError("rng is required: pass np.random.default_rng(seed)")
    if n_boot < 2:
        raise ValueError(f"n_boot={n_boot!r} must be >= 2")
    counts, sums_r, sums_t = sector_sums(particles, profile, n_sectors, rotations)
    for k in range(rotations):
        order = _canonical_sectors(counts[k], sums_r[k])
        counts[k], sums_r[k], sums_t[k] = counts[k][order], sums_r[k][order], sums_t[k][order]
    keys = np.concatenate([counts.reshape(rotations, -1), sums_r.reshape(rotations, -1)], axis=1)
    grid_order = np.lexsort(tuple(keys.T[::-1]))
    weights = rng.multinomial(n_sectors, np.full(n_sectors, 1.0 / n_sectors), size=n_boot).astype(float)
    grid = grid_order[np.arange(n_boot) % rotations]
    c = np.empty((n_boot, profile.n_bins))
    s_r = np.empty_like(c)
    s_t = np.empty_like(c)
    for k in range(rotations):
        rows = np.flatnonzero(grid == k)
        c[rows], s_r[rows], s_t[rows] = weights[rows] @ counts[k], weights[rows] @ sums_r[k], weights[rows] @ sums_t[k]
    with np.errstate(invalid="ignore", divide="ignore"):
        rep_r = np.where(c > 0, s_r / c, profile.d_r)
        rep_t = np.where(c > 0, s_t / c, profile.d_theta)
    return np.stack([rep_r, rep_t], axis=1)
