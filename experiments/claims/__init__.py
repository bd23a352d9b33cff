"""Verdicts on the paper's claims from the rows of a sweep: the six claims, their resolutions, their inputs.

Every verdict is one of ``reproduced``, ``refuted``, ``inconclusive``, decided by the rules of
:mod:`.rules` (re-exported here): the statistics are across **independent packings**
(different placement seeds), never over runs that share one jammed packing as if they were
independent.  A value claim is an equivalence test (TOST) of the ensemble 95 % t-interval of the
mean against the paper's value +- the claim's *resolution*: ``reproduced`` when the interval lies
inside the margin, ``refuted`` when it misses it, ``inconclusive`` otherwise (or with fewer than 2
packings).

Resolutions (named constants, each with its reason): :data:`NU_TOLERANCE`,
:data:`KAPPA_TOLERANCE`, :data:`THETA_TOLERANCE`, :data:`RATIO_TOLERANCE`,
:data:`PRESSURE_TOLERANCE`.  A claim made of several values is ``refuted`` if any part is,
``reproduced`` if all parts are, else ``inconclusive`` (:func:`combine`).

``kappa`` of the screened scene is compared in grain units (our radii are the paper's 0.4 ... 0.7): a
material parameter does not depend on the container size, while ``kappa r_out^2`` does (N = 2000 has r_out ~ 27
against the paper's 75).  "No screening" is the opposite question, the screening length against the system:
``kappa r_out^2`` below :data:`NO_SCREENING_KAPPA_R_OUT2` (:func:`judge_no_screening`).  ``theta`` enters as
``|theta|``: a mirror image of a packing flips ``theta`` and ``d_theta``, so only ``|theta|`` is a property of
the material.  The screened scene's values come from the fitted three-parameter model (``odd`` block), as in the
paper, which fits ``kappa, theta, nu`` simultaneously; the unscreened scene's nu from the elastic model.  Intervals
of nu respect its range (:data:`NU_BOUNDS`).

**Growth exponent.**  The printed PDE fixes ``a = 1/2`` (radii times ``phi^(1/2)``); the authors' public script
grows by ``phi^(1/4)``.  Claims are judged under each (:func:`evaluate_claims_by_exponent`, labels
:data:`EXPONENT_LABELS`); at ``a = 1/4`` the printed PDE's fitted nu is ``nu_fit = (nu - 1)/2``
(:func:`nu_name`), not a Poisson ratio.  Each claim carries its context (:func:`run_context`: exponent,
relaxer, growth-to-overlap ratio, linear regime) when the rows record them.

**Sign change** (:func:`judge_sign_change`), **chirality** by magnitude (:func:`judge_chirality_magnitude`:
each packing's own coherent tangential response against its disorder, combined over packings; a preferred
handedness, which mirror symmetry forbids, is reported beside it) and the **constant ratio**
(:func:`judge_ratio`) have their own rules, stated there.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from ...analysis.data.linearity import LINEAR_GROWTH_TO_OVERLAP
from .rules import (
    KAPPA_R_OUT2_BOUNDS,
    LEVEL,
    NO_SCREENING_KAPPA_R_OUT2,
    NU_BOUNDS,
    SIGNIFICANCE,
    Interval,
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

__all__ = [
    "CLAIM_IDS",
    "EXPONENT_LABELS",
    "KAPPA_R_OUT2_BOUNDS",
    "KAPPA_TOLERANCE",
    "LEVEL",
    "NO_SCREENING_KAPPA_R_OUT2",
    "NU_BOUNDS",
    "NU_TOLERANCE",
    "PRESSURE_TOLERANCE",
    "QUANTITIES",
    "RATIO_TOLERANCE",
    "SIGNIFICANCE",
    "THETA_TOLERANCE",
    "Claim",
    "Interval",
    "Verdict",
    "combine",
    "ensemble_interval",
    "evaluate_claims",
    "evaluate_claims_by_exponent",
    "exponent_label",
    "group_intervals",
    "judge_chirality",
    "judge_chirality_magnitude",
    "judge_no_screening",
    "judge_ratio",
    "judge_sign_change",
    "judge_value",
    "magnitude_p_from_amplitude",
    "nu_name",
    "paper_field_rows",
    "select",
    "sign_test_p",
    "uniform_null_rows",
]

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
    "chirality": "chiral symmetry broken: a non-vanishing tangential displacement at P = 0.005 (each packing's own "
                 "coherent response; mirror symmetry allows it only spontaneously, with random handedness)",
}

#: The two readings of the growth convention, by growth exponent ``a`` (radii times ``phi^a``): the printed PDE
#: (growth strain ``(phi - 1)/2``) fixes ``a = 1/2``; the authors' public LAMMPS script grows by ``phi^(1/4)``.
EXPONENT_LABELS = {0.5: "printed PDE (a = 1/2)", 0.25: "authors' script (a = 1/4)"}


def exponent_label(growth_exponent: float) -> str:
    """``"printed PDE (a = 1/2)"``, ``"authors' script (a = 1/4)"``, else ``"a = <value>"``.

    >>> exponent_label(0.25)
    "authors' script (a = 1/4)"
    """
    for a, label in EXPONENT_LABELS.items():
        if math.isclose(float(growth_exponent), a, rel_tol=1e-9):
            return label
    return f"a = {float(growth_exponent):g}"


def nu_name(growth_exponent: float) -> str:
    """What the fitted ``nu`` is at growth exponent ``a``: the Poisson ratio at ``a = 1/2``, else
    ``nu_fit = 2 a (1 + nu) - 1`` (the printed PDE models ``a = 1/2``; the response scales as ``a (1 + nu)``),
    which is ``(nu - 1)/2`` at ``a = 1/4``: not a Poisson ratio.

    >>> nu_name(0.5), nu_name(0.25)
    ('nu', 'nu_fit = (nu - 1)/2')
    """
    a = float(growth_exponent)
    if math.isclose(a, 0.5, rel_tol=1e-9):
        return "nu"
    if math.isclose(a, 0.25, rel_tol=1e-9):
        return "nu_fit = (nu - 1)/2"
    return f"nu_fit = {2 * a:g} (1 + nu) - 1"


def _unjammed(row: dict) -> bool:
    """The row's ``unjammed_after`` (a bool, or its text in ``sweep.csv``; False when missing)."""
    return row.get("unjammed_after") in (True, "True", "true", 1, "1")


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
    """Equal within 1e-9; False when either is missing (None, or the empty cell of a CSV row: a field without an
    R/r_out)."""
    try:
        return math.isclose(float(a), float(b), rel_tol=1e-9, abs_tol=0.0)
    except (TypeError, ValueError):
        return False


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
    """A claim of the paper with the verdict of our runs.

    ``context``: what the verdict was measured under (:func:`run_context`: growth exponent and its label, relaxer,
    growth-to-overlap ratio and whether the runs are in the linear regime); in :meth:`to_dict` with ``context=True``.
    """

    id: str
    paper: str
    measured: str
    verdict: str
    evidence: str
    details: dict = field(default_factory=dict, compare=False)
    context: dict = field(default_factory=dict, compare=False)

    def to_dict(self, *, context: bool = False) -> dict:
        """``id``, ``paper``, ``measured``, ``verdict``, ``evidence``; with ``context``, also the keys of
        :attr:`context` and, when the rule gave numbers, ``details`` (the chirality's: its magnitude test's
        combined ``p_value``, :func:`~.rules.judge_chirality_magnitude`)."""
        out: dict[str, object] = {"id": self.id, "paper": self.paper, "measured": self.measured,
                                  "verdict": self.verdict, "evidence": self.evidence}
        if context:
            out.update(self.context)
            if self.details:
                out["details"] = dict(self.details)
        return out


