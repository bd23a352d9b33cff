"""App. B: Euler-Lagrange equations of the energy, elimination of q, odd extension."""

import pytest
import sympy as sp

from oddgrowth.derivations import energy, energy_checks
from oddgrowth.derivations.symbols import Y, kappa_p, nu


@pytest.fixture(scope="module")
def step():
    return energy_checks.derive()


def test_every_check_passes(step):
    failed = [(c.name, c.detail) for c in step.checks if not c.passed]
    assert not failed


def test_P_over_d_is_mu_kappa_p(step):
    assert sp.cancel(step.results["P_over_d"] - Y / (2 * (1 + nu)) * kappa_p) == 0


def test_euler_lagrange_for_d_contains_lam_grad_phi():
    x = energy.x
    _d1, _d2, _q11, _q12, phi = energy.fields()
    EL = energy.euler_lagrange()
    mu = Y / (2 * (1 + nu))
    coeff = sp.cancel(EL[0].coeff(sp.Derivative(phi, x)) / (-mu))
    assert sp.cancel(coeff + (1 + nu) / (1 - nu)) == 0  # -lam d_x phi


def test_q_equation_constant():
    d1, _d2, q11, _q12, _ = energy.fields()
    EL = energy.euler_lagrange()
    x = energy.x
    ratio = sp.cancel(EL[2].coeff(sp.Derivative(q11, (x, 2))) / EL[2].coeff(sp.Derivative(d1, x)))
    assert sp.cancel(ratio - 2 * (1 + nu) / (Y * kappa_p)) == 0


def test_errata_of_app_b(step):
    lines = {e.line for e in step.errata}
    assert {105, 317, 318, 325, 331, 338} <= lines
