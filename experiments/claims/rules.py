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
``inconclusive`` (:func:`combine`).  **Sign change** (:func:`judge_sign_change`), **chirality** by magnitude
(:func:`judge_chirality_magnitude`; the preferred-handedness test :func:`judge_chirality`, :func:`sign_test_p`,
answers what mirror symmetry forbids), **no screening** (:func:`judge_no_screening`: ``kappa r_out^2`` below
:data:`NO_SCREENING_KAPPA_R_OUT2`) and a **constant ratio** (:func:`judge_ratio`) have their own rules, stated
there.  Intervals respect the quantity's range (``bounds``: :data:`NU_BOUNDS`, :data:`KAPPA_R_OUT2_BOUNDS`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ...analysis.fit.tangential import combine_magnitudes

__all__ = [
    "KAPPA_R_OUT2_BOUNDS",
    "LEVEL",
    "NO_SCREENING_KAPPA_R_OUT2",
    "NU_BOUNDS",
    "SIGNIFICANCE",
    "Interval",
    "Verdict",
    "combine",
    "ensemble_interval",
    "judge_chirality",
    "judge_chirality_magnitude",
    "judge_no_screening",
    "judge_ratio",
    "judge_sign_change",
    "judge_value",
    "magnitude_p_from_amplitude",
    "sign_test_p",
]

#: Confidence level of every ensemble interval.
LEVEL = 0.95
#: Significance of the ensemble handedness test and of the magnitude test.
SIGNIFICANCE = 0.05
#: The range of a fitted nu (the fitter's bounds; a 2D Poisson ratio lies in [-1, 1]): its intervals stay inside.
NU_BOUNDS = (-1.0, 1.0)
#: ``kappa r_out^2 >= 0`` (``kappa = hypot(kappa_e, kappa_o)``).
KAPPA_R_OUT2_BOUNDS = (0.0, math.inf)
#: "No screening": ``kappa r_out^2`` below this, i.e. a screening length ``1/sqrt(kappa)`` longer than the container
#: radius.  Then the displacement differs from the elastic one by at most 4 % rms (``numerics.bessel_solution``,
#: R/r_out = 6: 4.0 % at nu = -0.1, 2.3 % at nu = 0.35; 8 % / 5 % at 2, 24 % / 13 % at 5); the paper's screened
#: scene has 0.026 x 75^2 = 146.  (The old margin, kappa within +-0.01 grain units^-2, allowed kappa r_out^2 ~ 55:
#: a screening length of r_out/7, a response 2-6 times the elastic one, passed as "no screening".)
NO_SCREENING_KAPPA_R_OUT2 = 1.0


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