#: Row keys naming the relaxer of a run, in the order they are looked for.
RELAXER_KEYS = ("relaxer", "relax_method")


def run_context(rows: Sequence[dict], growth_exponent: float) -> dict:
    """What a verdict on ``rows`` was measured under: ``growth_exponent``, ``label`` (:func:`exponent_label`),
    ``nu`` (:func:`nu_name`), ``relaxer`` (the rows' distinct relaxers, ``None`` when no row records one),
    ``growth_to_overlap`` (the ensemble interval of the rows' ``growth_to_overlap``, ``None`` without it) and
    ``linear_regime`` (every such row below :data:`~oddgrowth.analysis.data.linearity.LINEAR_GROWTH_TO_OVERLAP`;
    ``None`` without it).

    >>> run_context([{"relaxer": "damped", "growth_to_overlap": 8.5}], 0.5)["linear_regime"]
    False
    """
    relaxers = sorted({str(r[k]) for r in rows for k in RELAXER_KEYS[:1] if r.get(k) not in (None, "")}
                      or {str(r[k]) for r in rows for k in RELAXER_KEYS[1:] if r.get(k) not in (None, "")})
    ratios = [_value(r, "growth_to_overlap") for r in rows]
    ratios = [x for x in ratios if x is not None and math.isfinite(x)]
    return {"growth_exponent": float(growth_exponent), "label": exponent_label(growth_exponent),
            "nu": nu_name(growth_exponent), "relaxer": relaxers or None,
            "growth_to_overlap": ensemble_interval(ratios).to_dict() if ratios else None,
            "linear_regime": all(x < LINEAR_GROWTH_TO_OVERLAP for x in ratios) if ratios else None}


