"""The regime map's figures, from the document of ``regime_map.json`` (and, for the collapse, the run files).

- ``linear.png``: (a) ``d_r(r) / s`` of the amplitude series of one packing per pressure (the collapse);
  (b) the profile deviation, (c) the contacts changed and (d) the pressure change against the growth-to-overlap
  ratio, every run of the linear study.
- ``parameters.png``: the fitted ``kappa r_out^2``, ``theta``, odd and elastic ``nu`` against the growth strength,
  with the packings' own ``nu`` from their moduli.
- ``probes.png``: the fitted parameters per probe and pressure (mean and standard error over seeds).
- ``size.png``: the screening length in grain diameters and the tangential ratio against ``N``, with the slopes of
  the two pictures (:data:`~.tables.PREDICTED_SLOPES`) drawn through the smallest ``N``'s mean.
"""

from __future__ import annotations

import math
import os

import numpy as np

from ...paper_figs.fig1 import save
from .tables import PREDICTED_SLOPES, PROFILE_TOLERANCE

__all__ = ["draw"]


def _collapse_curves(out: str, doc: dict):
    """Per pressure: ``[(strength, r/r_out, d_r/s)]`` of the first seed's amplitude series at exponent 1/2."""
    from ...analysis.data.profiles import radial_components, radial_profile

    curves: dict[float, list] = {}
    n0 = doc["config"]["linear_N"][0]
    seed = min(doc["config"]["seeds"])
    for e in doc["linear"]:
        if e["series"] != "amplitude" or e["N"] != n0 or e["seed"] != seed or e["growth_exponent"] != 0.5:
            continue
        path = os.path.join(out, "runs", e["name"] + ".npz")
        if not os.path.exists(path):
            continue
        with np.load(path, allow_pickle=False) as z:
            r_out = float(z["r_out"])
            p = radial_profile(radial_components(z["positions_before"], z["positions_after"], z["center"], r_out),
                               r_out)
        curves.setdefault(e["pressure"], []).append((e["strength"], p.r / r_out, p.d_r / e["strength"]))
    return curves


def _linear_figure(path: str, out: str, doc: dict) -> str:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 7.6), layout="constrained")
    axes = fig.subplots(2, 2)
    curves = _collapse_curves(out, doc)
    ax = axes[0, 0]
    styles = ["-", "--", "-.", ":"]
    for i, (p, cs) in enumerate(sorted(curves.items(), reverse=True)):
        for j, (s, x, y) in enumerate(sorted(cs)):
            ax.plot(x, y, styles[j % 4], color=f"C{i}", lw=1.2, label=f"P = {p:g}, s = {s:.2g}")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set(xlabel="r / r_out", ylabel="d_r / s  (s = max|phi - 1|)", title="(a) response per unit growth strength")
    ax.legend(fontsize=6, ncol=2)
    pressures = sorted({e["pressure"] for e in doc["linear"]}, reverse=True)
    for ax, key, label, scale in ((axes[0, 1], "profile_deviation", "profile deviation from smallest strength", 1),
                                  (axes[1, 0], "contacts_changed", "contacts changed (%)", 100),
                                  (axes[1, 1], "pressure_change", "pressure change on growth (%)", 100)):
        for i, p in enumerate(pressures):
            pts = [e for e in doc["linear"] if e["pressure"] == p and e["strength"] != 0
                   and e["name"] != e["reference"] and math.isfinite(e["growth_to_overlap"])]
            for a, marker in ((0.5, "o"), (0.25, "s")):
                g = [e for e in pts if e["growth_exponent"] == a]
                if g:
                    ax.plot([e["growth_to_overlap"] for e in g], [scale * e[key] for e in g], marker, color=f"C{i}",
                            ms=4, alpha=0.75, ls="none", label=f"P = {p:g}, a = {a:g}")
        ax.set_xscale("log")
        ax.axvline(1.0, color="0.5", lw=0.8, ls=":")
        ax.set(xlabel="growth-to-overlap ratio (largest radius change / mean overlap)", ylabel=label)
    axes[0, 1].set_yscale("log")
    axes[0, 1].axhline(PROFILE_TOLERANCE, color="k", lw=0.8, ls="--")
    axes[0, 1].set_title(f"(b) linear below the dashed line ({PROFILE_TOLERANCE:.0%})")
    axes[1, 0].set_yscale("symlog", linthresh=0.01)
    axes[1, 0].set_title("(c) the contact network")
    axes[1, 1].set_title("(d) the pressure")
    axes[0, 1].legend(fontsize=6)
    return save(fig, path)


