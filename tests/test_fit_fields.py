"""The fit problem of any growth field (analysis/fit/fields.py): the paper's sphere unchanged, the scaled sphere as
amplitude x the closed form, the Gaussian bump through its spectral model; recovery, misspecification, mirror
images, ensembles of one field on different disks, the sliding wall's local fit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oddgrowth import displacement
from oddgrowth.analysis.data.displacement import DisplacementData
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.analysis.fit.fields import FieldProblem, problems
from oddgrowth.analysis.fit.fit_profiles import fit_samples
from oddgrowth.analysis.fit.problem import Problem, Sample
from oddgrowth.theory.growth import GaussianBump, Sphere

R_OUT, R = 75.0, 450.0
TRUTH = (300.0, 0.6, 0.3)  # kappa r_out^2, theta, nu
BUMP = GaussianBump(0.01, 25.0)


def _sample(field, truth=TRUTH, *, r_out=R_OUT, m=40, noise=0.02, seed=1, name="sample", growth="same", grain=None):
    """A binned profile of ``field``'s response at ``truth`` plus Gaussian noise ``noise max|d|`` (its sigma)."""
    kh, theta, nu = truth
    r = np.linspace(0.02, 0.97, m) * r_out
    d_r, d_t = displacement(r, kappa=kh / r_out**2, theta=theta, nu=nu, r_out=r_out, growth=field.on_disk(r_out))
    sigma = noise * max(np.max(np.abs(d_r)), np.max(np.abs(d_t))) * np.ones(m)
    rng = np.random.default_rng(seed)
    return Sample(r, d_r + sigma * rng.normal(size=m), d_t + sigma * rng.normal(size=m), sigma, sigma, name=name,
                  r_out=r_out, growth=field if growth == "same" else growth, grain_diameter=grain)


def test_the_paper_sphere_stays_the_problem_of_R():
    """Sphere(R) given as a field is fitted by Problem exactly as by R (the existing suite guards Problem itself)."""
    s = _sample(Sphere(R))
    search, problem = problems([s])
    assert type(search) is Problem and problem is search and search.R == R
    by_R = fit_samples([Sample(s.r, s.d_r, s.d_theta, s.sigma_r, s.sigma_theta, R=R, r_out=R_OUT)], null_replicates=0)
    by_field = fit_samples([s], null_replicates=0)
    assert by_field.to_dict() == by_R.to_dict()


def test_field_problem_of_the_paper_sphere_is_the_problem_bit_for_bit():
    """FieldProblem's sphere groups run Problem's formulas: model and Jacobian equal at every point."""
    s = _sample(Sphere(R))
    plain = Problem([Sample(s.r, s.d_r, s.d_theta, s.sigma_r, s.sigma_theta, R=R, r_out=R_OUT)])
    field = FieldProblem([s])
    for x in ([300.0, 150.0, 0.3], [-40.0, 0.0, -0.2], [1000.0, -900.0, 0.8]):
        assert np.array_equal(field.model(*x), plain.model(*x))
        assert np.array_equal(field.model_jacobian(x), plain.model_jacobian(x))
    assert np.array_equal(field.elastic_base(), plain.elastic_base())
    X = np.array([-30.0, 2.0, 300.0, (20 + 3j) ** 2])
    assert np.array_equal(field.scaled_response(X, interpolated=True), plain.scaled_response(X, interpolated=True))


def test_the_scaled_sphere_is_amplitude_times_the_paper_model():
    s = _sample(Sphere(R, amplitude=0.25))
    plain = Problem([Sample(s.r, s.d_r, s.d_theta, s.sigma_r, s.sigma_theta, R=R, r_out=R_OUT)])
    field = FieldProblem([s])
    x = [300.0, 150.0, 0.3]
    np.testing.assert_allclose(field.model(*x), 0.25 * plain.model(*x), rtol=1e-15, atol=0)
    np.testing.assert_allclose(field.model_jacobian(x), 0.25 * plain.model_jacobian(x), rtol=1e-15, atol=0)


@pytest.mark.parametrize("field", [BUMP, Sphere(R, amplitude=0.3), GaussianBump(-0.02, 12.0)])
def test_a_fit_recovers_its_field_parameters(field):
    """Noise 2 % of max |d| on 40 bins: the odd model finds (kappa r_out^2, theta, nu) within 4 standard errors,
    chi2/dof ~ 1, and the chirality (uncalibrated here) is found."""
    fit = fit_samples([_sample(field)], null_replicates=0)
    o = fit.odd
    for key, true in zip(("kappa_r_out2", "theta", "nu"), TRUTH):
        assert abs(o.params[key] - true) < 4 * o.stderr[key], (key, o.params[key], o.stderr[key])
    assert o.chi2_dof < 2.0 and o.converged
    # the likelihood ratio finds the chirality, but an uncalibrated test (no null replicates) claims nothing
    assert fit.chirality["likelihood_ratio_chiral"] and not fit.chirality["chiral"] and fit.model != "odd"
    assert fit.scene["growth"] == [field.to_dict()]


def test_misspecified_field_is_seen_in_chi2():
    """Data of the Gaussian bump fitted as the scaled sphere (and the reverse): the wrong field's best fit is far
    worse than the right one's (the fit does not absorb a different field's shape into (kappa, theta, nu))."""
    sphere = Sphere(R, amplitude=0.3)
    for truth_field, wrong in ((GaussianBump(0.02, 12.0), sphere), (sphere, GaussianBump(0.02, 12.0))):
        data = _sample(truth_field, noise=0.01)
        right = fit_samples([data], null_replicates=0).odd
        other = fit_samples([_sample(truth_field, noise=0.01, growth=wrong)], null_replicates=0).odd
        assert right.chi2_dof < 2.0 and other.chi2_dof > 5 * right.chi2_dof


