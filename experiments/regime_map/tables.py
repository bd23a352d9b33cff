r"""The regime map's tables and verdicts, from a sweep's rows and its run files.

- :func:`linear_table`: per run of the linear study, its growth strength ``s = max |phi - 1|``, growth-to-overlap
  ratio, pressure change, contacts changed, and how far its response per unit strength is from that of the
  smallest strength of its packing and series (:func:`~oddgrowth.analysis.data.linearity.response_collapse`);
  :func:`linear_ranges`: per pressure, the largest strength whose runs all collapse (every seed).
- :func:`probe_table` and :func:`probe_consistency`: the fitted ``(kappa, theta, nu)`` of each probe of one
  packing, and a chi-square test that the probes agree.
- :func:`moduli_table`: every packing's own ``nu`` (:func:`~oddgrowth.numerics.md.moduli.moduli`) beside the
  fitted elastic ``nu`` at each exponent (at ``a = 1/4`` also ``2 nu_fit + 1``, the Poisson ratio the map
  ``nu_fit = (nu - 1)/2`` gives back: docs/ERRATA.md).
- :func:`size_table` and :func:`size_trends`: the fitted screening length in grain diameters and the tangential
  magnitude against ``N``, with the log-log slopes the two pictures predict.

A response is linear at strength ``s`` when its angle-averaged radial profile per unit strength,
``d_r(r) / s``, is within :data:`PROFILE_TOLERANCE` of the smallest strength's (relative rms): the profile is what
the theory is fitted to.  The per-disk deviation and the contacts changed are reported beside it (rearrangements
show there first).
"""

from __future__ import annotations

import json
import math
import os
from collections import defaultdict
from typing import Any

import numpy as np
from scipy import stats

from ...analysis.data.linearity import contact_changes, growth_strength, response_collapse, run_field
from .studies import REFERENCE_R_RATIO

__all__ = ["PROFILE_TOLERANCE", "at_strength", "linear_ranges", "linear_table", "moduli_table", "probe_consistency",
           "probe_table", "size_table", "size_trends"]

#: Largest relative rms deviation of ``d_r(r)/s`` from the smallest strength's for a run to count as linear.
#: Measured on N = 2000, P = 2 (seed 1): strengths 7e-5 and 7e-4 agree to 1.0 %, the paper's 7e-3 is 26 % off;
#: at P = 0.005 7e-4 is 72 % off 7e-5.  5 % is well above the relaxation's own error (f_tol = 1e-6: the 1 % of a
#: response 10x smaller) and below the deviations that change a fit.
PROFILE_TOLERANCE = 0.05
#: Probes agree when the chi-square test of their fitted parameters (per packing, summed over packings) has
#: p above this.
CONSISTENCY_LEVEL = 0.05


