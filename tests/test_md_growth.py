"""Differential growth of the disk radii (numerics/md/growth.py), for every growth field."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oddgrowth.numerics.md import growth
from oddgrowth.theory.growth import GaussianBump, Inclusion, Sphere, Uniform, phi_sphere, sphere_c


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
    res = growth.grow_sphere(pos, radii, R, r_out, exponent, center=center)
    # Same formula, same operations: exact up to the hypot / sqrt rounding of r (1 ulp).
    expected = radii * phi_sphere(rho, R, r_out) ** exponent
    np.testing.assert_allclose(res.radii, expected, rtol=1e-14)
    assert res.area_ratio == pytest.approx(np.sum(res.radii**2) / np.sum(radii**2), rel=1e-15)
    assert res.c == sphere_c(R, r_out)


def test_default_exponent_is_half_and_area_factor():
    res = growth.grow_sphere([[0.0, 0.0], [3.0, 4.0]], [0.5, 0.5], R=30.0, r_out=6.0)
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
    res = growth.grow_sphere(pos, np.full(n, 0.01), R=1.0, r_out=1.0)
    assert abs(res.area_ratio - 1.0) < 2e-3


def test_R_must_exceed_half_r_out():
    with pytest.raises(ValueError, match=r"R=2.0 must be > r_out/2 = 2.5"):
        growth.grow_sphere([[0.0, 0.0]], [0.5], R=2.0, r_out=5.0)


# --- every growth field (issue 28) ---------------------------------------------------------------------------

def _cloud(n, r_out, seed, center=(0.0, 0.0)):
    rng = np.random.default_rng(seed)
    rho = r_out * np.sqrt(rng.random(n))
    ang = 2 * np.pi * rng.random(n)
    return np.asarray(center) + np.column_stack((rho * np.cos(ang), rho * np.sin(ang))), rho


FIELDS = [Sphere(60.0), Sphere(60.0, amplitude=0.25), Sphere(60.0, amplitude=-2.0), GaussianBump(0.02, 3.0),
          GaussianBump(-0.05, 6.0), Inclusion(2.5, 0.025), Inclusion(4.0, -0.1, inner="sliding"), Uniform(0.01)]


@pytest.mark.parametrize("field", FIELDS, ids=[f.describe() for f in FIELDS])
@pytest.mark.parametrize("exponent", [0.5, 0.25, 1.0])
def test_every_field_multiplies_each_radius_by_phi_to_the_exponent(field, exponent):
    r_out, center = 10.0, np.array([0.3, -0.2])
    pos, rho = _cloud(300, r_out, 3, center)
    radii = np.random.default_rng(4).choice([0.4, 0.5, 0.6, 0.7], size=300)
    placed = field.on_disk(r_out)
    res = growth.grow(pos, radii, placed, exponent, center=center)
    np.testing.assert_allclose(res.factors, placed.phi(rho) ** exponent, rtol=1e-14)  # r by hypot vs by sqrt
    np.testing.assert_array_equal(res.radii, radii * res.factors)
    assert res.area_ratio == pytest.approx(np.sum(res.radii**2) / np.sum(radii**2), rel=1e-15)
    assert res.field is placed
    if isinstance(field, Sphere):
        assert res.c == placed.c
    else:
        assert np.isnan(res.c)


def test_the_paper_sphere_as_a_field_is_bitwise_the_sphere_by_R():
    pos, _ = _cloud(500, 20.0, 5)
    radii = np.full(500, 0.5)
    by_radius = growth.grow_sphere(pos, radii, 120.0, 20.0, 0.5)
    by_field = growth.grow(pos, radii, Sphere(120.0).on_disk(20.0), 0.5)
    np.testing.assert_array_equal(by_field.radii, by_radius.radii)
    np.testing.assert_array_equal(by_field.factors, by_radius.factors)
    assert (by_field.area_ratio, by_field.c) == (by_radius.area_ratio, by_radius.c)


@pytest.mark.parametrize("exponent", [0.5, 0.25])
def test_the_inclusion_grows_exactly_the_disks_within_r_in(exponent):
    """The grain set is ``|r_i - centre| <= r_in``, the edge included; each of its radii times
    ``((1 + delta/r_in)^2)^a`` (``1 + delta/r_in`` at a = 1/2), every other radius unchanged to the bit."""
    r_in, delta, center = 2.0, 0.02, np.array([1.0, 1.0])
    pos, rho = _cloud(400, 10.0, 6, center)
    edge = np.array([[r_in, 0.0], [0.0, -np.nextafter(r_in, 3.0)]])  # on the edge, and just outside it
    pos = np.vstack([pos, center + edge])
    rho = np.hypot(*(pos - center).T)
    radii = np.random.default_rng(7).choice([0.4, 0.5, 0.6, 0.7], size=len(pos))
    res = growth.grow(pos, radii, Inclusion(r_in, delta).on_disk(10.0), exponent, center=center)
    inside = rho <= r_in
    assert inside[-2] and not inside[-1] and 5 < inside.sum() < 50
    assert np.all(res.factors[~inside] == 1.0) and np.all(res.radii[~inside] == radii[~inside])
    np.testing.assert_allclose(res.factors[inside], (1 + delta / r_in) ** (2 * exponent), rtol=1e-15)
    if exponent == 0.5:
        np.testing.assert_allclose(res.radii[inside], radii[inside] * (1 + delta / r_in), rtol=1e-15)
    s2 = (1 + delta / r_in) ** (4 * exponent)
    expected_ratio = 1 + (s2 - 1) * np.sum(radii[inside] ** 2) / np.sum(radii**2)
    assert res.area_ratio == pytest.approx(expected_ratio, rel=1e-14)


def test_the_gaussian_bump_keeps_the_area_of_a_uniform_disk():
    # g0 keeps the reference area: the particle mean of phi over a uniform cloud is 1 within its sampling error
    # (std(phi)/sqrt(n) = 0.05 * 0.29 / 141 ~ 1e-4 at amplitude 0.05)
    pos, _ = _cloud(20000, 1.0, 0)
    res = growth.grow(pos, np.full(20000, 0.01), GaussianBump(0.05, 0.3).on_disk(1.0))
    assert abs(res.area_ratio - 1.0) < 5e-4


def test_grow_needs_a_placed_field():
    with pytest.raises(ValueError, match="is not placed on a disk"):
        growth.grow([[0.0, 0.0]], [0.5], GaussianBump(0.01, 1.0))
    with pytest.raises(TypeError, match=r"is not a GrowthField .* use grow_sphere"):
        growth.grow([[0.0, 0.0]], [0.5], 2.0)
