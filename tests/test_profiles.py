"""Radial decomposition, binning and the sector bootstrap."""

from __future__ import annotations

import numpy as np
import pytest

from oddgrowth.analysis.data.profiles import (
    merge_sparse_bins,
    radial_components,
    radial_profile,
    sector_bootstrap,
    sector_sums,
    wedge_sums,
)
from oddgrowth.analysis.data.synthetic import synthetic_particles


def test_components_of_pure_radial_and_pure_rotational_fields():
    rng = np.random.default_rng(0)
    center = np.array([3.0, -2.0])
    before = center + rng.uniform(-5, 5, (200, 2))
    rel = before - center
    radial = before + 0.01 * rel  # d = 0.01 r e_r
    rotated = before + 0.02 * np.stack([-rel[:, 1], rel[:, 0]], axis=1)  # d = 0.02 r e_theta
    r = np.hypot(rel[:, 0], rel[:, 1])
    inside = r <= 5.0
    p = radial_components(before, radial, center, 5.0)
    np.testing.assert_allclose(p.d_r, 0.01 * r[inside], rtol=1e-12)
    np.testing.assert_allclose(p.d_theta, 0.0, atol=1e-15)
    q = radial_components(before, rotated, center, 5.0)
    np.testing.assert_allclose(q.d_theta, 0.02 * r[inside], rtol=1e-12)
    np.testing.assert_allclose(q.d_r, 0.0, atol=1e-15)
    assert p.n_outside == np.count_nonzero(~inside) > 0


def test_bins_match_a_direct_computation():
    rng = np.random.default_rng(1)
    data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, n=3000, rng=rng)
    parts = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
    prof = radial_profile(parts, data.r_out, bins=10, min_count=10)
    edges = np.linspace(0, data.r_out, 11)
    for k in range(prof.n_bins):
        lo, hi = prof.edges[k]
        sel = (parts.r >= lo) & ((parts.r < hi) | (hi == edges[-1]))
        assert prof.count[k] == sel.sum()
        assert prof.d_r[k] == pytest.approx(parts.d_r[sel].mean(), rel=1e-12)
        assert prof.se_theta[k] == pytest.approx(parts.d_theta[sel].std(ddof=1) / np.sqrt(sel.sum()), rel=1e-10)
        assert prof.r[k] == pytest.approx(parts.r[sel].mean(), rel=1e-12)


def test_sparse_bins_are_dropped_on_request_and_too_few_bins_fail():
    rng = np.random.default_rng(2)
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=200, rng=rng)
    parts = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
    prof = radial_profile(parts, data.r_out, bins=50, min_count=10, sparse="drop")
    assert prof.n_dropped_bins > 0 and np.all(prof.count >= 10)
    assert prof.n_in_range == 200 and prof.n_used < 200 and prof.dropped_fraction == 1 - prof.n_used / 200
    with pytest.raises(ValueError, match="sparse='keep' must be one of merge, drop"):
        radial_profile(parts, data.r_out, bins=50, sparse="keep")
    with pytest.raises(ValueError, match="need at least 2"):
        radial_profile(parts, data.r_out, bins=50, min_count=1000)
    with pytest.raises(ValueError, match="bins=0 must be an integer >= 1"):
        radial_profile(parts, data.r_out, bins=0)
    with pytest.raises(ValueError, match="increasing list"):
        radial_profile(parts, data.r_out, bins=[0.0, 5.0, 3.0])


def test_sparse_bins_are_merged_by_default_so_every_grain_is_used():
    """Issue 32: 50 equal-width bins on a small packing left its inner bins below 10 grains, and they were
    dropped (no data near the centre).  By default they are merged with their outer neighbours: every grain
    in the range is in a bin of at least 10, and the merged bins tile the range without gaps."""
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=500, r_out=13.6, R=81.6,
                               rng=np.random.default_rng(5))
    parts = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
    prof = radial_profile(parts, data.r_out, bins=50)
    assert prof.n_used == prof.n_in_range == 500 and prof.dropped_fraction == 0.0
    assert prof.n_dropped_bins == 0 and prof.n_merged_bins == 50 - prof.n_bins > 0
    assert np.all(prof.count >= 10)
    np.testing.assert_array_equal(prof.edges[1:, 0], prof.edges[:-1, 1])  # contiguous
    assert prof.edges[0, 0] == 0.0 and prof.edges[-1, 1] == data.r_out
    # the old rule loses the centre: its first kept bin starts far out
    old = radial_profile(parts, data.r_out, bins=50, sparse="drop")
    assert old.edges[0, 0] > 3.0 and old.dropped_fraction > 0.15


