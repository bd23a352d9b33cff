"""The sliding-wall derivation: every check passes; B0 by two routes; the erratum on the boundary conditions."""

import math

import mpmath
import pytest
import sympy as sp

from oddgrowth.derivations import sliding, sliding_checks
from oddgrowth.derivations.symbols import R, nu, r_out, theta


@pytest.fixture(scope="module")
def step():
    return sliding_checks.derive()


def test_every_check_passes(step):
    failed = [(c.name, c.detail) for c in step.checks if not c.passed]
    assert not failed
    assert len(step.checks) >= 8


def test_rotation_limit_two_routes_agree():
    b0 = sliding.rotation_limit()
    assert sp.simplify(b0 - sliding.rotation_limit_from_perturbation()) == 0
    value = float(b0.subs({theta: math.pi / 6, nu: 0.35, R: 450, r_out: 75}))
    assert value == pytest.approx(-1.35 * 75**2 * math.tan(math.pi / 6) / (48 * 450**2), rel=1e-14)


def test_closed_form_reduces_to_a_rotation_at_theta_pi_half():
    with mpmath.workdps(30):
        k, n, R_ = mpmath.mpf(2), mpmath.mpf("0.3"), mpmath.mpf(3)
        d_r, d_t = sliding.closed_form_mp(mpmath.mpf("0.4"), k, mpmath.pi / 2, n, R_, mpmath.mpf(1))
        lam = (1 + n) / (1 - n)
        assert abs(d_r) < mpmath.mpf(10) ** -25
        assert abs(d_t - lam * mpmath.mpf("0.4") / (k * R_**2)) < mpmath.mpf(10) ** -25


def test_erratum_on_the_boundary_condition(step):
    (erratum,) = step.errata
    assert erratum.line == 323 and erratum.kind == "ambiguity"
    assert "q_{r\\theta}(r_out) = 0" in erratum.correct
