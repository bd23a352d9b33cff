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
bin mean).  Bins with fewer than :data:`MIN_BIN_COUNT` particles are dropped.

Naive errors are too small: non-affine displacements of jammed packings are
correlated over many grains (swirls), so :func:`sector_bootstrap` resamples
whole angular sectors (with replacement) and recomputes the bin means; the
spread of the replicates is the error the fitter uses for model selection.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .defaults import DEFAULT_BINS, DEFAULT_BOOTSTRAP

__all__ = [
    "DEFAULT_BINS",
    "DEFAULT_BOOTSTRAP",
    "DEFAULT_SECTORS",
    "MIN_BIN_COUNT",
    "ParticleDisplacements",
    "Profile",
    "radial_components",
    "radial_profile",
    "sector_bootstrap",
    "sector_sums",
]

#: Bins with fewer particles are dropped: a standard error from fewer than ~10
#: samples is itself uncertain by more than 20 %.
MIN_BIN_COUNT = 10

#: Default number of angular sectors for the bootstrap: wide enough (45 deg, ~60 grain diameters at
#: r_out = 75, ~8 at r = 10) to contain a swirl, many enough to resample.  On the synthetic swirl model
#: of the tests (Gaussian vortices of radius 6) the bootstrap recovers ~70 % of the true scatter of the
#: bin means (16 sectors: ~63 %), against ~15 % for the naive errors: a known, documented underestimate.
DEFAULT_SECTORS = 8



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
        Bins with fewer than ``min_count`` particles, dropped.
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

    @property
    def n_bins(self) -> int:
        return int(self.r.size)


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


def radial_profile(particles: ParticleDisplacements, r_out: float, *, bins=DEFAULT_BINS,
                   min_count: int = MIN_BIN_COUNT) -> Profile:
    """Bin ``particles`` radially: equal-width ``bins`` on ``[0, r_out]`` or explicit edges.

    Raises
    ------
    ValueError
        When fewer than 2 bins keep ``min_count`` particles (nothing to fit).
    """
    edges = _edges(r_out, bins)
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
    )


def sector_sums(particles: ParticleDisplacements, profile: Profile, n_sectors: int = DEFAULT_SECTORS):
    """Per-sector, per-bin particle counts and sums of ``d_r``, ``d_theta``: three ``[n_sectors, m]`` arrays.

    Sectors are ``n_sectors`` equal angular wedges starting at ``-pi`` (symmetric under ``angle -> -angle``:
    a mirror image swaps sector ``k`` and ``n_sectors - 1 - k``); bins are those of ``profile``.
    """
    edges = np.append(profile.edges[:, 0], profile.edges[-1, 1])
    idx = _bin_index(particles.r, edges)
    # only the kept bins: map each particle to its kept-bin position (or -1)
    keep_lower = profile.edges[:, 0]
    all_lower = edges[:-1]
    position = -np.ones(all_lower.size, dtype=int)
    for k, lo in enumerate(keep_lower):
        position[np.searchsorted(all_lower, lo)] = k
    kb = np.where(idx >= 0, position[np.clip(idx, 0, None)], -1)
    ok = kb >= 0
    m = profile.n_bins
    sector = np.minimum(((particles.angle + np.pi) / (2 * np.pi) * n_sectors).astype(int), n_sectors - 1)
    flat = sector[ok] * m + kb[ok]
    size = n_sectors * m
    counts = np.bincount(flat, minlength=size).reshape(n_sectors, m).astype(float)
    sums_r = np.bincount(flat, weights=particles.d_r[ok], minlength=size).reshape(n_sectors, m)
    sums_t = np.bincount(flat, weights=particles.d_theta[ok], minlength=size).reshape(n_sectors, m)
    return counts, sums_r, sums_t


def sector_bootstrap(particles: ParticleDisplacements, profile: Profile, *, n_boot: int = DEFAULT_BOOTSTRAP,
                     n_sectors: int = DEFAULT_SECTORS, rng=None) -> np.ndarray:
    """Bin means recomputed from angular sectors resampled with replacement.

    Returns
    -------
    ndarray [n_boot, 2, m]
        Replicates of ``(d_r, d_theta)`` for the ``m`` bins of ``profile``.  A
        replicate whose draw leaves a bin empty reuses the bin's full-sample mean
        there (rare at the default sizes).

    Notes
    -----
    Per-sector, per-bin sums are formed once; a replicate is a multinomial
    weight vector over sectors, so the cost is one ``[n_boot, n_sectors] @
    [n_sectors, m]`` product.  The weights are drawn over the sectors in a
    canonical order (sorted by their particle counts per bin, then their sums of
    ``d_r``), which a mirror image (``angle -> -angle``) does not change: its
    replicates are those of the data with ``d_theta`` negated, so its errors and
    fits are the same.
    """
    if rng is None:
        raise ValueError("rng is required: pass np.random.default_rng(seed)")
    if n_boot < 2:
        raise ValueError(f"n_boot={n_boot!r} must be >= 2")
    counts, sums_r, sums_t = sector_sums(particles, profile, n_sectors)
    # sectors in a canonical order (by their per-bin counts, then sums of d_r: both unchanged by a mirror image,
    # which only permutes the sectors), so that the image of the data gets the image of every replicate
    order = np.lexsort(tuple(sums_r.T[::-1]) + tuple(counts.T[::-1]))
    counts, sums_r, sums_t = counts[order], sums_r[order], sums_t[order]
    weights = rng.multinomial(n_sectors, np.full(n_sectors, 1.0 / n_sectors), size=n_boot).astype(float)
    c = weights @ counts
    with np.errstate(invalid="ignore", divide="ignore"):
        rep_r = np.where(c > 0, (weights @ sums_r) / c, profile.d_r)
        rep_t = np.where(c > 0, (weights @ sums_t) / c, profile.d_theta)
    return np.stack([rep_r, rep_t], axis=1)