def ensemble_interval(values: Iterable, level: float = LEVEL, *, bounds: tuple[float, float] | None = None) -> Interval:
    """The mean of the finite ``values`` and its ``level`` t-interval (infinite for fewer than 2 values).

    ``bounds``: the quantity's allowed range ``(lo, hi)`` (e.g. :data:`NU_BOUNDS` for a Poisson ratio): the interval
    is intersected with it.  The intersection covers the true value exactly as often as the t-interval does (the true
    value lies in the range), and no end runs past a bound (nu piled at its bound 1 gave t-intervals up to 1.2).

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
    lo, hi = mean - half, mean + half
    if bounds is not None:
        lo, hi = max(lo, bounds[0]), min(hi, bounds[1])
    return Interval(mean, lo, hi, n, sd, level)


@dataclass(frozen=True)
class Verdict:
    """One rule's outcome: ``verdict`` and the numbers behind it, in words (``measured``, ``evidence``), and, for a
    rule that has them, as numbers (``details``: e.g. the chirality's combined magnitude p-value)."""

    verdict: str
    measured: str
    evidence: str
    details: dict = field(default_factory=dict, compare=False)

    def __post_init__(self):
        if self.verdict not in ("reproduced", "refuted", "inconclusive"):
            raise ValueError(f"verdict={self.verdict!r} must be reproduced, refuted or inconclusive")


def judge_value(values: Iterable, paper: float, tolerance: float, *, name: str = "value",
                level: float = LEVEL, bounds: tuple[float, float] | None = None) -> Verdict:
    """Equivalence test of the ensemble of ``values`` against the paper's ``paper +- tolerance``.

    ``reproduced`` when the ``level`` interval of the mean lies inside ``[paper - tol, paper + tol]``,
    ``refuted`` when it does not overlap it, ``inconclusive`` otherwise (including fewer than 2 values).
    ``bounds``: the quantity's range, which the interval respects (:func:`ensemble_interval`).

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
    iv = ensemble_interval(values, level, bounds=bounds)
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
    hi, lo = ensemble_interval(nu_high, level, bounds=NU_BOUNDS), ensemble_interval(nu_low, level, bounds=NU_BOUNDS)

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

    ``handedness[i]`` is +1/-1 where packing ``i``'s tangential amplitude is significant (beyond the cut of
    :func:`oddgrowth.analysis.fit.handedness.handedness_cut`: 5 % false positives), else 0.  Mirror symmetry makes
    "no preferred handedness" true for any material, so this is not the chirality claim's rule
    (:func:`judge_chirality_magnitude` is); it stays as the answer to "is there a preferred handedness".  The
    test is the fitter's ensemble test when ``ensemble`` (``p_value``, ``n_plus``, ``n_minus``, ``n_zero``,
    ``test``, from a model-free basis) is given, else the exact two-sided sign test of the significant signs
    (:func:`sign_test_p`).  Never one packing's fitted sign.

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
        return Verdict("refuted", measured, f"independent packings turn both ways, each significantly; "
                                            f"{test}: p = {p:.3g}{mean}")
    return Verdict("inconclusive", measured, f"{test}: p = {p:.3g} >= {alpha} and no significant packing of the "
                                             f"opposite handedness{mean}")


def judge_no_screening(kappa_r_out2: Iterable, *, bound: float = NO_SCREENING_KAPPA_R_OUT2,
                       level: float = LEVEL) -> Verdict:
    """"No screening": the screening length against the system, ``kappa r_out^2`` below ``bound``.

    One-sided on the ensemble interval of ``kappa r_out^2`` (one value per packing, each with its own ``r_out``;
    the interval respects ``kappa r_out^2 >= 0``): ``reproduced`` when its upper end is below ``bound``
    (:data:`NO_SCREENING_KAPPA_R_OUT2`: a screening length longer than the container), ``refuted`` when its lower
    end is above, ``inconclusive`` otherwise or with fewer than 2 packings.

    Examples
    --------
    >>> judge_no_screening([0.1, 0.3, 0.2]).verdict
    'reproduced'
    >>> judge_no_screening([40.0, 55.0, 50.0]).verdict   # kappa = 0.01 at r_out = 73: a screening length of r_out/7
    'refuted'
    """
    if not (math.isfinite(bound) and bound > 0):
        raise ValueError(f"bound={bound!r} must be finite and > 0")
    iv = ensemble_interval(kappa_r_out2, level, bounds=KAPPA_R_OUT2_BOUNDS)
    measured = f"kappa r_out^2 = {iv.text()}"
    pct = f"{100 * level:.0f} %"
    if iv.n < 2:
        return Verdict("inconclusive", measured, f"{iv.n} independent value(s): an interval needs at least 2")
    if iv.hi < bound:
        return Verdict("reproduced", measured, f"the {pct} interval [{iv.lo:.3g}, {iv.hi:.3g}] lies below "
                                               f"{bound:g}: the screening length exceeds the container radius")
    if iv.lo > bound:
        return Verdict("refuted", measured, f"the {pct} interval [{iv.lo:.3g}, {iv.hi:.3g}] lies above {bound:g}: "
                                            "a screening length 1/sqrt(kappa) of about "
                                            f"r_out/{math.sqrt(iv.mean):.2g}, shorter than the container radius")
    return Verdict("inconclusive", measured, f"the {pct} interval [{iv.lo:.3g}, {iv.hi:.3g}] contains the bound "
                                             f"{bound:g} (screening length = container radius)")


def magnitude_p_from_amplitude(amplitude: float, stderr: float, n_sectors: int = 8) -> float:
    """Two-sided p of ``|A|/s`` against Student's t with ``n_sectors - 1`` dof (the sector jackknife's).

    The magnitude test on the single-signed shape, for rows without a sign-flip p-value of the profile: it sees
    no profile that changes sign (:mod:`oddgrowth.analysis.fit.tangential` sees any).

    >>> round(magnitude_p_from_amplitude(2.0, 1.0), 4)   # the old cut |A| > 2 s: 8.6 % false positives
    0.0856
    """
    from scipy import stats

    if not (math.isfinite(amplitude) and math.isfinite(stderr) and stderr > 0):
        raise ValueError(f"amplitude={amplitude!r}, stderr={stderr!r}: need finite values and stderr > 0")
    return float(2.0 * stats.t.sf(abs(amplitude) / stderr, n_sectors - 1))


def judge_chirality_magnitude(p_values: Sequence[float], *, alpha: float = SIGNIFICANCE, test: str = "",
                              combined: dict | None = None, statistics: Sequence[float] | None = None,
                              null_statistics: Sequence[float] | None = None) -> Verdict:
    """Chiral symmetry broken spontaneously: each packing's own tangential response exceeds its disorder.

    ``p_values``: one per independent packing, each from a magnitude test of its tangential response (any sign;
    ``test`` says which).  Mirror symmetry forbids a preferred handedness over packings, not a coherent response of
    each packing, so the signs are ignored and the packings' p-values are combined by Fisher's method
    (:func:`oddgrowth.analysis.fit.tangential.combine_magnitudes`), or ``combined`` (the fitter's own combination
    over the same packings, ``p_value``, ``method``) is used when given.

    That combination is not a test against disorder on real packings: the sector sign-flip null assumes
    independent sectors, and real packings' displacements are correlated across them.  Grown uniformly (no
    gradient: no material responds coherently, :class:`oddgrowth.theory.growth.Uniform`), real packings reject it
    far above its nominal rate (:data:`~oddgrowth.analysis.fit.tangential.REAL_PACKING_NULL`).  So the rule is:

    * with ``statistics`` (the packings' magnitude statistics ``T``) and ``null_statistics`` (``T`` of packings of
      the same scene grown uniformly, the null that the data provide): ``reproduced`` when the packings' ``T`` lie
      above the null's (Mann-Whitney, one-sided, ``p < alpha``), else ``inconclusive``;
    * without them: ``inconclusive`` whatever the combined p (a small one is reported with the reason it does not
      show a response beyond disorder).

    Never ``refuted``: a test that does not reject shows no absence.  ``details``: ``test``, ``p_value`` (the
    calibrated one when there is a null, else the combined sign-flip p), ``sign_flip_p``, ``alpha``, ``n_samples``,
    ``n_significant``, ``n_null``, ``calibrated``, ``method``.

    Examples
    --------
    >>> judge_chirality_magnitude([0.01, 0.02, 0.008]).verdict   # no null of real packings: not decidable
    'inconclusive'
    >>> judge_chirality_magnitude([0.01] * 6, statistics=[7.5, 7.8, 7.2, 7.9, 7.6, 7.7],
    ...                           null_statistics=[3.1, 4.2, 2.5, 5.0, 3.3, 4.4]).verdict
    'reproduced'
    """
    from scipy import stats

    from ...analysis.fit.tangential import REAL_PACKING_NULL

    p = [float(x) for x in p_values if x is not None and math.isfinite(float(x))]
    T = [float(x) for x in (statistics or ()) if x is not None and math.isfinite(float(x))]
    null = [float(x) for x in (null_statistics or ()) if x is not None and math.isfinite(float(x))]
    if not p and not combined and not (T and null):
        return Verdict("inconclusive", "no packings with a magnitude test", "no runs with a tangential response")
    c: dict
    if combined and combined.get("p_value") is not None:
        c = {"p_value": float(combined["p_value"]), "method": str(combined.get("method", "fitter's combination")),
             "n_samples": int(combined.get("n_samples", len(p))),
             "n_significant": int(combined.get("n_significant", sum(x < alpha for x in p)))}
    elif p:
        c = combine_magnitudes([{"p_value": max(x, 1e-300)} for x in p], alpha=alpha)
    else:
        c = {"p_value": math.nan, "method": "", "n_samples": len(T), "n_significant": 0}
    how = f"{test + '; ' if test else ''}{c['method']}".strip("; ")
    details = {"test": "tangential magnitude", "p_value": c["p_value"], "sign_flip_p": c["p_value"], "alpha": alpha,
               "n_samples": c["n_samples"], "n_significant": c["n_significant"], "n_null": len(null),
               "calibrated": bool(T and null), "method": how}
    if T and null:
        calibrated = float(stats.mannwhitneyu(T, null, alternative="greater").pvalue)
        details.update(p_value=calibrated, method=f"{how}; against {len(null)} uniformly grown packings of the "
                                                  "scene (Mann-Whitney, one-sided)")
        measured = (f"tangential magnitude: median T = {np.median(T):.3g} over {len(T)} packings against "
                    f"{np.median(null):.3g} over {len(null)} grown uniformly: p = {calibrated:.3g}")
        if calibrated < alpha:
            return Verdict("reproduced", measured, f"{details['method']}: p = {calibrated:.3g} < {alpha}: the "
                                                   "packings' tangential "
                                                   "responses exceed what their disorder gives under a growth no "
                                                   "material responds to", details)
        return Verdict("inconclusive", measured, f"{details['method']}: p = {calibrated:.3g} >= {alpha}: no "
                                                 "tangential response beyond "
                                                 "that of uniformly grown packings (which does not show there is "
                                                 "none)", details)
    measured = (f"tangential magnitude: combined sign-flip p = {c['p_value']:.3g} over {c['n_samples']} packings "
                f"({c['n_significant']} significant alone at {alpha})")
    if c["p_value"] < alpha:
        return Verdict("inconclusive", measured, f"{how}: p = {c['p_value']:.3g} < {alpha}, but the sector "
                                                 f"sign-flip null is liberal on real packings ({REAL_PACKING_NULL}): "
                                                 "without uniformly grown packings of the scene this is not a "
                                                 "response beyond disorder", details)
    return Verdict("inconclusive", measured, f"{how}: p = {c['p_value']:.3g} >= {alpha}: no tangential response "
                                             "beyond the disorder detected (which does not show there is none)",
                   details)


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