def test_an_ensemble_of_one_field_on_different_disks():
    """Two packings of one bump on disks r_out = 75 and 60 (kappa shared in grain units, grain 1): the joint fit
    recovers the material; each sample keeps its own field and disk."""
    a = _sample(BUMP, name="a", grain=1.0)
    kh_b = TRUTH[0] * (60.0 / 75.0) ** 2  # the same kappa (per grain) on the smaller disk
    b = _sample(BUMP, (kh_b, TRUTH[1], TRUTH[2]), r_out=60.0, name="b", seed=2, grain=1.0)
    fit = fit_samples([a, b], null_replicates=0)
    assert fit.odd.params["kappa_r_out2"] == pytest.approx(TRUTH[0], rel=0.1)
    assert fit.odd.params["theta"] == pytest.approx(TRUTH[1], abs=0.1)
    assert len(fit.scene["growth"]) == 2 and fit.units.startswith("kappa shared in grain units")


@pytest.mark.parametrize("field", [BUMP, Sphere(R, amplitude=0.3)])
def test_mirror_image_flips_theta_and_keeps_the_calibrated_test(field):
    """The mirror image of a sample: theta -> -theta, the same nu, kappa and chirality statistics."""
    s = _sample(field, noise=0.05)
    a, b = fit_samples([s], null_replicates=9), fit_samples([s.mirrored()], null_replicates=9)
    assert b.odd.params["theta"] == pytest.approx(-a.odd.params["theta"], rel=1e-9)
    assert b.odd.params["nu"] == pytest.approx(a.odd.params["nu"], rel=1e-9)
    assert b.chirality["statistic"] == pytest.approx(a.chirality["statistic"], rel=1e-9)
    np.testing.assert_allclose(b.chirality["null_statistics"], a.chirality["null_statistics"], rtol=1e-6, atol=1e-9)
    assert b.chirality["p_value"] == a.chirality["p_value"]


def _particles(field, n=300, seed=4, truth=TRUTH, r_out=R_OUT):
    """``n`` particles displaced by ``field``'s response plus noise, recorded with the field (an NPZ's contents)."""
    rng = np.random.default_rng(seed)
    kh, theta, nu = truth
    r = r_out * np.sqrt(rng.random(n)) * (1 - 1e-12)
    a = rng.uniform(-np.pi, np.pi, n)
    d_r, d_t = displacement(r, kappa=kh / r_out**2, theta=theta, nu=nu, r_out=r_out, growth=field.on_disk(r_out))
    noise = 0.2 * np.max(np.abs(d_r))
    d_r, d_t = d_r + rng.normal(0, noise, n), d_t + rng.normal(0, noise, n)
    xy = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    d = np.stack([d_r * np.cos(a) - d_t * np.sin(a), d_r * np.sin(a) + d_t * np.cos(a)], axis=1)
    return DisplacementData("run.npz", xy, xy + d, center=np.zeros(2), r_out=r_out, growth=field)


@pytest.mark.parametrize("field", [BUMP, Sphere(R, amplitude=0.3)])
def test_the_pipeline_fits_a_file_of_any_field_and_its_mirror_image(field):
    """300 particles of a bump or scaled-sphere run: the file's field is fitted, the mirror image (.mirrored())
    has the opposite theta and tangential amplitude and the same p-value."""
    data = _particles(field)
    a, b = (fit_datasets([d], bins=8, bootstrap=20, null_replicates=9, refits=0) for d in (data, data.mirrored()))
    assert a.joint.scene["growth"] == [field.to_dict()] and b.samples[0].growth == field
    assert b.joint.odd.params["theta"] == pytest.approx(-a.joint.odd.params["theta"], rel=1e-6)
    assert b.samples[0].tangential["amplitude"] == pytest.approx(-a.samples[0].tangential["amplitude"], rel=1e-9)
    assert b.joint.chirality["p_value"] == a.joint.chirality["p_value"]


def test_sliding_wall_of_a_bump_is_fitted_locally_from_the_clamped_search():
    """The sliding wall: the registered evaluator's scene model, local fits from the clamped spectral search, the
    null replicates refitted locally (chirality_test_local)."""
    data = _sample(BUMP, m=12)
    fit = fit_samples([data], null_replicates=3, wall="sliding")
    assert fit.scene["wall"] == "sliding" and fit.scene["source"] == "exact" and "local fits" in fit.scene["search"]
    assert "refitted locally" in fit.chirality["test"] and fit.chirality["n_null"] == 3
    assert math.isfinite(fit.odd.chi2) and fit.odd.chi2 <= fit.even.chi2 + 1e-9


def test_an_ensemble_of_bump_files_refits_each_with_its_own_field():
    """Two files of the bump fitted together: each sample alone is refitted with its own field (the refit of the
    second sample used to drop it and ask for a sphere radius: "R and r_out are needed"), and it reports what
    fitting that file alone reports."""
    a, b = _particles(BUMP, seed=4), _particles(BUMP, seed=5)
    b = DisplacementData("run2.npz", b.positions_before, b.positions_after, center=b.center, r_out=b.r_out,
                         growth=BUMP)
    options = {"bins": 8, "bootstrap": 0, "null_replicates": 0, "refits": 0}
    both = fit_datasets([a, b], **options)
    alone = fit_datasets([b], **options)
    assert len(both.per_sample) == 2
    theirs = alone.joint.odd.params
    assert both.per_sample[1]["odd"]["params"] == pytest.approx({k: theirs[k] for k in both.per_sample[1]["odd"]
                                                                 ["params"]}, rel=1e-9)
