"""Model-free handedness: a mirror image flips it exactly; sample + mirror is never chiral; the ensemble test."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.displacement import DisplacementData
from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.analysis.fit.datasets import fit_datasets, model_curves, profile_data
from oddgrowth.analysis.fit.handedness import ensemble_test

FITS = Path(__file__).resolve().parent / "data" / "fits"


@pytest.fixture(scope="module")
def md():
    return read_displacements(str(FITS / "md_P2_R6_s1.npz"))


def test_mirror_flips_d_theta_and_handedness_exactly(md):
    chiral = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=6000, rng=np.random.default_rng(0))
    for data in (md, chiral):
        a = profile_data(data, r_out=data.r_out, center=data.center, bootstrap=0)
        m = data.mirrored()
        b = profile_data(m, r_out=data.r_out, center=m.center, bootstrap=0)
        np.testing.assert_array_equal(b.profile.d_theta, -a.profile.d_theta)
        np.testing.assert_array_equal(b.profile.d_r, a.profile.d_r)
        assert b.tangential["amplitude"] == -a.tangential["amplitude"]
        assert b.tangential["stderr"] == a.tangential["stderr"]
        assert b.tangential["handedness"] == -a.tangential["handedness"]
    t = profile_data(chiral, r_out=75.0, center=(0.0, 0.0), bootstrap=0).tangential
    assert t["handedness"] == 1 and t["amplitude"] > 10 * t["stderr"]


def rotated(data, degrees):
    """``data`` turned by ``degrees`` about its centre (positions before and after alike)."""
    a = math.radians(degrees)
    turn = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    c = data.center
    return DisplacementData(f"{data.source} (rotated {degrees} deg)", (data.positions_before - c) @ turn.T + c,
                            (data.positions_after - c) @ turn.T + c, center=c, r_out=data.r_out, R=data.R,
                            meta=dict(data.meta))


#: Relative tolerance of "the same error" for a rotated copy: the rotated coordinates differ from the exact
#: rotation by rounding (~1e-16 relative), which the bin and sector sums carry into the errors; measured at
#: most 3e-13 on these four packings.  With sectors fixed in the lab frame a bin's error moved by up to 96 %.
ROTATION_RTOL = 1e-9


@pytest.mark.parametrize("name", ["md_P2_R6_s1", "md_P0.005_R6_s1", "md_P0.005_R10_s1", "lammps_P2_R6_s1"])
def test_rotating_the_data_changes_no_error_and_no_verdict(name):
    """Real MD packings turned about their centre through 0, 1, ..., 44 degrees: the sector bootstrap's errors,
    the jackknife error of the tangential amplitude, its ratio to the amplitude and the handedness stay the same
    (to ROTATION_RTOL).  With the old lab-frame sectors md_P0.005_R6_s1's |A|/s ran from 0.91 to 1.67 over these
    angles, md_P0.005_R10_s1's from 6.75 to 9.51, and a bin's bootstrap error moved by 45-96 % (each packing)."""
    data = read_displacements(str(FITS / f"{name}.npz"))
    base = profile_data(data, r_out=data.r_out, center=data.center, bootstrap=200)
    t0 = base.tangential
    for degrees in range(1, 45):
        turned = profile_data(rotated(data, degrees), r_out=data.r_out, center=data.center, bootstrap=200)
        t = turned.tangential
        np.testing.assert_allclose(turned.sigma_r, base.sigma_r, rtol=ROTATION_RTOL, err_msg=f"{degrees} deg")
        np.testing.assert_allclose(turned.sigma_theta, base.sigma_theta, rtol=ROTATION_RTOL, err_msg=f"{degrees} deg")
        assert t["stderr"] == pytest.approx(t0["stderr"], rel=ROTATION_RTOL), degrees
        assert t["amplitude"] / t["stderr"] == pytest.approx(t0["amplitude"] / t0["stderr"], rel=ROTATION_RTOL)
        assert t["handedness"] == t0["handedness"], degrees


def test_rotating_the_data_changes_no_chirality_test():
    """The chirality test's null replicates come from the sector bootstrap: a rotated packing gets the same
    statistic, null statistics and p-value."""
    data = read_displacements(str(FITS / "md_P2_R6_s1.npz"))
    kw = dict(null_replicates=9, refits=0)
    a, b = fit_datasets([data], **kw).joint, fit_datasets([rotated(data, 30)], **kw).joint
    assert b.chirality["p_value"] == a.chirality["p_value"] and b.model == a.model
    np.testing.assert_allclose(b.chirality["null_statistics"], a.chirality["null_statistics"], rtol=1e-6, atol=1e-9)
    assert b.odd.params["kappa_o"] == pytest.approx(a.odd.params["kappa_o"], rel=1e-6)


def test_mirror_flips_the_fitted_tangential_response():
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=6000, rng=np.random.default_rng(1))
    kw = dict(bootstrap=0, null_replicates=0, refits=0)
    a, b = fit_datasets([data], **kw), fit_datasets([data.mirrored()], **kw)
    assert b.joint.odd.params["kappa_o"] == pytest.approx(-a.joint.odd.params["kappa_o"], rel=1e-6)
    ta, tb = model_curves(a)["odd"][1], model_curves(b)["odd"][1]
    np.testing.assert_allclose(tb, -ta, rtol=1e-5, atol=1e-9 * np.max(np.abs(ta)))


@pytest.mark.parametrize("which", ["md", "chiral synthetic"])
def test_sample_plus_mirror_is_never_chiral_or_odd(md, which):
    data = md if which == "md" else synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=6000,
                                                         rng=np.random.default_rng(2))
    fit = fit_datasets([data, data.mirrored()], bootstrap=50, null_replicates=0, refits=0, per_sample=False)
    ens = fit.ensemble
    assert ens["p_value"] == 1.0 and not ens["chiral"] and ens["mean_amplitude"] == 0.0
    assert not fit.joint.chirality["chiral"] and fit.joint.model != "odd"
    assert ens["n_plus"] == ens["n_minus"]


def test_ensemble_test_is_exact_and_valid_for_few_samples():
    rng = np.random.default_rng(3)
    # under the null (symmetric amplitudes) the rejection rate at 5 % is at most 5 %, for 3 samples and for 30
    for n in (3, 8, 30):
        rejections = np.mean([ensemble_test(rng.choice([-1.0, 1.0], n) * rng.lognormal(0, 1, n), [0] * n,
                                            seed=k)["chiral"] for k in range(60 if n == 30 else 300)])
        assert rejections <= 0.05 + 3 * math.sqrt(0.05 * 0.95 / 300), (n, rejections)
    assert ensemble_test([1.0, 1.2, 0.8], [1, 1, 1])["p_value"] == 0.25  # 3 agreeing samples prove nothing
    strong = ensemble_test(1.0 + 0.1 * rng.normal(size=30), [1] * 30)
    assert strong["chiral"] and strong["p_value"] < 1e-3 and strong["n_plus"] == 30
