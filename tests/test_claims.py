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


#: Container radius of the constructed rows (N = 2000).
R_OUT = 27.0


def _rows_from(scenes, *, magnitude_p=None, statistic=None):
    """Rows of a constructed sweep: ``scenes[(P, R_ratio)] = [(kappa, theta, nu, dP/P, handedness), ...]``
    (``magnitude_p``, ``statistic``: each row's ``tangential_magnitude_p`` and ``_statistic``, absent by default)."""
    rows = []
    for (p, q), runs in scenes.items():
        for seed, (kappa, theta, nu, change, hand) in enumerate(runs, start=1):
            rows.append({"status": "ok", "name": f"P{p}_R{q}_s{seed}", "pressure": p, "R_ratio": q,
                         "growth_exponent": 0.5, "seed": seed, "odd_kappa": kappa, "odd_theta": theta, "odd_nu": nu,
                         "odd_kappa_r_out2": kappa * R_OUT**2, "r_out": R_OUT,
                         "elastic_nu": nu, "pressure_change": change, "handedness": hand,
                         "tangential_amplitude": 1e-3 * hand, "area_ratio": 1.0, "model": "odd",
                         **({} if magnitude_p is None else {"tangential_magnitude_p": magnitude_p}),
                         **({} if statistic is None else {"tangential_magnitude_statistic": statistic})})
    return rows


def _uniform_rows(statistics, pressure=0.005):
    """Rows grown uniformly (the chirality rule's null): no R_ratio, growth ``uniform``, no fit."""
    return [{"status": "ok", "name": f"P{pressure}_uniform_s{s}", "pressure": pressure, "growth": "uniform",
             "growth_exponent": 0.5, "seed": s, "R_ratio": "", "tangential_magnitude_statistic": t,
             "tangential_magnitude_p": 0.03} for s, t in enumerate(statistics, start=101)]


PAPER_LIKE = {
    (2.0, 6.0): [(0.0, 0.0, -0.11, 0.01, 0), (0.0002, 0.0, -0.10, 0.0, 0), (0.0, 0.0, -0.09, -0.01, 0)],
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
                        "pressure-invariance": "reproduced", "chirality": "inconclusive"}  # no magnitude test
    # 3 packings each at the smallest p of 8 sectors (Fisher p = 2e-5): the sign-flip null alone is liberal on real
    # packings, so this decides nothing; above uniformly grown packings' statistics it reproduces
    assert _verdicts(_rows_from(PAPER_LIKE, magnitude_p=0.0078125))["chirality"] == "inconclusive"
    chiral = _rows_from(PAPER_LIKE, magnitude_p=0.0078125, statistic=7.9) + _uniform_rows([2.0, 3.1, 4.5, 2.7, 5.2])
    assert _verdicts(chiral)["chirality"] == "reproduced"
    chirality = {c.id: c for c in evaluate_claims(chiral)}["chirality"]
    assert chirality.details["calibrated"] and chirality.details["n_null"] == 5
    # the uniform rows are no part of any other claim
    assert {k: v for k, v in _verdicts(chiral).items() if k != "chirality"} == \
        {k: v for k, v in verdicts.items() if k != "chirality"}


def test_claims_on_contrary_data_are_refuted():
    contrary = {
        (2.0, 6.0): [(0.05, 0.0, 0.50, 0.2, 0), (0.06, 0.0, 0.52, 0.21, 0), (0.05, 0.0, 0.55, 0.19, 0)],
        (0.005, 6.0): [(0.10, 1.5, 0.80, 0.6, 1), (0.11, 1.5, 0.82, 0.62, -1), (0.10, 1.4, 0.81, 0.61, 1)],
        (0.005, 4.0): [(0.10, 1.5, 0.50, 0.6, 1), (0.10, 1.5, 0.51, 0.6, 1), (0.10, 1.5, 0.49, 0.6, 1)],
    }
    verdicts = _verdicts(_rows_from(contrary, magnitude_p=0.6))
    # no coherent tangential response: not shown absent by a test that does not reject
    assert verdicts.pop("chirality") == "inconclusive"
    assert set(verdicts.values()) == {"refuted"}


def test_the_pressure_claim_says_when_packings_unjammed():
    """A run whose packing lost its contacts on growth (the row's ``unjammed_after``, as sweep.csv spells it) is named
    in the pressure claim's evidence; with none, the evidence does not mention it."""
    rows = _rows_from(PAPER_LIKE)
    plain = {c.id: c for c in evaluate_claims(rows)}["pressure-invariance"]
    assert "unjammed" not in plain.evidence
    rows[3]["unjammed_after"] = "True"  # the first P = 0.005 row
    lost = {c.id: c for c in evaluate_claims(rows)}["pressure-invariance"]
    assert "1 of 6 packings unjammed on growth" in lost.evidence and "at P = 0.005" in lost.evidence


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


def _high_pressure_rows(kappa, odd_nu, elastic_nu, r_out=73.65):
    return [{"status": "ok", "name": f"P2_s{k}", "pressure": 2.0, "R_ratio": 6.0, "growth_exponent": 0.5, "seed": k,
             "odd_kappa": ka, "odd_kappa_r_out2": ka * r_out**2, "odd_nu": on, "elastic_nu": en, "model": "elastic"}
            for k, (ka, on, en) in enumerate(zip(kappa, odd_nu, elastic_nu), start=1)]


