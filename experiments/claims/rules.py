"""Three-valued verdict rules on an ensemble of independent packings: explicit, statistical, stated here.

Every verdict (:class:`Verdict`) is one of ``reproduced``, ``refuted``, ``inconclusive``, decided by a
rule stated here and in the docstring of the function that applies it.  The statistics are across
**independent packings** (different placement seeds): the fit of one packing has a standard error
that ignores packing-to-packing disorder, and runs that start from one jammed packing are not
independent of each other, so the caller never pools them as if they were.

**Value** (:func:`judge_value`).  The measured quantity's ensemble 95 % interval is the t-interval of
the mean over the seeds, ``mean +- t_{0.975, n-1} s / sqrt(n)`` (:func:`ensemble_interval`; needs
``n >= 2``).  The claim's *margin* is ``[paper - tol, paper + tol]``, ``tol`` the resolution of the
claim.  This is an equivalence test (two one-sided tests, TOST):

* ``reproduced``: the whole interval lies inside the margin (equal within the claim's resolution);
* ``refuted``: the interval and the margin do not overlap (different by more than the resolution);
* ``inconclusive``: they overlap partly (too few or too scattered packings to decide), or ``n < 2``.

A claim made of several values is ``refuted`` if any part is, ``reproduced`` if all parts are, else
``inconclusive`` (:func:`combine`).  **Sign change** (:func:`judge_sign_change`), **chirality**
(:func:`judge_chirality`, :func:`sign_test_p`) and a **constant ratio** (:func:`judge_ratio`) have
their own rules, stated there.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "LEVEL",
    "SIGNIFICANCE",
    "Interval",
    "Verdict",
    "combine",
    "ensemble_interval",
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
