"""The stable solver against the 40-digit mpmath table, on the hard cases, and by its properties."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from oddgrowth.numerics.bessel_solution import (
    RESONANCE_CONDITION_LIMIT,
    displacement,
    eigenvalues,
    solve,
)
from oddgrowth.theory.errors import ResonanceError

EPS = np.finfo(float).eps
TABLE = json.loads((Path(__file__).parent / "data" / "solver_reference.json").read_text())
VALUE_CASES = [c for c in TABLE["cases"] if c["expect"] == "value"]
RESONANT_CASES = [c for c in TABLE["cases"] if c["expect"] == "resonance"]
#: the issue's target: normwise relative error 1e-10, or 10x the float64 floor (condition * eps)
TARGET = 1e-10
FLOOR_FACTOR = 10.0


def _params(case):
    return {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}


def _normwise_error(d_r, d_theta, ref_r, ref_t):
    return np.max(np.hypot(d_r - ref_r, d_theta - ref_t)) / np.max(np.hypot(ref_r, ref_t))


@pytest.mark.parametrize("case", VALUE_CASES, ids=[f"{c['group']}: {c['name']}" for c in VALUE_CASES])
def test_matches_40_digit_reference(case):
    sol = solve(case["r"], **_params(case))
    ref_r = np.array([float(x) for x in case["d_r"]])
    ref_t = np.array([float(x) for x in case["d_theta"]])
    err = _normwise_error(sol.d_r, sol.d_theta, ref_r, ref_t)
    tol = max(TARGET, FLOOR_FACTOR * sol.condition * EPS)
    assert err <= tol, f"{sol.regime}: error {err:.3g} > {tol:.3g} (condition {sol.condition:.3g})"
    assert np.all(np.isfinite(sol.d_r)) and np.all(np.isfinite(sol.d_theta))


def test_table_covers_the_hard_cases():
    groups = {c["group"] for c in TABLE["cases"]}
    for needed in (
        "elastic",
        "small-kappa",
        "double-root",
        "complex/negative theta",
        "large kappa r_out^2",
        "extreme nu",
        "theta near 0 or pi",
        "near resonance",
        "resonance",
        "double root at a resonance",
    ):
        assert needed in groups
    kappas = [c["kappa"] for c in VALUE_CASES]
    assert min(k for k in kappas if k > 0) <= 1e-14 and max(c["kappa"] * c["r_out"] ** 2 for c in VALUE_CASES) >= 1e6
    nus = {c["nu"] for c in VALUE_CASES}
    assert {0.999, -0.999, 0.999999, -0.999999} <= nus
    regimes = {solve(c["r"], **_params(c)).regime for c in VALUE_CASES}
    assert regimes == {"elastic", "series", "bessel", "confluent"}


@pytest.mark.parametrize("case", RESONANT_CASES, ids=[c["name"] for c in RESONANT_CASES])
def test_exact_resonance_raises_and_names_the_mode(case):
    with pytest.raises(ResonanceError, match=r"resonance: J1\(omega_p r_out\) = 0") as info:
        solve(case["r"], **_params(case))
    assert info.value.mode == "omega_p"
    assert info.value.condition > RESONANCE_CONDITION_LIMIT


def test_elastic_formula_exact():
    r = np.linspace(0, 75.0, 11)
    d_r, d_t = displacement(r, kappa=0.0, theta=0.3, nu=-0.1, R=450.0, r_out=75.0)
    np.testing.assert_allclose(d_r, 0.9 * r * (75.0**2 - r**2) / (16 * 450.0**2), rtol=4 * EPS, atol=0)
    assert np.all(d_t == 0.0)


def test_endpoints_vanish_exactly():
    for kappa, theta in ((0.026, math.pi / 6), (3.0, 2.0), (1e-9, -1.0), (0.026, 0.5345268685837)):
        d_r, d_t = displacement(np.array([0.0, 75.0]), kappa=kappa, theta=theta, nu=0.35, R=450.0, r_out=75.0)
        assert np.all(d_r == 0.0) and np.all(d_t == 0.0)


def test_broadcasts_over_r_shape():
    r = np.linspace(0, 2.0, 6).reshape(2, 3)
    d_r, d_t = displacement(r, kappa=5.0, theta=0.4, nu=0.1, R=10.0, r_out=2.0)
    assert d_r.shape == d_t.shape == (2, 3)
    flat_r, _flat_t = displacement(r.ravel(), kappa=5.0, theta=0.4, nu=0.1, R=10.0, r_out=2.0)
    np.testing.assert_array_equal(d_r.ravel(), flat_r)
    scalar = displacement(1.0, kappa=5.0, theta=0.4, nu=0.1, R=10.0, r_out=2.0)
    assert scalar[0].shape == () and scalar[1].shape == ()


def test_eigenvalues_solve_the_characteristic_equation():
    for kappa, theta, nu in ((0.026, 0.5, 0.35), (2.0, 2.5, -0.7), (1e-3, 0.0, 0.999999), (5.0, 1.2, 0.2)):
        lam = (1 + nu) / (1 - nu)
        for mu in eigenvalues(kappa, theta, nu):
            # det(Gamma - mu D) = (1+lam) mu^2 - kappa cos(theta) (lam+2) mu + kappa^2, scaled by kappa^2
            residual = (1 + lam) * mu**2 - kappa * math.cos(theta) * (lam + 2) * mu + kappa**2
            assert abs(residual) <= 1e-13 * (1 + lam) * kappa**2


def test_paper_scene_is_near_the_double_root():
    # the paper's low-pressure fit has omega_m and omega_p within 12 % of each other
    mu_m, mu_p = eigenvalues(0.026, math.pi / 6, 0.35)
    assert mu_m.imag == mu_p.imag == 0.0 and 0.88 < math.sqrt(mu_m.real / mu_p.real) < 0.9


def test_small_kappa_is_continuous_with_elastic():
    r = np.linspace(0, 75.0, 31)
    base = displacement(r, kappa=0.0, theta=0.3, nu=0.2, R=450.0, r_out=75.0)[0]
    for kappa in (1e-16, 1e-12, 1e-9):
        d_r, d_t = displacement(r, kappa=kappa, theta=0.3, nu=0.2, R=450.0, r_out=75.0)
        # first correction is O(kappa r_out^2) relative
        assert np.max(np.abs(d_r - base)) <= 2 * kappa * 75.0**2 * np.max(np.abs(base)) + 4 * EPS
        assert np.max(np.abs(d_t)) <= kappa * 75.0**2 * np.max(np.abs(base))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(nu=1.2), r"nu=1.2 is outside \(-1, 1\)"),
        (dict(nu=-1.0), r"nu=-1.0 is outside \(-1, 1\)"),
        (dict(kappa=-1e-3), r"kappa=-0.001 must be >= 0"),
        (dict(kappa=float("nan")), r"kappa=nan is not finite"),
        (dict(theta=float("inf")), r"theta=inf is not finite"),
        (dict(R=37.5), r"R=37.5 must be > r_out/2 = 37.5"),
        (dict(r_out=0.0), r"r_out=0.0 must be > 0"),
        (dict(r=[0.0, 75.1]), r"r=75.1 is outside \[0, r_out\] = \[0, 75.0\]"),
        (dict(r=[-1e-9]), r"r=-1e-09 is outside"),
        (dict(r=[float("nan")]), r"r=nan is not finite"),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    args = dict(r=[0.0, 10.0], kappa=0.026, theta=0.5, nu=0.35, R=450.0, r_out=75.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        solve(**args)


def test_non_number_is_a_type_error():
    with pytest.raises(TypeError, match=r"nu='0\.3' is not a real number"):
        solve([1.0], kappa=0.0, theta=0.0, nu="0.3", R=450.0, r_out=75.0)


# --- properties over random admissible parameters ---------------------------------------------------


def _chebyshev_residual(kappa, theta, nu, R, r_out, n=80, field=displacement):
    """Max ODE residual of the float solution, by spectral differentiation of its Chebyshev interpolant.

    Returns (residual, scale): the residual of ``D L1[v] + Gamma v + (lam r / R^2) e_r`` at interior
    points, and the size of its largest term there.  Spectral differentiation on ``n`` points costs
    about ``eps * n^4`` relative, hence the tolerance used below.
    """
    from numpy.polynomial import chebyshev as C

    x = np.cos(np.pi * (np.arange(n) + 0.5) / n)  # Chebyshev points on (-1, 1)
    r = 0.5 * r_out * (x + 1)
    d_r, d_t = field(r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out)
    lam = (1 + nu) / (1 - nu)
    r_eval = r_out * np.linspace(0.1, 0.9, 41)
    x_eval = 2 * r_eval / r_out - 1
    out, scale = [], 0.0
    terms = {}
    for name, comp in (("r", d_r), ("t", d_t)):
        coef = C.chebfit(x, comp, n - 1)
        v = C.chebval(x_eval, coef)
        dv = C.chebval(x_eval, C.chebder(coef)) * (2 / r_out)
        d2v = C.chebval(x_eval, C.chebder(coef, 2)) * (2 / r_out) ** 2
        terms[name] = (v, d2v + dv / r_eval - v / r_eval**2)
    (vr, L1r), (vt, L1t) = terms["r"], terms["t"]
    c, s = math.cos(theta), math.sin(theta)
    res_r = (1 + lam) * L1r + kappa * (c * vr - s * vt) + lam * r_eval / R**2
    res_t = L1t + kappa * (s * vr + c * vt)
    scale = max(np.max(np.abs((1 + lam) * L1r)), np.max(np.abs(lam * r_eval / R**2)), np.max(np.abs(L1t)))
    out = max(np.max(np.abs(res_r)), np.max(np.abs(res_t)))
    return out, scale


admissible = dict(
    kappa_hat=st.one_of(st.just(0.0), st.floats(1e-8, 300.0)),
    theta=st.floats(-math.pi, math.pi),
    nu=st.floats(-0.95, 0.95),
    R_ratio=st.floats(0.6, 50.0),
    r_out=st.floats(0.1, 100.0),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(**admissible)
def test_solution_satisfies_the_ode(kappa_hat, theta, nu, R_ratio, r_out):
    kappa, R = kappa_hat / r_out**2, R_ratio * r_out
    try:
        sol = solve(np.array([r_out]), kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out)
    except ResonanceError:
        assume(False)
    assume(sol.condition < 1e4)  # near a resonance the residual test measures the resonance, not the solver
    residual, scale = _chebyshev_residual(kappa, theta, nu, R, r_out)
    assert residual <= 1e-6 * scale, (residual, scale)
    assert sol.d_r[0] == 0.0 and sol.d_theta[0] == 0.0  # d(r_out) = 0


@settings(max_examples=200, deadline=None)
@given(**admissible)
def test_mirror_symmetry_flips_only_d_theta(kappa_hat, theta, nu, R_ratio, r_out):
    kappa, R = kappa_hat / r_out**2, R_ratio * r_out
    r = np.linspace(0.0, r_out, 9)
    try:
        plus = displacement(r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out)
        minus = displacement(r, kappa=kappa, theta=-theta, nu=nu, R=R, r_out=r_out)
    except ResonanceError:
        assume(False)
    scale = max(np.max(np.abs(plus[0])), np.max(np.abs(plus[1])), 1e-300)
    np.testing.assert_allclose(minus[0], plus[0], rtol=0, atol=8 * EPS * scale)
    np.testing.assert_allclose(minus[1], -plus[1], rtol=0, atol=8 * EPS * scale)


def test_residual_check_detects_a_wrong_solution():
    """The ODE-residual property must be able to fail: a sign error in theta is caught."""
    kappa, theta, nu, R, r_out = 0.026, 0.5, 0.35, 450.0, 75.0
    good, scale = _chebyshev_residual(kappa, theta, nu, R, r_out)
    assert good <= 1e-6 * scale
    # the theta-mirrored field (a sign error in Rot) must not pass
    mirrored = lambda r, **kw: displacement(r, **{**kw, "theta": -kw["theta"]})  # noqa: E731
    bad, _ = _chebyshev_residual(kappa, theta, nu, R, r_out, field=mirrored)
    assert bad > 1e-3 * scale


def test_series_coefficients_are_cached_per_grid_and_read_only():
    from oddgrowth.numerics.series_branch import eta

    u = np.linspace(0.0, 1.0, 7)
    first = eta(u)
    assert np.shares_memory(eta(u.copy()), first)  # same contents: the cached array
    assert not first.flags.writeable
    assert eta(np.linspace(0.0, 1.0, 8)).shape[0] == 8


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
@pytest.mark.parametrize("kappa", [1e-6, 0.026, 5.0])  # series, Bessel, large
def test_scalar_radius_gives_scalar_shape(kappa, wall):
    d_r, d_t = displacement(37.5, kappa=kappa, theta=0.3, nu=0.35, R=450.0, r_out=75.0, wall=wall)
    assert np.shape(d_r) == np.shape(d_t) == ()
    grid = displacement(np.array([[37.5]]), kappa=kappa, theta=0.3, nu=0.35, R=450.0, r_out=75.0, wall=wall)
    assert grid[0].shape == (1, 1) and float(grid[0][0, 0]) == float(d_r)


def test_reported_error_bound_holds_on_both_reference_tables():
    """``Solution.error_bound`` (``ROUNDING_FACTOR x condition x eps`` for the closed forms, plus the spectral
    estimate for the exact source) is not exceeded by the measured error on any value case of either table."""
    walls = json.loads((Path(__file__).parent / "data" / "wall_reference.json").read_text())
    cases = VALUE_CASES + [c for c in walls["cases"] if c["expect"] == "value"]
    worst = 0.0
    for case in cases:
        extra = {k: case[k] for k in ("wall", "source") if k in case}
        sol = solve(case["r"], **_params(case), **extra)
        ref_r = np.array([float(x) for x in case["d_r"]])
        ref_t = np.array([float(x) for x in case["d_theta"]])
        worst = max(worst, _normwise_error(sol.d_r, sol.d_theta, ref_r, ref_t) / sol.error_bound)
    assert worst <= 1.0, f"measured error up to {worst:.3g} times the reported bound"
