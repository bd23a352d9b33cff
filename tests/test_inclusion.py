"""The inflated-inclusion evaluator: the 30-digit table, its resonances, identities (ODE, walls, mirror, linearity),
limits (kappa -> 0, the double root, kappa r_out^2 to 1e6, nu -> +-1, r_in/r_out), blocks and bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import oddgrowth
from oddgrowth import Inclusion
from oddgrowth.numerics import blocks
from oddgrowth.numerics import inclusion as inc
from oddgrowth.numerics.fields import solver_for
from oddgrowth.numerics.regimes import RESONANCE_CONDITION_LIMIT
from oddgrowth.theory.errors import ResonanceError

EPS = np.finfo(float).eps
TABLE = json.loads((Path(__file__).parent / "data" / "inclusion_reference.json").read_text())
VALUES = [c for c in TABLE["cases"] if c["expect"] == "value"]
RESONANT = [c for c in TABLE["cases"] if c["expect"] == "resonance"]
COMBOS = [("clamped", "clamped"), ("clamped", "sliding"), ("sliding", "clamped"), ("sliding", "sliding")]
#: an error bound that says "useful": every table case away from a resonance must be at least this accurate
USEFUL_BOUND = 1e-10


def _radii(case):
    """The table's radii: ``r_in + (r_out - r_in) t`` for its fractions, both ends exact (as its generator)."""
    r_in, r_out = case["r_in"], case["r_out"]
    rs = [r_in + (r_out - r_in) * t for t in TABLE["fractions"]]
    rs[0], rs[-1] = r_in, r_out
    return np.array(rs)


def _solve(case, r=None):
    growth = Inclusion(case["r_in"], case["delta"], inner=case["inner"])
    return oddgrowth.solve(_radii(case) if r is None else r, kappa=case["kappa"], theta=case["theta"], nu=case["nu"],
                           r_out=case["r_out"], growth=growth, wall=case["wall"])


def _error(sol, case):
    ref_r = np.array([float(x) for x in case["d_r"]])
    ref_t = np.array([float(x) for x in case["d_theta"]])
    return float(np.max(np.hypot(sol.d_r - ref_r, sol.d_theta - ref_t)) / np.max(np.hypot(ref_r, ref_t)))


def _id(c):
    return f"{c['group']}: {c['inner'][0].upper()}{c['wall'][0].upper()} {c['name']}"


@pytest.mark.parametrize("case", VALUES, ids=[_id(c) for c in VALUES])
def test_matches_the_30_digit_table_within_its_error_bound(case):
    """The reported ``error_bound`` bounds the normwise error against the oracle (and is useful away from the
    resonances)."""
    sol = _solve(case)
    err = _error(sol, case)
    assert err <= sol.error_bound, f"{sol.regime}: error {err:.3g} > bound {sol.error_bound:.3g}"
    assert sol.error_bound >= inc.ROUNDING_FACTOR * sol.condition * EPS  # the bound covers the problem's floor
    if "resonance" not in case["group"]:
        assert sol.error_bound <= USEFUL_BOUND, f"bound {sol.error_bound:.3g} (condition {sol.condition:.3g})"
    assert sol.wall == case["wall"] and sol.source == "none" and sol.evaluator == "closed form"


@pytest.mark.parametrize("case", RESONANT, ids=[_id(c) for c in RESONANT])
def test_the_scenes_own_resonances_raise(case):
    with pytest.raises(ResonanceError, match="resonance of the inclusion scene") as info:
        _solve(case)
    assert info.value.mode == "inclusion" and info.value.condition > RESONANCE_CONDITION_LIMIT
    assert math.isnan(info.value.omega.real)


