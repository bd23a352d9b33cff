"""The fit of the inflated-inclusion scene (issue 28): delta projected out, no nu in the elastic model, recovery,
misspecification, mirror images, ensembles, tiny MD runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oddgrowth import displacement
from oddgrowth.analysis.data.readers import read_npz
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.analysis.fit.fit_profiles import fit_samples
from oddgrowth.analysis.fit.inclusion import InclusionProblem, fit_inclusion
from oddgrowth.analysis.fit.problem import Sample
from oddgrowth.numerics.md import protocol
from oddgrowth.theory.growth import Inclusion

R_OUT, R_IN, DELTA = 30.0, 3.0, 0.05
TRUE = dict(kappa=40.0 / R_OUT**2, theta=0.8, nu=0.3)
WALLS = [(inner, wall) for inner in ("clamped", "sliding") for wall in ("clamped", "sliding")]


def _sample(r_in=R_IN, delta=DELTA, inner="clamped", wall="clamped", fitted_as=None, noise=0.02, seed=1, r_out=R_OUT,
            n=25, **material):
    material = {**TRUE, **material}
    r = np.linspace(r_in + 0.5, r_out - 0.5, n)
    d_r, d_t = displacement(r, r_out=r_out, growth=Inclusion(r_in, delta, inner=inner), wall=wall, **material)
    rng = np.random.default_rng(seed)
    sig = noise * DELTA * np.ones_like(r)
    field = fitted_as if fitted_as is not None else Inclusion(r_in, 0.08, inner=inner)  # imposed != effective
    return Sample(r, d_r + sig * rng.normal(size=n), d_t + sig * rng.normal(size=n), sig, sig, growth=field,
                  r_out=r_out, name=f"incl{seed}")


@pytest.mark.parametrize("inner, wall", WALLS)
def test_the_fast_model_is_the_evaluator(inner, wall):
    """The fit's model (no condition estimate) against ``displacement(growth=Inclusion(r_in, 1.0, inner))``."""
    s = _sample(inner=inner, wall=wall)
    p = InclusionProblem([s], wall=wall)
    for kh, theta, nu in [(0.3, 0.4, 0.2), (40.0, 0.8, 0.3), (700.0, -2.0, -0.5), (5.0, math.pi, 0.6)]:
        g = p.unit((kh * math.cos(theta), kh * math.sin(theta), nu))
        ref = displacement(s.r, kappa=kh / R_OUT**2, theta=theta, nu=nu, r_out=R_OUT,
                           growth=Inclusion(R_IN, 1.0, inner=inner), wall=wall)
        assert np.allclose(g[: s.r.size], ref[0], rtol=0, atol=1e-13)
        assert np.allclose(g[s.r.size :], ref[1], rtol=0, atol=1e-13)


@pytest.mark.parametrize("inner, wall", WALLS)
def test_the_elastic_model_has_no_nu_and_is_the_geometry_alone(inner, wall):
    """kappa = 0: d_r = delta r_in (r_out^2/r - r)/(r_out^2 - r_in^2) for every wall; no nu; d_theta = 0."""
    s = _sample(inner=inner, wall=wall, kappa=0.0)
    p = InclusionProblem([s], wall=wall)
    g = p.elastic_base()
    r = s.r
    assert np.allclose(g[: r.size], R_IN * (R_OUT**2 / r - r) / (R_OUT**2 - R_IN**2), rtol=1e-13, atol=0)
    assert np.all(g[r.size :] == 0.0)
    fit = fit_inclusion([s], wall=wall, null_replicates=0)
    assert "nu" not in fit.elastic.params and fit.elastic.covariance_names == ("delta",)
    assert abs(fit.elastic.params["delta"] - DELTA) < 4 * fit.elastic.stderr["delta"]


def test_both_walls_sliding_give_the_rotation_of_the_limit_kappa_to_zero():
    """With both walls sliding the rigid rotation is free at kappa = 0; the model is the limit kappa -> 0+,
    d_theta = B r with B = -delta r_in tan(theta)/(r_out^2 + r_in^2); the elastic model (theta = 0) has none."""
    s = _sample(inner="sliding", wall="sliding")
    p = InclusionProblem([s], wall="sliding")
    theta = 0.7
    g = p.unit((1e-120 * math.cos(theta), 1e-120 * math.sin(theta), 0.3))
    B = -R_IN * math.tan(theta) / (R_OUT**2 + R_IN**2)
    assert np.allclose(g[s.r.size :], B * s.r, rtol=1e-12, atol=0)
    assert np.all(p.elastic_base()[s.r.size :] == 0.0)


@pytest.mark.parametrize("inner, wall", [("clamped", "clamped"), ("sliding", "sliding")])
def test_recovers_kappa_theta_nu_delta_within_their_errors(inner, wall):
    s = _sample(inner=inner, wall=wall)
    fit = fit_inclusion([s], wall=wall, null_replicates=0)
    odd = fit.odd
    truth = {"kappa_r_out2": TRUE["kappa"] * R_OUT**2, "theta": TRUE["theta"], "nu": TRUE["nu"], "delta": DELTA}
    for key, value in truth.items():
        assert abs(odd.params[key] - value) < 4 * odd.stderr[key], (key, odd.params[key], odd.stderr[key])
        assert odd.stderr[key] < 0.15 * max(abs(value), 0.1)
    assert odd.params["delta_imposed"] == 0.08
    assert odd.params["delta_ratio"] == pytest.approx(odd.params["delta"] / 0.08)
    assert odd.converged and not odd.flags and odd.chi2_dof < 2.0
    assert fit.even.stderr["nu"] == math.inf and any("nu is not determined" in w for w in fit.even.warnings)


