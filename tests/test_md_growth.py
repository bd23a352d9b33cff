"""Differential growth of the disk radii (numerics/md/growth.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oddgrowth.numerics.md import growth
from oddgrowth.theory.growth import phi_sphere, sphere_c


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10**6), ratio=st.floats(0.6, 20.0), exponent=st.floats(-1.0, 2.0))
def test_radii_scale_by_phi_to_the_exponent(seed, ratio, exponent):
    rng = np.random.default_rng(seed)
    r_out = 10.0
    R = ratio * r_out
    rho = r_out * np.sqrt(rng.random(40))
    ang = 2 * np.pi * rng.random(40)
    center = np.array([0.3, -0.2])
    pos = center + np.column_stack((rho * np.cos(ang), rho * np.sin(ang)))
    radii = rng.choice([0.4, 0.5, 0.6, 0.7], size=40)
    res = growth.grow(pos, radii, R, r_out, exponent, center=center)
    # Same formula, same operations: exact up to the hypot / sqrt rounding of r (1 ulp).
    expected = radii * phi_sphere(rho, R, r_out) ** exponent
    np.testing.assert_allclose(res.radii, expected, rtol=1e-14)
    assert res.area_ratio == pytest.approx(np.sum(res.radii**2) / np.sum(radii**2), rel=1e-15)
    assert res.c == sphere_c(R, r_out)


def test_default_exponent_is_half_and_area_factor():
    res = growth.grow([[0.0, 0.0], [3.0, 4.0]], [0.5, 0.5], R=30.0, r_out=6.0)
    phi = phi_sphere(np.array([0.0, 5.0]), 30.0, 6.0)
    np.testing.assert_allclose((res.radii / 0.5) ** 2, phi, rtol=1e-15)
    assert growth.DEFAULT_GROWTH_EXPONENT == 0.5


def test_uniform_disk_area_ratio_close_to_one():
    # c keeps the reference area pi r_out^2: a uniform cloud's discrete area ratio ~ 1 (sampling
    # error of the mean of phi over 20000 points ~ std(phi)/sqrt(n) ~ 2e-4 for R = r_out).
    rng = np.random.default_rng(0)
    n = 20000
    rho = np.sqrt(rng.random(n))
    ang = 2 * np.pi * rng.random(n)
    pos = np.column_stack((rho * np.cos(ang), rho * np.sin(ang)))
    res = growth.grow(pos, np.full(n, 0.01), R=1.0, r_out=1.0)
    assert abs(res.area_ratio - 1.0) < 2e-3


def test_R_must_exceed_half_r_out():
    with pytest.raises(ValueError, match=r"R=2.0 must be > r_out/2 = 2.5"):
        growth.grow([[0.0, 0.0]], [0.5], R=2.0, r_out=5.0)