def test_merging_changes_nothing_where_no_bin_is_sparse():
    """Where today's rule drops nothing, the merged profile is the same, bit for bit."""
    data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, n=3000, rng=np.random.default_rng(1))
    parts = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
    new = radial_profile(parts, data.r_out, bins=10)
    old = radial_profile(parts, data.r_out, bins=10, sparse="drop")
    assert old.n_dropped_bins == 0 and new.n_merged_bins == 0
    for name in ("r", "d_r", "d_theta", "se_r", "se_theta", "count", "edges"):
        np.testing.assert_array_equal(getattr(new, name), getattr(old, name))


def test_a_sparse_outer_remainder_joins_the_bin_inside_it():
    edges = np.arange(6.0)
    np.testing.assert_array_equal(merge_sparse_bins(edges, np.array([12, 11, 3, 2, 1]), 10), [0.0, 1.0, 5.0])
    np.testing.assert_array_equal(merge_sparse_bins(edges, np.array([1, 1, 1, 1, 1]), 10), [0.0, 5.0])


def _bin_means(data, bins=20):
    parts = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
    return parts, radial_profile(parts, data.r_out, bins=bins)


def test_bootstrap_is_seeded_and_close_to_naive_for_independent_noise():
    data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, rng=np.random.default_rng(3))
    parts, prof = _bin_means(data)
    a = sector_bootstrap(parts, prof, n_boot=300, rng=np.random.default_rng(7))
    b = sector_bootstrap(parts, prof, n_boot=300, rng=np.random.default_rng(7))
    np.testing.assert_array_equal(a, b)
    ratio = a.std(axis=0, ddof=1)[1] / prof.se_theta
    # iid grains: sector resampling estimates the same error (300 replicates: ~10 % scatter per bin)
    assert 0.75 < np.median(ratio) < 1.25


def test_bootstrap_captures_correlated_swirls_that_naive_errors_miss():
    """Across independent realisations with swirls (Gaussian vortices), the true scatter of the bin means
    of d_theta is several times the naive error; the sector bootstrap of one realisation recovers most of
    it (measured ~0.70 of the true scatter with 8 sectors: a documented underestimate)."""
    truth = dict(kappa=0.026, theta=0.5, nu=0.35, swirl=1.5)
    means, boot, naive = [], [], []
    for seed in range(12):
        data = synthetic_particles(**truth, rng=np.random.default_rng(100 + seed))
        parts, prof = _bin_means(data)
        means.append(prof.d_theta)
        boot.append(sector_bootstrap(parts, prof, n_boot=200, rng=np.random.default_rng(seed)).std(axis=0, ddof=1)[1])
        naive.append(prof.se_theta)
    true_sd = np.std(means, axis=0, ddof=1)
    inner = slice(3, -3)  # the swirl vanishes at r = 0 and r_out
    assert np.median(true_sd[inner] / np.mean(naive, axis=0)[inner]) > 2.0
    ratio = np.median(np.mean(boot, axis=0)[inner] / true_sd[inner])
    assert 0.55 < ratio < 1.5, ratio


def test_every_grids_sector_sums_are_sums_of_the_wedges():
    """wedge_sums (the sign-flip test's pieces): grid g's sector k is the union of the wedges q with
    ((q - g) // M) mod n = k, exactly as sector_sums assigns them; a mirror image maps wedge q onto -1 - q."""
    data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, n=3000, rng=np.random.default_rng(4))
    particles = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
    profile = radial_profile(particles, data.r_out, bins=12)
    n, m = 8, 8
    wedges = wedge_sums(particles, profile, n, m)
    _, _, sums_t = sector_sums(particles, profile, n, m)
    q = np.arange(n * m)
    for g in range(m):
        sector = ((q - g) // m) % n
        from_wedges = np.stack([wedges[sector == k].sum(axis=0) for k in range(n)])
        np.testing.assert_allclose(from_wedges, sums_t[g], rtol=1e-12, atol=1e-12)
    flipped = radial_components(data.positions_before * [1, -1], data.positions_after * [1, -1], data.center * [1, -1],
                                data.r_out)
    np.testing.assert_allclose(wedge_sums(flipped, profile, n, m), -wedges[::-1], rtol=1e-12, atol=1e-12)