def test_misspecified_radius_or_wall_is_seen_in_chi2():
    """Data of one r_in (or inner wall) fitted with another: the odd fit is clearly worse than the right one."""
    right = fit_inclusion([_sample()], null_replicates=0).odd
    wrong_r = fit_inclusion([_sample(fitted_as=Inclusion(2.0, 0.08))], null_replicates=0).odd
    wrong_wall = fit_inclusion([_sample(inner="sliding", fitted_as=Inclusion(R_IN, 0.08))], null_replicates=0).odd
    assert right.chi2_dof < 2.0
    assert wrong_r.chi2_dof > 3 * right.chi2_dof and wrong_wall.chi2_dof > 3 * right.chi2_dof


def test_an_ensemble_shares_the_material_and_fits_each_delta():
    """Two samples, each its own r_in, delta and r_out (one material: kappa in the common length unit)."""
    a = _sample(seed=1)
    b = _sample(r_in=4.0, delta=0.03, r_out=40.0, seed=2, fitted_as=Inclusion(4.0, 0.04))
    fit = fit_inclusion([a, b], null_replicates=0)
    odd = fit.odd
    assert {"delta_0", "delta_1"} <= set(odd.params)
    assert abs(odd.params["delta_0"] - DELTA) < 4 * odd.stderr["delta_0"]
    assert abs(odd.params["delta_1"] - 0.03) < 4 * odd.stderr["delta_1"]
    assert abs(odd.params["kappa"] - TRUE["kappa"]) < 4 * odd.stderr["kappa"]
    assert abs(odd.params["theta"] - TRUE["theta"]) < 4 * odd.stderr["theta"]


def test_a_mirror_image_flips_theta_exactly_and_keeps_the_test():
    s = _sample()
    m = s.mirrored()
    f, g = fit_inclusion([s], null_replicates=9), fit_inclusion([m], null_replicates=9)
    assert g.odd.params["theta"] == pytest.approx(-f.odd.params["theta"], abs=1e-9)
    for key in ("kappa_r_out2", "nu", "delta"):
        assert g.odd.params[key] == pytest.approx(f.odd.params[key], rel=1e-9)
    assert g.odd.chi2 == pytest.approx(f.odd.chi2, rel=1e-12) and g.even.chi2 == pytest.approx(f.even.chi2, rel=1e-12)
    assert g.model == f.model


def test_fit_samples_sends_inclusions_here_and_refuses_a_source():
    s = _sample()
    assert fit_samples([s], null_replicates=0).scene["source"] == "none"
    with pytest.raises(ValueError, match=r"^source='exact' has no meaning for the inclusion scene"):
        fit_samples([s], null_replicates=0, source="exact")


def test_a_resonance_of_the_annulus_is_flagged():
    """Data made next to a resonance of the clamped annulus (even, real X_a): the optimum carries the flag."""
    from scipy import optimize, special

    u_in = R_IN / R_OUT

    def det(z):
        return special.j1(z * u_in) * special.y1(z) - special.j1(z) * special.y1(z * u_in)

    z1 = optimize.brentq(det, 2.0, 5.0)
    X_a = (z1 * (1 + 2e-7)) ** 2  # kappa_e (1 - nu)/2 r_out^2 at nu = 0.3
    kappa = 2 * X_a / (1 - 0.3) / R_OUT**2
    s = _sample(kappa=kappa, theta=0.0, noise=1e-4)
    p = InclusionProblem([s])
    assert p.condition((kappa * R_OUT**2, 0.0, 0.3)) > 1e6
    fit = fit_inclusion([s], null_replicates=0)
    assert "resonance" in fit.even.flags and fit.model != "even"


@pytest.fixture(scope="module")
def md_inclusion(tmp_path_factory):
    """A tiny MD inclusion run (N = 200, P = 2) through the library's protocol."""
    out = tmp_path_factory.mktemp("md") / "incl.npz"
    params = protocol.SimulationParameters(N=200, pressure=2.0, seed=3, relax="fire",
                                           growth=Inclusion(1.2, 0.06))
    protocol.simulate(params, out, checkpoint_interval=None)
    return read_npz(str(out))


def test_a_tiny_md_inclusion_run_is_fitted_and_its_mirror_flips_theta(md_inclusion):
    """Data the model does not describe exactly: the fit converges, delta is finite with an error, and the
    mirror image (DisplacementData.mirrored) flips theta exactly."""
    f = fit_datasets([md_inclusion], bins=10, bootstrap=40, null_replicates=9, refits=0)
    g = fit_datasets([md_inclusion.mirrored()], bins=10, bootstrap=40, null_replicates=9, refits=0)
    a, b = f.joint, g.joint
    assert a.odd.converged and math.isfinite(a.odd.params["delta"]) and 0 < a.odd.stderr["delta"] < math.inf
    assert a.odd.params["delta_imposed"] == 0.06 and f.samples[0].r_min == pytest.approx(1.2)
    # the evaluator's d_theta at -theta is minus the one at theta to rounding (not bit for bit), and an MD optimum
    # lies in a flat valley: the optimiser's stop (xtol 1e-8) moves it by ~1e-7; chi2 to ~1e-9
    assert b.odd.params["theta"] == pytest.approx(-a.odd.params["theta"], rel=1e-6)
    assert b.odd.params["delta"] == pytest.approx(a.odd.params["delta"], rel=1e-6)
    assert b.odd.chi2 == pytest.approx(a.odd.chi2, rel=1e-8)
    assert b.chirality["p_value"] == a.chirality["p_value"] and b.model == a.model
