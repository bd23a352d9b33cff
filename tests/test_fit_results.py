"""Fit results: covariance scaling, information criteria, serialisation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from oddgrowth.analysis.fit.results import ModelFit, covariance, information


def test_covariance_is_inflated_never_deflated():
    J = np.array([[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]])
    base, _, _ = covariance(J, chi2=1.0, dof=3)
    np.testing.assert_allclose(base, np.linalg.inv(J.T @ J), rtol=1e-12)
    inflated, sd, corr = covariance(J, chi2=12.0, dof=3)
    np.testing.assert_allclose(inflated, 4.0 * base, rtol=1e-12)
    np.testing.assert_allclose(sd, np.sqrt(np.diag(inflated)), rtol=1e-12)
    assert corr[0, 0] == pytest.approx(1.0) and -1 < corr[0, 1] < 0


def test_undetermined_parameters_get_infinite_errors_not_zero():
    """A zero column (a model that could not be evaluated) or a degenerate pair of columns: the
    parameters involved are not measured, so their stderr is inf (a pseudo-inverse gives 0)."""
    J = np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [1.0, 1.0, 0.0]])
    cov, sd, corr = covariance(J, chi2=1.0, dof=3)
    np.testing.assert_allclose(cov[:2, :2], np.linalg.inv(J[:, :2].T @ J[:, :2]), rtol=1e-12)
    assert np.isinf(sd[2]) and np.all(np.isfinite(sd[:2]))
    assert np.isnan(cov[0, 2]) and np.isinf(cov[2, 2]) and np.isnan(corr[2, 0])
    same = np.array([[1.0, 1.0, 0.5], [2.0, 2.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]])
    _, sd, _ = covariance(same, chi2=1.0, dof=1)
    assert np.isinf(sd[0]) and np.isinf(sd[1]) and np.isfinite(sd[2])
    _, sd, _ = covariance(np.zeros((5, 3)), chi2=1.0, dof=2)
    assert np.all(np.isinf(sd))


def test_badly_scaled_columns_keep_their_errors():
    """Columns 1e9 apart: equilibration keeps the small one (pinv's relative cut-off does not act on it)."""
    rng = np.random.default_rng(0)
    J = rng.normal(size=(40, 2)) * np.array([1e9, 1e-9])
    cov, _sd, _ = covariance(J, chi2=1.0, dof=38)
    np.testing.assert_allclose(cov, np.linalg.inv(J.T @ J), rtol=1e-9)


def test_information_criteria():
    aic, bic = information(5.0, 3, 100)
    assert aic == 11.0 and bic == pytest.approx(5.0 + 3 * math.log(100))


def test_model_fit_serialises_to_json():
    fit = ModelFit("elastic", {"nu": 0.3}, {"nu": 0.01}, np.ones((1, 1)), 10.0, 9, 12.0, 12.3, True,
                   covariance=np.array([[1e-4]]), covariance_names=("nu",))
    doc = json.loads(json.dumps(fit.to_dict()))
    assert doc["params"] == {"nu": 0.3} and doc["chi2_dof"] == pytest.approx(10 / 9)
    assert doc["covariance_names"] == ["nu"] and doc["nu"] == 0.3
