"""The fitter on a LAMMPS growth response and on sliding-wall data, against the brute-force oracle (issue 9).

``tests/data/fits/lammps_P2_R6_s1.npz`` is a LAMMPS-engine packing (N = 2000; how it was made:
tests/data/fits/README.md).  Oracle agreement as in tests/test_oracle.py: the fitter's odd chi2 is at
most the oracle's plus 1e-6 relative (the oracle's Nelder-Mead polish converges to ~1e-8 relative; a
lower fitter chi2 is fine), and on this profile the two optima are the same point: the oracle is not
lower by more than :data:`SAME_RTOL` either.

Sliding-wall data: particles displaced by the exact *sliding*-wall solution (``d_r(r_out) = 0``, zero
shear traction: ``d_theta(r_out) != 0``) plus noise, fitted by the clamped-wall model
(``d(r_out) = 0``), which cannot describe it.  The synthetic module's ``wall_slip`` option adds an
ad-hoc slip term; this is the physical misspecification of issue 10's frictionless wall.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.displacement import DisplacementData
from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.analysis.fit.oracle import oracle_odd
from oddgrowth.analysis.fit.problem import Problem
from oddgrowth.numerics.bessel_solution import displacement

LAMMPS_FILE = Path(__file__).resolve().parent / "data" / "fits" / "lammps_P2_R6_s1.npz"
#: The oracle (grid step 0.3 in omega r_out, Nelder-Mead polish) reaches the fitter's optimum to this
#: relative chi2 on the LAMMPS profile (measured: see the test).
SAME_RTOL = 1e-6
#: Fitter vs oracle: the fitter may not be above the oracle by more than this (relative).
MISS_RTOL = 1e-6
KW = dict(null_replicates=0, refits=0)  # the default profile (50 bins, sector bootstrap 200); no calibration


def sliding_wall_particles(*, kappa, theta, nu, n, rng, R=450.0, r_out=75.0, noise_fraction=0.5) -> DisplacementData:
    """Particles uniform in the disk, displaced by the sliding-wall solution plus independent noise."""
    r = r_out * np.sqrt(rng.random(n)) * (1 - 1e-12)
    phi = rng.uniform(-np.pi, np.pi, n)
    d_r, d_t = displacement(r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out, wall="sliding")
    noise = noise_fraction * max(np.max(np.abs(d_r)), np.max(np.abs(d_t)))
    d_r, d_t = d_r + rng.normal(0.0, noise, n), d_t + rng.normal(0.0, noise, n)
    c, s = np.cos(phi), np.sin(phi)
    before = np.stack([r * c, r * s], axis=1)
    after = before + np.stack([d_r * c - d_t * s, d_r * s + d_t * c], axis=1)
    return DisplacementData("sliding wall", before, after, center=np.zeros(2), r_out=r_out, R=R)


@pytest.fixture(scope="module")
def lammps():
    return read_displacements(str(LAMMPS_FILE))


@pytest.fixture(scope="module")
def lammps_fit(lammps):
    return fit_datasets([lammps], **KW)


def test_the_file_is_a_lammps_growth_response(lammps):
    assert lammps.meta["engine"] == "lammps" and lammps.n == 2000
    assert abs(lammps.R - 6 * lammps.r_out) <= 1e-12 * lammps.R


def test_fitter_equals_the_oracle_on_a_lammps_packing(lammps_fit):
    fit = lammps_fit
    oracle = oracle_odd(Problem([fit.samples[0].as_sample()]), z_step=0.3)
    odd = fit.joint.odd
    assert odd.chi2 <= oracle["chi2"] * (1 + MISS_RTOL), (odd.params, oracle["x"])
    assert oracle["chi2"] >= odd.chi2 * (1 - SAME_RTOL), (odd.params, oracle["x"])
    assert odd.branches[0]["chi2"] == odd.chi2 and fit.joint.even.chi2 >= odd.chi2 * (1 - 1e-9)


def test_mirror_image_flips_handedness(lammps, lammps_fit):
    """The model-free tangential amplitude flips exactly (default profile); the fitted kappa_o flips exactly
    with naive errors, which are mirror-invariant."""
    b = fit_datasets([lammps.mirrored()], **KW)
    ta, tb = lammps_fit.samples[0].tangential, b.samples[0].tangential
    assert ta["amplitude"] != 0.0
    assert tb["amplitude"] == -ta["amplitude"] and tb["stderr"] == ta["stderr"]
    assert tb["handedness"] == -ta["handedness"]
    naive_a, naive_b = (fit_datasets([d], bootstrap=0, **KW).joint.odd for d in (lammps, lammps.mirrored()))
    assert naive_b.chi2 == pytest.approx(naive_a.chi2, rel=1e-9)
    assert naive_a.params["kappa_o"] != 0.0
    assert naive_b.params["kappa_o"] == pytest.approx(-naive_a.params["kappa_o"], rel=1e-6)
    assert naive_b.params["nu"] == pytest.approx(naive_a.params["nu"], rel=1e-9, abs=1e-12)


def test_default_fit_of_a_mirror_image_has_the_same_chi2(lammps, lammps_fit):
    """The sector bootstrap draws its sectors in a mirror-invariant order, so the image's errors and fit are the
    data's (before that fix: 45.005 vs 47.861)."""
    b = fit_datasets([lammps.mirrored()], **KW)
    assert b.joint.odd.chi2 == pytest.approx(lammps_fit.joint.odd.chi2, rel=1e-6)


#: Sliding-wall cases (kappa, theta, nu, seed; R = 450, r_out = 75, 8000 particles, noise 0.5 max|d|).  The
#: second and third were misses of the fitter's search, found since the twelve best grid branches start local
#: fits (fit_search.N_POLISH): seed 7, fitter 387.31 on branch "1,7", oracle 365.91 on "1,5" at
#: kappa r_out^2 = (315.24, 207.97), nu = 0.8821, its grid point ranked 10th; seed 9, fitter 293.33 on "1,6",
#: oracle 284.00 on "1,5" at (319.95, 216.30), nu = 0.8846, ranked 9th with grid chi2 604.75 (the ten best grid
#: branches within 9 % of each other).
SLIDING_CASES = [
    pytest.param(0.026, math.pi / 6, 0.35, 7, id="kappa 0.026, theta pi/6"),
    pytest.param(0.01, 0.4, 0.3, 7, id="kappa 0.01, theta 0.4"),
    pytest.param(0.01, 0.4, 0.3, 9, id="kappa 0.01, theta 0.4, seed 9"),
]


@pytest.mark.parametrize(("kappa", "theta", "nu", "seed"), SLIDING_CASES)
def test_fitter_reaches_the_oracle_on_sliding_wall_data(kappa, theta, nu, seed):
    data = sliding_wall_particles(kappa=kappa, theta=theta, nu=nu, n=8000, rng=np.random.default_rng(seed))
    fit = fit_datasets([data], **KW)
    assert fit.joint.odd.chi2_dof > 3  # the clamped model does not describe the sliding wall
    oracle = oracle_odd(Problem([fit.samples[0].as_sample()]), z_step=0.3)
    assert fit.joint.odd.chi2 <= oracle["chi2"] * (1 + MISS_RTOL), (fit.joint.odd.params, oracle["x"])