def test_elastic_claim_uses_the_elastic_models_nu():
    """Issue 30: with kappa about 0 the odd fit's nu piles at its bound 1; the claim is about the elastic model's nu
    (the old rule judged the odd nu: refuted)."""
    rows = _high_pressure_rows([0.0, 1e-5, 0.0], [0.999999999, 0.9, 0.999999999], [-0.11, -0.10, -0.09])
    claim = {c.id: c for c in evaluate_claims(rows)}["elastic-high-pressure"]
    assert claim.verdict == "reproduced", claim.evidence
    assert "elastic-model nu = -0.1" in claim.measured


def test_a_ten_grain_screening_length_is_not_no_screening():
    """Issue 30: the old margin kappa = 0 +- 0.01 (grain units) passed kappa = 0.01, a screening length of 10 grain
    units, i.e. kappa r_out^2 ~ 54 at N = 15000; no screening is kappa r_out^2 below NO_SCREENING_KAPPA_R_OUT2."""
    rows = _high_pressure_rows([0.0090, 0.0095, 0.0092], [-0.1] * 3, [-0.11, -0.10, -0.09])
    claim = {c.id: c for c in evaluate_claims(rows)}["elastic-high-pressure"]
    assert claim.verdict == "refuted" and "kappa r_out^2 = " in claim.measured
    assert claims.NO_SCREENING_KAPPA_R_OUT2 == 1.0 and "NO_SCREENING_KAPPA_R_OUT2" in claims.__doc__


def test_nu_intervals_respect_the_bound_one():
    """Issue 30: odd nu piled at the bound gave t-intervals past 1."""
    rows = _rows_from({(0.005, 6.0): [(0.026, 0.5, 0.999999999, 0.0, 1), (0.026, 0.5, 0.999999999, 0.0, 1),
                                      (0.026, 0.5, 0.6, 0.0, 1)]})
    claim = {c.id: c for c in evaluate_claims(rows)}["odd-low-pressure"]
    nu_part = claim.measured.split("; ")[-1]
    hi = float(nu_part.split("[")[1].split(",")[1].split("]")[0])
    assert nu_part.startswith("nu = ") and hi <= 1.0


def test_chirality_is_judged_by_magnitude_not_by_a_preferred_sign():
    """Issue 30: packings of both handednesses, each with a coherent response, are what spontaneous breaking predicts:
    the old rule refuted them; by magnitude, against uniformly grown packings, they reproduce the claim, whatever
    the signs."""
    scene = {(0.005, 6.0): [(0.026, 0.5, 0.35, 0.0, h) for h in (1, -1, 1, -1, 1, -1)]}
    rows = _rows_from(scene)
    for r, h in zip(rows, (1, -1, 1, -1, 1, -1)):
        r.update(tangential_amplitude=4e-3 * h, tangential_stderr=1e-3,  # |A|/s = 4 each: p = 0.005 against t(7)
                 tangential_magnitude_statistic=7.5 + 0.05 * h)
    alone = {c.id: c for c in evaluate_claims(rows)}["chirality"]
    assert alone.verdict == "inconclusive" and "combined sign-flip p" in alone.measured
    rows += _uniform_rows([2.1, 3.5, 4.4, 1.9, 3.0, 2.6])
    claim = {c.id: c for c in evaluate_claims(rows)}["chirality"]
    assert claim.verdict == "reproduced" and "grown uniformly" in claim.measured
    assert "|A|/s" in claim.evidence and "mirror symmetry forbids" in claim.evidence
    mirrored = [dict(r, tangential_amplitude=-r["tangential_amplitude"], handedness=-r["handedness"])
                if "handedness" in r else r for r in rows]  # (a mirror image leaves T unchanged)
    again = {c.id: c for c in evaluate_claims(mirrored)}["chirality"]
    assert again.verdict == claim.verdict and again.measured == claim.measured


def test_claims_by_exponent_labels_and_context():
    rows = _rows_from(PAPER_LIKE)
    rows += [dict(r, growth_exponent=0.25, name=r["name"] + "_a0.25") for r in rows]
    for r in rows:
        r.update(relaxer="newton", growth_to_overlap=8.5 if r["pressure"] == 0.005 else 0.015)
    out = claims.evaluate_claims_by_exponent(rows)
    assert list(out) == ["0.5", "0.25"]
    assert out["0.5"]["label"] == "printed PDE (a = 1/2)" and out["0.25"]["label"] == "authors' script (a = 1/4)"
    quarter = {c["id"]: c for c in out["0.25"]["claims"]}
    assert "nu_fit = (nu - 1)/2" in quarter["odd-low-pressure"]["measured"]
    assert all("Poisson" not in c["measured"] for c in out["0.25"]["claims"])
    low = quarter["odd-low-pressure"]
    assert low["relaxer"] == ["newton"] and low["linear_regime"] is False and low["growth_to_overlap"]["mean"] == 8.5
    assert quarter["elastic-high-pressure"]["linear_regime"] is True
    assert set(out["0.5"]["claims"][0]) >= {"id", "verdict", "growth_exponent", "label", "relaxer", "growth_to_overlap"}
