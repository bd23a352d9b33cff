"""Verdicts on the paper's claims from the rows of a sweep: explicit, statistical, three-valued.

Every verdict is one of ``reproduced``, ``refuted``, ``inconclusive``, decided by a rule stated here
and in the docstring of the function that applies it.  The statistics are across **independent
packings** (different placement seeds): the fit of one packing has a standard error that ignores
packing-to-packing disorder, and runs that start from one jammed packing (a curvature series with
shared packings) are not independent of each other, so they are never pooled as if they were.

**Value claims** (``judge_value``).  The measured quantity's ensemble 95 % interval is the
t-interval of the mean over the seeds, ``mean +- t_{0.975, n-1} s / sqrt(n)`` (needs ``n >= 2``).
The claim's *margin* is ``[paper - tol, paper + tol]``, ``tol`` the resolution of the claim (below).
This is an equivalence test (two one-sided tests, TOST):

* ``reproduced``: the whole interval lies inside the margin (equal within the claim's resolution);
* ``refuted``: the interval and the margin do not overlap (different by more than the resolution);
* ``inconclusive``: they overlap partly (too few or too scattered packings to decide), or ``n < 2``.

Resolutions (named constants, each with its reason): :data:`NU_TOLERANCE`,
:data:`KAPPA_TOLERANCE`, :data:`THETA_TOLERANCE`, :data:`RATIO_TOLERANCE`,
:data:`PRESSURE_TOLERANCE`.  A claim made of several values is ``refuted`` if any part is,
``reproduced`` if all parts are, else ``inconclusive`` (:func:`combine`).

``kappa`` is compared in grain units (our radii are the paper's 0.4 ... 0.7): a material parameter
does not depend on the container size, while ``kappa r_out^2`` does (N = 2000 has r_out ~ 27 against
the paper's 75).  ``theta`` enters as ``|theta|``: a mirror image of a packing flips ``theta`` and
``d_theta``, so only ``|theta|`` is a property of the material; the sign is the handedness, judged
by the chirality rule.  All values come from the fitted three-parameter model (``odd`` block), as
in the paper, which fits ``kappa, theta, nu`` simultaneously.

**Sign change** (:func:`judge_sign_change`), **chirality** (:func:`judge_chirality`) and the
**constant ratio** (:func:`judge_ratio`) have their own rules, stated there.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "CLAIM_IDS",
    "KAPPA_TOLERANCE",
    "LEVEL",
    "NU_TOLERANCE",
    "PRESSURE_TOLERANCE",
    "RATIO_TOLERANCE",
    "SIGNIFICANCE",
    "THETA_TOLERANCE",
    "Claim",
    "Interval",
    "Verdict",
    "combine",
    "ensemble_interval",
    "evaluate_claims",
    "group_intervals",
    "judge_chirality",
    "judge_ratio",
    "judge_sign_change",
    "judge_value",
    "sign_test_p",
]

#: Confidence level of every ensemble interval.
LEVEL = 0.95
#: Significance of the ensemble handedness test.
SIGNIFICANCE = 0.05
#: Resolution of a Poisson-ratio claim: the paper quotes nu = -0.1 and 0.35, one significant digit; a
#: difference below 0.1 would change none of its statements (the sign change is 0.45).
NU_TOLERANCE = 0.1
#: Resolution of a kappa claim (grain units^-2): 0.01 is ~40 % of the paper's 0.026, i.e. the screening
#: length 1/sqrt(kappa) = 6.2 known to ~20 % (5.3 ... 7.6 grain units).
KAPPA_TOLERANCE = 0.01
#: Resolution of the odd phase: the paper says theta ~ pi/6; +-pi/12 (15 degrees) is "about".
THETA_TOLERANCE = math.pi / 12
#: Resolution of theta/nu "near-constant around 1.1", read off the paper's Fig. 4(d).
RATIO_TOLERANCE = 0.3
#: Resolution of "pressure unchanged by growth": a relative change below 5 %, five times the 1 % tolerance
#: on the pressure with which the compression itself stops.
PRESSURE_TOLERANCE = 0.05

#: The claims, in the order they are reported, with the paper's statement.
CLAIM_IDS = {
    "elastic-high-pressure": "kappa = 0 and nu = -0.1 at P = 2 (R_curv/r_out = 6)",
    "odd-low-pressure": "kappa = 0.026, theta ~ pi/6, nu = 0.35 at P = 0.005 (R_curv/r_out = 6)",
    "theta-over-nu": "theta/nu ~ 1.1, near-constant over R_curv at fixed P = 0.005",
    "nu-sign-change": "nu changes sign at the onset of screening (negative at high P, positive at low P)",
    "pressure-invariance": "the choice of c keeps the pressure unchanged by growth",
    "chirality": "the tangential response has a preferred handedness (chiral symmetry broken)",
}


@dataclass(frozen=True)
class Interval:
    """Ensemble mean and its ``level`` t-interval over ``n`` independent values (``sd``: their spread)."""

    mean: float
    lo: float
    hi: float
    n: int
    sd: float
    level: float = LEVEL

    def to_dict(self) -> dict:
        return {"mean": self.mean, "lo": self.lo, "hi": self.hi, "n": self.n, "sd": self.sd, "level": self.level}

    def text(self, fmt: str = ".3g") -> str:
        if self.n < 2:
            return f"{self.mean:{fmt}} (n = {self.n}: no interval)" if self.n else "no data"
        return f"{self.mean:{fmt}} [{self.lo:{fmt}}, {self.hi:{fmt}}] (n = {self.n}, sd {self.sd:{fmt}})"


def ensemble_interval(values: Iterable, level: float = LEVEL) -> Interval:
    """The mean of the finite ``values`` and its ``level`` t-interval (infinite for fewer than 2 values).

    Examples
    --------
    >>> iv = ensemble_interval([1.0, 2.0, 3.0])
    >>> iv.mean, round(iv.lo, 4), round(iv.hi, 4)       # 2 -+ t_{0.975,2} * 1/sqrt(3)
    (2.0, -0.4841, 4.4841)
    >>> ensemble_interval([5.0]).lo
    -inf
    """
    from scipy import stats

    x = np.asarray([v for v in values if v is not None], dtype=float)
    x = x[np.isfinite(x)]
    n = int(x.size)
    if n == 0:
        return Interval(math.nan, -math.inf, math.inf, 0, math.nan, level)
    mean = float(x.mean())
    if n < 2:
        return Interval(mean, -math.inf, math.inf, 1, math.nan, level)
    sd = float(x.std(ddof=1))
    half = float(stats.t.ppf(0.5 + level / 2, n - 1)) * sd / math.sqrt(n)
    return Interval(mean, mean - half, mean + half, n, sd, level)


@dataclass(frozen=True)
class Verdict:
    """One rule's outcome: ``verdict`` and the numbers behind it, in words (``measured``, ``evidence``)."""

    verdict: str
    measured: str
    evidence: str

    def __post_init__(self):
        if self.verdict not in ("reproduced", "refuted", "inconclusive"):
            raise ValueError(f"verdict={self.verdict!r} must be reproduced, refuted or inconclusive")