def test_the_table_covers_the_box_of_the_issue():
    groups = {c["group"] for c in VALUES}
    for needed in ("elastic", "small kappa", "paper-like", "complex", "negative real", "double root", "extreme nu",
                   "theta near 0, pi", "near resonance", "small-kappa resonance", "large kappa r_out^2"):
        assert needed in groups, needed
    assert {(c["inner"], c["wall"]) for c in VALUES} == set(COMBOS)
    assert {(c["inner"], c["wall"]) for c in RESONANT} == set(COMBOS)
    x_hat = [c["kappa"] * c["r_out"] ** 2 for c in VALUES]
    assert min(x_hat) == 0.0 and max(x_hat) >= 1e5 and any(1e3 <= x <= 3000 for x in x_hat)
    thetas = [c["theta"] for c in VALUES]
    assert min(thetas) < -3.0 and max(thetas) > 3.1
    nus = [c["nu"] for c in VALUES]
    assert min(nus) <= -0.9 and max(nus) >= 0.95
    ratios = [c["r_in"] / c["r_out"] for c in VALUES]
    assert min(ratios) <= 0.01 and max(ratios) >= 0.2
    regimes = {_solve(c).regime for c in VALUES}
    assert regimes == {"elastic", "series", "bessel", "confluent"}


def test_next_to_a_resonance_the_condition_is_the_distance():
    """1e-3 and 1e-9 from each pair's resonance: the reported condition grows like the inverse distance (the
    problem's own), and the error stays below the bound."""
    for inner, wall in COMBOS:
        near = {c["name"].split("X_res*")[1]: c for c in VALUES if c["group"] == "near resonance"
                and (c["inner"], c["wall"]) == (inner, wall)}
        far, close = _solve(near["(1+1e-3)"]), _solve(near["(1+1e-9)"])
        assert 1e2 < far.condition < 1e5 and 1e8 < close.condition < 1e11
        assert 1e4 < close.condition / far.condition < 1e8


def test_the_condition_is_the_problems_own_where_a_plain_basis_would_not_be():
    """At kappa r_out^2 = 3000 with complex frequencies a plain J1/Y1 wall system has condition ~1e16
    (derivations.inclusion); the reported condition (and the error bound) stay small."""
    (case,) = [c for c in VALUES
               if c["name"] == "kappa r_out^2=3000 theta=1.2" and c["inner"] == c["wall"] == "clamped"]
    sol = _solve(case)
    assert sol.condition < 1e3 and sol.error_bound < 1e-12
    assert _error(sol, case) < 1e-14


# --- identities -------------------------------------------------------------------------------------------------
def _chebyshev_in_log(u_in, n):
    """Chebyshev-Lobatto points in ``s = log u`` on ``[log u_in, 0]`` and the derivative matrix ``d/ds``."""
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)
    c = np.where((j == 0) | (j == n), 2.0, 1.0) * (-1.0) ** j
    dx = x[:, None] - x[None, :]
    D = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    D -= np.diag(D.sum(axis=1))
    half = -math.log(u_in) / 2.0
    s = math.log(u_in) / 2.0 + half * x  # x = 1 -> s = 0 (u = 1), x = -1 -> u = u_in
    return np.exp(s), D / half


def _residuals(kappa_hat, theta, nu, u_in, inner, wall, n=64):
    """``u^2 (D L1 v + A v)`` on a log-Chebyshev grid (``u^2 L1 = d^2/ds^2 - 1``) relative to ``max |v|``, and the
    shear ``(d/du - 1/u) v_theta`` at the sliding walls (relative too), by spectral differentiation."""
    u, Ds = _chebyshev_in_log(u_in, n)
    u[0], u[-1] = 1.0, u_in
    r_out = 75.0
    sol = oddgrowth.solve(u * r_out, kappa=kappa_hat / r_out**2, theta=theta, nu=nu, r_out=r_out,
                          growth=Inclusion(u_in * r_out, 0.75, inner=inner), wall=wall)
    v = np.stack([sol.d_r, sol.d_theta])
    lam = (1 + nu) / (1 - nu)
    A = kappa_hat * np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    vs = v @ Ds.T
    vss = vs @ Ds.T
    res = np.diag([1 + lam, 1.0]) @ (vss - v) + (u**2) * (A @ v)
    scale = np.max(np.abs(v))
    shear = vs[1] / u - v[1] / u  # (d/du - 1/u) v_t, d/du = (1/u) d/ds
    out = {"ode": float(np.max(np.abs(res)) / scale / max(1.0, kappa_hat)),
           "inner shear": float(abs(shear[-1]) / scale * u_in), "outer shear": float(abs(shear[0]) / scale)}
    return sol, out


