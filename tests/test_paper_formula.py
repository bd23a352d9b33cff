"""The paper's printed App. C formula: where it agrees with the reference and where it fails."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.numerics.bessel_solution import displacement
from oddgrowth.numerics.paper_formula import paper_formula

TABLE = json.loads((Path(__file__).parent / "data" / "solver_reference.json").read_text())
SCENE = dict(R=450.0, r_out=75.0)
R_GRID = np.linspace(0.0, 75.0, 33)


def _case(name):
    return next(c for c in TABLE["cases"] if c["name"] == name)


def _error(case):
    params = {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}
    d_r, d_t = paper_formula(case["r"], **params)
    ref_r = np.array([float(x) for x in case["d_r"]])
    ref_t = np.array([float(x) for x in case["d_theta"]])
    return np.max(np.hypot(d_r - ref_r, d_t - ref_t)) / np.max(np.hypot(ref_r, ref_t))


@pytest.mark.parametrize(
    "name",
    [
        "paper odd fit kappa=0.026 theta=pi/6 nu=0.35",
        "theta=1",  # complex omega
        "theta=2.2",  # |theta| > pi/2
        "kappa r_out^2=1000 theta=0.3",
    ],
)
def test_agrees_with_reference_on_generic_cases(name):
    # float64 evaluation of a formula with moderate cancellation: 1e-12 relative is ample
    assert _error(_case(name)) < 1e-12


def test_loses_the_sign_of_theta():
    """Paper line 377: sqrt((k^2 - wm^4)(k^2 - wp^4)) = k^2 (lam+2)|sin theta|/(lam+1) >= 0."""
    params = dict(kappa=0.026, theta=-math.pi / 6, nu=0.35, **SCENE)
    paper_r, paper_t = paper_formula(R_GRID, **params)
    true_r, true_t = displacement(R_GRID, **params)
    np.testing.assert_allclose(paper_r, true_r, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(paper_t, -true_t, rtol=1e-10, atol=1e-14)  # wrong sign
    assert np.max(np.abs(true_t)) > 0.05


def test_fails_at_and_near_kappa_zero():
    with np.errstate(all="ignore"):
        d_r, _ = paper_formula(R_GRID, kappa=0.0, theta=0.0, nu=-0.1, **SCENE)
    assert not np.all(np.isfinite(d_r))  # 0/0
    # catastrophic cancellation: relative error grows like eps / (kappa r_out^2)^2
    assert _error(_case("kappa=1e-14")) > 1e-4
    assert _error(_case("kappa=1e-8")) > 1e-10


def test_fails_near_the_double_root():
    assert _error(_case("kappa=0.026 theta=theta_dr")) > 1e-9


def test_overflows_for_large_kappa_with_complex_omega():
    case = _case("kappa r_out^2=1e+06 theta=2.0")
    params = {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}
    d_r, d_t = paper_formula(case["r"], **params)
    assert not (np.all(np.isfinite(d_r)) and np.all(np.isfinite(d_t)))