def judge_value(values: Iterable, paper: float, tolerance: float, *, name: str = "value",
                level: float = LEVEL) -> Verdict:
    """Equivalence test of the ensemble of ``values`` against the paper's ``paper +- tolerance``.

    ``reproduced`` when the ``level`` interval of the mean lies inside ``[paper - tol, paper + tol]``,
    ``refuted`` when it does not overlap it, ``inconclusive`` otherwise (including fewer than 2 values).

    Examples
    --------
    >>> judge_value([0.33, 0.36, 0.35], 0.35, 0.1).verdict
    'reproduced'
    >>> judge_value([0.80, 0.82, 0.79], 0.35, 0.1).verdict
    'refuted'
    >>> judge_value([0.1, 0.5, 0.9], 0.35, 0.1).verdict
    'inconclusive'
    """
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise ValueError(f"tolerance={tolerance!r} must be finite and > 0")
    iv = ensemble_interval(values, level)
    lo, hi = paper - tolerance, paper + tolerance
    measured = f"{name} = {iv.text()}"
    if iv.n < 2:
        return Verdict("inconclusive", measured, f"{iv.n} independent value(s): an interval needs at least 2")
    pct = f"{100 * level:.0f} %"
    if lo <= iv.lo and iv.hi <= hi:
        return Verdict("reproduced", measured,
                       f"the {pct} interval [{iv.lo:.3g}, {iv.hi:.3g}] lies inside the margin "
                       f"{paper:g} +- {tolerance:.3g}")
    if iv.hi < lo or iv.lo > hi:
        return Verdict("refuted", measured,
                       f"the {pct} interval [{iv.lo:.3g}, {iv.hi:.3g}] misses the margin {paper:g} +- {tolerance:.3g}")
    return Verdict("inconclusive", measured,
                   f"the {pct} interval [{iv.lo:.3g}, {iv.hi:.3g}] overlaps the margin {paper:g} +- {tolerance:.3g} "
                   "only partly (more packings would decide)")


