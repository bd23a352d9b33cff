"""The synthetic-data generator: noise-free data reproduce the theory; noise is zero-mean."""

from __future__ import annotations

import numpy as np

from oddgrowth.analysis.data.profiles import radial_components
from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.numerics.bessel_solution import displacement


def test_noise_free_particles_follow_the_theory():
    data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, n=2000, noise_fraction=0.0,
                               rng=np.random.default_rng(0), center=(5.0, -3.0))
    parts = radial_components(data.positions_before, data.positions_after, data.center, data.r_out)
    d_r, d_t = displacement(parts.r, kappa=0.026, theta=0.5, nu=0.35, R=450.0, r_out=75.0)
    np.testing.assert_allclose(parts.d_r, d_r, atol=1e-12)
    np.testing.assert_allclose(parts.d_theta, d_t, atol=1e-12)
    assert parts.r.size == 2000 and np.all(data.center == [5.0, -3.0])


def test_noise_and_swirls_are_zero_mean_and_seeded():
    kw = dict(kappa=0.0, theta=0.0, nu=0.1, n=20000, swirl=1.0)
    a = synthetic_particles(**kw, rng=np.random.default_rng(1))
    b = synthetic_particles(**kw, rng=np.random.default_rng(1))
    np.testing.assert_array_equal(a.positions_after, b.positions_after)
    parts = radial_components(a.positions_before, a.positions_after, a.center, a.r_out)
    d_r, _ = displacement(parts.r, kappa=0.0, theta=0.0, nu=0.1, R=450.0, r_out=75.0)
    scale = np.max(np.abs(d_r))
    assert abs(np.mean(parts.d_r - d_r)) < 0.05 * scale
    assert abs(np.mean(parts.d_theta)) < 0.05 * scale