def _claim(cid: str, v: Verdict, note: str = "", context: dict | None = None) -> Claim:
    evidence = v.evidence + (f" ({note})" if note else "")
    return Claim(cid, CLAIM_IDS[cid], v.measured, v.verdict, evidence, details=dict(v.details),
                 context=dict(context or {}))


def _models(rows) -> str:
    models = [r.get("model") for r in rows]
    counts = {m: models.count(m) for m in sorted({m for m in models if m})}
    return "preferred models: " + ", ".join(f"{m} {c}" for m, c in counts.items()) if counts else "no fits"


#: Row key of a run's magnitude test of its tangential profile (the fitter's ``samples[0].tangential_magnitude``
#: ``p_value``), used when present; else :func:`magnitude_p_from_amplitude` of ``tangential_amplitude``.
MAGNITUDE_P_KEY = "tangential_magnitude_p"
#: The row column of the magnitude statistic ``T`` and the growth field of the rows that are its null.
MAGNITUDE_STATISTIC_KEY, NULL_GROWTH = "tangential_magnitude_statistic", "uniform"


def paper_field_rows(rows) -> list[dict]:
    """The rows grown by the paper's field (the sphere at its own amplitude): what every claim is about.  A sweep
    that also ran other fields (``--growth gaussian,uniform``, a scaled sphere) keeps them out of the claims."""
    out = []
    for r in rows:
        if str(r.get("growth") or "sphere") != "sphere":
            continue
        params = r.get("growth_params") or {}
        if isinstance(params, str):
            try:
                params = json.loads(params) if params.strip() else {}
            except ValueError:
                params = {}
        if float(params.get("amplitude", 1.0)) == 1.0:
            out.append(r)
    return out


def uniform_null_rows(rows, pressure: float, growth_exponent: float) -> list[dict]:
    """The rows grown uniformly (``growth`` ``uniform``: no material responds coherently) at ``pressure`` and
    ``growth_exponent``, with a magnitude statistic: the chirality rule's null of real packings."""
    return [r for r in rows if str(r.get("growth") or "") == NULL_GROWTH and r.get("status", "ok") == "ok"
            and _close(r.get("pressure"), pressure) and _close(r.get("growth_exponent"), growth_exponent)
            and _value(r, MAGNITUDE_STATISTIC_KEY) is not None]


def _magnitude_p_values(rows) -> tuple[list[float], str]:
    """Per-packing magnitude p-values of ``rows`` and which test gave them."""
    if rows and all(_value(r, MAGNITUDE_P_KEY) is not None for r in rows):
        return [float(_value(r, MAGNITUDE_P_KEY)) for r in rows], \
            "per packing: the sector sign-flip test of the tangential profile (any shape and sign)"
    out = []
    for r in rows:
        a, s = _value(r, "tangential_amplitude"), _value(r, "tangential_stderr")
        if a is not None and s is not None and math.isfinite(a) and math.isfinite(s) and s > 0:
            out.append(magnitude_p_from_amplitude(a, s))
    return out, ("per packing: |A|/s of the single-signed projection against t(7) (the rows have no sign-flip "
                 "p-value of the profile; this sees no profile that changes sign)")


