"""The spectral fit model of a smooth field (analysis/fit/spectral.py): against the closed form, the registered
evaluator, central differences and the mirror image."""

from __future__ import annotations

import numpy as np
import pytest

from oddgrowth import solve
from oddgrowth.analysis.fit.problem import response_on_grid
from oddgrowth.analysis.fit.spectral import FIT_TOL, SpectralResponse
from oddgrowth.theory.growth import GaussianBump, Sphere

R_OUT, R = 75.0, 450.0
U = np.linspace(0.01, 0.99, 50)
#: (kappa r_out^2, theta, nu): real and complex pairs, negative eigenvalues, near the double root
#: ((3 - nu)^2 cos^2 theta = 8 (1 - nu): nu = 0.3, cos theta = 0.877; Z ~ 8.5, between resonances), the
#: searched range's end
POINTS = [(50.0, 0.5, 0.3), (500.0, 1.0, 0.1), (2000.0, 2.5, -0.5), (61.0, np.arccos(0.8765), 0.3),
          (1500.0, 0.0, 0.9), (1e-3, 0.3, 0.2), (800.0, -3.0, -0.9)]


def _leading(r):
    return -r / R**2


def test_scalar_responses_of_the_leading_source_are_the_closed_form():
    """The sphere's leading source: R(X; u) = sigma H(X; u), sigma = r_out^3/(2 R^2), for real, negative and complex
    eigenvalues of the search grids (relative to each response's largest value)."""
    X = np.concatenate([-np.geomspace(0.1, 2000, 30), np.linspace(0.5, 2000, 97)])
    Xc = (np.array([3 + 1j, 20 + 4j, 33 + 0.3j, 33 + 4j, 1 + 0.3j])) ** 2
    resp = SpectralResponse(_leading, R_OUT, U)
    sigma = R_OUT**3 / (2 * R**2)
    for grid in (X, Xc):
        H = sigma * response_on_grid(U, grid)
        err = np.max(np.abs(resp.scalar(grid) - H), axis=1) / np.max(np.abs(H), axis=1)
        assert np.max(err) < 1e-10  # FIT_TOL truncation, times the response's sensitivity next to the resonances


@pytest.mark.parametrize("field", [GaussianBump(0.01, 25.0), GaussianBump(-0.02, 8.0), Sphere(R, amplitude=0.4)])
@pytest.mark.parametrize("kh, theta, nu", POINTS)
def test_the_model_is_the_registered_evaluator(field, kh, theta, nu):
    """The 2x2 spectral model against solve(growth=...) (the general evaluator, or the sphere's exact source):
    both resolved to ~1e-11, so they agree to 1e-10 of max |d|."""
    placed = field.on_disk(R_OUT)
    resp = SpectralResponse.of_field(placed, U)
    d_r, d_t = resp.model(kh * np.cos(theta), kh * np.sin(theta), nu)
    sol = solve(U * R_OUT, kappa=kh / R_OUT**2, theta=theta, nu=nu, growth=placed, r_out=R_OUT, source="exact")
    scale = max(np.max(np.abs(sol.d_r)), np.max(np.abs(sol.d_theta)))
    assert np.max(np.abs(d_r - sol.d_r)) < 1e-10 * scale and np.max(np.abs(d_t - sol.d_theta)) < 1e-10 * scale


@pytest.mark.parametrize("kh, theta, nu", POINTS)
def test_the_jacobian_is_the_derivative_of_the_model(kh, theta, nu):
    """Implicit differentiation against central differences of step h = 1e-5 max(|x|, 1): their difference is the
    central differences' own error, O(h^2 f''') + O(eps f/h), below 1e-7 of the column's size."""
    resp = SpectralResponse.of_field(GaussianBump(0.01, 25.0, r_out=R_OUT), U)
    x = np.array([kh * np.cos(theta), kh * np.sin(theta), nu])
    _, _, J_r, J_t = resp.model(*x, jacobian=True)
    scale = max(np.max(np.abs(resp.model(*x)[0])), 1e-300)
    for k in range(3):
        h = 1e-5 * max(abs(x[k]), 1.0)
        hi, lo = x.copy(), x.copy()
        hi[k] += h
        lo[k] -= h
        (rp, tp), (rm, tm) = resp.model(*hi), resp.model(*lo)
        size = max(np.max(np.abs(J_r[:, k])), np.max(np.abs(J_t[:, k])), scale / max(abs(x[k]), 1.0))
        assert np.max(np.abs((rp - rm) / (2 * h) - J_r[:, k])) < 1e-7 * size
        assert np.max(np.abs((tp - tm) / (2 * h) - J_t[:, k])) < 1e-7 * size


def test_the_mirror_image_flips_d_theta_exactly():
    """kappa_o -> -kappa_o: d_r unchanged and d_theta negated bit for bit (the LU pivots on equal magnitudes)."""
    resp = SpectralResponse.of_field(GaussianBump(0.01, 25.0, r_out=R_OUT), U)
    for kh, theta, nu in POINTS:
        a = resp.model(kh * np.cos(theta), kh * np.sin(theta), nu, jacobian=True)
        b = resp.model(kh * np.cos(theta), -kh * np.sin(theta), nu, jacobian=True)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], -b[1])
        assert np.array_equal(a[2][:, [0, 2]], b[2][:, [0, 2]]) and np.array_equal(a[2][:, 1], -b[2][:, 1])


def test_resolution_follows_the_field():
    """A narrow bump needs more Chebyshev points than a wide one; both meet FIT_TOL (checked through solve)."""
    wide = SpectralResponse.of_field(GaussianBump(0.01, 40.0, r_out=R_OUT), U)
    narrow = SpectralResponse.of_field(GaussianBump(0.01, 3.0, r_out=R_OUT), U)
    assert narrow.n > wide.n and FIT_TOL < 1e-10