def _load(out: str, row: dict) -> dict:
    with np.load(os.path.join(out, row["run_file"]), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _params(row: dict) -> dict:
    try:
        return json.loads(row.get("growth_params") or "{}")
    except ValueError:
        return {}


def _num(row: dict, key: str | None) -> float:
    v: Any = row.get(key) if key else None
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def series_of(row: dict) -> list[str]:
    """The linear study's series a sphere row belongs to: ``amplitude`` (the scaled sphere at
    :data:`~.studies.REFERENCE_R_RATIO`), ``curvature`` (the paper's sphere at any ``R / r_out``); both for the
    paper's scene, none for another field."""
    if row.get("growth") != "sphere":
        return []
    amplitude = float(_params(row).get("amplitude", 1.0))
    out = []
    if _num(row, "R_ratio") == REFERENCE_R_RATIO:
        out.append("amplitude")
    if amplitude == 1.0:
        out.append("curvature")
    return out


def _packing(row: dict) -> tuple:
    return (int(row["N"]), float(row["pressure"]), int(row["seed"]))


def linear_table(rows: list[dict], out: str) -> list[dict]:
    """One entry per (run, series) of the linear study's ``rows`` (status ok), sorted by packing, series,
    exponent and strength.  Keys: the run's ``name``, ``N``, ``pressure``, ``seed``, ``growth_exponent``,
    ``series``, ``amplitude``, ``R_ratio``, ``strength``, ``reference`` (the name of the smallest strength of its
    packing, series and exponent), ``disk_deviation``, ``profile_deviation``, ``tangential_deviation``,
    ``collapses`` (``profile_deviation <= PROFILE_TOLERANCE``; True for the reference), ``growth_to_overlap``,
    ``pressure_change``, ``contacts_changed`` (fraction), and the fitted ``odd_kappa_r_out2``, ``odd_theta``,
    ``odd_nu``, ``elastic_nu`` (and their stderr), ``tangential_magnitude_p``, ``odd_vs_even_p`` and the fit's
    preferred ``model``; ``calibrated_model`` and ``calibrated_odd_vs_even_p`` are empty and NaN until
    :func:`.calibration.apply` fills them in."""
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for row in rows:
        if row.get("status") != "ok":
            continue
        for series in series_of(row):
            key = (*_packing(row), float(row["growth_exponent"]), series)
            groups[key].append(row)
    table = []
    # the run files of one packing (its series and exponents share them), each read and counted once
    cache: dict[str, dict] = {}
    changes: dict[str, float] = {}
    packing = None

    def arrays(row):
        if row["name"] not in cache:
            cache[row["name"]] = _load(out, row)
        return cache[row["name"]]

    def changed(row):
        if row["name"] not in changes:
            a = arrays(row)
            changes[row["name"]] = contact_changes(a["positions_before"], a["radii_before"], a["positions_after"],
                                                   a["radii_after"])["changed_fraction"]
        return changes[row["name"]]

    for key in sorted(groups):
        if key[:3] != packing:
            packing = key[:3]
            cache.clear()
        members = groups[key]
        strength = {r["name"]: growth_strength(run_field(arrays(r)), float(arrays(r)["r_out"])) for r in members}
        members.sort(key=lambda r: strength[r["name"]])
        ref = members[0]
        for r in members:
            a = arrays(r)
            if r is ref:
                dev = {"disk_deviation": 0.0, "profile_deviation": 0.0, "tangential_deviation": 0.0}
            else:
                dev = response_collapse(arrays(ref), a)
            entry = {"name": r["name"], "N": key[0], "pressure": key[1], "seed": key[2], "growth_exponent": key[3],
                     "series": key[4], "amplitude": float(_params(r).get("amplitude", 1.0)),
                     "R_ratio": _num(r, "R_ratio"), "strength": strength[r["name"]], "reference": ref["name"],
                     "disk_deviation": dev["disk_deviation"], "profile_deviation": dev["profile_deviation"],
                     "tangential_deviation": dev["tangential_deviation"],
                     "collapses": bool(dev["profile_deviation"] <= PROFILE_TOLERANCE),
                     "growth_to_overlap": _num(r, "growth_to_overlap"), "pressure_change": _num(r, "pressure_change"),
                     "contacts_changed": changed(r)}
            for k in ("odd_kappa", "odd_kappa_stderr", "odd_kappa_r_out2", "odd_theta", "odd_theta_stderr", "odd_nu",
                      "odd_nu_stderr", "elastic_nu", "elastic_nu_stderr", "tangential_magnitude_p", "odd_vs_even_p",
                      "r_out"):
                entry[k] = _num(r, k)
            entry["odd_kappa_r_out2_stderr"] = entry["odd_kappa_stderr"] * entry["r_out"] ** 2
            entry["model"] = r.get("model") or ""  # the fit's preferred model (its rule: docs/fit.md)
            # the calibrated verdict (.calibration, at the linear strengths; none yet)
            entry["calibrated_model"], entry["calibrated_odd_vs_even_p"] = "", math.nan
            table.append(entry)
    return table


def at_strength(entries: list[dict], strength: float) -> list[dict]:
    """The ``entries`` at growth strength ``strength`` (to 1e-9 relative: the strengths of one field shape are
    computed from the same formula); none when ``strength`` is NaN or None (no such strength)."""
    if strength is None or math.isnan(strength):
        return []
    return [e for e in entries if abs(e["strength"] - strength) <= 1e-9 * strength]


def linear_ranges(table: list[dict]) -> list[dict]:
    """Per ``(N, pressure, growth_exponent)`` of the amplitude series: the largest strength up to which every
    seed's runs collapse (``linear_strength``; NaN when the second-smallest strength already fails: no linear range
    down to the smallest scanned), the smallest that fails (``first_nonlinear_strength``; NaN: none), and at the
    linear one the mean growth-to-overlap ratio, pressure change and contacts changed over seeds, and how many of its
    fits prefer each model (``linear_models``: by the calibrated odd-versus-even test where every fit there has one,
    :mod:`.calibration`, and ``models_calibrated`` True; otherwise by the fits' own rule, which without null
    replicates never prefers odd)."""
    by: dict[tuple, list[dict]] = defaultdict(list)
    for e in table:
        if e["series"] == "amplitude":
            by[(e["N"], e["pressure"], e["growth_exponent"])].append(e)
    out = []
    for key in sorted(by):
        entries = by[key]
        strengths = sorted({e["strength"] for e in entries})
        seeds = sorted({e["seed"] for e in entries})
        # a strength is linear when every seed's run there and below collapses
        linear, failed = math.nan, math.nan
        for s in strengths:
            at = at_strength(entries, s)
            if all(e["collapses"] for e in at) and len({e["seed"] for e in at}) == len(seeds):
                linear = s
            else:
                failed = s
                break
        if linear == strengths[0]:  # only the reference itself: nothing was shown to collapse
            linear = math.nan
        at, fail = at_strength(entries, linear), at_strength(entries, failed)

        calibrated = bool(at) and all(e.get("calibrated_model") for e in at)

        def model(e, calibrated=calibrated):
            return e["calibrated_model"] if calibrated else e.get("model", "")

        def mean(es, k):
            values = [e[k] for e in es if not math.isnan(e[k])]
            return float(np.mean(values)) if values else math.nan

        out.append({"N": key[0], "pressure": key[1], "growth_exponent": key[2], "seeds": len(seeds),
                    "smallest_strength": strengths[0], "linear_strength": linear,
                    "linear_amplitude": mean(at, "amplitude"),
                    "linear_growth_to_overlap": mean(at, "growth_to_overlap"),
                    "linear_pressure_change": mean(at, "pressure_change"),
                    "linear_contacts_changed": mean(at, "contacts_changed"),
                    "linear_profile_deviation": max((e["profile_deviation"] for e in at), default=math.nan),
                    "linear_models": {m: sum(model(e) == m for e in at) for m in sorted({model(e) for e in at})},
                    "models_calibrated": calibrated,
                    "first_nonlinear_strength": failed,
                    "nonlinear_growth_to_overlap": mean(fail, "growth_to_overlap"),
                    "nonlinear_profile_deviation": max((e["profile_deviation"] for e in fail), default=math.nan),
                    "nonlinear_contacts_changed": mean(fail, "contacts_changed")})
    return out


def probe_strengths(ranges: list[dict], pressures, exponent: float = 0.5) -> dict[float, dict]:
    """Per pressure, the growth strength of the probe and size studies: the smallest over ``N`` of the linear
    strength (``linear``: True), or the smallest scanned strength when no linear range was found (``linear``:
    False: the probes are then not known to be linear)."""
    out = {}
    for p in pressures:
        rs = [r for r in ranges if r["pressure"] == p and r["growth_exponent"] == exponent]
        linear = [r["linear_strength"] for r in rs if not math.isnan(r["linear_strength"])]
        if rs and len(linear) == len(rs):
            out[p] = {"strength": min(linear), "linear": True}
        else:
            out[p] = {"strength": min(r["smallest_strength"] for r in rs) if rs else math.nan, "linear": False}
    return out


def probe_label(row: dict) -> str:
    """``sphere``, ``gaussian W=6.87``, ``inclusion r_in=5.49``: a probe's name in tables and figures."""
    p = _params(row)
    if row.get("growth") == "gaussian":
        return f"gaussian W={float(p['width']):g}"
    if row.get("growth") == "inclusion":
        return f"inclusion r_in={float(p['r_in']):g}"
    return "sphere"


PARAMETERS = (("kappa_r_out2", "odd_kappa_r_out2", None), ("theta", "odd_theta", "odd_theta_stderr"),
              ("nu", "odd_nu", "odd_nu_stderr"), ("elastic_nu", "elastic_nu", "elastic_nu_stderr"))


def _usable(kappa_r_out2: float, stderr: float) -> bool:
    """A fitted ``kappa r_out^2`` is a measurement when it has a finite error and lies in the searched range
    (``[0, KAPPA_HAT_MAX]``, :mod:`oddgrowth.analysis.fit.search`): a fit that ran past it (seen: 1e6 with no
    error) sits on a flat direction of the misfit, not at a screening length."""
    from ...analysis.fit.search import KAPPA_HAT_MAX

    return bool(math.isfinite(kappa_r_out2) and math.isfinite(stderr) and 0 <= kappa_r_out2 <= KAPPA_HAT_MAX)


def probe_table(rows: list[dict], out: str) -> list[dict]:
    """One entry per probe run (``rows`` of the probe study, status ok): packing, ``probe``, growth strength and
    the fitted parameters with their stderr (``kappa_r_out2_stderr`` from ``odd_kappa_stderr r_out^2``)."""
    table = []
    for r in rows:
        if r.get("status") != "ok":
            continue
        a = _load(out, r)
        r_out = float(a["r_out"])
        e = {"name": r["name"], "N": int(r["N"]), "pressure": float(r["pressure"]), "seed": int(r["seed"]),
             "probe": probe_label(r), "strength": growth_strength(run_field(a), r_out),
             "growth_to_overlap": _num(r, "growth_to_overlap"), "r_out": r_out}
        for name, key, err in PARAMETERS:
            e[name] = _num(r, key)
            e[name + "_stderr"] = _num(r, err) if err else _num(r, "odd_kappa_stderr") * r_out**2
        if r.get("growth") == "inclusion":  # its response at kappa = 0 is geometric: its fit does not measure nu
            e["nu"] = e["nu_stderr"] = e["elastic_nu"] = e["elastic_nu_stderr"] = math.nan
        e["usable"] = _usable(e["kappa_r_out2"], e["kappa_r_out2_stderr"])
        table.append(e)
    return sorted(table, key=lambda e: (e["N"], -e["pressure"], e["seed"], e["probe"]))


def probe_consistency(table: list[dict]) -> list[dict]:
    """Per ``(N, pressure)`` and parameter: do the probes of one packing give the same value?

    For each packing, ``chi2 = sum_i (x_i - xbar)^2 / sigma_i^2`` over its probes with a finite value and stderr
    (``xbar`` the inverse-variance mean), ``k - 1`` degrees of freedom; summed over the packings, ``p`` from the
    chi-square distribution.  ``agree``: ``p > CONSISTENCY_LEVEL``.  Only fits whose ``kappa r_out^2`` is a
    measurement (:func:`_usable`) and whose parameter has a finite error enter, and ``theta`` is compared as an
    angle (modulo ``2 pi``).  The errors are the fits' (sector bootstrap); the probes of one packing share its
    disorder, so their errors are correlated, which a test treating them as independent does not know: read ``p``
    as a guide, not as a calibrated level.  The inclusion's ``nu`` is not constrained by its fit (its response at
    ``kappa = 0`` is geometric): :func:`probe_table` leaves its ``nu`` out.  Also
    ``by_probe``: each probe's mean over packings and its standard error (NaN for one packing)."""
    by: dict[tuple, list[dict]] = defaultdict(list)
    for e in table:
        by[(e["N"], e["pressure"])].append(e)
    out = []
    for (n, p), entries in sorted(by.items(), key=lambda kv: (kv[0][0], -kv[0][1])):
        for name, _key, _err in PARAMETERS:
            chi2, dof = 0.0, 0
            packings: dict[int, list[dict]] = defaultdict(list)
            for e in entries:
                packings[e["seed"]].append(e)
            for members in packings.values():
                ok = [(e[name], e[name + "_stderr"]) for e in members if e["usable"]
                      and math.isfinite(e[name]) and math.isfinite(e[name + "_stderr"]) and e[name + "_stderr"] > 0]
                if len(ok) < 2:
                    continue
                x, s = np.array(ok).T
                if name == "theta":  # an angle: each value within pi of the first (theta and theta - 2 pi agree)
                    x = x[0] + np.remainder(x - x[0] + math.pi, 2 * math.pi) - math.pi
                w = 1.0 / s**2
                xbar = float(np.sum(w * x) / np.sum(w))
                chi2 += float(np.sum(w * (x - xbar) ** 2))
                dof += len(ok) - 1
            by_probe = {}
            for probe in sorted({e["probe"] for e in entries}):
                values = [e[name] for e in entries if e["probe"] == probe and e["usable"] and math.isfinite(e[name])
                          and math.isfinite(e[name + "_stderr"])]
                if name == "theta" and values:  # circular mean of an angle
                    values = [values[0] + math.remainder(v - values[0], 2 * math.pi) for v in values]
                by_probe[probe] = {"mean": float(np.mean(values)) if values else math.nan,
                                   "stderr": float(np.std(values, ddof=1) / math.sqrt(len(values)))
                                   if len(values) > 1 else math.nan, "n": len(values)}
            pval = float(stats.chi2.sf(chi2, dof)) if dof else math.nan
            out.append({"N": n, "pressure": p, "parameter": name, "chi2": chi2, "dof": dof, "p_value": pval,
                        "agree": (bool(pval > CONSISTENCY_LEVEL) if dof else None), "by_probe": by_probe})
    return out


def moduli_table(rows: list[dict], out: str, linear: list[dict], strengths: dict[float, dict]) -> list[dict]:
    """Per packing of the linear study: its moduli (``B``, ``G``, ``nu`` and errors, of the state before growth)
    beside the fitted elastic ``nu`` at the probe strength and at the paper's (``E = 1``), per exponent; at
    ``a = 1/4`` also ``2 nu_fit + 1``."""
    from ...numerics.md.moduli import moduli
    from ...paper_figs.convention import unmapped

    first: dict[tuple, dict] = {}
    for r in rows:
        if r.get("status") == "ok":
            first.setdefault(_packing(r), r)
    table = []
    for key in sorted(first, key=lambda k: (k[0], -k[1], k[2])):
        a = _load(out, first[key])
        m = moduli(a["positions_before"], a["radii_before"], float(a["r_out"]))
        e = {"N": key[0], "pressure": key[1], "seed": key[2], "B": m.B, "B_err": m.B_err, "G": m.G, "G_err": m.G_err,
             "nu": m.nu, "nu_err": m.nu_err, "moduli_warnings": list(m.warnings)}
        s_probe = strengths.get(key[1], {}).get("strength", math.nan)
        for entry in linear:
            if (entry["N"], entry["pressure"], entry["seed"]) != key or entry["series"] != "amplitude":
                continue
            tag = f"a{entry['growth_exponent']:g}"
            which = ("probe" if abs(entry["strength"] - s_probe) <= 1e-9 * s_probe
                     else "paper" if entry["amplitude"] == 1.0 else None)
            if which is None:
                continue
            nu_fit, err = entry["elastic_nu"], entry["elastic_nu_stderr"]
            if entry["growth_exponent"] != 0.5:
                # the growth-exponent map nu_fit = 2a(1 + nu) - 1 (oddgrowth derive) inverted; its slope 1/(2a)
                a = entry["growth_exponent"]
                nu_fit, err = unmapped(nu_fit, a), err / (2.0 * a)
            e[f"elastic_nu_{which}_{tag}"] = nu_fit
            e[f"elastic_nu_{which}_{tag}_stderr"] = err
        table.append(e)
    return table


def _tangential_ratio(a: dict) -> float:
    """rms ``d_theta(r)`` over rms ``d_r(r)`` of a run's angle-averaged profiles (default bins)."""
    from ...analysis.data.profiles import radial_components, radial_profile

    r_out = float(a["r_out"])
    p = radial_profile(radial_components(a["positions_before"], a["positions_after"], a["center"], r_out), r_out)
    return float(np.linalg.norm(p.d_theta) / np.linalg.norm(p.d_r))


def size_table(rows: list[dict], out: str) -> list[dict]:
    """Per run of the size study (status ok): ``N``, ``pressure``, ``seed``, ``r_out``, the mean grain diameter,
    the fitted ``kappa`` (grain units), ``kappa r_out^2``, the screening length ``1/sqrt(kappa)`` in grain
    diameters (``inf`` for ``kappa <= 0``) and ``tangential_ratio`` (rms ``d_theta`` / rms ``d_r`` of the profiles)
    and the fit's magnitude test ``tangential_magnitude_p``."""
    table = []
    for r in rows:
        if r.get("status") != "ok":
            continue
        a = _load(out, r)
        diameter = 2.0 * float(np.mean(a["radii_before"]))
        kappa = _num(r, "odd_kappa")
        table.append({"name": r["name"], "N": int(r["N"]), "pressure": float(r["pressure"]), "seed": int(r["seed"]),
                      "r_out": float(a["r_out"]), "diameter": diameter, "kappa": kappa,
                      "kappa_stderr": _num(r, "odd_kappa_stderr"), "kappa_r_out2": _num(r, "odd_kappa_r_out2"),
                      "usable": _usable(_num(r, "odd_kappa_r_out2"), _num(r, "odd_kappa_stderr")),
                      "screening_length": (1.0 / math.sqrt(kappa) / diameter if kappa > 0 else math.inf),
                      "tangential_ratio": _tangential_ratio(a), "odd_theta": _num(r, "odd_theta"),
                      "tangential_magnitude_p": _num(r, "tangential_magnitude_p")})
    return sorted(table, key=lambda e: (-e["pressure"], e["N"], e["seed"]))


#: The log-log slopes against N of two pictures, drawn beside the data.  Screening length: a length fixed in grain
#: units (dipole screening with a material constant) has slope 0; a fitted length that scales with the disk,
#: ``l ~ r_out ~ N^(1/2)`` (``kappa r_out^2`` independent of N: no intrinsic length), slope 1/2.  Tangential
#: ratio (rms ``d_theta`` over rms ``d_r`` of the ring averages): a response of the material's own handedness
#: keeps it of order one (slope 0, up to how ``kappa r_out^2`` changes); disorder alone averages out over the
#: grains of a ring, as ``1/sqrt(grains per bin) ~ N^(-1/2)`` when the non-affine displacements are correlated
#: over the disk, faster when they are correlated over a few grains: slope -1/2 is the slowest decay disorder
#: gives.  These are scalings, not fits: with a few seeds per N they can exclude a picture, not prove one.
PREDICTED_SLOPES = {"screening_length": {"dipole screening": 0.0, "no intrinsic length": 0.5},
                    "tangential_ratio": {"odd response": 0.0, "disorder only": -0.5}}


def size_trends(table: list[dict]) -> list[dict]:
    """Per pressure and quantity (``screening_length``, ``tangential_ratio``): the least-squares slope of
    ``log quantity`` against ``log N`` over every run with a finite positive value (stderr from the fit), and how
    many standard errors it is from each predicted slope (:data:`PREDICTED_SLOPES`).  Left out of the screening
    length: ``n_unusable`` runs whose ``kappa r_out^2`` is no measurement (:func:`_usable`: outside the searched
    range or without an error) and ``n_infinite`` runs with ``kappa <= 0`` (no screening length)."""
    out = []
    for p in sorted({e["pressure"] for e in table}, reverse=True):
        entries = [e for e in table if e["pressure"] == p]
        for quantity, predictions in PREDICTED_SLOPES.items():
            kept = [e for e in entries if quantity != "screening_length" or e.get("usable", True)]
            ok = [(e["N"], e[quantity]) for e in kept if math.isfinite(e[quantity]) and e[quantity] > 0]
            res = {"pressure": p, "quantity": quantity, "n": len(ok), "n_unusable": len(entries) - len(kept),
                   "n_infinite": len(kept) - len(ok),
                   "sizes": sorted({n for n, _ in ok}), "slope": math.nan, "slope_stderr": math.nan,
                   "z_from": {}}
            if len({n for n, _ in ok}) >= 2 and len(ok) >= 3:
                x, y = np.log(np.array(ok, dtype=float)).T
                fit = stats.linregress(x, y)
                res["slope"], res["slope_stderr"] = float(fit.slope), float(fit.stderr)
                res["z_from"] = {k: (float(fit.slope) - v) / float(fit.stderr) if fit.stderr > 0 else math.nan
                                 for k, v in predictions.items()}
            out.append(res)
    return out