def _parameters_figure(path: str, doc: dict) -> str:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 7.2), layout="constrained")
    axes = fig.subplots(2, 2).ravel()
    entries = [e for e in doc["linear"] if e["series"] == "amplitude" and e["growth_exponent"] == 0.5]
    pressures = sorted({e["pressure"] for e in entries}, reverse=True)
    keys = (("odd_kappa_r_out2", "kappa r_out^2 (odd fit)"), ("odd_theta", "theta (odd fit)"),
            ("odd_nu", "nu (odd fit)"), ("elastic_nu", "nu (elastic fit)"))
    for ax, (key, label) in zip(axes, keys, strict=True):
        for i, p in enumerate(pressures):
            for seed in sorted({e["seed"] for e in entries}):
                g = sorted((e for e in entries if e["pressure"] == p and e["seed"] == seed),
                           key=lambda e: e["strength"])
                ax.plot([e["strength"] for e in g], [e[key] for e in g], "o-", color=f"C{i}", ms=3, lw=0.8,
                        alpha=0.8, label=f"P = {p:g}" if seed == min(e["seed"] for e in entries) else None)
        for r in doc["linear_ranges"]:
            if r["growth_exponent"] == 0.5 and math.isfinite(r["linear_strength"]):
                ax.axvline(r["linear_strength"], color=f"C{pressures.index(r['pressure'])}", lw=0.8, ls=":")
        ax.set_xscale("log")
        ax.set(xlabel="growth strength s = max|phi - 1|", ylabel=label)
    axes[0].set_yscale("symlog", linthresh=1.0)
    for i, p in enumerate(pressures):
        nus = [m["nu"] for m in doc["moduli"] if m["pressure"] == p and math.isfinite(m["nu"])]
        if nus:
            for ax in axes[2:]:
                ax.axhline(float(np.mean(nus)), color=f"C{i}", lw=1.5, ls="--", alpha=0.6)
    axes[3].set_title("dashed: nu from the packings' own moduli; dotted: end of the linear range", fontsize=8)
    axes[0].legend(fontsize=7)
    return save(fig, path)


def _probes_figure(path: str, doc: dict) -> str:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 3.8), layout="constrained")
    names = ("kappa_r_out2", "theta", "nu", "elastic_nu")
    axes = fig.subplots(1, len(names))
    for ax, name in zip(axes, names, strict=True):
        rows = [c for c in doc["probe_consistency"] if c["parameter"] == name]
        probes = sorted({k for c in rows for k in c["by_probe"]})
        for i, c in enumerate(rows):
            x = np.arange(len(probes)) + 0.12 * i
            y = [c["by_probe"].get(k, {}).get("mean", math.nan) for k in probes]
            err = [c["by_probe"].get(k, {}).get("stderr", math.nan) for k in probes]
            err = [0 if not math.isfinite(v) else v for v in err]
            ax.errorbar(x, y, yerr=err, fmt="o", color=f"C{i}", ms=4, capsize=2,
                        label=f"N = {c['N']}, P = {c['pressure']:g} (p = {c['p_value']:.2g})")
        ax.set_xticks(np.arange(len(probes)), probes, rotation=30, ha="right", fontsize=7)
        ax.set_title(name, fontsize=9)
        if name == "kappa_r_out2":
            ax.set_yscale("symlog", linthresh=1.0)
        ax.legend(fontsize=6)
    return save(fig, path)


def _size_figure(path: str, doc: dict) -> str:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4.2), layout="constrained")
    axes = fig.subplots(1, 2)
    size = doc["size"]
    pressures = sorted({e["pressure"] for e in size}, reverse=True)
    for ax, quantity, label in ((axes[0], "screening_length", "screening length 1/sqrt(kappa) (grain diameters)"),
                                (axes[1], "tangential_ratio", "rms d_theta / rms d_r")):
        for i, p in enumerate(pressures):
            g = [e for e in size if e["pressure"] == p and math.isfinite(e[quantity]) and e[quantity] > 0]
            if not g:
                continue
            ax.plot([e["N"] for e in g], [e[quantity] for e in g], "o", color=f"C{i}", ms=5, label=f"P = {p:g}")
            n0 = min(e["N"] for e in g)
            y0 = float(np.exp(np.mean([math.log(e[quantity]) for e in g if e["N"] == n0])))
            ns = np.array(sorted({e["N"] for e in g}), dtype=float)
            for (name, slope), style in zip(PREDICTED_SLOPES[quantity].items(), ("--", ":"), strict=True):
                ax.plot(ns, y0 * (ns / n0) ** slope, style, color=f"C{i}", lw=1,
                        label=f"{name} (slope {slope:g})" if i == 0 else None)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set(xlabel="N (grains)", ylabel=label)
        ax.legend(fontsize=7)
    return save(fig, path)


def draw(out: str, doc: dict) -> list[str]:
    """Write the four figures into ``out``; their paths."""
    return [_linear_figure(os.path.join(out, "linear.png"), out, doc),
            _parameters_figure(os.path.join(out, "parameters.png"), doc),
            _probes_figure(os.path.join(out, "probes.png"), doc),
            _size_figure(os.path.join(out, "size.png"), doc)]
