"""Verdict rules of experiments/claims/rules.py on constructed inputs: each reproduces, refutes, stays inconclusive."""

import math

import numpy as np
import pytest
from scipy import stats

from oddgrowth.experiments.claims.rules import (
    NU_BOUNDS,
    Verdict,
    combine,
    ensemble_interval,
    judge_chirality,
    judge_chirality_magnitude,
    judge_no_screening,
    judge_ratio,
    judge_sign_change,
    judge_value,
    magnitude_p_from_amplitude,
    sign_test_p,
)


def test_interval_is_the_student_t_interval():
    values = [0.31, 0.36, 0.40, 0.33]
    iv = ensemble_interval(values)
    lo, hi = stats.t.interval(0.95, len(values) - 1, loc=sum(values) / 4, scale=stats.sem(values))
    assert iv.n == 4 and math.isclose(iv.lo, lo, rel_tol=1e-12) and math.isclose(iv.hi, hi, rel_tol=1e-12)
    assert ensemble_interval([None, float("nan"), 1.0, 2.0]).n == 2  # missing and non-finite values are dropped


@pytest.mark.parametrize("values, verdict", [
    ([0.34, 0.35, 0.36], "reproduced"),   # interval inside 0.35 +- 0.1
    ([0.70, 0.72, 0.71], "refuted"),      # interval entirely outside the margin
    ([-0.2, 0.4, 1.0], "inconclusive"),   # wide: overlaps the margin partly
    ([0.44, 0.47, 0.50], "inconclusive"), # paper value outside the interval, but within the resolution
    ([0.35], "inconclusive"),             # one packing: no interval
])
def test_value_rule(values, verdict):
    assert judge_value(values, 0.35, 0.1, name="nu").verdict == verdict


def test_value_rule_edges_follow_the_interval_exactly():
    values = [0.30, 0.35, 0.40]
    iv = ensemble_interval(values)
    just_inside = max(0.35 - iv.lo, iv.hi - 0.35) * (1 + 1e-9)
    assert judge_value(values, 0.35, just_inside).verdict == "reproduced"
    assert judge_value(values, 0.35, just_inside * 0.99).verdict == "inconclusive"
    miss = iv.hi + 0.01  # margin [miss - tol, miss + tol] starts just above the interval
    assert judge_value(values, miss + 0.05, 0.049).verdict == "refuted"
    with pytest.raises(ValueError, match="tolerance"):
        judge_value(values, 0.35, 0.0)


def test_combine():
    ok, bad, unsure = (Verdict(v, v, v) for v in ("reproduced", "refuted", "inconclusive"))
    assert combine([ok, ok]).verdict == "reproduced"
    assert combine([ok, unsure]).verdict == "inconclusive"
    assert combine([unsure, bad, ok]).verdict == "refuted"
    assert combine([]).verdict == "inconclusive"
    with pytest.raises(ValueError, match="verdict"):
        Verdict("maybe", "", "")


@pytest.mark.parametrize("high, low, verdict", [
    ([-0.12, -0.10, -0.09], [0.30, 0.35, 0.40], "reproduced"),
    ([0.30, 0.35, 0.40], [-0.12, -0.10, -0.09], "reproduced"),  # a sign change either way
    ([0.50, 0.52, 0.55], [0.30, 0.35, 0.40], "refuted"),
    ([-0.5, -0.52, -0.55], [-0.3, -0.35, -0.4], "refuted"),
    ([-0.3, 0.2, 0.05], [0.30, 0.35, 0.40], "inconclusive"),
    ([-0.1], [0.35], "inconclusive"),
])
def test_sign_change_rule(high, low, verdict):
    assert judge_sign_change(high, low).verdict == verdict


def test_sign_test_against_scipy():
    for n_plus, n_minus in ((3, 0), (5, 1), (6, 0), (4, 4), (10, 2)):
        expected = stats.binomtest(n_plus, n_plus + n_minus, 0.5).pvalue
        assert math.isclose(sign_test_p(n_plus, n_minus), expected, rel_tol=1e-12)
    assert sign_test_p(0, 0) == 1.0


@pytest.mark.parametrize("hands, verdict", [
    ([1] * 6, "reproduced"),          # p = 0.031
    ([-1] * 7 + [0], "reproduced"),
    ([1, -1, 1], "refuted"),          # both handednesses, each significant
    ([1, 1, 1], "inconclusive"),      # p = 0.25 with three packings
    ([0, 0, 0], "inconclusive"),
    ([1] * 5 + [0] * 3, "inconclusive"),  # p = 0.0625
])
def test_chirality_rule(hands, verdict):
    assert judge_chirality(hands).verdict == verdict