def evaluate_claims(rows: Sequence[dict], groups: Sequence[dict] = (), *, high_pressure: float = 2.0,
                    low_pressure: float = 0.005, R_ratio: float = 6.0, growth_exponent: float = 0.5) -> list[Claim]:
    """The six claims of :data:`CLAIM_IDS`, judged on a sweep's ``rows`` (and ``groups``, for the ensemble test).

    The representative runs are those at ``R_ratio`` (the paper's R_curv/r_out = 450/75) and
    ``growth_exponent``; the pressure series is every pressure at ``R_ratio``; the curvature series
    is every R/r_out at ``low_pressure``.  A claim whose runs are missing is ``inconclusive``.

    Rules: *elastic-high-pressure*: no screening (:func:`judge_no_screening`, ``kappa r_out^2`` of the odd fit below
    :data:`NO_SCREENING_KAPPA_R_OUT2`) and the **elastic** model's ``nu`` (kappa is about 0 there: the odd fit's nu
    is then poorly determined, often at its bound) against -0.1; *odd-low-pressure*: the odd fit's kappa,
    ``|theta|`` and nu; *nu-sign-change*: the elastic nu at the highest pressure against the odd nu at the lowest
    (the paper's -0.1 and 0.35); *chirality*: by magnitude (:func:`judge_chirality_magnitude`), against the rows
    grown uniformly at the low pressure when there are any (:func:`uniform_null_rows`: the null real packings
    provide; without them the claim cannot be reproduced), the preferred-handedness test reported beside it. Every
    nu interval respects :data:`NU_BOUNDS`; at ``a != 1/2`` the fitted nu is named ``nu_fit`` (:func:`nu_name`), not
    a Poisson ratio. Each claim carries its :func:`run_context`.

    Examples
    --------
    >>> rows = [{"status": "ok", "pressure": 2.0, "R_ratio": 6.0, "growth_exponent": 0.5, "odd_kappa_r_out2": 0.1,
    ...          "elastic_nu": -0.1 + 0.01 * s, "handedness": 0} for s in (-1, 0, 1)]
    >>> [c.verdict for c in evaluate_claims(rows)][:2]
    ['reproduced', 'inconclusive']
    """
    everything, rows = rows, paper_field_rows(rows)
    base = {"R_ratio": float(R_ratio), "growth_exponent": float(growth_exponent)}
    high = select(rows, pressure=float(high_pressure), **base)
    low = select(rows, pressure=float(low_pressure), **base)
    q = QUANTITIES
    nu = nu_name(growth_exponent)
    claims = []

    parts = [judge_no_screening([q["kappa_r_out2"](r) for r in high]),
             judge_value([q["elastic_nu"](r) for r in high], -0.1, NU_TOLERANCE, name=f"elastic-model {nu}",
                         bounds=NU_BOUNDS)] if high else []
    odd_nu = ensemble_interval([q["nu"](r) for r in high], bounds=NU_BOUNDS).text()
    claims.append(_claim("elastic-high-pressure", combine(parts),
                         f"P = {high_pressure:g}, {len(high)} packings; {_models(high)}; odd-fit {nu} = {odd_nu}"
                         if high else "no runs", run_context(high, growth_exponent)))

    parts = [judge_value([q["kappa"](r) for r in low], 0.026, KAPPA_TOLERANCE, name="kappa",
                         bounds=KAPPA_R_OUT2_BOUNDS),
             judge_value([q["abs_theta"](r) for r in low], math.pi / 6, THETA_TOLERANCE, name="|theta|"),
             judge_value([q["nu"](r) for r in low], 0.35, NU_TOLERANCE, name=nu, bounds=NU_BOUNDS)] if low else []
    claims.append(_claim("odd-low-pressure", combine(parts),
                         f"P = {low_pressure:g}, {len(low)} packings; {_models(low)}; kappa r_out^2 = "
                         f"{ensemble_interval([q['kappa_r_out2'](r) for r in low], bounds=KAPPA_R_OUT2_BOUNDS).text()}"
                         if low else "no runs", run_context(low, growth_exponent)))

    curvature = select(rows, pressure=float(low_pressure), growth_exponent=float(growth_exponent))
    series: dict[float, list[float | None]] = {}
    for r in curvature:
        series.setdefault(float(r["R_ratio"]), []).append(q["theta_over_nu"](r))
    claims.append(_claim("theta-over-nu", judge_ratio(series, 1.1, RATIO_TOLERANCE) if series else combine([]),
                         f"|theta|/{nu} per packing at P = {low_pressure:g}, R/r_out in "
                         f"{sorted(series)}; packings of one seed share their jammed state across R/r_out",
                         run_context(curvature, growth_exponent)))

    pressure_series = select(rows, **base)
    pressures = sorted({float(r["pressure"]) for r in pressure_series})
    if len(pressures) >= 2:
        top = [q["elastic_nu"](r) for r in pressure_series if _close(r["pressure"], pressures[-1])]
        bottom = [q["nu"](r) for r in pressure_series if _close(r["pressure"], pressures[0])]
        kappas = [ensemble_interval([q["kappa_r_out2"](r) for r in pressure_series if _close(r["pressure"], p)],
                                    bounds=KAPPA_R_OUT2_BOUNDS).text() for p in (pressures[-1], pressures[0])]
        v = judge_sign_change(top, bottom)
        note = (f"{nu}: elastic model at P = {pressures[-1]:g}, odd model at P = {pressures[0]:g}; kappa r_out^2 there "
                f"= {kappas[0]} vs {kappas[1]}")
    else:
        v, note = Verdict("inconclusive", "fewer than 2 pressures", "a sign change needs 2 pressures"), ""
    ends = [r for r in pressure_series if pressures and (_close(r["pressure"], pressures[0])
                                                         or _close(r["pressure"], pressures[-1]))]
    claims.append(_claim("nu-sign-change", v, note, run_context(ends, growth_exponent)))

    parts = []
    for p in pressures:
        members = [r for r in pressure_series if _close(r["pressure"], p)]
        parts.append(judge_value([q["pressure_change"](r) for r in members], 0.0, PRESSURE_TOLERANCE,
                                 name=f"(P_after - P_before)/P_before at P = {p:g}"))
    area = ensemble_interval([q["area_ratio_minus_1"](r) for r in pressure_series])
    note = f"discrete area ratio - 1 = {area.text()}" if pressure_series else ""
    lost = [r for r in pressure_series if _unjammed(r)]
    if lost:  # said only when it happened: the pressure change of such a packing is its loss of every contact
        where = ", ".join(sorted({f"{r['pressure']:g}" for r in lost}))
        note += (f"; {len(lost)} of {len(pressure_series)} packings unjammed on growth (pressure below what f_tol "
                 f"resolves): at P = {where}")
    claims.append(_claim("pressure-invariance", combine(parts), note, run_context(pressure_series, growth_exponent)))

    group = next((g for g in groups if _close(g.get("pressure"), low_pressure) and _close(g.get("R_ratio"), R_ratio)
                  and _close(g.get("growth_exponent"), growth_exponent) and g.get("ok")), None)
    ensemble = group.get("ensemble") if group else None
    p_values, test = _magnitude_p_values(low)
    combined = ensemble.get("tangential_magnitude") if isinstance(ensemble, dict) else None
    null = uniform_null_rows(everything, low_pressure, growth_exponent)
    if p_values or combined:
        v = judge_chirality_magnitude(
            p_values, test=test, combined=combined,
            statistics=[_value(r, MAGNITUDE_STATISTIC_KEY) for r in low] if null else None,
            null_statistics=[_value(r, MAGNITUDE_STATISTIC_KEY) for r in null] if null else None)
        hands = [r.get("handedness") for r in low if r.get("handedness") not in (None, "")]
        preferred = judge_chirality([int(float(str(h))) for h in hands], ensemble=ensemble) if hands else None
        sources = sorted({str(r.get("tangential_source")) for r in low})
        note = (f"P = {low_pressure:g}, independent seeds only; amplitude from {', '.join(sources)}"
                + (f"; a preferred handedness, which mirror symmetry forbids whatever the material: "
                   f"{preferred.measured}" if preferred else ""))
    else:
        v, note = Verdict("inconclusive", "no packings", "no runs at the low pressure"), ""
    claims.append(_claim("chirality", v, note, run_context(low, growth_exponent)))
    return claims