def combine(parts: Sequence[Verdict]) -> Verdict:
    """All parts reproduced: reproduced; any part refuted: refuted; otherwise inconclusive.

    Examples
    --------
    >>> ok, bad = Verdict("reproduced", "a", "x"), Verdict("refuted", "b", "y")
    >>> combine([ok, ok]).verdict, combine([ok, bad]).verdict, combine([]).verdict
    ('reproduced', 'refuted', 'inconclusive')
    """
    if not parts:
        return Verdict("inconclusive", "no data", "no runs for this claim")
    verdicts = [p.verdict for p in parts]
    if "refuted" in verdicts:
        verdict = "refuted"
    elif all(v == "reproduced" for v in verdicts):
        verdict = "reproduced"
    else:
        verdict = "inconclusive"
    return Verdict(verdict, "; ".join(p.measured for p in parts),
                   "; ".join(f"{p.verdict}: {p.evidence}" for p in parts))


def judge_sign_change(nu_high: Iterable, nu_low: Iterable, *, level: float = LEVEL) -> Verdict:
    """Does ``nu`` change sign between the highest and the lowest pressure?

    ``reproduced`` when both ensemble intervals exclude 0 with opposite signs; ``refuted`` when both
    exclude 0 with the same sign (no sign change over the measured range); ``inconclusive`` when an
    interval contains 0 (or has fewer than 2 values).

    Examples
    --------
    >>> judge_sign_change([-0.12, -0.1, -0.09], [0.3, 0.35, 0.4]).verdict
    'reproduced'
    >>> judge_sign_change([0.5, 0.52, 0.55], [0.3, 0.35, 0.4]).verdict
    'refuted'
    >>> judge_sign_change([-0.3, 0.2, 0.05], [0.3, 0.35, 0.4]).verdict
    'inconclusive'
    """
    hi, lo = ensemble_interval(nu_high, level), ensemble_interval(nu_low, level)

    def side(iv: Interval) -> int:
        return 1 if iv.lo > 0 else (-1 if iv.hi < 0 else 0)

    measured = f"nu(high P) = {hi.text()}; nu(low P) = {lo.text()}"
    s_hi, s_lo = side(hi), side(lo)
    if hi.n < 2 or lo.n < 2 or 0 in (s_hi, s_lo):
        return Verdict("inconclusive", measured, "an interval contains 0 (or has fewer than 2 packings): "
                                                 "the sign is not determined at one end")
    if s_hi != s_lo:
        return Verdict("reproduced", measured, f"nu is {'negative' if s_hi < 0 else 'positive'} at high P and "
                                               f"{'negative' if s_lo < 0 else 'positive'} at low P, both intervals "
                                               "excluding 0")
    return Verdict("refuted", measured, f"nu is {'positive' if s_hi > 0 else 'negative'} at both ends, both "
                                        "intervals excluding 0: no sign change in the measured range")


def sign_test_p(n_plus: int, n_minus: int) -> float:
    """Two-sided exact binomial sign test of ``n_plus`` against ``n_minus`` (p = 1 with no signs).

    Examples
    --------
    >>> sign_test_p(3, 0), sign_test_p(6, 0) < 0.05, sign_test_p(1, 1)
    (0.25, True, 1.0)
    """
    n = n_plus + n_minus
    if n == 0:
        return 1.0
    k = min(n_plus, n_minus)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0**n
    return min(1.0, 2.0 * tail)


