"""Chirality by magnitude (analysis/fit/tangential.py) on packings whose answer is known (issue 30).

Random-sign chiral packings: each packing's magnitude test and their combination positive, the preferred-handedness
test negative.  Achiral packings: both negative, at their stated false-positive rates (measured over many null
draws, within binomial error).  A packing and its mirror image: the same magnitude, the opposite sign.  A profile
that changes sign: seen by the magnitude test, not by the single-signed projection.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.displacement import DisplacementData
from oddgrowth.analysis.data.profiles import radial_components, radial_profile
from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.analysis.fit.datasets import fit_datasets, profile_data
from oddgrowth.analysis.fit.handedness import HANDEDNESS_FALSE_POSITIVE, ensemble_test, tangential_amplitude
from oddgrowth.analysis.fit.tangential import (
    ALPHA,
    EXACT_MAX_SECTORS,
    combine_magnitudes,
    sign_flip_statistic,
    tangential_magnitude,
)

FITS = Path(__file__).resolve().parent / "data" / "fits"
#: Container radius of the synthetic packings (N = 2000 at the paper's density) and its sector count.
R_OUT, SECTORS = 27.0, 8
#: The smallest p with 8 sectors, 1/128, and the exact size of the enumerated test at ALPHA: 6 of 128 patterns.
P_MIN = 2.0 ** (1 - SECTORS)
EXACT_SIZE = math.floor(ALPHA / P_MIN) * P_MIN
#: Null draws of the rate checks (binomial sd of a 5 % rate: 1.3 % with 300, 1.0 % with 500 draws).
N_MAGNITUDE_DRAWS, N_HANDEDNESS_DRAWS = 300, 500


def _particles(data: DisplacementData, r_out: float = R_OUT):
    particles = radial_components(data.positions_before, data.positions_after, data.center, r_out)
    return particles, radial_profile(particles, r_out, bins=np.linspace(0.0, r_out - 1.0, 26))


def _achiral(seed: int, n: int = 1000) -> DisplacementData:
    """An achiral (elastic: d_theta = 0 on average) packing with independent grain noise."""
    return synthetic_particles(kappa=0.0, theta=0.0, nu=0.3, R=6 * R_OUT, r_out=R_OUT, n=n,
                               rng=np.random.default_rng(seed))


@pytest.fixture(scope="module")
def null_draws():
    """``(magnitude p-values, |A|/s)`` of achiral packings: the magnitude test on the first N_MAGNITUDE_DRAWS."""
    p_values, z = [], []
    for k in range(N_HANDEDNESS_DRAWS):
        particles, profile = _particles(_achiral(k))
        t = tangential_amplitude(particles, profile, R_OUT, n_sectors=SECTORS)
        z.append(abs(t["amplitude"]) / t["stderr"])
        if k < N_MAGNITUDE_DRAWS:
            p_values.append(tangential_magnitude(particles, profile, R_OUT, n_sectors=SECTORS)["p_value"])
    return np.array(p_values), np.array(z)


def _binomial_sd(rate: float, n: int) -> float:
    return math.sqrt(rate * (1 - rate) / n)


def test_achiral_packings_pass_the_magnitude_test_at_its_exact_size(null_draws):
    """The enumerated sign-flip test has size 6/128 = 4.7 % at 5 %: measured within 3 binomial sd of it (6.0 %)."""
    p_values, _ = null_draws
    rate = float(np.mean(p_values < ALPHA))
    assert abs(rate - EXACT_SIZE) <= 3 * _binomial_sd(EXACT_SIZE, p_values.size), rate
    assert p_values.min() >= P_MIN and np.mean(p_values) == pytest.approx(0.5, abs=0.06)  # uniform-like


def test_achiral_ensembles_are_not_chiral_by_magnitude(null_draws):
    """Fisher's combination over independent achiral packings (100 ensembles of 3) rejects at most at 5 % (4 %)."""
    p_values, _ = null_draws
    groups = p_values.reshape(-1, 3)
    rate = float(np.mean([combine_magnitudes([{"p_value": p} for p in g])["significant"] for g in groups]))
    assert rate <= ALPHA + 3 * _binomial_sd(ALPHA, groups.shape[0]), rate


def test_the_handedness_cut_has_its_stated_false_positive_rate(null_draws):
    """Issue 30: |A| > 2 s gave an achiral packing a handedness 8.6 % of the time (t with 7 dof; measured 9.0 %);
    the cut at the t quantile gives at most HANDEDNESS_FALSE_POSITIVE = 5 % (measured 4.2 %)."""
    _, z = null_draws
    particles, profile = _particles(_achiral(0))
    cut = tangential_amplitude(particles, profile, R_OUT, n_sectors=SECTORS)["cut"]
    rate = float(np.mean(z > cut))
    assert rate <= HANDEDNESS_FALSE_POSITIVE + 3 * _binomial_sd(HANDEDNESS_FALSE_POSITIVE, z.size), rate
    assert float(np.mean(z > 2.0)) > HANDEDNESS_FALSE_POSITIVE  # the old cut, for the record