@pytest.mark.parametrize("inner, wall", COMBOS)
@pytest.mark.parametrize("kappa_hat, theta, nu, u_in", [(0.5, 0.4, 0.3, 0.05), (40.0, 1.3, -0.5, 0.02),
                                                        (120.0, -2.8, 0.8, 0.15), (25.0, 0.5345, 0.35, 0.1)])
def test_substituted_back_the_field_solves_the_system_and_the_walls(kappa_hat, theta, nu, u_in, inner, wall):
    """Spectral derivatives in ``log r`` (64 points; differentiation error ~1e-10 of max|v| for these scenes)."""
    sol, res = _residuals(kappa_hat, theta, nu, u_in, inner, wall)
    assert res["ode"] < 1e-8, res
    if inner == "sliding":
        assert res["inner shear"] < 1e-8, res
    if wall == "sliding":
        assert res["outer shear"] < 1e-8, res
    # the Dirichlet conditions hold exactly (imposed where r is a wall)
    assert sol.d_r[-1] == 0.75 and sol.d_r[0] == 0.0
    if inner == "clamped":
        assert sol.d_theta[-1] == 0.0
    if wall == "clamped":
        assert sol.d_theta[0] == 0.0


@settings(max_examples=40, deadline=None)
@given(log_x=st.floats(-3, math.log10(3000)), theta=st.floats(-math.pi, math.pi), nu=st.floats(-0.9, 0.95),
       log_u=st.floats(math.log10(0.01), math.log10(0.2)), combo=st.sampled_from(COMBOS))
def test_property_sweep_over_the_box(log_x, theta, nu, log_u, combo):
    """Over the issue's parameter box: mirror symmetry theta -> -theta flips d_theta, linearity in delta, finite and
    useful bounds (or a ResonanceError), and the ODE by spectral derivatives where they resolve the field."""
    inner, wall = combo
    kappa_hat, u_in, r_out = 10.0**log_x, 10.0**log_u, 75.0
    r = u_in * r_out + (r_out - u_in * r_out) * np.linspace(0.0, 1.0, 9)
    r[-1] = r_out

    def run(th, delta=0.75):
        return oddgrowth.solve(r, kappa=kappa_hat / r_out**2, theta=th, nu=nu, r_out=r_out,
                               growth=Inclusion(u_in * r_out, delta, inner=inner), wall=wall)

    try:
        sol = run(theta)
    except ResonanceError:
        return
    mirror, doubled = run(-theta), run(theta, 1.5)
    scale = np.max(np.hypot(sol.d_r, sol.d_theta))
    floor = 4 * sol.error_bound * scale
    assert np.max(np.abs(mirror.d_r - sol.d_r)) <= floor
    assert np.max(np.abs(mirror.d_theta + sol.d_theta)) <= floor
    np.testing.assert_allclose(doubled.d_r, 2.0 * sol.d_r, rtol=4 * EPS, atol=0)
    np.testing.assert_allclose(doubled.d_theta, 2.0 * sol.d_theta, rtol=4 * EPS, atol=0)
    assert math.isfinite(sol.error_bound) and sol.error_bound >= inc.ROUNDING_FACTOR * EPS
    if kappa_hat <= 400 and sol.condition < 1e6:
        _, res = _residuals(kappa_hat, theta, nu, u_in, inner, wall)
        assert res["ode"] < 1e-7, res


