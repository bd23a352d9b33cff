"""App. C: eigenvalues, closed form, comparison with the printed solution, limits."""

import mpmath
import numpy as np
import pytest
import sympy as sp

from oddgrowth.derivations import solution, solution_checks
from oddgrowth.derivations.symbols import kappa, nu, r, r_out, theta


@pytest.fixture(scope="module")
def step():
    return solution_checks.derive()


def test_every_check_passes(step):
    failed = [(c.name, c.detail) for c in step.checks if not c.passed]
    assert not failed
    assert {c.method for c in step.checks} == {"symbolic", "numeric"}


def test_omega_sq_sum_and_product():
    wm, wp = solution.omega_sq()
    assert sp.expand(wm + wp - kappa * sp.cos(theta) * (3 - nu) / 2) == 0
    assert sp.expand(wm * wp - kappa**2 * (1 - nu) / 2) == 0


def test_paper_d_theta_sign_for_negative_theta():
    args = (mpmath.mpf("0.4"), mpmath.mpf("0.7"), mpmath.mpf("-0.3"), mpmath.mpf("0.35"), mpmath.mpf(10), mpmath.mpf(1))
    with mpmath.workdps(40):
        ours = solution.closed_form_mp(*args)
        paper = solution.paper_solution_mp(*args)
        assert abs(paper[0] - ours[0]) < mpmath.mpf(10) ** -35 * abs(ours[0])
        assert abs(paper[1] + ours[1]) < mpmath.mpf(10) ** -35 * abs(ours[1])
        assert ours[1].real < 0  # d_theta is odd in theta


def test_elastic_limit_of_closed_form():
    with mpmath.workdps(40):
        r_, nu_, R_ = mpmath.mpf("0.3"), mpmath.mpf("-0.1"), mpmath.mpf(7)
        d_r, d_t = solution.closed_form_mp(r_, mpmath.mpf(10) ** -20, mpmath.mpf("0.5"), nu_, R_, mpmath.mpf(1))
        assert abs(d_r - (1 + nu_) * r_ * (1 - r_**2) / (16 * R_**2)) < mpmath.mpf(10) ** -20
        assert abs(d_t) < mpmath.mpf(10) ** -20


def test_small_kappa_series_first_correction_is_odd_in_theta():
    (_, dr1, _), (_, dt1, _) = solution.small_kappa_series()
    assert sp.expand(dt1.subs(theta, -theta) + dt1) == 0
    assert sp.expand(dr1.subs(theta, -theta) - dr1) == 0
    assert sp.expand(dr1.subs(r, r_out)) == 0


def test_bessel_coefficients():
    c = solution.bessel_series_coeffs(26)
    assert c[:3] == (1, sp.Rational(-1, 8), sp.Rational(1, 192))
    assert len(c) == 26


def test_lower_bessel():
    z = sp.Symbol("z", positive=True)
    e = solution.lower_bessel(sp.besselj(3, z))
    assert not e.has(sp.besselj(3, z)) and not e.has(sp.besselj(2, z))
    assert abs(float(sp.N(e.subs(z, 1.3) - sp.besselj(3, 1.3)))) < 1e-14


def test_errata_of_app_c(step):
    lines = {e.line: e for e in step.errata}
    assert lines[377].kind == "error"
    assert lines[402].kind == "ambiguity"


def test_double_root_theta():
    with mpmath.workdps(40):
        nu_ = mpmath.mpf("0.35")
        tc = solution.critical_theta_mp(nu_)
        assert abs((3 - nu_) ** 2 * mpmath.cos(tc) ** 2 - 8 * (1 - nu_)) < mpmath.mpf(10) ** -38
    assert np.isclose(float(tc), 0.534527, atol=1e-6)  # acos(sqrt(5.2)/2.65); pi/6 lies just inside the real branch
