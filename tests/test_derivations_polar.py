"""Axisymmetric reduction and its source term."""

import mpmath
import pytest
import sympy as sp

from oddgrowth.derivations import polar, polar_checks
from oddgrowth.derivations.symbols import R, lam_of_nu, nu, r, r_out


@pytest.fixture(scope="module")
def step():
    return polar_checks.derive()


def test_every_check_passes(step):
    failed = [(c.name, c.detail) for c in step.checks if not c.passed]
    assert not failed


def test_L1_annihilates_r_and_1_over_r():
    assert sp.cancel(polar.L1(r)) == 0 and sp.cancel(polar.L1(1 / r)) == 0
    assert sp.cancel(polar.L1(r**3) - 8 * r) == 0


def test_exact_source_tends_to_leading():
    exact = polar.source_exact()
    with mpmath.workdps(30):
        for R_ in (1e2, 1e3, 1e4):
            vals = {nu: sp.Rational(1, 3), r: sp.Rational(1, 2), r_out: 1, R: R_}
            ratio = sp.N(exact.subs(vals) / polar.source_leading().subs(vals), 30)
            assert abs(ratio - 1) < 2 / R_**2  # correction (1/2 - 3 rho^2/4) (r_out/R)^2


def test_results(step):
    assert sp.cancel(step.results["source_leading"] + lam_of_nu * r / R**2) == 0
