"""App. A: curvature from Christoffel -> Riemann, constant-curvature family, area, c, expansion."""

import pytest
import sympy as sp

from oddgrowth.derivations import metric, metric_checks
from oddgrowth.derivations.symbols import R, r, r_out


@pytest.fixture(scope="module")
def step():
    return metric_checks.derive()


def test_every_check_passes(step):
    failed = [(c.name, c.detail) for c in step.checks if not c.passed]
    assert not failed
    assert len(step.checks) >= 15


def test_flat_polar_metric_has_zero_curvature():
    assert metric.gaussian_curvature(sp.diag(1, r**2), (r, metric.t_angle)) == 0


def test_sphere_and_hyperbolic_plane():
    th, ph, a = sp.symbols("th ph a", positive=True)
    assert sp.cancel(metric.gaussian_curvature(sp.diag(a**2, a**2 * sp.sin(th) ** 2), (th, ph)) - 1 / a**2) == 0
    yy = sp.Symbol("yy", positive=True)
    # Poincare half plane: K = -1 (a sign error in riemann() would give +1)
    assert sp.cancel(metric.gaussian_curvature(sp.diag(1 / yy**2, 1 / yy**2), (sp.Symbol("xx"), yy)) + 1) == 0


def test_paper_phi_has_curvature_one_over_R_squared():
    K = metric.gaussian_curvature(metric.conformal_polar_metric(metric.phi_paper()), (r, metric.t_angle))
    assert sp.cancel(K - 1 / R**2) == 0


def test_uniform_growth_is_flat():
    assert metric.gaussian_curvature(metric.conformal_polar_metric(sp.Integer(4)), (r, metric.t_angle)) == 0


def test_area_and_c(step):
    assert sp.cancel(step.results["area"] - sp.pi * r_out**2) == 0
    assert step.results["c"] == sp.sqrt(4 - (r_out / R) ** 2)
    assert step.results["curvature"] == 1 / R**2


def test_leading_source_term(step):
    assert step.results["dphi_dr_leading"] == -r / R**2
    assert sp.expand(sp.diff(step.results["phi_leading"], r) + r / R**2) == 0


def test_erratum_on_conformal_curvature(step):
    lines = {e.line: e for e in step.errata}
    assert lines[206].kind == "error" and "e^{-2" in lines[206].correct
