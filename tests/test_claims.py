"""The paper's six claims (experiments/claims/__init__.py) judged on constructed sweep rows: three-valued verdicts.

The rules themselves are tested in test_claims_rules.py.
"""

import math

from oddgrowth.experiments import claims
from oddgrowth.experiments.claims import CLAIM_IDS, evaluate_claims
from oddgrowth.experiments.claims import rules as claims_rules


def test_the_rules_are_reexported():
    for name in claims_rules.__all__:
        assert getattr(claims, name) is getattr(claims_rules, name)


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