def test_linearity_in_delta_is_exact_up_to_rounding():
    base = dict(kappa=0.03, theta=0.9, nu=0.2, r_out=75.0, wall="sliding")
    r = np.linspace(2.0, 75.0, 7)
    a = oddgrowth.solve(r, **base, growth=Inclusion(2.0, 0.1, inner="sliding"))
    b = oddgrowth.solve(r, **base, growth=Inclusion(2.0, -0.37, inner="sliding"))
    np.testing.assert_allclose(b.d_r, -3.7 * a.d_r, rtol=4 * EPS, atol=1e-300)
    np.testing.assert_allclose(b.d_theta, -3.7 * a.d_theta, rtol=4 * EPS, atol=1e-300)
    assert a.condition == b.condition and a.regime == b.regime


# --- limits -------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("inner, wall", COMBOS)
def test_kappa_zero_is_the_derived_elastic_solution_and_tiny_kappa_joins_it(inner, wall):
    r_in, r_out, delta, theta = 3.0, 75.0, 0.2, 0.7
    r = np.linspace(r_in, r_out, 9)
    growth = Inclusion(r_in, delta, inner=inner)
    elastic = oddgrowth.solve(r, kappa=0.0, theta=theta, nu=0.1, r_out=r_out, growth=growth, wall=wall)
    assert elastic.regime == "elastic"
    np.testing.assert_allclose(elastic.d_r, delta * r_in * (r_out**2 / r - r) / (r_out**2 - r_in**2), rtol=1e-15,
                               atol=1e-18)
    rotation = -delta * r_in * math.tan(theta) / (r_out**2 + r_in**2) if inner == wall == "sliding" else 0.0
    np.testing.assert_allclose(elastic.d_theta, rotation * r, rtol=1e-15, atol=1e-300)
    previous = None
    for x_hat in (1e-4, 1e-6, 1e-8):  # d - d_elastic = O(kappa): 100x smaller kappa, ~100x closer
        sol = oddgrowth.solve(r, kappa=x_hat / r_out**2, theta=theta, nu=0.1, r_out=r_out, growth=growth, wall=wall)
        assert sol.regime == "series"
        deviation = np.max(np.hypot(sol.d_r - elastic.d_r, sol.d_theta - elastic.d_theta)) / delta
        if previous is not None:
            assert deviation <= previous / 50
        previous = deviation
    at_threshold = oddgrowth.solve(r, kappa=2 * inc.KAPPA_HAT_ELASTIC / r_out**2, theta=theta, nu=0.1, r_out=r_out,
                                   growth=growth, wall=wall)
    assert np.max(np.hypot(at_threshold.d_r - elastic.d_r, at_threshold.d_theta - elastic.d_theta)) <= 4 * EPS * delta


def test_small_kappa_keeps_d_theta_relatively_accurate():
    """The series branch is exact through kappa -> 0: the O(kappa) tangential field is right to rounding relative to
    itself, not only to max|d| (the weakly pinned CS scene, where it is largest)."""
    (case,) = [c for c in VALUES if c["name"] == "kappa r_out^2=1e-14" and c["inner"] == "clamped"
               and c["wall"] == "sliding"]
    sol = _solve(case)
    ref_t = np.array([float(x) for x in case["d_theta"]])
    assert np.max(np.abs(sol.d_theta - ref_t)) <= 1e-12 * np.max(np.abs(ref_t))


def test_both_walls_sliding_at_kappa_zero_and_theta_pi_half_is_a_resonance():
    """The rotation limit ``B ~ tan(theta)`` has no limit at theta = pi/2: the solver says so."""
    growth = Inclusion(3.0, 0.2, inner="sliding")
    with pytest.raises(ResonanceError, match="resonance of the inclusion scene"):
        oddgrowth.solve([3.0, 75.0], kappa=0.0, theta=math.pi / 2, nu=0.1, r_out=75.0, growth=growth, wall="sliding")
    sol = oddgrowth.solve([3.0, 75.0], kappa=0.0, theta=math.pi / 2, nu=0.1, r_out=75.0, growth=growth,
                          wall="clamped")
    assert sol.d_theta.tolist() == [0.0, 0.0]


