"""The Chebyshev spectral solver: against the mpmath oracle, its error estimate, both walls, every source."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oddgrowth.numerics.chebyshev import solve_spectral
from oddgrowth.numerics.reference_walls import reference_displacement_walls

R_GRID = np.linspace(0.0, 75.0, 9)
CASES = [  # kappa, theta, nu, R
    (0.026, math.pi / 6, 0.35, 450.0),
    (1e-10, 0.5, 0.35, 450.0),
    (0.0, 0.5, -0.2, 150.0),
    (0.2, 2.0, 0.35, 150.0),
    (0.026, -1.2, 0.6, 90.0),
]


def _oracle(kappa, theta, nu, R, wall, source):
    d_r, d_t = reference_displacement_walls(R_GRID, kappa=kappa, theta=theta, nu=nu, R=R, r_out=75.0, wall=wall,
                                            source=source, digits=20)
    return np.array([float(x) for x in d_r]), np.array([float(x) for x in d_t])


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
@pytest.mark.parametrize("source", ["leading", "exact"])
@pytest.mark.parametrize("case", CASES)
def test_matches_the_oracle_and_the_estimate_is_honest(case, wall, source):
    import oddgrowth

    kappa, theta, nu, R = case
    condition = oddgrowth.solve([1.0], kappa=kappa, theta=theta, nu=nu, R=R, r_out=75.0, wall=wall).condition
    sol = solve_spectral(*case, 75.0, wall=wall, source=source, tol=1e-13, condition=condition)
    d_r, d_t = sol.evaluate(R_GRID)
    ref_r, ref_t = _oracle(*case, wall, source)
    err = np.max(np.hypot(d_r - ref_r, d_t - ref_t)) / np.max(np.hypot(ref_r, ref_t))
    assert sol.converged
    assert err <= 1e-10  # the target
    assert err <= 10 * sol.error_estimate  # the estimate is not optimistic by more than 10x


def test_looser_tolerance_uses_fewer_points_and_says_so():
    fine = solve_spectral(0.2, 2.0, 0.35, 150.0, 75.0, wall="sliding", source="exact", tol=1e-13)
    coarse = solve_spectral(0.2, 2.0, 0.35, 150.0, 75.0, wall="sliding", source="exact", tol=1e-4)
    assert coarse.n < fine.n and coarse.error_estimate > fine.error_estimate
    d_f = np.array(fine.evaluate(R_GRID))
    d_c = np.array(coarse.evaluate(R_GRID))
    assert np.max(np.abs(d_f - d_c)) / np.max(np.abs(d_f)) <= 10 * coarse.error_estimate


def test_boundary_conditions_hold_exactly_at_the_wall():
    for wall in ("clamped", "sliding"):
        sol = solve_spectral(0.026, 0.5, 0.35, 450.0, 75.0, wall=wall, source="exact")
        d_r, d_t = sol.evaluate(np.array([75.0]))
        assert d_r[0] == 0.0 and (d_t[0] == 0.0) == (wall == "clamped")


def test_sliding_traction_vanishes_at_the_wall():
    sol = solve_spectral(0.3, 0.7, 0.35, 150.0, 75.0, wall="sliding", source="exact")
    h = 1e-4
    r = np.array([75.0 - 2 * h, 75.0 - h, 75.0])
    _, d_t = sol.evaluate(r)
    slope = (3 * d_t[2] - 4 * d_t[1] + d_t[0]) / (2 * h)  # one-sided, O(h^2)
    assert abs(slope - d_t[2] / 75.0) <= 1e-7 * np.max(np.abs(d_t)) / 75.0 * 1e3