def judge_chirality(handedness: Sequence[int], *, amplitudes: Sequence[float | None] | None = None,
                    ensemble: dict | None = None, alpha: float = SIGNIFICANCE) -> Verdict:
    """Preferred handedness across independent packings, from each packing's model-free handedness.

    ``handedness[i]`` is +1/-1 where packing ``i``'s tangential amplitude is significant (> 2 standard
    errors), else 0.  The test is the fitter's ensemble test when ``ensemble`` (``p_value``,
    ``n_plus``, ``n_minus``, ``n_zero``, ``test``, from a model-free basis) is given, else the exact
    two-sided sign test of the significant signs (:func:`sign_test_p`).  Never one packing's fitted sign.

    ``reproduced`` when the test rejects "no preferred handedness" at ``alpha``; ``refuted`` when
    independent packings are significantly of *both* handednesses (then the sense of rotation is not
    a property of the material but of each packing's disorder: mirror symmetry, broken spontaneously
    at most); ``inconclusive`` otherwise (e.g. 3 packings turning the same way give p = 0.25).

    Examples
    --------
    >>> judge_chirality([1, 1, 1, 1, 1, 1]).verdict
    'reproduced'
    >>> judge_chirality([1, -1, 1]).verdict
    'refuted'
    >>> judge_chirality([1, 1, 0]).verdict
    'inconclusive'
    """
    h = [int(x) for x in handedness]
    if any(x not in (-1, 0, 1) for x in h):
        raise ValueError(f"handedness={h!r}: each must be -1, 0 or +1")
    n_plus, n_minus, n_zero = h.count(1), h.count(-1), h.count(0)
    if ensemble and ensemble.get("p_value") is not None and ensemble.get("basis") == "model-free":
        p = float(ensemble["p_value"])
        test = ensemble.get("test") or "fitter's ensemble test"
        n_plus = int(ensemble.get("n_plus", n_plus))
        n_minus = int(ensemble.get("n_minus", n_minus))
        n_zero = int(ensemble.get("n_zero", n_zero))
    else:
        p = sign_test_p(n_plus, n_minus)
        test = "exact two-sided sign test of the significant model-free handedness"
    mean = ""
    if amplitudes:
        iv = ensemble_interval(amplitudes)
        mean = f"; mean tangential amplitude {iv.text('.2e')}"
    total = n_plus + n_minus + n_zero
    measured = f"handedness +1: {n_plus}, -1: {n_minus}, 0: {n_zero} of {total} packings; p = {p:.3g}"
    if p < alpha:
        return Verdict("reproduced", measured, f"{test}: p = {p:.3g} < {alpha}{mean}")
    if n_plus >= 1 and n_minus >= 1:
        return Verdict("refuted", measured, f"independent packings turn both ways, each significantly (> 2 s.e.); "
                                            f"{test}: p = {p:.3g}{mean}")
    return Verdict("inconclusive", measured, f"{test}: p = {p:.3g} >= {alpha} and no significant packing of the "
                                             f"opposite handedness{mean}")


def judge_ratio(series: Mapping[float, Sequence[float | None]], paper: float, tolerance: float) -> Verdict:
    """A ratio "near-constant around ``paper``" over a series (key: e.g. R/r_out; values: one per seed).

    Each point of the series is judged by :func:`judge_value` and the parts are combined
    (:func:`combine`); a constant needs at least 2 points of the series, else ``inconclusive``.

    Examples
    --------
    >>> judge_ratio({4: [1.0, 1.1, 1.2], 6: [1.05, 1.1, 1.15]}, 1.1, 0.3).verdict
    'reproduced'
    >>> judge_ratio({4: [3.0, 3.1, 3.2], 6: [1.05, 1.1, 1.15]}, 1.1, 0.3).verdict
    'refuted'
    """
    parts = []
    for key in sorted(series):
        v = judge_value(series[key], paper, tolerance, name=f"ratio at {key:g}")
        parts.append(v)
    verdict = combine(parts)
    if len(series) < 2 and verdict.verdict == "reproduced":
        return Verdict("inconclusive", verdict.measured, "a constant over a series needs at least 2 points")
    return verdict


# ---------------------------------------------------------------------------------------------
# From sweep rows to the six claims


def _value(row: dict, key: str):
    v = row.get(key)
    if v is None or v == "":
        return None
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def _abs_theta(row):
    t = _value(row, "odd_theta")
    return None if t is None else abs(t)


def _theta_over_nu(row):
    t, nu = _abs_theta(row), _value(row, "odd_nu")
    if t is None or nu is None or nu == 0:
        return None
    return t / nu


def _close(a, b) -> bool:
    return a is not None and b is not None and math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=0.0)