def evaluate_claims_by_exponent(rows: Sequence[dict], groups: Sequence[dict] = (), *,
                                exponents: Sequence[float] | None = None, **where) -> dict:
    """:func:`evaluate_claims` under each growth exponent: ``{"0.5": {...}, "0.25": {...}}``.

    ``exponents``: default every ``growth_exponent`` of the ``ok`` rows, largest first.  Each value is
    ``{"growth_exponent", "label", "nu", "claims"}``, ``claims`` the JSON of the claims with their context
    (:meth:`Claim.to_dict` with ``context=True``); ``where``: ``high_pressure``, ``low_pressure``, ``R_ratio``.

    Examples
    --------
    >>> rows = [{"status": "ok", "pressure": 2.0, "R_ratio": 6.0, "growth_exponent": a} for a in (0.5, 0.25)]
    >>> out = evaluate_claims_by_exponent(rows)
    >>> list(out), out["0.25"]["label"], out["0.25"]["nu"]
    (['0.5', '0.25'], "authors' script (a = 1/4)", 'nu_fit = (nu - 1)/2')
    """
    if exponents is None:
        exponents = sorted({float(r["growth_exponent"]) for r in rows
                            if r.get("status") == "ok" and _value(r, "growth_exponent") is not None}, reverse=True)
    out = {}
    for a in exponents:
        claims = evaluate_claims(rows, groups, growth_exponent=float(a), **where)
        out[f"{float(a):g}"] = {"growth_exponent": float(a), "label": exponent_label(a), "nu": nu_name(a),
                                "claims": [c.to_dict(context=True) for c in claims]}
    return out
