"""From data to fit: scene resolution, warnings, serialisation."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from oddgrowth.analysis.displacement_data import DisplacementData
from oddgrowth.analysis.pipeline import MissingSceneError, fit_datasets, profile_data, scene_of
from oddgrowth.analysis.synthetic import synthetic_particles


def test_scene_from_file_or_options_or_error():
    rng = np.random.default_rng(0)
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=500, rng=rng)
    assert scene_of(data)[:2] == (450.0, 75.0)
    assert scene_of(data, R=500.0)[0] == 500.0
    bare = DisplacementData("bare.csv", data.positions_before, data.positions_after)
    with pytest.raises(MissingSceneError, match=r"bare.csv: the file does not give R, r_out, center; pass R, r_out"):
        scene_of(bare)
    with pytest.raises(MissingSceneError) as info:
        scene_of(bare, R=400.0)
    assert info.value.missing == ["r_out", "center"] and "--" not in str(info.value)
    with pytest.raises(ValueError, match="must be > r_out/2"):
        scene_of(data, R=30.0)


def test_ensemble_must_share_the_scene():
    rng = np.random.default_rng(1)
    a = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=3000, rng=rng)
    b = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=3000, rng=rng, R=500.0, source="other")
    with pytest.raises(ValueError, match=r"other: R=500.0, r_out=75.0 differ from the first input"):
        fit_datasets([a, b], bootstrap=0)


def test_particles_outside_are_counted_and_result_serialises():
    rng = np.random.default_rng(2)
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=6000, rng=rng)
    fit = fit_datasets([data], r_out=70.0, bootstrap=50)
    doc = json.loads(json.dumps(fit.to_dict()))
    assert any("beyond r_out=70 dropped" in w for w in doc["warnings"])
    for key in ("model", "odd", "elastic", "n_particles", "n_bins", "warnings"):
        assert key in doc
    for key in ("kappa", "theta", "nu", "stderr", "chi2_dof", "aic", "bic", "converged"):
        assert key in doc["odd"]
    assert set(doc["elastic"]["stderr"]) == {"nu"}
    assert doc["n_particles"] < 6000 and doc["sigma_method"].startswith("sector bootstrap")


def test_bootstrap_errors_never_below_naive():
    data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, n=4000, rng=np.random.default_rng(4))
    p = profile_data(data, r_out=75.0, center=(0.0, 0.0), bins=20, bootstrap=100)
    assert np.all(p.sigma_r >= p.profile.se_r) and np.all(p.sigma_theta >= p.profile.se_theta)
    with pytest.raises(ValueError, match="bootstrap=1 must be 0"):
        profile_data(data, r_out=75.0, center=(0.0, 0.0), bootstrap=1)


def test_naive_errors_are_flagged():
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=3000, rng=np.random.default_rng(5))
    fit = fit_datasets([data], bootstrap=0)
    assert any("errors are naive" in w for w in fit.warnings)