def select(rows: Iterable[dict], **where) -> list[dict]:
    """Rows with ``status == "ok"`` whose fields equal (floats: within 1e-9) the given values."""
    out = []
    for row in rows:
        if row.get("status") != "ok":
            continue
        if all(_close(row.get(k), v) if isinstance(v, float) else row.get(k) == v for k, v in where.items()):
            out.append(row)
    return out


def group_intervals(rows: Iterable[dict], by: str, quantities: dict[str, Callable[[dict], float | None]],
                    **where) -> list[dict]:
    """For each value of ``by`` among the selected rows: ``{by: value, name: Interval.to_dict(), ...}``.

    The ensemble error bars of the figures.  ``quantities`` maps a name to a function of a row.

    Examples
    --------
    >>> rows = [{"status": "ok", "pressure": p, "odd_nu": nu} for p, nu in ((2.0, -0.1), (2.0, -0.2), (0.005, 0.3))]
    >>> out = group_intervals(rows, "pressure", {"nu": lambda r: r["odd_nu"]})
    >>> [(g["pressure"], round(g["nu"]["mean"], 3), g["nu"]["n"]) for g in out]
    [(0.005, 0.3, 1), (2.0, -0.15, 2)]
    """
    chosen = select(rows, **where)
    keys = sorted({float(r[by]) for r in chosen if r.get(by) is not None})
    out = []
    for key in keys:
        members = [r for r in chosen if _close(r.get(by), key)]
        entry: dict = {by: key, "runs": [r.get("name") for r in members]}
        for name, fn in quantities.items():
            entry[name] = ensemble_interval([fn(r) for r in members]).to_dict()
        out.append(entry)
    return out


#: Quantities of a row, as the claims and figures use them.
QUANTITIES: dict[str, Callable[[dict], float | None]] = {
    "kappa": lambda r: _value(r, "odd_kappa"),
    "abs_theta": _abs_theta,
    "nu": lambda r: _value(r, "odd_nu"),
    "theta_over_nu": _theta_over_nu,
    "elastic_nu": lambda r: _value(r, "elastic_nu"),
    "kappa_r_out2": lambda r: _value(r, "odd_kappa_r_out2"),
    "pressure_change": lambda r: _value(r, "pressure_change"),
    "tangential_amplitude": lambda r: _value(r, "tangential_amplitude"),
    "area_ratio_minus_1": lambda r: None if _value(r, "area_ratio") is None else _value(r, "area_ratio") - 1.0,
}


@dataclass(frozen=True)
class Claim:
    """A claim of the paper with the verdict of our runs."""

    id: str
    paper: str
    measured: str
    verdict: str
    evidence: str
    details: dict = field(default_factory=dict, compare=False)

    def to_dict(self) -> dict:
        return {"id": self.id, "paper": self.paper, "measured": self.measured, "verdict": self.verdict,
                "evidence": self.evidence}


def _claim(cid: str, v: Verdict, note: str = "") -> Claim:
    evidence = v.evidence + (f" ({note})" if note else "")
    return Claim(cid, CLAIM_IDS[cid], v.measured, v.verdict, evidence)


def _models(rows) -> str:
    models = [r.get("model") for r in rows]
    counts = {m: models.count(m) for m in sorted({m for m in models if m})}
    return "preferred models: " + ", ".join(f"{m} {c}" for m, c in counts.items()) if counts else "no fits"