def test_random_sign_chiral_packings_are_chiral_by_magnitude_not_by_handedness():
    """Six odd packings whose handedness is random (theta = +-pi/6, 3 each way, in random order): spontaneous
    breaking.  Each packing's magnitude test and their combination reject; the preferred-handedness test does not."""
    rng = np.random.default_rng(30)
    signs = rng.permutation([1, 1, 1, -1, -1, -1])
    amplitudes, hands, magnitudes = [], [], []
    for k, sign in enumerate(signs):
        data = synthetic_particles(kappa=0.026, theta=sign * math.pi / 6, nu=0.35, R=6 * R_OUT, r_out=R_OUT, n=2000,
                                   rng=np.random.default_rng(100 + k), swirl=0.3)
        particles, profile = _particles(data)
        t = tangential_amplitude(particles, profile, R_OUT, n_sectors=SECTORS)
        amplitudes.append(t["amplitude"])
        hands.append(t["handedness"])
        magnitudes.append(tangential_magnitude(particles, profile, R_OUT, n_sectors=SECTORS))
    assert hands == list(signs)  # each packing turns its own way
    assert all(m["significant"] and m["p_value"] == P_MIN for m in magnitudes)
    combined = combine_magnitudes(magnitudes)
    assert combined["significant"] and combined["p_value"] < 1e-6 and combined["n_significant"] == 6
    preferred = ensemble_test(amplitudes, hands)
    assert not preferred["chiral"] and preferred["p_value"] > 0.5


@pytest.mark.parametrize("name", ["md_P0.005_R10_s1", "md_P2_R6_s1", "lammps_P2_R6_s1"])
def test_a_mirror_image_has_the_same_magnitude_and_the_opposite_sign(name):
    data = read_displacements(str(FITS / f"{name}.npz"))
    image = data.mirrored()
    a = profile_data(data, r_out=data.r_out, center=data.center, bootstrap=0)
    b = profile_data(image, r_out=data.r_out, center=image.center, bootstrap=0)
    ma, mb = a.tangential_magnitude, b.tangential_magnitude
    assert mb["statistic"] == pytest.approx(ma["statistic"], rel=1e-9) and mb["p_value"] == ma["p_value"]
    assert b.tangential["amplitude"] == -a.tangential["amplitude"]
    assert b.tangential["handedness"] == -a.tangential["handedness"]
    both = combine_magnitudes([ma, mb])
    assert both["sample_p_values"][0] == both["sample_p_values"][1]


def test_a_sign_changing_profile_is_seen_by_magnitude_not_by_the_single_signed_projection():
    """d_theta ~ u (1 - u^2)(u^2 - 0.4): orthogonal to the fixed shape u (1 - u^2) over a uniform disk, as a
    torque-free container's profile can be.  The projection sees nothing; the magnitude test sees it."""
    rng = np.random.default_rng(7)
    n = 3000
    r = R_OUT * np.sqrt(rng.random(n)) * (1 - 1e-12)
    angle = rng.uniform(-np.pi, np.pi, n)
    u = r / R_OUT
    d_theta = 0.05 * u * (1 - u**2) * (u**2 - 0.4) + rng.normal(0.0, 0.002, n)
    before = np.stack([r * np.cos(angle), r * np.sin(angle)], axis=1)
    after = before + d_theta[:, None] * np.stack([-np.sin(angle), np.cos(angle)], axis=1)
    particles, profile = _particles(DisplacementData("sign change", before, after, center=np.zeros(2), r_out=R_OUT))
    t = tangential_amplitude(particles, profile, R_OUT, n_sectors=SECTORS)
    m = tangential_magnitude(particles, profile, R_OUT, n_sectors=SECTORS)
    assert t["handedness"] == 0 and abs(t["amplitude"]) < t["cut"] * t["stderr"]
    assert m["p_value"] == P_MIN and m["statistic"] > 7.9


def test_the_statistic_depends_on_the_span_only():
    rng = np.random.default_rng(1)
    V = rng.normal(size=(8, 3))
    T = sign_flip_statistic(V)
    assert 0 <= T <= 8
    assert sign_flip_statistic(V @ rng.normal(size=(3, 3))) == pytest.approx(T, rel=1e-10)  # another basis
    assert sign_flip_statistic(-V[rng.permutation(8)]) == pytest.approx(T, rel=1e-10)  # mirror: negated, relabelled
    coherent = np.ones((8, 1)) @ rng.normal(size=(1, 3))
    assert sign_flip_statistic(coherent) == pytest.approx(8.0)  # every sector the same profile
    assert sign_flip_statistic(np.zeros((8, 3))) == 0.0


def test_bad_arguments_are_refused():
    particles, profile = _particles(_achiral(0))
    with pytest.raises(ValueError, match=r"n_basis=8 must be an integer in \[1, 7\]"):
        tangential_magnitude(particles, profile, R_OUT, n_sectors=8, n_basis=8)
    with pytest.raises(ValueError, match=rf"n_sectors=17 must be an integer in \[2, {EXACT_MAX_SECTORS}\]"):
        tangential_magnitude(particles, profile, R_OUT, n_sectors=17)
    with pytest.raises(ValueError, match="no packings"):
        combine_magnitudes([])
    with pytest.raises(ValueError, match="p_value"):
        combine_magnitudes([{"p_value": 0.0}])


def test_fit_reports_the_magnitude_per_sample_and_per_ensemble():
    data = [synthetic_particles(kappa=0.026, theta=s * math.pi / 6, nu=0.35, R=6 * R_OUT, r_out=R_OUT, n=2000,
                                rng=np.random.default_rng(s + 5), source=f"s{s}") for s in (1, -1)]
    doc = fit_datasets(data, bootstrap=0, null_replicates=0, refits=0, per_sample=False).to_dict()
    for sample in doc["samples"]:
        assert {"statistic", "dof", "p_value", "method"} <= set(sample["tangential_magnitude"])
        assert sample["tangential_magnitude"]["dof"] == 3 and sample["tangential_magnitude"]["significant"]
    ensemble = doc["ensemble"]["tangential_magnitude"]
    assert {"statistic", "dof", "p_value", "method"} <= set(ensemble) and ensemble["dof"] == 4
    assert ensemble["significant"] and not doc["ensemble"]["chiral"]  # coherent, of no preferred handedness