@pytest.mark.parametrize("side", [-1, 1])
def test_the_branches_join_at_the_series_radius_and_the_double_root(side):
    """Just inside and outside the series disk, and inside and outside the confluent band around the double root,
    every branch meets the closed form at 60 digits within its own bound."""
    from oddgrowth.theory.material import double_root_theta

    r_out, r_in = 75.0, 2.0
    r = np.linspace(r_in, r_out, 7)
    growth = Inclusion(r_in, 0.1, inner="sliding")
    xi = max(abs(v) for v in np.roots([1.0, 0.5 * (3 - 0.35) * math.cos(0.3), 0.5 * (1 - 0.35)]))
    x_hat = inc.SERIES_RADIUS / xi * (1 + side * 1e-6)
    sol = oddgrowth.solve(r, kappa=x_hat / r_out**2, theta=0.3, nu=0.35, r_out=r_out, growth=growth)
    assert sol.regime == ("bessel" if side > 0 else "series")
    ref = _mp_reference(r, x_hat / r_out**2, 0.3, 0.35, r_in, 0.1, r_out, "sliding", "clamped")
    assert np.max(np.hypot(sol.d_r - ref[0], sol.d_theta - ref[1])) / 0.1 <= sol.error_bound
    th = double_root_theta(0.35)
    regimes = set()
    for dt in np.geomspace(1e-5, 2e-2, 12):
        sol = oddgrowth.solve(r, kappa=100.0 / r_out**2, theta=th + side * dt, nu=0.35, r_out=r_out, growth=growth)
        regimes.add(sol.regime)
        ref = _mp_reference(r, 100.0 / r_out**2, th + side * dt, 0.35, r_in, 0.1, r_out, "sliding", "clamped")
        assert np.max(np.hypot(sol.d_r - ref[0], sol.d_theta - ref[1])) / 0.1 <= sol.error_bound
    assert regimes == {"confluent", "bessel"}


def _mp_reference(r, kappa, theta, nu, r_in, delta, r_out, inner, wall, dps=60):
    """The closed form at ``dps`` digits in the scaled basis (derivations.inclusion): for checks beyond the stored
    oracle (its basis, at high precision; the oracle itself agrees with it on the table, see its generator)."""
    from oddgrowth.derivations import inclusion as derivation

    with mpmath.workdps(dps):
        f = derivation.closed_form_solution(*(mpmath.mpf(float(x)) for x in (kappa, theta, nu, r_in, delta, r_out)),
                                            inner, wall, basis="scaled")
        values = [f(mpmath.mpf(float(x))) for x in r]
    return np.array([float(a) for a, _ in values]), np.array([float(b) for _, b in values])


@pytest.mark.parametrize("theta", [0.3, 1.2, 2.5, -3.0, 0.5345268686])
@pytest.mark.parametrize("inner, wall", [("clamped", "sliding"), ("sliding", "clamped")])
def test_kappa_r_out_squared_one_million_is_stable(theta, inner, wall):
    """Beyond the oracle's range (it costs ~20 s at 1e5): against the closed form in the scaled basis at 60 digits;
    real, complex, negative-real and near-double-root frequencies, ``|omega| r_out ~ 1000``."""
    r_out, r_in = 75.0, 3.75
    r = np.array([r_in, r_in * 1.01, r_in * 1.1, 10.0, 40.0, 74.9, r_out])
    sol = oddgrowth.solve(r, kappa=1e6 / r_out**2, theta=theta, nu=0.35, r_out=r_out,
                          growth=Inclusion(r_in, 0.75, inner=inner), wall=wall)
    ref = _mp_reference(r, 1e6 / r_out**2, theta, 0.35, r_in, 0.75, r_out, inner, wall, dps=80)
    err = np.max(np.hypot(sol.d_r - ref[0], sol.d_theta - ref[1])) / np.max(np.hypot(*ref))
    assert err <= sol.error_bound and sol.error_bound < 1e-8


