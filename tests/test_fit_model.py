"""The fit's forward model: equals the solver, analytic Jacobian, sample validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oddgrowth.analysis.data.synthetic import R_OUT_PAPER, R_PAPER
from oddgrowth.analysis.fit import problem as fit_model
from oddgrowth.analysis.fit.fit_profiles import fit_samples
from oddgrowth.analysis.fit.problem import Sample
from oddgrowth.numerics.bessel_solution import displacement

R, RO = R_PAPER, R_OUT_PAPER


def test_analytic_jacobian_matches_finite_differences():
    r = (np.arange(50) + 0.5) * RO / 50
    problem = fit_model.Problem([Sample(r, np.zeros(50), np.zeros(50), np.ones(50), np.ones(50))], R, RO)
    for x in ((126.4, 73.0, 0.35), (0.0, 0.0, -0.1), (-20.0, 30.0, 0.9), (300.0, -50.0, -0.7), (1e-3, 2e-3, 0.5)):
        J = problem.model_jacobian(np.array(x))
        F = fit_model.central_jacobian(problem.model, np.array(x), rel_step=1e-5)
        assert np.max(np.abs(J - F)) <= 1e-6 * np.max(np.abs(F)), x


def test_model_equals_the_solver():
    r = (np.arange(50) + 0.5) * RO / 50
    problem = fit_model.Problem([Sample(r, np.zeros(50), np.zeros(50), np.ones(50), np.ones(50))], R, RO)
    for kh, th, nu in ((146.0, 0.5, 0.35), (3.0, -2.0, 0.1), (0.0, 0.0, 0.3)):
        m = problem.model(kh * math.cos(th), kh * math.sin(th), nu)
        d_r, d_t = displacement(r, kappa=kh / RO**2, theta=th, nu=nu, R=R, r_out=RO)
        np.testing.assert_allclose(m, np.concatenate([d_r, d_t]), rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("kwargs, message", [
    (dict(n_bins=3), "3 bins; need at least 4"),
    (dict(sigma=0.0), "errors must be > 0"),
    (dict(nan=True), "d_r contains NaN or inf"),
])
def test_bad_samples(kwargs, message):
    m = kwargs.get("n_bins", 10)
    r = np.linspace(1.0, 70.0, m)
    d_r = np.full(m, np.nan) if kwargs.get("nan") else np.zeros(m)
    with pytest.raises(ValueError, match=message):
        fit_samples([Sample(r, d_r, np.zeros(m), np.full(m, kwargs.get("sigma", 1.0)), np.ones(m))], R=R, r_out=RO,
                    null_replicates=0)


def test_interpolated_responses_match_direct_evaluation_on_every_search_grid():
    """The scans' Chebyshev-interpolated ``H(X; u)`` against direct Bessel evaluation, on all their grids.

    Tolerance: 2e-11 of each row's max |H| and 1e-12 of the grid's (measured <= 4e-12 and 3e-13: the rows
    at the smallest |X| = 0.0025 carry the cancellation of ``(Psi - u)/X``, ~eps/|X| = 4e-14 absolute, in
    both evaluations; elsewhere the two agree to ~1e-15).
    """
    from oddgrowth.analysis.fit import search as fs

    even_X = fs._even_grid()[0]
    Zr = fs.odd_real_grid()
    Zc = (np.arange(fs.ODD_COMPLEX_RE_STEP, fs.ODD_COMPLEX_RE_MAX + 1e-9, fs.ODD_COMPLEX_RE_STEP)[:, None]
          + 1j * fs.ODD_COMPLEX_IM[None, :]).ravel()
    rng = np.random.default_rng(7)
    for X in (even_X, Zr**2, -(fs.ODD_Y**2), Zc**2):
        for _ in range(3):
            u = np.sort(rng.uniform(0.0, 1.0, 40))
            u[0], u[-1] = 0.0, 1.0
            direct = fit_model.response_on_grid(u, X)
            error = np.abs(fit_model.interpolated_response(u, X) - direct)
            row_max = np.max(np.abs(direct), axis=1, keepdims=True)
            assert np.max(error / row_max) < 2e-11
            assert np.max(error) < 1e-12 * np.max(row_max)


def test_interpolated_response_outside_unit_interval_falls_back_to_direct():
    u = np.array([0.2, 1.05])
    X = np.array([3.0, 250.0])
    assert np.array_equal(fit_model.interpolated_response(u, X), fit_model.response_on_grid(u, X))
