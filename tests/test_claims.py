"""Verdict rules of analysis/claims.py on constructed inputs: each rule reproduces, refutes and stays inconclusive."""

import math

import pytest
from scipy import stats

from oddgrowth.analysis import claims
from oddgrowth.analysis.claims import (
    CLAIM_IDS,
    Verdict,
    combine,
    ensemble_interval,
    evaluate_claims,
    judge_chirality,
    judge_ratio,
    judge_sign_change,
    judge_value,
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


def _rows_from(scenes):
    """Rows of a constructed sweep: ``scenes[(P, R_ratio)] = [(kappa, theta, nu, dP/P, handedness), ...]``."""
    rows = []
    for (p, q), runs in scenes.items():
        for seed, (kappa, theta, nu, change, hand) in enumerate(runs, start=1):
            rows.append({"status": "ok", "name": f"P{p}_R{q}_s{seed}", "pressure": p, "R_ratio": q,
                         "growth_exponent": 0.5, "seed": seed, "odd_kappa": kappa, "odd_theta": theta, "odd_nu": nu,
                         "elastic_nu": nu, "pressure_change": change, "handedness": hand,
                         "tangential_amplitude": 1e-3 * hand, "area_ratio": 1.0, "model": "odd"})
    return rows


PAPER_LIKE = {
    (2.0, 6.0): [(0.0, 0.0, -0.11, 0.01, 0), (0.001, 0.0, -0.10, 0.0, 0), (0.0, 0.0, -0.09, -0.01, 0)],
    # theta/nu = 1.1 (the paper's theta ~ pi/6 and nu = 0.35 would give 1.5: its Fig. 4 value is 1.1)
    (0.005, 6.0): [(0.026, 0.385, 0.35, 0.01, 1), (0.025, -0.374, 0.34, 0.0, 1), (0.027, 0.396, 0.36, 0.005, 1)],
    (0.005, 4.0): [(0.03, 0.45, 0.40, 0.0, 1), (0.03, 0.44, 0.40, 0.0, 1), (0.03, 0.46, 0.41, 0.0, 1)],
}


def _verdicts(rows):
    result = {c.id: c for c in evaluate_claims(rows)}
    assert list(result) == list(CLAIM_IDS)
    return {k: c.verdict for k, c in result.items()}


def test_claims_on_paper_like_data_are_reproduced():
    verdicts = _verdicts(_rows_from(PAPER_LIKE))
    assert verdicts == {"elastic-high-pressure": "reproduced", "odd-low-pressure": "reproduced",
                        "theta-over-nu": "reproduced", "nu-sign-change": "reproduced",
                        "pressure-invariance": "reproduced", "chirality": "inconclusive"}  # 3 packings: p = 0.25


def test_claims_on_contrary_data_are_refuted():
    contrary = {
        (2.0, 6.0): [(0.05, 0.0, 0.50, 0.2, 0), (0.06, 0.0, 0.52, 0.21, 0), (0.05, 0.0, 0.55, 0.19, 0)],
        (0.005, 6.0): [(0.10, 1.5, 0.80, 0.6, 1), (0.11, 1.5, 0.82, 0.62, -1), (0.10, 1.4, 0.81, 0.61, 1)],
        (0.005, 4.0): [(0.10, 1.5, 0.50, 0.6, 1), (0.10, 1.5, 0.51, 0.6, 1), (0.10, 1.5, 0.49, 0.6, 1)],
    }
    assert set(_verdicts(_rows_from(contrary)).values()) == {"refuted"}


def test_claims_without_runs_or_with_one_seed_are_inconclusive():
    assert set(_verdicts([]).values()) == {"inconclusive"}
    one_seed = {k: v[:1] for k, v in PAPER_LIKE.items()}
    assert set(_verdicts(_rows_from(one_seed)).values()) == {"inconclusive"}
    failed = [dict(r, status="failed") for r in _rows_from(PAPER_LIKE)]
    assert set(_verdicts(failed).values()) == {"inconclusive"}


def test_theta_enters_as_its_magnitude_mirror_images_agree():
    rows = _rows_from(PAPER_LIKE)
    mirrored = [dict(r, odd_theta=-r["odd_theta"], handedness=-r["handedness"]) for r in rows]
    a = {c.id: (c.verdict, c.measured) for c in evaluate_claims(rows)}
    b = {c.id: (c.verdict, c.measured) for c in evaluate_claims(mirrored)}
    for cid in ("odd-low-pressure", "theta-over-nu", "elastic-high-pressure"):
        assert a[cid] == b[cid]


def test_tolerances_are_the_documented_constants():
    assert claims.NU_TOLERANCE == 0.1 and math.isclose(claims.THETA_TOLERANCE, math.pi / 12)
    for name in ("NU_TOLERANCE", "KAPPA_TOLERANCE", "THETA_TOLERANCE", "RATIO_TOLERANCE", "PRESSURE_TOLERANCE"):
        assert name in claims.__doc__