def evaluate_claims(rows: Sequence[dict], groups: Sequence[dict] = (), *, high_pressure: float = 2.0,
                    low_pressure: float = 0.005, R_ratio: float = 6.0, growth_exponent: float = 0.5) -> list[Claim]:
    """The six claims of :data:`CLAIM_IDS`, judged on a sweep's ``rows`` (and ``groups``, for the ensemble test).

    The representative runs are those at ``R_ratio`` (the paper's R_curv/r_out = 450/75) and
    ``growth_exponent``; the pressure series is every pressure at ``R_ratio``; the curvature series
    is every R/r_out at ``low_pressure``.  A claim whose runs are missing is ``inconclusive``.

    Examples
    --------
    >>> rows = [{"status": "ok", "pressure": 2.0, "R_ratio": 6.0, "growth_exponent": 0.5, "odd_kappa": 0.0,
    ...          "odd_nu": -0.1 + 0.01 * s, "handedness": 0} for s in (-1, 0, 1)]
    >>> [c.verdict for c in evaluate_claims(rows)][:2]
    ['reproduced', 'inconclusive']
    """
    base = {"R_ratio": float(R_ratio), "growth_exponent": float(growth_exponent)}
    high = select(rows, pressure=float(high_pressure), **base)
    low = select(rows, pressure=float(low_pressure), **base)
    q = QUANTITIES
    claims = []

    parts = [judge_value([q["kappa"](r) for r in high], 0.0, KAPPA_TOLERANCE, name="kappa"),
             judge_value([q["nu"](r) for r in high], -0.1, NU_TOLERANCE, name="nu")] if high else []
    claims.append(_claim("elastic-high-pressure", combine(parts),
                         f"P = {high_pressure:g}, {len(high)} packings; {_models(high)}; elastic-model nu = "
                         f"{ensemble_interval([q['elastic_nu'](r) for r in high]).text()}" if high else "no runs"))

    parts = [judge_value([q["kappa"](r) for r in low], 0.026, KAPPA_TOLERANCE, name="kappa"),
             judge_value([q["abs_theta"](r) for r in low], math.pi / 6, THETA_TOLERANCE, name="|theta|"),
             judge_value([q["nu"](r) for r in low], 0.35, NU_TOLERANCE, name="nu")] if low else []
    claims.append(_claim("odd-low-pressure", combine(parts),
                         f"P = {low_pressure:g}, {len(low)} packings; {_models(low)}; kappa r_out^2 = "
                         f"{ensemble_interval([q['kappa_r_out2'](r) for r in low]).text()}" if low else "no runs"))

    curvature = select(rows, pressure=float(low_pressure), growth_exponent=float(growth_exponent))
    series: dict[float, list[float | None]] = {}
    for r in curvature:
        series.setdefault(float(r["R_ratio"]), []).append(q["theta_over_nu"](r))
    claims.append(_claim("theta-over-nu", judge_ratio(series, 1.1, RATIO_TOLERANCE) if series else combine([]),
                         f"|theta|/nu per packing at P = {low_pressure:g}, R/r_out in "
                         f"{sorted(series)}; packings of one seed share their jammed state across R/r_out"))

    pressure_series = select(rows, **base)
    pressures = sorted({float(r["pressure"]) for r in pressure_series})
    if len(pressures) >= 2:
        top = [q["nu"](r) for r in pressure_series if _close(r["pressure"], pressures[-1])]
        bottom = [q["nu"](r) for r in pressure_series if _close(r["pressure"], pressures[0])]
        kappas = [ensemble_interval([q["kappa"](r) for r in pressure_series if _close(r["pressure"], p)]).text()
                  for p in (pressures[-1], pressures[0])]
        v = judge_sign_change(top, bottom)
        note = f"P = {pressures[-1]:g} vs {pressures[0]:g}; kappa there = {kappas[0]} vs {kappas[1]}"
    else:
        v, note = Verdict("inconclusive", "fewer than 2 pressures", "a sign change needs 2 pressures"), ""
    claims.append(_claim("nu-sign-change", v, note))

    parts = []
    for p in pressures:
        members = [r for r in pressure_series if _close(r["pressure"], p)]
        parts.append(judge_value([q["pressure_change"](r) for r in members], 0.0, PRESSURE_TOLERANCE,
                                 name=f"(P_after - P_before)/P_before at P = {p:g}"))
    area = ensemble_interval([q["area_ratio_minus_1"](r) for r in pressure_series])
    claims.append(_claim("pressure-invariance", combine(parts),
                         f"discrete area ratio - 1 = {area.text()}" if pressure_series else ""))

    hands = [r.get("handedness") for r in low if r.get("handedness") not in (None, "")]
    group = next((g for g in groups if _close(g.get("pressure"), low_pressure) and _close(g.get("R_ratio"), R_ratio)
                  and _close(g.get("growth_exponent"), growth_exponent) and g.get("ok")), None)
    ensemble = group.get("ensemble") if group else None
    if hands:
        v = judge_chirality([int(float(h)) for h in hands if h is not None],
                            amplitudes=[q["tangential_amplitude"](r) for r in low],
                            ensemble=ensemble)
        sources = sorted({str(r.get("tangential_source")) for r in low})
        note = f"P = {low_pressure:g}, independent seeds only; amplitude from {', '.join(sources)}"
    else:
        v, note = Verdict("inconclusive", "no packings", "no runs at the low pressure"), ""
    claims.append(_claim("chirality", v, note))
    return claims
