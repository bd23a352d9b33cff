"""Synthetic particle displacement data from the theory (seeded): for tests, benchmarks and teaching."""

from __future__ import annotations

import numpy as np

from ...numerics.bessel_solution import displacement
from ...theory import validate
from .displacement import DisplacementData

#: Paper scene and particle count.
R_PAPER, R_OUT_PAPER, N_PAPER = 450.0, 75.0, 15000
#: Per-particle noise as a fraction of the largest |d|: non-affine displacements of jammed packings are
#: comparable to the affine response; with ~300 grains per bin the bin means carry ~3 % noise.
NOISE_FRACTION = 0.5
#: Correlated "swirl" noise: vortex count and radius (grain diameters ~1.1 at the paper's radii).
N_VORTICES = 40
VORTEX_RADIUS = 6.0


def synthetic_particles(*, kappa, theta, nu, R=R_PAPER, r_out=R_OUT_PAPER, n=N_PAPER, noise_fraction=NOISE_FRACTION,
                        rng, center=(0.0, 0.0), swirl=0.0, wall_slip=0.0, source="synthetic"):
    """Particles uniform in the disk, displaced by the theory plus noise.

    ``wall_slip`` makes data the model does not describe (a sliding-wall-like misspecification): a
    tangential displacement ``wall_slip * max|d| * (r/r_out)^3`` that does not vanish at the wall,
    where the model pins ``d(r_out) = 0``.

    ``swirl`` adds spatially correlated noise: ``N_VORTICES`` Gaussian vortices of radius
    ``VORTEX_RADIUS`` at random centres with random signs and peak speed ``swirl * max|d|``, as the
    swirls of non-affine displacement in jammed packings.  Zero mean, but it correlates grains over
    many diameters, so the naive per-bin errors underestimate the scatter of the bin means.

    The scene parameters are checked by :func:`~oddgrowth.numerics.bessel_solution.displacement`; ``n`` must be an
    integer, ``noise_fraction``, ``swirl``, ``wall_slip`` finite real numbers and ``center`` real numbers (booleans,
    complex numbers, strings and masked arrays are refused with a ``TypeError`` naming the argument).
    """
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"n={validate.value_repr(n)} must be an integer, got {type(n).__name__}")
    noise_fraction = validate.real_scalar("noise_fraction", noise_fraction)
    swirl = validate.real_scalar("swirl", swirl)
    wall_slip = validate.real_scalar("wall_slip", wall_slip)
    center = validate.real_array("center", center)
    r = r_out * np.sqrt(rng.random(n)) * (1 - 1e-12)
    phi = rng.uniform(-np.pi, np.pi, n)
    d_r, d_t = displacement(r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out)
    scale = max(np.max(np.abs(d_r)), np.max(np.abs(d_t)), 1e-12)
    noise = noise_fraction * scale
    d_r = d_r + rng.normal(0.0, noise, n)
    d_t = d_t + rng.normal(0.0, noise, n) + wall_slip * scale * (r / r_out) ** 3
    c, s = np.cos(phi), np.sin(phi)
    xy = np.stack([r * c, r * s], axis=1)
    d_xy = np.stack([d_r * c - d_t * s, d_r * s + d_t * c], axis=1)
    if swirl:
        ell = VORTEX_RADIUS * r_out / R_OUT_PAPER
        rv = r_out * np.sqrt(rng.random(N_VORTICES))
        pv = rng.uniform(-np.pi, np.pi, N_VORTICES)
        for xv, yv, sign in zip(rv * np.cos(pv), rv * np.sin(pv), rng.choice([-1.0, 1.0], N_VORTICES)):
            dx, dy = xy[:, 0] - xv, xy[:, 1] - yv
            g = sign * swirl * scale * np.exp(-(dx * dx + dy * dy) / (2 * ell * ell)) / ell
            d_xy += np.stack([-dy * g, dx * g], axis=1)
    before = xy + center
    after = before + d_xy
    return DisplacementData(source, before, after, center=center, r_out=r_out, R=R)
