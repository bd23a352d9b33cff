"""The derivation step ``fields`` (Gaussian bump, scaled sphere): every check passes, the results say what they should,
and the checks can fail."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from oddgrowth.derivations import fields, fields_checks, report
from oddgrowth.derivations.symbols import A_amp, E_amp, R, r, r_out, width


@pytest.fixture(scope="module")
def step():
    return fields_checks.derive()


def test_every_check_passes(step):
    failed = [(c.name, c.detail) for c in step.checks if not c.passed]
    assert not failed
    assert len(step.checks) >= 25
    assert "fields" in report.STEPS


@pytest.mark.parametrize("statement", [
    "K of the Gaussian bump's metric", "reference area is pi r_out^2 for every amplitude and width",
    "the bump's source lam phi'", "the bump's elastic d_r solves", "the torque balance gives d_theta = B0 r",
    "wide bump", "scaled sphere phi = 1 + E (p - 1)", "scaled sphere's reference area is pi r_out^2 for every E",
    "the scaled sphere's elastic d_r (exact source)", "exact source: B0", "the generated blocks",
])
def test_the_step_states(step, statement):
    assert any(statement in c.name for c in step.checks), statement


def test_results_use_only_the_allowed_symbols(step):
    for name in ("gaussian_curvature", "gaussian_elastic_d_r", "gaussian_sliding_B0", "scaled_sphere_curvature",
                 "scaled_sphere_elastic_d_r", "scaled_sphere_sliding_B0"):
        assert {s.name for s in step.results[name].free_symbols} <= report.ALLOWED_SYMBOLS, name


def test_bump_curvature_sign_pattern(step):
    """A cap of the sign of A inside r ~ sqrt(2) w, a ring of the opposite sign beyond (small amplitude)."""
    K = sp.lambdify((r, A_amp, width, r_out), step.results["gaussian_curvature"], "numpy")
    w = 10.0
    for A in (1e-3, -1e-3):
        inside, outside = K(np.array([0.0, 1.3 * w]), A, w, 75.0), K(np.array([1.5 * w, 4.0 * w]), A, w, 75.0)
        assert np.all(np.sign(inside) == np.sign(A)) and np.all(np.sign(outside) == -np.sign(A))
        assert K(0.0, A, w, 75.0) == pytest.approx(A / w**2, rel=1e-2)
    # the total curvature has the sign of A
    total = sp.lambdify((A_amp, width, r_out), step.results["gaussian_total_curvature"], "numpy")
    assert total(0.01, 10.0, 75.0) > 0 > total(-0.01, 10.0, 75.0)


def test_scaled_sphere_curvature_is_one_over_R2_at_amplitude_one(step):
    K = step.results["scaled_sphere_curvature"]
    assert sp.simplify(K.subs(E_amp, 1) - 1 / R**2) == 0
    f = sp.lambdify((r, E_amp, R, r_out), K, "numpy")
    assert f(30.0, 0.01, 450.0, 75.0) == pytest.approx(0.01 / 450.0**2, rel=1e-2)


def test_a_wrong_statement_fails(monkeypatch):
    """The checks can fail: a curvature with the wrong sign of the ring, an elastic d_r off by a constant."""
    monkeypatch.setattr(fields_checks, "gaussian_curvature_closed",
                        lambda: fields.gaussian_curvature_closed().subs(width**2, -(width**2)))
    monkeypatch.setattr(fields_checks, "gaussian_elastic_closed",
                        lambda: fields.gaussian_elastic_closed() + r**3 / 1000)
    bad = fields_checks.derive()
    failed = {c.name for c in bad.checks if not c.passed}
    assert any("K of the Gaussian bump's metric" in n for n in failed)
    assert any("elastic d_r solves" in n for n in failed)
    assert math.isfinite(bad.seconds)
