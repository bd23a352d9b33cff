"""The Chebyshev spectral solver: against the mpmath oracle, its error estimate, both walls, every source."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oddgrowth.numerics.chebyshev import MAX_OMEGA_R_OUT, SpectralResolutionError, solve_spectral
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


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
def test_resolves_omega_r_out_1000_against_the_closed_form(wall):
    """Real frequencies at kappa r_out^2 = 1e6 (``omega r_out = 1000``, just inside :data:`MAX_OMEGA_R_OUT`): the
    leading source, whose closed form is exact there, agrees to 1e-9 (measured 2e-11; the mpmath oracle costs
    minutes a case at this size)."""
    import oddgrowth

    r = np.linspace(0.0, 75.0, 1001)
    p = dict(kappa=1e6 / 75.0**2, theta=0.0, nu=0.35, R=450.0, r_out=75.0)
    closed = oddgrowth.solve(r, **p, wall=wall)
    sol = solve_spectral(*p.values(), wall=wall, source="leading", tol=1e-10, condition=closed.condition)
    d_r, d_t = sol.evaluate(r)
    err = np.max(np.hypot(d_r - closed.d_r, d_t - closed.d_theta)) / np.max(np.hypot(closed.d_r, closed.d_theta))
    assert sol.converged and err <= 1e-9
    assert err <= 10 * sol.error_estimate


def test_beyond_the_resolution_limit_it_raises_instead_of_returning_noise():
    """Just beyond the limit (``omega r_out = 1140``) the solver refuses, and so does the exact source; the closed
    form still works.  (Further out, at kappa r_out^2 = 1e7, theta = 0.3, the N_MAX solution had no correct digit:
    error 1.2 against the closed form while its tail estimate said 6e-4.)"""
    import oddgrowth

    p = dict(kappa=1.3e6 / 75.0**2, theta=0.0, nu=0.35, R=450.0, r_out=75.0)  # omega r_out = 1140
    assert math.sqrt(1.3e6) > MAX_OMEGA_R_OUT
    with pytest.raises(SpectralResolutionError, match=r"Re\(omega\) r_out = 1140 > 1100"):
        solve_spectral(*p.values(), wall="clamped", source="exact")
    for wall in ("clamped", "sliding"):
        with pytest.raises(SpectralResolutionError, match="use the leading source"):
            oddgrowth.solve([10.0, 75.0], **p, wall=wall, source="exact")
        assert np.all(np.isfinite(oddgrowth.solve([10.0, 75.0], **p, wall=wall).d_r))


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
@pytest.mark.parametrize("X", [3.0, 146.25, 1e4])
def test_rounding_does_not_grow_with_the_number_of_points(monkeypatch, wall, X):
    """The ultraspherical discretisation is well conditioned: forced to N = 1024 points (what a narrow bump needs)
    the leading source still agrees with its closed form (accurate to 6e-14 here against the oracle) to
    ``max(1e-12, 256 condition eps)``: measured 5e-12 at kappa r_out^2 = 1e4 (condition 172, already at N = 256),
    <= 2e-13 below.  (Collocation, used before, lost ~N^4 eps: 5e-7 for the sliding wall's traction row at N = 1024,
    2e-9 clamped, 6e-8 at 1e4.)"""
    import oddgrowth
    import oddgrowth.numerics.chebyshev as cheb

    monkeypatch.setattr(cheb, "N_MIN", 1024)
    monkeypatch.setattr(cheb, "N_MAX", 1024)
    r = np.linspace(0.0, 75.0, 201)
    p = dict(kappa=X / 75.0**2, theta=0.5, nu=0.3, R=450.0, r_out=75.0)
    closed = oddgrowth.solve(r, **p, wall=wall)
    sol = cheb.solve_spectral(*p.values(), wall=wall, source="leading", tol=1e-30, condition=closed.condition)
    d_r, d_t = sol.evaluate(r)
    assert sol.n == 1024
    err = np.max(np.hypot(d_r - closed.d_r, d_t - closed.d_theta)) / np.max(np.hypot(closed.d_r, closed.d_theta))
    assert err <= max(1e-12, 256 * closed.condition * np.finfo(float).eps)
