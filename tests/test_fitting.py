"""The fitter: recovery with honest uncertainties, model selection, hard cases, Jacobian, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oddgrowth.analysis.data.synthetic import R_OUT_PAPER, R_PAPER, synthetic_particles
from oddgrowth.analysis.fit.datasets import fit_datasets, model_curves
from oddgrowth.analysis.fit.fit_profiles import Sample, fit_samples
from oddgrowth.numerics.bessel_solution import displacement
from oddgrowth.theory.material import double_root_theta

R, RO = R_PAPER, R_OUT_PAPER
THETA_DR = double_root_theta(0.35)
K_RES = 0.0026101281141553593  # J1(omega r_out) = 0 at theta = 0, nu = 0.35 (first zero)

CASES = {
    "paper odd fit": (0.026, math.pi / 6, 0.35),
    "double root": (0.026, THETA_DR, 0.35),
    "complex omega": (0.03, 1.3, 0.2),
    "theta < 0, |theta| > pi/2": (0.02, -2.2, -0.3),
    "tiny kappa": (2e-6, 0.7, -0.1),
    "near resonance": (K_RES * 0.97, 0.05, 0.35),
}


def _mahalanobis(fit, truth):
    """(x - x_true)^T C^-1 (x - x_true) in the Cartesian parameters (kappa_e, kappa_o, nu)."""
    kappa, theta, nu = truth
    o = fit.odd
    x = np.array([o.params["kappa_e"], o.params["kappa_o"], o.params["nu"]])
    t = np.array([kappa * math.cos(theta), kappa * math.sin(theta), nu])
    sd = np.array([o.stderr["kappa_e"], o.stderr["kappa_o"], o.stderr["nu"]])
    return x, t, sd


@pytest.mark.parametrize("name", list(CASES))
def test_recovery_within_reported_uncertainty(name):
    """Coverage over seeds: each Cartesian parameter within 2 stderr in most realisations.

    Honest 2-sigma intervals cover 95.4 %; with 16 seeds we require >= 11 (expected ~15.3; the chance
    of < 11 for a correct 95 % interval is below 1e-4), and no global failure (chi2/dof < 2).
    """
    truth = CASES[name]
    hits, n = 0, 16
    for seed in range(n):
        data = synthetic_particles(kappa=truth[0], theta=truth[1], nu=truth[2], rng=np.random.default_rng(seed))
        fit = fit_datasets([data], bootstrap=0, null_replicates=0, refits=0).joint
        assert fit.odd.chi2_dof < 2.0, (seed, fit.odd.params)
        x, t, sd = _mahalanobis(fit, truth)
        hits += bool(np.all(np.abs(x - t) <= 2 * sd))
    assert hits >= 11, f"{name}: {hits}/{n} realisations within 2 sigma"


def test_model_selection_elastic_even_odd():
    """Nested models: elastic data -> elastic; theta = 0 -> even (not odd); chiral data -> odd (calibrated test)."""
    rng = np.random.default_rng(3)
    kw = dict(bootstrap=0, null_replicates=20)
    elastic = fit_datasets([synthetic_particles(kappa=0.0, theta=0.0, nu=-0.1, rng=rng)], **kw).joint
    even = fit_datasets([synthetic_particles(kappa=0.026, theta=0.0, nu=0.35, rng=rng)], **kw).joint
    odd = fit_datasets([synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, rng=rng)], **kw).joint
    assert (elastic.model, even.model, odd.model) == ("elastic", "even", "odd")
    assert elastic.elastic.params["nu"] == pytest.approx(-0.1, abs=4 * elastic.elastic.stderr["nu"])
    assert even.chirality["p_value"] > 0.05 and odd.chirality["p_value"] == pytest.approx(1 / 21)
    assert even.even.params["kappa_e"] == pytest.approx(0.026, abs=4 * even.even.stderr["kappa_e"])
    assert odd.odd.bic < odd.elastic.bic - 100 and odd.odd.chi2_dof < 1.5 and odd.odd.n_agree >= 1
    for fit in (elastic, even, odd):  # nested: each model at least as good as the simpler one
        assert fit.odd.chi2 <= fit.even.chi2 * (1 + 1e-9) and fit.even.chi2 <= fit.elastic.chi2 * (1 + 1e-9)


def test_exact_kappa_zero_is_reachable_and_stable():
    r = (np.arange(50) + 0.5) * RO / 50
    d_r, d_t = displacement(r, kappa=0.0, theta=0.0, nu=0.2, R=R, r_out=RO)
    sample = Sample(r, d_r, d_t, np.full(50, 1e-4), np.full(50, 1e-4))
    fit = fit_samples([sample], R=R, r_out=RO, null_replicates=0)
    assert fit.odd.params["kappa"] < 1e-9 and fit.odd.chi2 < 1e-8
    assert fit.elastic.params["nu"] == pytest.approx(0.2, abs=1e-10)
    assert any("within 2 standard errors of 0" in w for w in fit.warnings)


def test_noise_free_data_is_recovered_exactly():
    r = (np.arange(50) + 0.5) * RO / 50
    for truth in CASES.values():
        d_r, d_t = displacement(r, kappa=truth[0], theta=truth[1], nu=truth[2], R=R, r_out=RO)
        scale = max(np.max(np.abs(d_r)), np.max(np.abs(d_t)))
        sample = Sample(r, d_r, d_t, np.full(50, 1e-3 * scale), np.full(50, 1e-3 * scale))
        o = fit_samples([sample], R=R, r_out=RO, null_replicates=0).odd
        assert o.params["kappa_e"] == pytest.approx(truth[0] * math.cos(truth[1]), abs=1e-6 * truth[0] + 1e-12)
        assert o.params["kappa_o"] == pytest.approx(truth[0] * math.sin(truth[1]), abs=1e-6 * truth[0] + 1e-12)
        assert o.params["nu"] == pytest.approx(truth[2], abs=1e-6)


def test_ensemble_reports_handedness():
    rng = np.random.default_rng(11)
    kw = dict(bootstrap=0, null_replicates=0, refits=0)
    same = [synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, rng=rng, source=f"s{i}") for i in range(6)]
    # the odd model needs the calibrated test (20 parametric null replicates: p >= 1/21 < 0.05)
    fit = fit_datasets(same, **{**kw, "null_replicates": 20}, per_sample=False)
    assert fit.ensemble["n_plus"] == 6 and fit.ensemble["chiral"] and fit.joint.model == "odd"
    assert fit.ensemble["p_value"] == pytest.approx(2 / 64)  # the smallest p of 6 samples: all signs agree
    mixed = [synthetic_particles(kappa=0.026, theta=s * math.pi / 6, nu=0.35, rng=rng, source=f"m{i}")
             for i, s in enumerate((1, -1, 1, -1))]
    fit = fit_datasets(mixed, **kw)
    assert fit.ensemble["n_plus"] == 2 and fit.ensemble["n_minus"] == 2
    assert not fit.ensemble["chiral"] and fit.joint.model != "odd"
    assert any("disagree on handedness" in w for w in fit.warnings)
    # the joint fit averages opposite handedness: its tangential response is much weaker than one sample's
    joint_t = model_curves(fit)["odd"][1]
    one = fit.per_sample[0]["odd"]["params"]
    single_t = displacement(np.linspace(0, RO, 300), kappa=one["kappa"], theta=one["theta"], nu=one["nu"], R=R,
                            r_out=RO)[1]
    assert np.max(np.abs(joint_t)) < 0.3 * np.max(np.abs(single_t))
