"""The flattened-sphere growth field: area preservation, limits, derivative, validation."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from scipy import integrate

from oddgrowth.theory.growth import SphereGrowth, dphi_dr, phi_sphere, phi_sphere_leading, sphere_c


@pytest.mark.parametrize("R, r_out", [(450.0, 75.0), (1.0, 1.9), (10.0, 1.0)])
def test_reference_area_is_preserved(R, r_out):
    # area of phi * eta over the disk = 2 pi int phi r dr must equal pi r_out^2
    area, _ = integrate.quad(lambda r: 2 * math.pi * r * phi_sphere(r, R, r_out), 0.0, r_out, epsabs=0, epsrel=1e-13)
    assert area == pytest.approx(math.pi * r_out**2, rel=1e-12)


def test_c_and_centre_value():
    assert sphere_c(450.0, 75.0) == pytest.approx(math.sqrt(4 - (75 / 450) ** 2), rel=1e-15)
    assert float(phi_sphere(0.0, 450.0, 75.0)) == pytest.approx(4 / (4 - (75 / 450) ** 2), rel=1e-15)


def test_leading_order_error_is_fourth_order():
    r = np.linspace(0.0, 1.0, 11)
    errors = [np.max(np.abs(phi_sphere(r, R, 1.0) - phi_sphere_leading(r, R, 1.0))) for R in (10.0, 20.0, 40.0)]
    # halving r_out/R divides the error by 16
    assert errors[0] / errors[1] == pytest.approx(16, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(16, rel=0.05)


def test_dphi_dr_matches_high_precision_derivative():
    R, r_out = 3.0, 2.0
    with mpmath.workdps(30):
        c2 = 4 - (mpmath.mpf(r_out) / R) ** 2
        phi = lambda r: 4 * c2 / (c2 + (r / R) ** 2) ** 2  # noqa: E731
        for r in (0.0, 0.7, 2.0):
            exact = float(mpmath.diff(phi, mpmath.mpf(r)))
            assert float(dphi_dr(r, R, r_out)) == pytest.approx(exact, rel=1e-14, abs=1e-300)
    np.testing.assert_allclose(dphi_dr(np.array([0.5, 1.0]), 1e3, 1.0), -np.array([0.5, 1.0]) / 1e6, rtol=1e-5)
    assert float(dphi_dr(0.5, 1e3, 1.0, order="leading")) == -0.5 / 1e6


def test_growth_object_validates():
    g = SphereGrowth(R=450.0, r_out=75.0)
    assert g.c == sphere_c(450.0, 75.0)
    np.testing.assert_array_equal(g.phi([0.0, 75.0]), phi_sphere([0.0, 75.0], 450.0, 75.0))
    with pytest.raises(ValueError, match=r"R=37.5 must be > r_out/2 = 37.5"):
        SphereGrowth(R=37.5, r_out=75.0)
    with pytest.raises(ValueError, match=r"r_out=-1.0 must be > 0"):
        SphereGrowth(R=37.5, r_out=-1.0)
    with pytest.raises(ValueError, match="order='cubic' is not one of"):
        g.phi(1.0, order="cubic")
    with pytest.raises(AttributeError):
        g.R = 3.0  # frozen


def test_growth_field_matches_the_sympy_derivation():
    """theory.growth is checked against derivations.metric (the source of the formula), at 1e-14."""
    import sympy as sp

    from oddgrowth.derivations import metric
    from oddgrowth.derivations.symbols import R as R_sym
    from oddgrowth.derivations.symbols import r as r_sym
    from oddgrowth.derivations.symbols import r_out as r_out_sym

    phi = metric.phi_paper(metric.c_paper())
    f_phi = sp.lambdify((r_sym, R_sym, r_out_sym), phi, modules=["numpy"])
    f_dphi = sp.lambdify((r_sym, R_sym, r_out_sym), sp.diff(phi, r_sym), modules=["numpy"])
    rng = np.random.default_rng(0)
    for _ in range(20):
        r_out = rng.uniform(0.1, 100.0)
        R = r_out * rng.uniform(0.51, 50.0)
        r = rng.uniform(0.0, r_out, 7)
        np.testing.assert_allclose(phi_sphere(r, R, r_out), f_phi(r, R, r_out), rtol=1e-14)
        np.testing.assert_allclose(dphi_dr(r, R, r_out), f_dphi(r, R, r_out), rtol=1e-13, atol=1e-300)
        assert sphere_c(R, r_out) == pytest.approx(
            float(metric.c_paper().subs({R_sym: R, r_out_sym: r_out})), rel=1e-15
        )