@pytest.mark.parametrize("nu", [-0.999999, 0.999999])
@pytest.mark.parametrize("inner, wall", COMBOS)
def test_nu_to_plus_minus_one(nu, inner, wall):
    r_out, r_in = 75.0, 3.75
    r = np.linspace(r_in, r_out, 6)
    sol = oddgrowth.solve(r, kappa=146.25 / r_out**2, theta=0.7, nu=nu, r_out=r_out,
                          growth=Inclusion(r_in, 0.75, inner=inner), wall=wall)
    ref = _mp_reference(r, 146.25 / r_out**2, 0.7, nu, r_in, 0.75, r_out, inner, wall)
    err = np.max(np.hypot(sol.d_r - ref[0], sol.d_theta - ref[1])) / np.max(np.hypot(*ref))
    assert err <= sol.error_bound < 1e-10


@pytest.mark.parametrize("u_in", [1e-6, 1e-4, 0.3, 0.7, 0.97])
@pytest.mark.parametrize("inner, wall", COMBOS)
def test_inclusion_radius_beyond_the_issues_range(u_in, inner, wall):
    r_out = 75.0
    r = u_in * r_out + (r_out - u_in * r_out) * np.linspace(0.0, 1.0, 6)
    r[-1] = r_out
    kappa = 40.0 / r_out**2
    sol = oddgrowth.solve(r, kappa=kappa, theta=0.9, nu=0.3, r_out=r_out, growth=Inclusion(u_in * r_out, 0.1,
                                                                                           inner=inner), wall=wall)
    ref = _mp_reference(r, kappa, 0.9, 0.3, u_in * r_out, 0.1, r_out, inner, wall)
    err = np.max(np.hypot(sol.d_r - ref[0], sol.d_theta - ref[1])) / np.max(np.hypot(*ref))
    assert err <= sol.error_bound


def test_the_weakly_pinned_rotation_resonance_sits_where_derived():
    """Inner clamped, outer sliding: the resonance ``kappa r_out^2 cos(theta) ~ 8 (r_in/r_out)^2`` (generated from
    the derivation) is found by the solver's condition."""
    from oddgrowth.numerics import _generated as gen

    r_out, r_in, theta = 75.0, 0.075, 0.3
    x_res = float(gen.inclusion_cs_resonance(r_in, r_out)) * r_out**2 / math.cos(theta)
    growth = Inclusion(r_in, 0.01, inner="clamped")
    conditions = []
    for f in (0.5, 0.99, 1.01, 2.0):
        sol = oddgrowth.solve([r_in, r_out], kappa=f * x_res / r_out**2, theta=theta, nu=0.35, r_out=r_out,
                              growth=growth, wall="sliding")
        conditions.append(sol.condition)
    assert conditions[1] > 50 * conditions[0] and conditions[2] > 50 * conditions[3]


# --- the interface ------------------------------------------------------------------------------------------------
def test_registered_for_the_inclusion_and_found_through_the_public_api():
    g = Inclusion(5.0, 0.1, r_out=75.0)
    assert solver_for(g) is inc.solve_inclusion
    d_r, d_t = oddgrowth.displacement([5.0, 40.0, 75.0], kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=g)
    assert d_r[0] == 0.1 and d_r[2] == 0.0 and d_t[0] == 0.0 and d_t[2] == 0.0


def test_source_has_no_meaning_here():
    g = Inclusion(5.0, 0.1)
    for source in ("leading", "exact"):
        with pytest.raises(ValueError, match=f"source='{source}' has no meaning for the inclusion scene"):
            oddgrowth.solve([10.0], kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=g, source=source)
    sol = oddgrowth.solve([10.0], kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=g, tol=1e-6)
    assert sol.source == "none" and sol.error_bound <= 1e-6


