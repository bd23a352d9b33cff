"""The nested models' reports: resonance warnings with bootstrap-refit errors, both nu bounds, no repeats, units."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.branches import J1_ZEROS, resonance_distance
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.analysis.fit.fit_profiles import Sample, fit_samples
from oddgrowth.numerics.bessel_solution import displacement

R, RO = 450.0, 75.0
FITS = Path(__file__).resolve().parent / "data" / "fits"


def test_optimum_next_to_a_resonance_gets_refit_errors():
    """Even data whose radial eigenvalue sits a relative 5e-4 below j_{1,2}: flagged, errors from refits."""
    nu = 0.35
    X_a = (J1_ZEROS[1] * (1 - 5e-4)) ** 2
    kappa = 2 * X_a / (1 - nu) / RO**2
    r = (np.arange(50) + 0.5) * RO / 50
    d_r, d_t = displacement(r, kappa=kappa, theta=0.0, nu=nu, R=R, r_out=RO)
    sigma = np.full(50, 1e-3 * np.max(np.abs(d_r)))
    noise = np.random.default_rng(0).normal(size=(2, 50)) * sigma
    fit = fit_samples([Sample(r, d_r + noise[0], d_t + noise[1], sigma, sigma)], R=R, r_out=RO, refits=20,
                      null_replicates=0)
    even = fit.even
    assert resonance_distance(even.params["kappa_e"] * RO**2 * (1 - even.params["nu"]) / 2) < 1e-3
    assert any("next to a resonance: errors unreliable" in w for w in even.warnings)
    assert even.error_method == "bootstrap refits (20, percentiles)"
    lo, hi = even.intervals["kappa_e"]
    assert lo <= even.params["kappa_e"] <= hi and even.stderr["kappa_e"] > 0
    assert len(fit.warnings) == len(set(fit.warnings))  # no warning twice


def test_both_nu_bounds_are_flagged():
    r = (np.arange(30) + 0.5) * RO / 30
    shape, _ = displacement(r, kappa=0.0, theta=0.0, nu=0.0, R=R, r_out=RO)
    sigma = np.full(30, 0.01 * np.max(shape))
    fit = fit_samples([Sample(r, -shape, np.zeros(30), sigma, sigma)], R=R, r_out=RO, null_replicates=0)
    assert any("elastic: nu=-1 is at its lower bound -1" in w for w in fit.warnings)
    assert len(fit.warnings) == len(set(fit.warnings))
    fit = fit_samples([Sample(r, 3 * shape, np.zeros(30), sigma, sigma)], R=R, r_out=RO, null_replicates=0)
    assert any("elastic: nu=1 is at its upper bound +1" in w for w in fit.warnings)


def test_units_kappa_r_out2_and_screening_length_in_grains():
    md = fit_datasets([read_displacements(str(FITS / "md_P0.005_R6_s1.npz"))], null_replicates=0, refits=0)
    s, p = md.samples[0], md.joint.even.params
    assert s.grain_diameter == pytest.approx(1.1, rel=0.05)
    assert p["kappa_r_out2"] == pytest.approx(p["kappa"] * s.r_out**2, rel=1e-12)
    assert p["screening_length_grains"] == pytest.approx(1 / math.sqrt(p["kappa"]) / s.grain_diameter, rel=1e-12)
    assert "grain units" in md.joint.units


def test_mirrored_sample_negates_d_theta_only():
    r = np.linspace(5, 70, 10)
    s = Sample(r, np.ones(10), np.arange(10.0), np.ones(10), np.ones(10), replicates=np.ones((3, 2, 10)))
    m = s.mirrored()
    np.testing.assert_array_equal(m.d_theta, -s.d_theta)
    np.testing.assert_array_equal(m.d_r, s.d_r)
    assert np.all(m.replicates[:, 1] == -1) and np.all(m.replicates[:, 0] == 1)


def test_optimum_pinned_at_the_end_of_the_searched_range_is_flagged():
    """Data with kappa r_out^2 = 5000 (beyond the searched 2000): the even optimum sits at the range end, flagged."""
    from oddgrowth.analysis.fit.fit_profiles import KAPPA_HAT_MAX

    R, RO = 450.0, 75.0
    r = (np.arange(50) + 0.5) * RO / 50
    d_r, d_t = displacement(r, kappa=5000 / RO**2, theta=0.0, nu=0.3, R=R, r_out=RO)
    s = 0.02 * np.max(np.abs(d_r))
    rng = np.random.default_rng(0)
    sample = Sample(r, d_r + s * rng.normal(size=50), d_t + s * rng.normal(size=50), np.full(50, s), np.full(50, s))
    fit = fit_samples([sample], R=R, r_out=RO, null_replicates=0, refits=0)
    assert fit.even.params["kappa_r_out2"] == pytest.approx(KAPPA_HAT_MAX, rel=0.01)
    assert any(w.startswith("even: kappa r_out^2 = 2000 is at the end of the searched range") for w in fit.warnings)


def _md_sample(bins=20):
    from oddgrowth.analysis.fit.datasets import profile_data, scene_of

    data = read_displacements(str(FITS / "md_P0.005_R6_s1.npz"))
    data = data[0] if isinstance(data, (list, tuple)) else data
    R_, r_out, center = scene_of(data)
    return profile_data(data, r_out=r_out, center=center, R=R_, bins=bins, bootstrap=0).as_sample()


def test_sliding_wall_fit_of_md_data_is_not_beaten_by_brute_force():
    """fit_scene (local fits from the paper model's search) against oracle_scene (a grid in kappa r_out^2, theta,
    nu evaluated by the solver, no eigenvalue structure, + Nelder-Mead) on a numpy-MD growth response: the
    fitter's odd chi2 is at most the oracle's (relative 1e-6).  The even and elastic models of the sliding wall
    equal the clamped ones (kappa_o = 0: no torque, d_theta = 0, the same radial problem)."""
    from oddgrowth.analysis.fit.oracle import oracle_scene
    from oddgrowth.analysis.fit.problem import Problem

    sample = _md_sample()
    clamped = fit_samples([sample], null_replicates=0, refits=0)
    sliding = fit_samples([sample], null_replicates=0, refits=0, wall="sliding")
    assert sliding.scene["wall"] == "sliding" and clamped.scene["wall"] == "clamped"
    assert sliding.elastic.chi2 == pytest.approx(clamped.elastic.chi2, rel=1e-9)
    assert sliding.even.chi2 == pytest.approx(clamped.even.chi2, rel=1e-6)
    oracle = oracle_scene(Problem([sample], wall="sliding"), n_kappa=16, n_theta=16, n_nu=6, polish=2)
    assert sliding.odd.chi2 <= oracle["chi2"] * (1 + 1e-6)
    mirrored = fit_samples([sample.mirrored()], null_replicates=0, refits=0, wall="sliding")
    assert mirrored.odd.chi2 == pytest.approx(sliding.odd.chi2, rel=1e-6)
    assert mirrored.odd.params["kappa_o"] == pytest.approx(-sliding.odd.params["kappa_o"], rel=1e-3, abs=1e-9)


def test_exact_source_fit_and_its_calibrated_chirality_test():
    """Exact growth source: elastic nu shifts by O((r_out/R)^2) from the leading source's; the calibrated test runs
    on the scene model (local refits of the null replicates) and says so."""
    sample = _md_sample()
    leading = fit_samples([sample], null_replicates=0, refits=0)
    exact = fit_samples([sample], null_replicates=9, refits=0, source="exact")
    assert exact.scene == {**exact.scene, "wall": "clamped", "source": "exact"}
    eps2 = (sample.r_out / sample.R) ** 2
    assert 0 < abs(exact.elastic.params["nu"] - leading.elastic.params["nu"]) < 2 * eps2
    assert exact.chirality["n_null"] == 9 and "refitted locally" in exact.chirality["test"]
    assert exact.odd.chi2 <= exact.even.chi2 * (1 + 1e-9) <= exact.elastic.chi2 * (1 + 1e-9)


def test_local_null_refits_take_the_given_evaluations():
    """``local_null_nfev`` reaches the scene model's null refits: one evaluation per local fit leaves each
    replicate at its starting points, so its statistics differ from the default's; the fit itself is the same.
    A value outside the integers >= 1 is refused naming the parameter."""
    sample = _md_sample()
    default = fit_samples([sample], null_replicates=4, refits=0, wall="sliding")
    one = fit_samples([sample], null_replicates=4, refits=0, wall="sliding", local_null_nfev=1)
    assert one.odd.chi2 == default.odd.chi2 and one.chirality["statistic"] == default.chirality["statistic"]
    assert one.chirality["null_statistics"] != default.chirality["null_statistics"]
    for bad in (0, 2.5, True):
        with pytest.raises(ValueError, match=r"local_null_nfev=.* must be an integer >= 1"):
            fit_samples([sample], null_replicates=4, refits=0, wall="sliding", local_null_nfev=bad)


def test_nu_at_its_bound_reports_no_curvature_interval_for_nu():
    """At an active bound nu = 1 the curvature is not an interval for nu: its error is inf, the screening
    errors (at fixed nu) stay finite.  Cases: synthetic data 2.5 times an elastic response (the closed-form
    elastic fit clips), and an MD packing whose odd fit ends at the bound (tests/data/fits)."""
    R, RO = 450.0, 75.0
    r = (np.arange(30) + 0.5) * RO / 30
    d_r, d_t = displacement(r, kappa=1e-3, theta=0.3, nu=0.5, R=R, r_out=RO)
    s = 0.01 * np.max(np.abs(d_r))
    rng = np.random.default_rng(1)
    sample = Sample(r, 2.5 * d_r + s * rng.normal(size=30), 2.5 * d_t + s * rng.normal(size=30), np.full(30, s),
                    np.full(30, s))
    fit = fit_samples([sample], R=R, r_out=RO, null_replicates=0, refits=0)
    assert fit.elastic.params["nu"] == pytest.approx(1.0, abs=1e-6) and math.isinf(fit.elastic.stderr["nu"])
    data = read_displacements(str(FITS / "md_P2_R6_s1.npz"))
    odd = fit_datasets([data[0] if isinstance(data, (list, tuple)) else data], null_replicates=0, refits=0).joint.odd
    assert odd.params["nu"] >= 1 - 1e-6, "this packing's odd fit ends at the bound (measured)"
    assert math.isinf(odd.stderr["nu"]) and "nu at its bound" in odd.error_method
    assert math.isfinite(odd.stderr["kappa_r_out2"]) and odd.stderr["kappa_r_out2"] > 0


def test_exact_source_beyond_the_spectral_range_is_a_rejected_step():
    """Where the exact source cannot be evaluated (SpectralResolutionError, kappa r_out^2 ~ 6e8: found by a null
    refit of bench_null_refits_local that wandered there and stopped the whole fit), the residual is the large
    finite RESONANT_RESIDUAL (the local fit rejects the step), and the Jacobian is zero, not an exception."""
    from oddgrowth.analysis.fit.problem import RESONANT_RESIDUAL, Problem
    from oddgrowth.numerics.chebyshev import SpectralResolutionError

    problem = Problem([_md_sample()], source="exact")
    far = np.array([5.7e8, -1.1e7, 0.3])
    with pytest.raises(SpectralResolutionError):
        problem.model(*far)
    np.testing.assert_array_equal(problem.residual(far), np.full(problem.n, RESONANT_RESIDUAL))
    np.testing.assert_array_equal(problem.residual_jacobian(far), np.zeros((problem.n, 3)))
    near = np.array([10.0, 1.0, 0.3])
    assert np.all(np.abs(problem.residual(near)) < RESONANT_RESIDUAL)
