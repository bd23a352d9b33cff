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
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from .rules import (
    LEVEL,
    SIGNIFICANCE,
    Interval,
    Verdict,
    combine,
    ensemble_interval,
    judge_chirality,
    judge_ratio,
    judge_sign_change,
    judge_value,
    sign_test_p,
)

__all__ = [
    "CLAIM_IDS",
    "KAPPA_TOLERANCE",
    "LEVEL",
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
    "group_intervals",
    "judge_chirality",
    "judge_ratio",
    "judge_sign_change",
    "judge_value",
    "select",
    "sign_test_p",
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
    "chirality": "the tangential response has a preferred handedness (chiral symmetry broken)",
}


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
