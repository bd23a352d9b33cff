"""The sliding-wall closed form: 30-digit table, kappa -> 0 (rigid rotation B0), its own resonances, symmetry."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import oddgrowth
from oddgrowth.numerics.bessel_solution import RESONANCE_CONDITION_LIMIT
from oddgrowth.numerics.chebyshev import solve_spectral
from oddgrowth.numerics.sliding import sliding_profile, sliding_rotation_limit
from oddgrowth.theory.errors import ResonanceError

EPS = np.finfo(float).eps
TABLE = json.loads((Path(__file__).parent / "data" / "wall_reference.json").read_text())
CASES = [c for c in TABLE["cases"] if c["wall"] == "sliding" and c["source"] == "leading" and c["expect"] == "value"]
RESONANT = [c for c in TABLE["cases"] if c["wall"] == "sliding" and c["expect"] == "resonance"]
TARGET, FLOOR_FACTOR = 1e-10, 10.0


def _params(case):
    return {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}


@pytest.mark.parametrize("case", CASES, ids=[f"{c['group']}: {c['name']}" for c in CASES])
def test_matches_the_30_digit_table(case):
    sol = oddgrowth.solve(case["r"], **_params(case), wall="sliding")
    ref_r = np.array([float(x) for x in case["d_r"]])
    ref_t = np.array([float(x) for x in case["d_theta"]])
    err = np.max(np.hypot(sol.d_r - ref_r, sol.d_theta - ref_t)) / np.max(np.hypot(ref_r, ref_t))
    tol = max(TARGET, FLOOR_FACTOR * sol.condition * EPS)
    assert err <= tol, f"{sol.regime}: error {err:.3g} > {tol:.3g} (condition {sol.condition:.3g})"
    assert sol.wall == "sliding" and sol.source == "leading"


def test_table_covers_the_hard_cases():
    groups = {c["group"] for c in CASES}
    for needed in ("elastic", "small-kappa", "double-root", "complex/negative theta", "large kappa r_out^2",
                   "extreme nu", "sliding near resonance"):
        assert needed in groups
    regimes = {oddgrowth.solve(c["r"], **_params(c), wall="sliding").regime for c in CASES}
    assert regimes == {"elastic", "series", "bessel", "confluent"}
    assert max(c["kappa"] * c["r_out"] ** 2 for c in CASES) >= 1e6


@pytest.mark.parametrize("case", RESONANT, ids=[c["name"] for c in RESONANT])
def test_own_resonances_raise(case):
    with pytest.raises(ResonanceError, match="resonance of the sliding wall") as info:
        oddgrowth.solve(case["r"], **_params(case), wall="sliding")
    assert info.value.condition > RESONANCE_CONDITION_LIMIT


def test_the_raise_limit_sits_between_two_adjacent_doubles():
    """The rotation-mode resonance at kappa r_out^2 = 0.5: the double nearest to it has condition 9.9e13, just
    under the limit, and is answered (the table checks it at 10 x condition x eps: measured error 2.6e-2 against
    a tolerance of 0.22); the double below has 1.01e14 and raises."""
    (under,) = [c for c in CASES if "just under the limit" in c["name"]]
    (over,) = [c for c in RESONANT if "just over the limit" in c["name"]]
    assert over["theta"] == math.nextafter(under["theta"], -math.inf)
    sol = oddgrowth.solve(under["r"], **_params(under), wall="sliding")
    assert 1e13 < sol.condition <= RESONANCE_CONDITION_LIMIT
    ref_r = np.array([float(x) for x in under["d_r"]])
    ref_t = np.array([float(x) for x in under["d_theta"]])
    err = np.max(np.hypot(sol.d_r - ref_r, sol.d_theta - ref_t)) / np.max(np.hypot(ref_r, ref_t))
    assert err <= FLOOR_FACTOR * sol.condition * EPS
    with pytest.raises(ResonanceError):
        oddgrowth.solve(over["r"], **_params(over), wall="sliding")


@pytest.mark.parametrize("X, theta, nu", [(2.0, 0.1, 0.99),
                                          (1.2525602547812353, 0.39009140825093747, 0.964149518833807)])
def test_a_mode_inside_the_series_disk_is_accurate(X, theta, nu):
    """Real eigenvalues ``X1 ~ 0.01``, ``X2 > 1`` (the ``"bessel"`` regime): the small mode's ``E_u`` by its series.

    The Bessel form ``(g(X u^2) - g(X))/X`` cancels like ``1/X1`` there (errors 3e-13 and 6e-13 before); the table's
    ``max(1e-10, ...)`` tolerance would not see that, so this asks for the float64 floor itself.
    """
    from oddgrowth.numerics.reference_walls import reference_displacement_walls

    r = np.linspace(0.0, 75.0, 9)
    p = dict(kappa=X / 75.0**2, theta=theta, nu=nu, R=450.0, r_out=75.0)
    sol = oddgrowth.solve(r, **p, wall="sliding")
    ref_r, ref_t = (np.array([float(x) for x in v])
                    for v in reference_displacement_walls(r, **p, wall="sliding", digits=20))
    err = np.max(np.hypot(sol.d_r - ref_r, sol.d_theta - ref_t)) / np.max(np.hypot(ref_r, ref_t))
    assert sol.regime == "bessel"
    assert err <= FLOOR_FACTOR * sol.condition * EPS


def test_not_resonant_where_the_clamped_wall_is():
    """At theta = 0 the clamped resonance J1(sqrt(kappa) r_out) = 0 is a regular point of the sliding wall."""
    from scipy.special import jn_zeros

    kappa = float(jn_zeros(1, 1)[0]) ** 2 / 75.0**2
    with pytest.raises(ResonanceError):
        oddgrowth.solve([30.0], kappa=kappa, theta=0.0, nu=0.35, R=450.0, r_out=75.0)
    sol = oddgrowth.solve([30.0, 75.0], kappa=kappa, theta=0.0, nu=0.35, R=450.0, r_out=75.0, wall="sliding")
    assert sol.condition < 1e3 and np.all(np.isfinite(sol.d_r))


@pytest.mark.parametrize("theta", [0.3, -0.7, 1.4, 2.5])
def test_kappa_to_zero_is_a_rigid_rotation_b0(theta):
    r = np.linspace(0.0, 75.0, 7)
    b0 = sliding_rotation_limit(theta, 0.35, 450.0, 75.0)
    assert b0 == pytest.approx(-1.35 * 75.0**2 * math.tan(theta) / (48 * 450.0**2), rel=1e-14)
    previous = None
    for kappa in (1e-6, 1e-8, 1e-10):
        sol = oddgrowth.solve(r, kappa=kappa, theta=theta, nu=0.35, R=450.0, r_out=75.0, wall="sliding")
        deviation = np.max(np.abs(sol.d_theta[1:] / r[1:] - b0)) / abs(b0)
        if previous is not None:
            assert deviation <= previous / 50  # O(kappa): 100x smaller kappa, ~100x closer
        previous = deviation
    at_zero = oddgrowth.solve(r, kappa=0.0, theta=theta, nu=0.35, R=450.0, r_out=75.0, wall="sliding")
    np.testing.assert_allclose(at_zero.d_theta, b0 * r, rtol=1e-15)
    assert at_zero.regime == "elastic"


def test_theta_pi_half_is_a_pure_rotation():
    kappa, nu = 0.01, 0.2
    lam = (1 + nu) / (1 - nu)
    r = np.linspace(0.0, 75.0, 5)
    sol = oddgrowth.solve(r, kappa=kappa, theta=math.pi / 2, nu=nu, R=450.0, r_out=75.0, wall="sliding")
    np.testing.assert_allclose(sol.d_theta, lam * r / (kappa * 450.0**2), rtol=1e-12)
    assert np.max(np.abs(sol.d_r)) <= 1e-12 * np.max(np.abs(sol.d_theta))


@settings(max_examples=40, deadline=None)
@given(log_x=st.floats(-6, 3.5), theta=st.floats(-3.1, 3.1), nu=st.floats(-0.9, 0.9))
def test_mirror_symmetry_and_agreement_with_the_spectral_solver(log_x, theta, nu):
    """theta -> -theta mirrors d_theta; two independent methods (closed form, Chebyshev) agree."""
    kappa = 10.0**log_x / 75.0**2
    r = np.linspace(0.0, 75.0, 11)
    try:
        sol = oddgrowth.solve(r, kappa=kappa, theta=theta, nu=nu, R=450.0, r_out=75.0, wall="sliding")
    except ResonanceError:
        return
    mirror = oddgrowth.solve(r, kappa=kappa, theta=-theta, nu=nu, R=450.0, r_out=75.0, wall="sliding")
    scale = np.max(np.hypot(sol.d_r, sol.d_theta))
    floor = max(1e-12, 100 * sol.condition * EPS)
    assert np.max(np.abs(mirror.d_r - sol.d_r)) <= floor * scale
    assert np.max(np.abs(mirror.d_theta + sol.d_theta)) <= floor * scale
    spectral = solve_spectral(kappa, theta, nu, 450.0, 75.0, wall="sliding", source="leading", tol=1e-12)
    if spectral.converged:
        s_r, s_t = spectral.evaluate(r)
        err = np.max(np.hypot(s_r - sol.d_r, s_t - sol.d_theta)) / scale
        assert err <= max(1e-9, 10 * sol.condition * spectral.error_estimate)


def test_profile_building_block_matches_solve():
    u = np.linspace(0.0, 1.0, 6)
    kappa, theta, nu, R, ro = 0.03, 0.9, 0.3, 300.0, 75.0
    f_r, f_t, regime, condition = sliding_profile(u, kappa * ro**2 * math.cos(theta), kappa * ro**2 * math.sin(theta),
                                                  nu)
    S = (1 + nu) * ro / (2 * R**2) * ro**2
    sol = oddgrowth.solve(u * ro, kappa=kappa, theta=theta, nu=nu, R=R, r_out=ro, wall="sliding")
    np.testing.assert_allclose(S * f_r, sol.d_r, rtol=1e-13, atol=1e-18)
    np.testing.assert_allclose(S * f_t, sol.d_theta, rtol=1e-13, atol=1e-18)
    assert regime == sol.regime and condition == sol.condition


def test_wall_and_source_are_validated():
    with pytest.raises(ValueError, match="wall='slip' is not one of clamped, sliding"):
        oddgrowth.solve([1.0], kappa=0.1, theta=0.0, nu=0.1, R=2.0, r_out=1.0, wall="slip")
    with pytest.raises(ValueError, match="source='full' is not one of leading, exact"):
        oddgrowth.solve([1.0], kappa=0.1, theta=0.0, nu=0.1, R=2.0, r_out=1.0, source="full")


def test_wall_profile_is_the_fitters_building_block_for_both_walls():
    from oddgrowth.numerics.bessel_solution import wall_profile

    u = np.linspace(0.0, 1.0, 5)
    kappa, theta, nu, R, ro = 0.02, 0.6, 0.3, 450.0, 75.0
    S = (1 + nu) * ro**3 / (2 * R**2)
    k_e, k_o = kappa * ro**2 * math.cos(theta), kappa * ro**2 * math.sin(theta)
    for wall in ("clamped", "sliding"):
        f_r, f_t, _, _ = wall_profile(u, k_e, k_o, nu, wall=wall)
        sol = oddgrowth.solve(u * ro, kappa=kappa, theta=theta, nu=nu, R=R, r_out=ro, wall=wall)
        np.testing.assert_allclose(S * f_r, sol.d_r, rtol=1e-12, atol=1e-17)
        np.testing.assert_allclose(S * f_t, sol.d_theta, rtol=1e-12, atol=1e-17)
    f_r, f_t, regime, _ = wall_profile(u, 0.0, 0.0, nu, wall="sliding")
    np.testing.assert_allclose(f_r, u * (1 - u * u) / 8, rtol=1e-15)
    assert not np.any(f_t) and regime == "series"
    (case,) = [c for c in RESONANT if "rotation" not in c["name"]][:1]
    X = case["kappa"] * case["r_out"] ** 2
    assert wall_profile(u, X * math.cos(case["theta"]), X * math.sin(case["theta"]), case["nu"],
                        wall="sliding")[2] == "resonant"
