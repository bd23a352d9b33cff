"""``regime_map.md``: the regime map's findings first, then its tables (from the document of ``regime_map.json``)."""

from __future__ import annotations

import math

__all__ = ["markdown"]


def _g(x, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return f"{x:.{digits}g}"


def _pm(x, err, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{_g(x, digits)} ± {_g(err, 2)}"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header), *("| " + " | ".join(r) + " |" for r in rows)]


def linear_lines(doc: dict) -> list[str]:
    lines = []
    for r in doc["linear_ranges"]:
        where = f"N = {r['N']}, P = {r['pressure']:g}, a = {r['growth_exponent']:g}"
        if math.isnan(r["linear_strength"]):
            lines.append(f"- {where}: **no linear range down to the smallest strength scanned** "
                         f"({_g(r['smallest_strength'])}); the next one deviates by "
                         f"{_g(100 * r['nonlinear_profile_deviation'], 2)} %.")
            continue
        models = ", ".join(f"{n} {m}" for m, n in r.get("linear_models", {}).items())
        text = (f"- {where}: linear up to strength {_g(r['linear_strength'])} (E = {_g(r['linear_amplitude'])} of the "
                f"paper's field; growth/overlap {_g(r['linear_growth_to_overlap'], 2)}, contacts changed "
                f"{_g(100 * r['linear_contacts_changed'], 2)} %; preferred models there"
                + (" (calibrated odd-versus-even test)" if r.get("models_calibrated") else
                   " (**uncalibrated**: odd cannot be preferred)") + f": {models})")
        if math.isnan(r["first_nonlinear_strength"]):
            text += "; every strength scanned collapses."
        else:
            text += (f"; at {_g(r['first_nonlinear_strength'])} (growth/overlap "
                     f"{_g(r['nonlinear_growth_to_overlap'], 2)}) the profile deviates by "
                     f"{_g(100 * r['nonlinear_profile_deviation'], 2)} % and "
                     f"{_g(100 * r['nonlinear_contacts_changed'], 2)} % of contacts change.")
        lines.append(text)
    return lines


def markdown(doc: dict) -> str:
    """The Markdown of ``regime_map.md``."""
    cfg = doc["config"]
    out = ["# Regime map of the granular response to growth", "",
           f"Mode `{cfg['mode']}`: N = {', '.join(map(str, cfg['linear_N']))} (linear and probe studies), seeds "
           f"{', '.join(map(str, cfg['seeds']))}, pressures {', '.join(f'{p:g}' for p in cfg['pressures'])}; sizes "
           f"{', '.join(map(str, cfg['sizes']))} at P = {', '.join(f'{p:g}' for p in cfg['size_pressures'])}. "
           f"Runs: {doc['runs']['total']} ({len(doc['runs']['failed'])} failed).", "",
           "## 1. Linear range (response per unit growth strength against the smallest strength's)", "",
           *linear_lines(doc), ""]
    out += _table(["N", "P", "a", "series", "E", "R/r_out", "strength", "growth/overlap", "dP/P", "contacts changed",
                   "profile dev.", "disk dev.", "kappa r_out^2", "theta", "nu (odd)", "nu (elastic)",
                   "calibrated model (p odd vs even)"],
                  [[str(e["N"]), _g(e["pressure"]), _g(e["growth_exponent"]), e["series"], _g(e["amplitude"]),
                    _g(e["R_ratio"]), _g(e["strength"]), _g(e["growth_to_overlap"], 2), _g(e["pressure_change"], 2),
                    _g(e["contacts_changed"], 2), _g(e["profile_deviation"], 2), _g(e["disk_deviation"], 2),
                    _g(e["odd_kappa_r_out2"]), _g(e["odd_theta"], 2), _g(e["odd_nu"]), _g(e["elastic_nu"]),
                    f"{e['calibrated_model']} ({_g(e['calibrated_odd_vs_even_p'], 2)})" if e.get("calibrated_model")
                    else "-"]
                   for e in doc["linear"] if e["seed"] == min(cfg["seeds"])])
    out += ["", "(First seed shown; every seed is in linear.csv.)", "",
            "## 2. Probe independence (same packings, each probe at the pressure's linear strength)", ""]
    for p, s in doc["probe_strengths"].items():
        out.append(f"- P = {p}: strength {_g(s['strength'])}" + ("" if s["linear"] else
                                                                  " (**not shown linear**: the smallest scanned)"))
    out.append("")
    out += _table(["N", "P", "parameter", "chi2 / dof", "p", "probes agree", "per probe (mean ± s.e. over seeds)"],
                  [[str(c["N"]), _g(c["pressure"]), c["parameter"], f"{_g(c['chi2'])} / {c['dof']}",
                    _g(c["p_value"], 2), {True: "yes", False: "**no**", None: "-"}[c["agree"]],
                    "; ".join(f"{k}: {_pm(v['mean'], v['stderr'])}" for k, v in c["by_probe"].items())]
                   for c in doc["probe_consistency"]])
    out += ["", "## 3. Independent moduli against the fitted elastic nu", ""]
    mkeys = sorted({k for e in doc["moduli"] for k in e if k.startswith("elastic_nu_") and not k.endswith("stderr")})
    out += _table(["N", "P", "seed", "B", "G", "nu (moduli)", *[k.replace("elastic_nu_", "fit ") for k in mkeys]],
                  [[str(e["N"]), _g(e["pressure"]), str(e["seed"]), _pm(e["B"], e["B_err"]), _pm(e["G"], e["G_err"]),
                    _pm(e["nu"], e["nu_err"]), *[_pm(e.get(k, math.nan), e.get(k + "_stderr", math.nan))
                                                 for k in mkeys]] for e in doc["moduli"]])
    out += ["", "(fit probe_a0.25: 2 nu_fit + 1 of the a = 1/4 fit, the Poisson ratio the map nu_fit = (nu - 1)/2 "
            "gives back.)", "", "## 4. System size", ""]
    for t in doc["size_trends"]:
        z = ", ".join(f"{_g(v, 2)} s.e. from {k}" for k, v in t["z_from"].items())
        out.append(f"- P = {t['pressure']:g}, {t['quantity']}: slope d log / d log N = "
                   f"{_pm(t['slope'], t['slope_stderr'])} over {t['n']} runs (N = "
                   f"{', '.join(map(str, t['sizes']))}; {t.get('n_unusable', 0)} fits outside the searched kappa "
                   f"range and "
                   f"{t['n_infinite']} with kappa <= 0 left out)" +
                   (f"; {z}." if z else "."))
    out.append("")
    out += _table(["N", "P", "seed", "r_out", "kappa r_out^2", "screening length / diameter", "tangential ratio",
                   "magnitude p"],
                  [[str(e["N"]), _g(e["pressure"]), str(e["seed"]), _g(e["r_out"]), _g(e["kappa_r_out2"]),
                    _g(e["screening_length"]), _g(e["tangential_ratio"], 2), _g(e["tangential_magnitude_p"], 2)]
                   for e in doc["size"]])
    out.append("")
    return "\n".join(out)
