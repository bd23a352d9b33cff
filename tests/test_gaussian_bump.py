"""The Gaussian bump's evaluator: the generated elastic closed form (kappa = 0) against mpmath, the hand-over to the
general evaluator, registration."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest

import oddgrowth
from oddgrowth.numerics import _generated as gen
from oddgrowth.numerics.fields import solver_for
from oddgrowth.numerics.gaussian_bump import solve_gaussian_bump
from oddgrowth.numerics.result import ROUNDING_FACTOR
from oddgrowth.numerics.smooth_field import solve_smooth_field
from oddgrowth.theory.errors import ResonanceError
from oddgrowth.theory.growth import GaussianBump
from oddgrowth.theory.material import Material

EPS = float(np.finfo(float).eps)
RO = 75.0
#: widths from r_out/100 (x = r_out^2/(2 w^2) = 5000) to 1e8 r_out (x = 5e-17): both branches of the generated
#: helpers (series for x <= 1 or 2, closed forms beyond) and their switch points
WIDTHS = (0.75, 7.5, RO / math.sqrt(2.0), RO / 2.0, RO / math.sqrt(2.0 * 1.0000001), RO, 3 * RO, 1e3, 1e5, 7.5e9)


def _e1(s):
    return (1 - mpmath.exp(-s)) / s if s != 0 else mpmath.mpf(1)


def _exact(r, nu, A, w, theta):
    """``(d_r, B0)`` of the derivation (:mod:`oddgrowth.derivations.fields`) to 30+ digits: at 120 digits, since
    ``1 - E1(x)(1 + x/2) = x^2/12 + ...`` cancels 2 log10(1/x) digits (32 at the widest width)."""
    with mpmath.workdps(120):
        nu_, A_, w_, ro = (mpmath.mpf(v) for v in (nu, A, w, RO))
        x = ro**2 / (2 * w_**2)
        d_r = [float((1 + nu_) * A_ * mpmath.mpf(ri) / 4 * (_e1(mpmath.mpf(ri) ** 2 / (2 * w_**2)) - _e1(x)))
               for ri in r]
        b0 = float(-(1 + nu_) * A_ * mpmath.tan(mpmath.mpf(theta)) / 2 * (1 - _e1(x) * (1 + x / 2)) / x)
    return np.array(d_r), b0


@pytest.mark.parametrize("width", WIDTHS)
def test_elastic_closed_form_matches_30_digits_at_every_width(width):
    """Tolerance: the evaluator's bound, ROUNDING_FACTOR x condition x eps (normwise)."""
    r = np.linspace(0.0, RO, 201)
    ref_r, b0 = _exact(r, 0.3, -0.02, width, 0.6)
    for wall in ("clamped", "sliding"):
        sol = oddgrowth.solve(r, kappa=0.0, theta=0.6, nu=0.3, r_out=RO, growth=GaussianBump(-0.02, width),
                              wall=wall)
        ref_t = b0 * r if wall == "sliding" else 0.0 * r
        err = np.max(np.hypot(sol.d_r - ref_r, sol.d_theta - ref_t)) / np.max(np.hypot(ref_r, ref_t))
        assert err <= sol.error_bound == ROUNDING_FACTOR * sol.condition * EPS
        assert (sol.regime, sol.evaluator, sol.source) == ("elastic", "closed form", "exact")
        assert sol.d_r[-1] == 0.0 and sol.d_r[0] == 0.0
    assert abs(float(gen.gaussian_sliding_rotation_limit(0.6, 0.3, -0.02, width, RO)) - b0) <= 4 * EPS * abs(b0)


def test_kappa_zero_hands_over_continuously_to_the_general_evaluator():
    """The closed form at kappa = 0 and the spectral solution at kappa = 0 and 1e-12 agree to their bounds."""
    r = np.linspace(0.0, RO, 33)
    bump = GaussianBump(0.01, 12.0, r_out=RO)
    for wall in ("clamped", "sliding"):
        closed = solve_gaussian_bump(r, Material(nu=0.2, theta=-1.0), bump, wall=wall, source=None, tol=None)
        scale = np.max(np.hypot(closed.d_r, closed.d_theta))
        for kappa in (0.0, 1e-12):
            spectral = solve_smooth_field(r, Material(nu=0.2, kappa=kappa, theta=-1.0), bump, wall=wall, source=None,
                                          tol=None)
            diff = np.max(np.hypot(spectral.d_r - closed.d_r, spectral.d_theta - closed.d_theta)) / scale
            assert diff <= spectral.error_bound + closed.error_bound + (kappa * RO**2 if kappa else 0.0)


def test_registered_for_the_bump_and_hands_the_rest_to_the_general_evaluator():
    bump = GaussianBump(0.01, 12.0, r_out=RO)
    assert solver_for(bump) is solve_gaussian_bump
    sol = oddgrowth.solve([0.0, 30.0, RO], kappa=0.02, theta=0.4, nu=0.3, r_out=RO, growth=bump)
    assert sol.evaluator.startswith("spectral (N=") and sol.regime == "bessel"


def test_sliding_rotation_at_theta_pi_over_2_is_refused():
    with pytest.raises(ResonanceError, match=r"rigid rotation at kappa=0 is unbounded at theta=1.5707963267948966"):
        oddgrowth.solve([10.0], kappa=0.0, theta=math.pi / 2, nu=0.3, r_out=RO, growth=GaussianBump(0.01, 12.0),
                        wall="sliding")
    # the clamped wall has no rotation to fix
    assert oddgrowth.solve([10.0], kappa=0.0, theta=math.pi / 2, nu=0.3, r_out=RO,
                           growth=GaussianBump(0.01, 12.0)).d_theta[0] == 0.0
