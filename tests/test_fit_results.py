"""Fit results: covariance scaling, information criteria, serialisation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from oddgrowth.analysis.fit_results import ModelFit, covariance, information


def test_covariance_is_inflated_never_deflated():
    J = np.array([[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]])
    base, _, _ = covariance(J, chi2=1.0, dof=3)
    np.testing.assert_allclose(base, np.linalg.inv(J.T @ J), rtol=1e-12)
    inflated, sd, corr = covariance(J, chi2=12.0, dof=3)
    np.testing.assert_allclose(inflated, 4.0 * base, rtol=1e-12)
    np.testing.assert_allclose(sd, np.sqrt(np.diag(inflated)), rtol=1e-12)
    assert corr[0, 0] == pytest.approx(1.0) and -1 < corr[0, 1] < 0


def test_information_criteria():
    aic, bic = information(5.0, 3, 100)
    assert aic == 11.0 and bic == pytest.approx(5.0 + 3 * math.log(100))


def test_model_fit_serialises_to_json():
    fit = ModelFit("elastic", {"nu": 0.3}, {"nu": 0.01}, np.ones((1, 1)), 10.0, 9, 12.0, 12.3, True,
                   covariance=np.array([[1e-4]]), covariance_names=("nu",))
    doc = json.loads(json.dumps(fit.to_dict()))
    assert doc["params"] == {"nu": 0.3} and doc["chi2_dof"] == pytest.approx(10 / 9)
    assert doc["covariance_names"] == ["nu"] and doc["nu"] == 0.3
