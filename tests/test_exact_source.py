"""Exact growth source: 30-digit table (both walls), O((r_out/R)^2) difference from the leading source, tol choice."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import oddgrowth
from oddgrowth.numerics.exact_source import leading_order_error_bound
from oddgrowth.theory.errors import ResonanceError

EPS = np.finfo(float).eps
TABLE = json.loads((Path(__file__).parent / "data" / "wall_reference.json").read_text())
CASES = [c for c in TABLE["cases"] if c["source"] == "exact" and c["expect"] == "value"]
LEADING = {(c["wall"], c["group"], c["name"]): c for c in TABLE["cases"]
           if c["source"] == "leading" and c["expect"] == "value"}
TARGET, FLOOR_FACTOR = 1e-10, 10.0


def _params(case):
    return {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}


def _ref(case):
    return np.array([float(x) for x in case["d_r"]]), np.array([float(x) for x in case["d_theta"]])


def _err(d_r, d_t, ref_r, ref_t):
    return np.max(np.hypot(d_r - ref_r, d_t - ref_t)) / np.max(np.hypot(ref_r, ref_t))


@pytest.mark.parametrize("case", CASES, ids=[f"{c['wall']} {c['group']}: {c['name']}" for c in CASES])
def test_matches_the_30_digit_table(case):
    sol = oddgrowth.solve(case["r"], **_params(case), wall=case["wall"], source="exact")
    err = _err(sol.d_r, sol.d_theta, *_ref(case))
    tol = max(TARGET, FLOOR_FACTOR * sol.condition * EPS)
    assert err <= tol, f"{sol.evaluator}: error {err:.3g} > {tol:.3g} (condition {sol.condition:.3g})"
    assert err <= max(10 * sol.error_bound, 1e-14)  # the reported bound is honest
    assert sol.source == "exact" and sol.wall == case["wall"]


@pytest.mark.parametrize("case", CASES, ids=[f"{c['wall']} {c['group']}: {c['name']}" for c in CASES])
def test_leading_source_is_within_its_bound_of_the_exact_one(case):
    leading = LEADING[(case["wall"], case["group"], case["name"])]
    diff = _err(*_ref(leading), *_ref(case))
    assert diff <= leading_order_error_bound(case["R"], case["r_out"])
    eps2 = (case["r_out"] / case["R"]) ** 2
    assert diff >= 0.05 * eps2  # and the difference is real: the exact source matters at this order


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
def test_difference_is_second_order_in_r_out_over_R(wall):
    r = np.linspace(0.0, 1.0, 17)
    params = dict(kappa=30.0, theta=0.8, nu=0.3, r_out=1.0)
    ratios = []
    for R in (12.0, 24.0, 48.0):
        e = oddgrowth.solve(r, **params, R=R, wall=wall, source="exact")
        lead = oddgrowth.solve(r, **params, R=R, wall=wall)
        ratios.append(_err(lead.d_r, lead.d_theta, e.d_r, e.d_theta) * R**2)
    assert ratios[0] == pytest.approx(ratios[2], rel=0.05)  # diff / eps^2 -> constant
    assert ratios[1] == pytest.approx(ratios[2], rel=0.02)


def test_mirror_symmetry():
    r = np.linspace(0.0, 75.0, 9)
    for wall in ("clamped", "sliding"):
        a = oddgrowth.solve(r, kappa=0.05, theta=0.9, nu=0.3, R=150.0, r_out=75.0, wall=wall, source="exact")
        b = oddgrowth.solve(r, kappa=0.05, theta=-0.9, nu=0.3, R=150.0, r_out=75.0, wall=wall, source="exact")
        scale = np.max(np.abs(a.d_theta))
        np.testing.assert_allclose(b.d_r, a.d_r, rtol=0, atol=1e-13 * scale)
        np.testing.assert_allclose(b.d_theta, -a.d_theta, rtol=0, atol=1e-13 * scale)


def test_tol_chooses_the_cheapest_evaluator_that_meets_it():
    r = np.linspace(0.0, 75.0, 9)
    p = dict(kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0)
    bound = leading_order_error_bound(450.0, 75.0)
    loose = oddgrowth.solve(r, **p, tol=2 * bound, wall="sliding")
    assert loose.source == "leading" and loose.evaluator == "closed form" and loose.error_bound <= 2 * bound
    tight = oddgrowth.solve(r, **p, tol=1e-6, wall="sliding")
    assert tight.source == "exact" and tight.error_bound <= 1e-6
    exact = oddgrowth.solve(r, **p, wall="sliding", source="exact")
    # the evaluator chosen for tol meets it against the exact model
    assert _err(loose.d_r, loose.d_theta, exact.d_r, exact.d_theta) <= 2 * bound
    assert _err(tight.d_r, tight.d_theta, exact.d_r, exact.d_theta) <= 1e-6
    d_r, _ = oddgrowth.displacement(r, **p, tol=1e-6, wall="sliding")
    np.testing.assert_array_equal(d_r, tight.d_r)
    with pytest.raises(ValueError, match="with source='leading' give no tol"):
        oddgrowth.solve(r, **p, tol=1e-3, source="leading")
    with pytest.raises(ValueError, match=r"tol=0\.0 must be > 0"):
        oddgrowth.solve(r, **p, tol=0.0)


RESONANT = [c for c in TABLE["cases"] if c["source"] == "exact" and c["expect"] == "resonance"]


def test_table_covers_the_hard_cases():
    """The exact source is checked on the hard cases of the leading one (kappa r_out^2 up to 1e5: beyond, the
    series oracle costs minutes a case; the spectral limit is tested in test_chebyshev.py)."""
    groups = {(c["wall"], c["group"]) for c in CASES}
    for wall in ("clamped", "sliding"):
        for needed in ("small-kappa", "double-root", "complex/negative theta", "large kappa r_out^2", "extreme nu",
                       "double root at a resonance"):
            assert (wall, needed) in groups
    assert ("clamped", "near resonance") in groups and ("sliding", "sliding near resonance") in groups
    assert max(c["kappa"] * c["r_out"] ** 2 for c in CASES) >= 1e5
    conditions = [oddgrowth.solve(c["r"], **_params(c), wall=c["wall"]).condition for c in CASES]
    assert max(conditions) >= 1e9  # within 1e-9 of a resonance


@pytest.mark.parametrize("case", RESONANT, ids=[f"{c['wall']}: {c['name']}" for c in RESONANT])
def test_resonances_raise_for_the_exact_source(case):
    with pytest.raises(ResonanceError):
        oddgrowth.solve(case["r"], **_params(case), wall=case["wall"], source="exact")


def test_resonance_of_the_leading_part_is_raised_for_the_exact_source_too():
    from scipy.special import jn_zeros

    kappa = float(jn_zeros(1, 1)[0]) ** 2 / 75.0**2
    with pytest.raises(ResonanceError):
        oddgrowth.solve([30.0], kappa=kappa, theta=0.0, nu=0.35, R=450.0, r_out=75.0, source="exact")


@settings(max_examples=15, deadline=None)
@given(log_x=st.floats(-3, 3), theta=st.floats(-3.1, 3.1), nu=st.floats(-0.8, 0.8), R=st.floats(60.0, 600.0),
       wall=st.sampled_from(["clamped", "sliding"]))
def test_ode_residual_and_boundary_conditions(log_x, theta, nu, R, wall):
    """Substitute back: D L1 v + Gamma v = lam phi'(r) e_r (finite differences, O(h^4)) and the wall's conditions."""
    from oddgrowth.theory.growth import dphi_dr

    kappa = 10.0**log_x / 75.0**2
    r = np.linspace(20.0, 70.0, 6)
    h = 0.05
    try:
        sols = [oddgrowth.solve(r + k * h, kappa=kappa, theta=theta, nu=nu, R=R, r_out=75.0, wall=wall,
                                source="exact") for k in (-2, -1, 0, 1, 2)]
    except ResonanceError:
        return
    lam = (1 + nu) / (1 - nu)
    c, s = math.cos(theta), math.sin(theta)
    v = [np.array([x.d_r, x.d_theta]) for x in sols]
    d1 = (v[0] - 8 * v[1] + 8 * v[3] - v[4]) / (12 * h)
    d2 = (-v[0] + 16 * v[1] - 30 * v[2] + 16 * v[3] - v[4]) / (12 * h * h)
    L1 = d2 + d1 / r - v[2] / r**2
    res_r = (1 + lam) * L1[0] + kappa * (c * v[2][0] - s * v[2][1]) - lam * dphi_dr(r, R, 75.0)
    res_t = L1[1] + kappa * (s * v[2][0] + c * v[2][1])
    scale = lam * 75.0 / R**2
    assert np.max(np.abs(res_r)) <= 1e-5 * scale and np.max(np.abs(res_t)) <= 1e-5 * scale
    hw = 2e-3  # one-sided O(hw^2) slope at the wall: truncation ~ hw^2 |omega|^3 |d| << the tolerance
    wall_sol = oddgrowth.solve([75.0 - 2 * hw, 75.0 - hw, 75.0], kappa=kappa, theta=theta, nu=nu, R=R, r_out=75.0,
                               wall=wall, source="exact")
    assert wall_sol.d_r[-1] == 0.0
    if wall == "clamped":
        assert wall_sol.d_theta[-1] == 0.0
    else:
        d_t = wall_sol.d_theta
        slope = (3 * d_t[2] - 4 * d_t[1] + d_t[0]) / (2 * hw)
        assert abs(slope - d_t[2] / 75.0) <= 1e-6 * np.max(np.abs(d_t)) / 75.0 + 1e-9 * scale