def test_chirality_uses_the_fitters_model_free_test_not_a_model_sign():
    model_free = {"p_value": 0.01, "n_plus": 3, "n_minus": 0, "n_zero": 0, "test": "t", "basis": "model-free"}
    assert judge_chirality([1, 1, 1], ensemble=model_free).verdict == "reproduced"
    model_based = {**model_free, "basis": "model-based"}  # sign(kappa_o): ignored, own sign test used
    assert judge_chirality([1, 1, 1], ensemble=model_based).verdict == "inconclusive"
    with pytest.raises(ValueError, match="handedness"):
        judge_chirality([2])


def test_ratio_rule():
    assert judge_ratio({4.0: [1.0, 1.1, 1.2], 6.0: [1.05, 1.1, 1.15]}, 1.1, 0.3).verdict == "reproduced"
    assert judge_ratio({4.0: [3.0, 3.1, 3.2], 6.0: [1.05, 1.1, 1.15]}, 1.1, 0.3).verdict == "refuted"
    assert judge_ratio({6.0: [1.05, 1.1, 1.15]}, 1.1, 0.3).verdict == "inconclusive"  # one point is no constant
    assert judge_ratio({4.0: [0.0, 1.1, 5.0], 6.0: [1.05, 1.1, 1.15]}, 1.1, 0.3).verdict == "inconclusive"


def test_interval_respects_its_bounds_and_keeps_its_centre():
    piled = [0.999999999, 0.999999999, 0.6]
    free, bounded = ensemble_interval(piled), ensemble_interval(piled, bounds=NU_BOUNDS)
    assert free.hi > 1.0 and bounded.hi == 1.0 and bounded.lo == free.lo and bounded.mean == free.mean


@pytest.mark.parametrize("values, verdict", [
    ([0.1, 0.2, 0.15], "reproduced"),
    ([40.0, 55.0, 50.0], "refuted"),
    ([0.2, 3.0, 0.5], "inconclusive"),  # the interval contains the bound
    ([0.1], "inconclusive"),
])
def test_no_screening_rule(values, verdict):
    assert judge_no_screening(values).verdict == verdict
    with pytest.raises(ValueError, match="bound"):
        judge_no_screening(values, bound=-1.0)


def test_magnitude_p_is_the_jackknife_t_and_the_old_cut_is_8_6_percent():
    assert magnitude_p_from_amplitude(-2.0, 1.0) == pytest.approx(2 * stats.t.sf(2.0, 7))
    assert magnitude_p_from_amplitude(2.0, 1.0) == pytest.approx(0.0856, abs=5e-5)
    with pytest.raises(ValueError, match="stderr"):
        magnitude_p_from_amplitude(1.0, 0.0)


def test_chirality_magnitude_rule_ignores_signs_and_prefers_the_fitters_combination():
    """The sign-flip combination alone decides nothing (it is liberal on real packings): a small one is inconclusive
    and says why; against uniformly grown packings of the scene the rule can reproduce."""
    alone = judge_chirality_magnitude([0.0078125] * 3)
    assert alone.verdict == "inconclusive" and "liberal on real packings" in alone.evidence
    assert alone.details["calibrated"] is False and alone.details["p_value"] == alone.details["sign_flip_p"] < 0.05
    assert judge_chirality_magnitude([0.5, 0.9, 0.3]).verdict == "inconclusive"
    assert judge_chirality_magnitude([]).verdict == "inconclusive"
    fitter = {"p_value": 0.2, "method": "Fisher (fitter)", "n_samples": 3, "n_significant": 0}
    v = judge_chirality_magnitude([0.0078125] * 3, combined=fitter)
    assert v.verdict == "inconclusive" and "Fisher (fitter)" in v.evidence


def test_chirality_against_the_uniform_null_decides_by_the_packings_own_statistics():
    """Mann-Whitney of the packings' T against uniformly grown packings' T: above them -> reproduced; drawn from the
    same distribution -> inconclusive at about the test's level (here the same values: p = 0.5 or more)."""
    from scipy import stats

    rng = np.random.default_rng(7)
    null = list(rng.chisquare(3, size=20))
    above = judge_chirality_magnitude([0.5] * 6, statistics=[x + 6.0 for x in null[:6]], null_statistics=null)
    assert above.verdict == "reproduced" and above.details["calibrated"] and above.details["n_null"] == 20
    assert above.details["p_value"] == pytest.approx(
        stats.mannwhitneyu([x + 6.0 for x in null[:6]], null, alternative="greater").pvalue)
    same = judge_chirality_magnitude([0.001] * 6, statistics=null[:6], null_statistics=null)
    assert same.verdict == "inconclusive" and same.details["p_value"] > 0.05 and same.details["sign_flip_p"] < 0.05
    rejections = sum(judge_chirality_magnitude([], statistics=list(rng.chisquare(3, size=6)),
                                               null_statistics=list(rng.chisquare(3, size=20))).verdict == "reproduced"
                     for _ in range(400))
    assert rejections / 400 <= 0.05 + 3 * math.sqrt(0.05 * 0.95 / 400)  # the calibrated test keeps its level
