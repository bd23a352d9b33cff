"""The inclusion derivation: every check passes; the rotation limit two ways; the resonances; the generated blocks."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from oddgrowth.derivations import inclusion, inclusion_checks
from oddgrowth.derivations.symbols import delta, nu, r, r_in, r_out, theta
from oddgrowth.numerics import _generated as gen


@pytest.fixture(scope="module")
def step():
    return inclusion_checks.derive()


def test_every_check_passes(step):
    failed = [(c.name, c.detail) for c in step.checks if not c.passed]
    assert not failed
    assert len(step.checks) >= 20
    assert {"inclusion_elastic_d_r", "inclusion_B", "inclusion_ss_resonance", "inclusion_cs_resonance"} <= set(
        step.results)


def test_only_both_walls_sliding_leave_the_rotation_free():
    dets = {(i, w): sp.simplify(inclusion.tangential_system(i, w).det()) for i, w in inclusion.COMBINATIONS}
    assert dets[("sliding", "sliding")] == 0
    assert all(d != 0 for k, d in dets.items() if k != ("sliding", "sliding"))


def test_rotation_limit_two_routes_agree():
    b = inclusion.rotation_limit()
    assert sp.simplify(b - inclusion.rotation_limit_from_perturbation()) == 0
    value = float(b.subs({theta: 0.7, delta: 0.2, r_in: 3.0, r_out: 75.0}))
    assert value == pytest.approx(-0.2 * 3.0 * math.tan(0.7) / (75.0**2 + 9.0), rel=1e-15)


def test_a_wrong_rotation_fails_the_check():
    """The checks can fail: the full disk's B0-like value is not the annulus's."""
    step = inclusion_checks.Step("t")
    assert not step.symbolic_zero("wrong", lambda: inclusion.rotation_limit() + delta * sp.tan(theta) / r_out,
                                  reduce=sp.simplify)


def test_generated_blocks_are_the_derivation():
    rng = np.random.default_rng(3)
    for _ in range(5):
        t_, n_, ri_, ro_, r_ = rng.uniform([-3, -0.9, 0.5, 10, 0], [3, 0.9, 5, 80, 1])
        rr = ri_ + (ro_ - ri_) * r_
        subs = {theta: t_, nu: n_, r_in: ri_, r_out: ro_, r: rr, delta: 1}
        assert float(gen.inclusion_elastic_d_r(rr, ri_, ro_)) == pytest.approx(
            float(inclusion.elastic_d_r().subs(subs)), rel=1e-13)
        assert float(gen.inclusion_rotation_limit(t_, ri_, ro_)) == pytest.approx(
            float(inclusion.rotation_limit().subs(subs)), rel=1e-13)
        assert float(gen.inclusion_ss_resonance(n_, ri_, ro_)) == pytest.approx(
            float(inclusion.ss_rotation_resonance().subs(subs)), rel=1e-13)
        unit = np.array(gen.inclusion_unit_operator(t_, n_), dtype=float)
        expected = np.array(inclusion.unit_operator().subs(subs), dtype=float).ravel()
        np.testing.assert_allclose(unit, expected, rtol=1e-14, atol=1e-16)
    h = inclusion.inward_coefficients(30)
    np.testing.assert_array_equal(np.array(gen.INCLUSION_INWARD_COEFFS), np.array([float(x) for x in h]))


def test_inward_series_is_the_bessel_combination():
    with mpmath.workdps(30):
        x, u = mpmath.mpf("2.3"), mpmath.mpf("0.04")
        series = 1 / u + sum(float(c) * x ** (j + 1) * u ** (2 * j + 1) * (float(h) - mpmath.log(u) / 2)
                             for j, (c, h) in enumerate(zip(gen.BESSEL_SERIES_COEFFS, gen.INCLUSION_INWARD_COEFFS)))
        assert abs(series - inclusion.inward_bessel_mp(x, u)) <= 1e-14 * abs(series)


def test_plain_basis_against_scaled_basis():
    """The reason for the float64 basis, at the issue's scene: ~1e16 against ~3."""
    with mpmath.workdps(60):
        plain = inclusion.wall_system_condition(3000, 2.0, 0.35, 0.05, "clamped", "clamped", "JY")
        scaled = inclusion.wall_system_condition(3000, 2.0, 0.35, 0.05, "clamped", "clamped", "scaled")
    assert plain > 1e15 and scaled < 10