def test_bad_input_names_the_argument():
    g = Inclusion(5.0, 0.1)
    with pytest.raises(ValueError, match=r"r=4\.0 is outside \[r_in, r_out\] = \[5\.0, 75\.0\]"):
        oddgrowth.solve([4.0, 10.0], kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=g)
    with pytest.raises(ValueError, match=r"r_in=1e-08 is below the smallest inclusion the solver takes"):
        oddgrowth.solve([1e-8], kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=Inclusion(1e-8, 1e-9))
    with pytest.raises(ValueError, match=r"r_in=80\.0 must be < r_out=75\.0"):
        oddgrowth.solve([80.0], kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=Inclusion(80.0, 1.0))


def test_empty_and_shaped_radii():
    g = Inclusion(5.0, 0.1)
    empty = oddgrowth.solve(np.zeros((0, 3)), kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=g)
    assert empty.d_r.shape == (0, 3) and empty.d_theta.shape == (0, 3)
    grid = np.linspace(5.0, 75.0, 12).reshape(3, 4)
    sol = oddgrowth.solve(grid, kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=g)
    flat = oddgrowth.solve(grid.ravel(), kappa=0.02, theta=0.4, nu=0.3, r_out=75.0, growth=g)
    assert sol.d_r.shape == (3, 4)
    np.testing.assert_array_equal(sol.d_r.ravel(), flat.d_r)


@pytest.mark.parametrize("kappa_hat, theta", [(0.3, 0.4), (200.0, 1.2), (100.0, 0.5345268686), (50.0, 0.3)])
def test_blocks_give_the_same_field(monkeypatch, kappa_hat, theta):
    """More than BLOCK_SIZE radii: evaluated block by block with one set-up (bounded work arrays), the same values."""
    r = np.linspace(2.0, 75.0, 1001)
    g = Inclusion(2.0, 0.1, inner="sliding")
    whole = oddgrowth.solve(r, kappa=kappa_hat / 75.0**2, theta=theta, nu=0.35, r_out=75.0, growth=g)
    monkeypatch.setattr(blocks, "BLOCK_SIZE", 100)
    parts = oddgrowth.solve(r, kappa=kappa_hat / 75.0**2, theta=theta, nu=0.35, r_out=75.0, growth=g)
    scale = np.max(np.hypot(whole.d_r, whole.d_theta))
    assert np.max(np.abs(parts.d_r - whole.d_r)) <= 4 * EPS * scale
    assert np.max(np.abs(parts.d_theta - whole.d_theta)) <= 4 * EPS * scale
    assert (parts.regime, parts.condition, parts.error_bound) == (whole.regime, whole.condition, whole.error_bound)


def test_torque_quadrature_integrates_the_modes_exactly():
    """The torque row's log-u Gauss-Legendre rule against the closed-form torque of a mode,
    ``int_{u_in}^1 u^2 J1(Z u) du = [u^2 J2(Z u)/Z]``, ``int u^2 Y1 = [u^2 Y2/Z]`` (derivations.inclusion)."""
    from scipy import special

    for u_in in (1e-4, 0.01, 0.2):
        u, w = inc._torque_rule(u_in)
        for Z in (0.05, 1.0, math.sqrt(inc.TORQUE_BELOW) * 1.6):
            exact_j = (special.jv(2, Z) - u_in**2 * special.jv(2, Z * u_in)) / Z
            assert abs(w @ special.j1(Z * u) - exact_j) <= 1e-14 * max(1.0, abs(exact_j))
            exact_y = (special.yv(2, Z) - u_in**2 * special.yv(2, Z * u_in)) / Z
            scale = max(abs(special.yv(2, Z)), u_in**2 * abs(special.yv(2, Z * u_in))) / Z
            assert abs(w @ special.y1(Z * u) - exact_y) <= 1e-14 * scale
