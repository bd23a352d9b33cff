# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 6. Is this response odd, and when? A regime map of the growth response
#
# Notebooks 3 and 5 fitted $(\kappa, \theta, \nu)$ to one packing's response to growth. Before those numbers can
# be read as *material constants*, and before $\theta \neq 0, \pi$ can be read as chirality, three conditions
# have to hold:
#
# 1. **linear response**: the theory is linear in the growth $\phi - 1$, so the measured displacement per unit
#    growth must not depend on how hard the packing is pushed;
# 2. **probe independence**: a material constant must come out the same whatever shape of growth field probes it;
# 3. **a length of the material**: a screening length $\ell = 1/\sqrt{\kappa}$ that belongs to the material stays
#    fixed in grain diameters as the system grows; one set by the container grows with it.
#
# `oddgrowth regime-map --quick` measures all three on jammed packings of Hertzian disks far above jamming
# ($P = 2$) and close to it ($P = 0.005$), and adds each packing's own Poisson ratio from its elastic moduli, an
# estimate that does not go through the model under test. This notebook reads the document that run wrote
# (`data/regime_map_quick.json`, the same as `docs/regime_map/quick/regime_map.json`) and asks what it says.
# Only one cell simulates (section 6.1, two packings of 300 grains, a few seconds), to show how the map's numbers
# are computed. Lengths are in the MD's units (grain radii 0.4-0.7).

# %%
import atexit
import json
import math
import shutil
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy import stats

from oddgrowth.analysis.data.linearity import (
    contact_changes,
    growth_strength,
    growth_to_overlap_of_run,
    response_collapse,
)
from oddgrowth.analysis.fit.search import KAPPA_HAT_MAX  # end of the searched kappa r_out^2 range
from oddgrowth.experiments.regime_map import MODES
from oddgrowth.experiments.regime_map.tables import PREDICTED_SLOPES, PROFILE_TOLERANCE
from oddgrowth.numerics.md import protocol
from oddgrowth.numerics.md.parameters import SimulationParameters
from oddgrowth.theory.growth import Sphere

#: the folder of this notebook (its stored inputs are in data/ beside it): the script's own when run as
#: `python notebooks/06_regime_map.py` from anywhere, else the kernel's working directory (Jupyter starts it there)
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
#: the document `oddgrowth regime-map --quick --out DIR` wrote as DIR/regime_map.json
DOCUMENT = HERE / "data" / "regime_map_quick.json"


def _nan(x):
    """The document with JSON's null (how the strict writer stores NaN: no value) back as NaN."""
    if isinstance(x, dict):
        return {k: _nan(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_nan(v) for v in x]
    return math.nan if x is None else x


def g(x, digits=3):
    """``x`` to ``digits`` significant digits, ``-`` for NaN."""
    return "-" if not math.isfinite(x) else f"{x:.{digits}g}"


def pm(x, err, digits=3):
    """``x +- err`` as text."""
    return f"{g(x, digits)} +- {g(err, 2)}"


doc = _nan(json.loads(DOCUMENT.read_text()))
cfg = doc["config"]
#: the growth strength s = max |phi - 1| of the paper's field (the sphere at R = 6 r_out): the scaled sphere of
#: amplitude E has s = E * S_PAPER
S_PAPER = growth_strength(Sphere(6.0), 1.0)
print(f"mode {cfg['mode']}: linear and probe studies at N = {cfg['linear_N']}, seeds {cfg['seeds']}, pressures "
      f"{cfg['pressures']}; amplitudes E = {cfg['amplitudes']} of the paper's field; growth exponents "
      f"{cfg['growth_exponents']}; size study N = {cfg['sizes']} at P = {cfg['size_pressures']}")
print(f"runs: {doc['runs']['total']}, failed: {len(doc['runs']['failed'])}")
print(f"growth strength of the paper's field s = max|phi - 1| = {S_PAPER:.3g}; E = 0.001 ... 1 spans "
      f"s = {min(cfg['amplitudes']) * S_PAPER:.2g} ... {max(cfg['amplitudes']) * S_PAPER:.2g}")

# %% [markdown]
# ## 6.1 Linear response: does $d/s$ collapse?
#
# The growth field $\phi(r)$ changes each disk's radius by the factor $\phi^a$ (here $a = 1/2$, the printed PDE's,
# and $a = 1/4$, the authors' script's). Its size is the **growth strength** $s = \max_r|\phi - 1|$; the paper's
# sphere at $R = 6\,r_\mathrm{out}$ has the strength printed above, and the scaled sphere
# $\phi = 1 + E(\phi_\mathrm{sphere} - 1)$ has $E$ times it. A linear response is proportional to $s$, so the
# runs of one packing at several $E$ give the same **response per unit strength** $d/s$. The map measures how far
# each run's angle-averaged radial profile $d_r(r)/s$ (what the theory is fitted to) is from the smallest
# strength's, as a relative rms deviation, and calls a run linear when it is within `PROFILE_TOLERANCE`. The
# **linear range** of a pressure is the largest strength up to which every seed collapses.
#
# Why it can fail: a jammed packing holds its contacts by overlaps. The **growth-to-overlap ratio** is the largest
# imposed radius change over the mean contact overlap of the packing before growth. When it approaches 1, growth
# alone opens and closes contacts, and the packing rearranges. Near jamming the overlaps are small (the pressure
# is carried by barely compressed contacts), so the same growth is a much larger push.

# %%
print(f"tolerance on the profile deviation: {PROFILE_TOLERANCE:.0%}")
for r in doc["linear_ranges"]:
    where = f"P = {r['pressure']:g}, a = {r['growth_exponent']:g} (N = {r['N']}, {r['seeds']} seeds)"
    if math.isnan(r["linear_strength"]):
        smallest = [e["growth_to_overlap"] for e in doc["linear"] if e["series"] == "amplitude"
                    and (e["pressure"], e["growth_exponent"]) == (r["pressure"], r["growth_exponent"])
                    and e["strength"] == r["smallest_strength"]]
        print(f"{where}: NO linear range: the smallest strength s = {r['smallest_strength']:.2g} (E = "
              f"{r['smallest_strength'] / S_PAPER:.2g}, growth/overlap {np.mean(smallest):.2g}) is the reference, and "
              f"the next, s = {r['first_nonlinear_strength']:.2g} (growth/overlap "
              f"{r['nonlinear_growth_to_overlap']:.2g}), already deviates by {r['nonlinear_profile_deviation']:.0%} "
              f"with {r['nonlinear_contacts_changed']:.2%} of contacts changed")
    else:
        print(f"{where}: linear up to s = {r['linear_strength']:.2g} (E = {r['linear_amplitude']:g}; growth/overlap "
              f"{r['linear_growth_to_overlap']:.2g}, profile deviation <= {r['linear_profile_deviation']:.1%}, "
              f"contacts changed {r['linear_contacts_changed']:.2%}); at s = {r['first_nonlinear_strength']:.2g} "
              f"(growth/overlap {r['nonlinear_growth_to_overlap']:.2g}) the profile deviates by up to "
              f"{r['nonlinear_profile_deviation']:.0%} and {r['nonlinear_contacts_changed']:.1%} of contacts change")
print("\nthe paper's amplitude (E = 1, R = 6 r_out), seed by seed:")
for e in doc["linear"]:
    if e["series"] == "amplitude" and e["amplitude"] == 1.0:
        print(f"  P = {e['pressure']:5g}, a = {e['growth_exponent']:4g}, seed {e['seed']}: growth/overlap "
              f"{e['growth_to_overlap']:.2g}, profile deviation {e['profile_deviation']:.1%}, contacts changed "
              f"{e['contacts_changed']:.1%}, pressure change on growth {e['pressure_change']:+.2%}")
print("\npressure change per unit strength, dP / (P s), along the amplitude series (P = 2, a = 1/2):")
for seed in cfg["seeds"]:
    es = sorted((e for e in doc["linear"] if e["pressure"] == 2.0 and e["growth_exponent"] == 0.5
                 and e["series"] == "amplitude" and e["seed"] == seed), key=lambda e: e["strength"])
    print(f"  seed {seed}: " + ", ".join(f"E = {e['amplitude']:g}: {e['pressure_change'] / e['strength']:+.2f}"
                                         for e in es)
          + f"  (dP/P from {es[0]['pressure_change']:.1e} to {es[-2]['pressure_change']:.1e} below E = 1)")

# %% [markdown]
# Every run of the scan (both seeds, both exponents, the amplitude series and the paper's sphere at
# $R/r_\mathrm{out} = 24$, a weaker push of nearly the same shape, against which the paper's sphere is compared
# in the curvature series), against its growth-to-overlap ratio. The reference runs (deviation 0 by definition)
# are left out of the left panel.

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for i, p in enumerate(sorted(cfg["pressures"], reverse=True)):
    for a, marker in ((0.5, "o"), (0.25, "s")):
        es = [e for e in doc["linear"] if e["pressure"] == p and e["growth_exponent"] == a]
        moved = [e for e in es if e["name"] != e["reference"]]
        label = f"P = {p:g}, a = {a:g}"
        axes[0].plot([e["growth_to_overlap"] for e in moved], [e["profile_deviation"] for e in moved], marker,
                     color=f"C{i}", alpha=0.75, ms=5, ls="none", label=label)
        axes[1].plot([e["growth_to_overlap"] for e in es], [100 * e["contacts_changed"] for e in es], marker,
                     color=f"C{i}", alpha=0.75, ms=5, ls="none", label=label)
axes[0].axhline(PROFILE_TOLERANCE, color="k", ls="--", lw=0.8)
axes[0].text(2e-3, PROFILE_TOLERANCE * 0.8, f"tolerance {PROFILE_TOLERANCE:.0%}", fontsize=8, va="top")
axes[0].set(xscale="log", yscale="log", xlabel="growth-to-overlap ratio", ylabel="profile deviation of $d_r/s$",
            title="(a) collapse of the response per unit strength")
axes[1].set(xscale="log", xlabel="growth-to-overlap ratio", ylabel="contacts changed (%)",
            title="(b) the contact network")
axes[1].set_yscale("symlog", linthresh=0.01)  # linear through 0 (no contact changed), logarithmic above
axes[1].set_ylim(bottom=0)
for ax in axes:
    ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
axes[0].legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# Read the two pressures apart:
#
# * **$P = 2$** is linear up to $E = 0.1$ ($s = 7 \times 10^{-4}$), where the largest radius change is about 2 % of
#   a mean overlap ($a = 1/2$). The paper's own amplitude, ten times stronger, is outside on seed 1 (the profile
#   deviates by 26 % and 5.3 % of the contacts change; the pressure, which rose in proportion to $s$ below,
#   $dP/(Ps) = +0.52$, falls) and at the edge of the tolerance on seed 2 (5.3 %). So even far above jamming the
#   paper's amplitude is not safely linear at $N = 2000$. (Seed 2's pressure change per unit strength is not
#   constant even where its profile collapses: there its relative pressure changes are $10^{-7}$ to $10^{-5}$
#   (printed), and the pressure is a less robust witness than the profile.)
# * **$P = 0.005$** has no linear range at all: the smallest strength scanned ($E = 0.001$, growth-to-overlap
#   below 1 %) is only the reference, and ten times more already moves the profile by 14 % ($a = 1/4$) to 22 %
#   ($a = 1/2$), with well under 1 % of the contacts changed. The growth is far too small to open contacts by
#   itself; the packing near jamming responds non-linearly through its soft, collective modes. Whether the
#   smallest strength is itself linear the scan cannot tell (it has nothing smaller to compare with). At the
#   paper's amplitude the growth is several mean overlaps, a tenth to a quarter of the contacts change, and on
#   seed 2 ($a = 1/2$) the pressure all but vanishes: the packing unjams.
#
# ### How one row of that table is made
#
# The same functions the map uses, on two small packings (300 grains, one at each pressure): jam, grow the scaled
# sphere at $E = 0.01$ (the reference), then from the same relaxed packing at $E = 0.1$ and $E = 1$.
# `response_collapse` compares $d/s$ with the reference's (per disk and as the radial profile) and
# `contact_changes` counts the contacts opened and formed.

# %%
workdir = Path(tempfile.mkdtemp(prefix="oddgrowth_nb06_"))
atexit.register(shutil.rmtree, workdir, ignore_errors=True)  # removed when the kernel (or the script) exits
N_DEMO, DEMO_E = 300, (0.01, 0.1, 1.0)
start = time.perf_counter()
for p in cfg["pressures"]:
    ref = workdir / f"P{p:g}_E{DEMO_E[0]:g}.npz"
    protocol.simulate(SimulationParameters(N=N_DEMO, pressure=p, R_ratio=6.0,
                                           growth={"name": "sphere", "amplitude": DEMO_E[0]}),
                      ref, checkpoint_interval=None)
    with np.load(ref) as z:
        reference = dict(z)
    for E in DEMO_E[1:]:
        path = workdir / f"P{p:g}_E{E:g}.npz"
        protocol.simulate(SimulationParameters(N=N_DEMO, pressure=None, R_ratio=6.0,
                                               growth={"name": "sphere", "amplitude": E}),
                          path, initial=ref, checkpoint_interval=None)
        with np.load(path) as z:
            run = dict(z)
        c = response_collapse(reference, run)
        k = contact_changes(run["positions_before"], run["radii_before"], run["positions_after"], run["radii_after"])
        print(f"N = {N_DEMO}, P = {p:5g}, E = {E:4g}: growth/overlap {growth_to_overlap_of_run(run)['ratio_max']:.2g}, "
              f"profile deviation {c['profile_deviation']:.1%}, per-disk deviation {c['disk_deviation']:.0%}, "
              f"contacts {k['opened']} opened + {k['formed']} formed of {k['n_before']}")
print(f"({time.perf_counter() - start:.1f} s)")

# %% [markdown]
# The per-disk deviation is larger than the profile's in every case: the angle average removes much of the
# disorder, which is why the linear criterion is set on the profile the theory is fitted to.
# The small packings order the same way as the map's: at $P = 0.005$ a tenth of the paper's amplitude already
# moves the profile more than the full amplitude does at $P = 2$. (For this one small packing the paper's
# amplitude at $P = 2$ stays within the tolerance; the linear range is a property of the packing size too,
# which is why the map states it at its $N$.)
#
# ## 6.2 What a fit returns inside and outside the linear range
#
# Each run was fitted (as in notebook 3) with the **odd** model, $\kappa = |\kappa|$, $\theta$ with
# $\kappa_e = \kappa\cos\theta$, $\kappa_o = \kappa\sin\theta$, and $\nu$, and with the **elastic** model
# ($\kappa = 0$, $\nu$ only). $\theta = 0$ (or $\pi$) is even dipole screening; $\theta \neq 0, \pi$ is the odd,
# chiral response. The fitted parameters of the amplitude series ($a = 1/2$) against the strength:

# %%
series = sorted((e for e in doc["linear"] if e["series"] == "amplitude" and e["growth_exponent"] == 0.5),
                key=lambda e: (-e["pressure"], e["seed"], e["strength"]))
print(f"{'P':>6s} {'seed':>4s} {'E':>6s} {'linear':>6s} {'kappa r_out^2':>18s} {'theta':>20s} {'nu (odd)':>16s} "
      f"{'nu (elastic)':>16s}")
for e in series:
    kr2_err = e["odd_kappa_stderr"] * e["r_out"] ** 2
    print(f"{e['pressure']:6g} {e['seed']:4d} {e['amplitude']:6g} {e['collapses']!s:>6s} "
          f"{pm(e['odd_kappa_r_out2'], kr2_err):>18s} {pm(e['odd_theta'], e['odd_theta_stderr'], 2):>20s} "
          f"{pm(e['odd_nu'], e['odd_nu_stderr']):>16s} {pm(e['elastic_nu'], e['elastic_nu_stderr']):>16s}")

lin = {r["pressure"]: r for r in doc["linear_ranges"] if r["growth_exponent"] == 0.5}
inside = [e for e in series if e["pressure"] == 2.0 and e["strength"] <= lin[2.0]["linear_strength"] * (1 + 1e-9)]
for seed in cfg["seeds"]:
    es = [e for e in inside if e["seed"] == seed]
    k = [e["odd_kappa_r_out2"] for e in es]
    z = [abs(e["odd_theta"]) / e["odd_theta_stderr"] for e in es]
    nu = [e["elastic_nu"] for e in es]
    print(f"P = 2, seed {seed}, inside the linear range (E <= {lin[2.0]['linear_amplitude']:g}): kappa r_out^2 "
          f"{min(k):.3g} ... {max(k):.3g}, |theta| / stderr <= {max(z):.2g}, elastic nu {min(nu):.3g} ... "
          f"{max(nu):.3g}")
for e in series:
    if e["pressure"] == 2.0 and e["amplitude"] == 1.0:
        print(f"P = 2, seed {e['seed']}, the paper's E = 1: kappa r_out^2 = {e['odd_kappa_r_out2']:.3g}, odd nu = "
              f"{e['odd_nu']:.3g}, elastic nu = {e['elastic_nu']:.3g}")
low_runs = [e for e in series if e["pressure"] == 0.005 and e["strength"] == lin[0.005]["smallest_strength"]]
for e in low_runs:
    print(f"P = 0.005, seed {e['seed']}, smallest strength (E = {e['amplitude']:g}): theta = "
          f"{pm(e['odd_theta'], e['odd_theta_stderr'], 2)} ({abs(e['odd_theta']) / e['odd_theta_stderr']:.1f} "
          f"standard errors from 0), odd nu = {e['odd_nu']:.3g}")

# %%
fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
panels = (("odd_kappa_r_out2", None, r"$\kappa r_\mathrm{out}^2$"), ("odd_theta", "odd_theta_stderr", r"$\theta$"),
          ("odd_nu", "odd_nu_stderr", r"$\nu$ (odd model)"), ("elastic_nu", "elastic_nu_stderr", r"$\nu$ (elastic)"))
for ax, (key, err, label) in zip(axes, panels):
    for i, p in enumerate(sorted(cfg["pressures"], reverse=True)):
        for seed, marker in zip(cfg["seeds"], "os"):
            es = [e for e in series if e["pressure"] == p and e["seed"] == seed]
            x = np.array([e["strength"] for e in es]) * (1.08 if seed == 2 else 1.0)  # seeds side by side
            y = np.array([e[key] for e in es])
            yerr = (np.array([e["odd_kappa_stderr"] * e["r_out"] ** 2 for e in es]) if err is None
                    else np.array([e[err] for e in es]))
            ax.errorbar(x, y, np.nan_to_num(yerr), fmt=marker + "-", color=f"C{i}", ms=4, capsize=2, lw=0.8,
                        label=f"P = {p:g}, seed {seed}")
    ax.axvspan(min(e["strength"] for e in series) / 1.5, lin[2.0]["linear_strength"] * 1.2, color="C0", alpha=0.08)
    ax.set(xscale="log", xlabel="growth strength $s$", title=label)
axes[0].set_yscale("log")
axes[2].axhline(1.0, color="k", lw=0.8, ls=":")
axes[0].legend(fontsize=7)
fig.suptitle("fitted parameters against the push (a = 1/2); shaded: the linear range at P = 2", y=1.02)
fig.tight_layout()
plt.show()

# %% [markdown]
# Which model do the linear-range runs prefer? The map's own fits are made without null replicates (cheap), and
# without them the fit never prefers the odd model: an uncalibrated likelihood ratio claims nothing. So the map
# refits the runs at the linear strength with the calibrated odd-versus-even test (99 sector-bootstrap
# replicates under the even null, each refitted; the smallest possible $p$ is 0.01):

# %%
for e in doc["linear"]:
    if e.get("calibrated_model"):
        print(f"P = {e['pressure']:g}, a = {e['growth_exponent']:g}, seed {e['seed']}, E = {e['amplitude']:g}: "
              f"calibrated model {e['calibrated_model']:7s} (odd vs even p = {e['calibrated_odd_vs_even_p']:.2g}), "
              f"theta = {pm(e['odd_theta'], e['odd_theta_stderr'], 2)}, tangential magnitude p = "
              f"{e['tangential_magnitude_p']:.2g}")

# %% [markdown]
# Inside the linear range at $P = 2$ the fit is stable: on seed 1, $\kappa r_\mathrm{out}^2 \approx 8$ with
# $\theta$ within its error of 0 and elastic $\nu \approx 0.74$, the same at every strength: a screened but
# **even** response. Seed 2 is different: its tangential response is beyond what the sector-to-sector scatter
# allows, so the calibrated test prefers the **odd** model at both exponents, yet its $\theta$ is within its
# error of 0 ($\kappa r_\mathrm{out}^2 \approx 4.6$ with errors nearly as large). The odd model is needed
# here for a tangential response, not for a phase the data resolve. Mirror symmetry makes the sign of such a
# response random from packing to packing; whether it belongs to the material (the paper's spontaneous
# chirality) or to disorder correlated over more than one sector is what the size study (6.5) asks.
#
# At the paper's amplitude seed 1 jumps: $\kappa
# r_\mathrm{out}^2$ to several hundred and the odd model's $\nu$ to the bound 1 of the fitter. Nothing in the
# material changed; the fit is describing a rearranged packing with a linear theory. At $P = 0.005$ the
# parameters wander with the strength and between seeds, as expected of a response that is not linear anywhere
# in the scan. One of them is a warning: at the smallest strength seed 2 returns $\theta = 0.37 \pm 0.038$, about
# ten standard errors from 0, with $\nu$ at its bound, while seed 1 at the same strength gives $\theta$ within its
# error of 0. Read alone, that fit would be "chirality"; here it is a packing not shown to respond linearly, and
# its error is the sector bootstrap's, which knows nothing of the scatter between packings.
#
# Note that the odd model's $\nu$ and the elastic model's $\nu$ are different numbers (about 0.5 and 0.74 on seed
# 1): with $\kappa > 0$ screening takes over part of what the elastic model must explain with $\nu$, so a
# "fitted Poisson ratio" means nothing without the model it was fitted in.
#
# ## 6.3 The Poisson ratio from the packing's own moduli
#
# An estimate of $\nu$ that does not go through the growth model: the bulk and shear moduli $B$, $G$ of the packing
# before growth, from its own linear response (the Born term minus the non-affine relaxation through the contact
# Hessian, the wall layer clamped, errors over angular sectors), and in 2D $\nu = (B - G)/(B + G)$.
#
# **The growth-exponent map.** The printed PDE takes the growth strain $(\phi - 1)/2$ (radii $\times \phi^{1/2}$);
# an MD that grows radii by $\phi^a$ imposes $a(\phi - 1)$. Without screening the radial response is
# proportional to $(1 + \nu)$ times the growth strain, so fitting data grown with exponent $a$ by the printed PDE
# returns $\tfrac12(1 + \nu_\mathrm{fit}) = a(1 + \nu)$, i.e. $\nu_\mathrm{fit} = 2a(1 + \nu) - 1$; at $a = 1/4$,
# $\nu_\mathrm{fit} = (\nu - 1)/2$, always negative (docs/ERRATA.md, the entry for the paper's line 412). The
# map's moduli table already maps the $a = 1/4$ fits back, $\nu = 2\nu_\mathrm{fit} + 1$. Check it on the raw
# fits first:

# %%
for seed in cfg["seeds"]:
    for p in cfg["pressures"]:
        pair = {e["growth_exponent"]: e for e in doc["linear"] if e["pressure"] == p and e["seed"] == seed
                and e["series"] == "amplitude" and e["amplitude"] == 0.1}
        quarter, half = pair[0.25], pair[0.5]
        print(f"P = {p:5g}, seed {seed}, E = 0.1: elastic nu_fit at a = 1/4 = {quarter['elastic_nu']:+.3f} -> "
              f"2 nu_fit + 1 = {2 * quarter['elastic_nu'] + 1:.3f}; at a = 1/2 nu_fit = {half['elastic_nu']:.3f}")

print(f"\n{'P':>6s} {'seed':>4s} {'B':>14s} {'G':>16s} {'B/G':>5s} {'nu (moduli)':>16s} {'fit a=1/2':>16s} "
      f"{'fit a=1/4 mapped':>16s} {'z (a=1/2)':>9s} {'paper E=1, a=1/2':>17s}")
for m in doc["moduli"]:
    fit, fit_err = m["elastic_nu_probe_a0.5"], m["elastic_nu_probe_a0.5_stderr"]
    zval = (fit - m["nu"]) / math.hypot(fit_err, m["nu_err"])
    print(f"{m['pressure']:6g} {m['seed']:4d} {pm(m['B'], m['B_err']):>14s} {pm(m['G'], m['G_err']):>16s} "
          f"{m['B'] / m['G']:5.0f} {pm(m['nu'], m['nu_err']):>16s} {pm(fit, fit_err):>16s} "
          f"{pm(m['elastic_nu_probe_a0.25'], m['elastic_nu_probe_a0.25_stderr']):>16s} {zval:9.1f} "
          f"{pm(m['elastic_nu_paper_a0.5'], m['elastic_nu_paper_a0.5_stderr']):>17s}")
strengths = {float(p): s for p, s in doc["probe_strengths"].items()}
print("(fits at the probe strength: " + ", ".join(f"P = {p:g}: s = {s['strength']:.2g}"
                                                 f"{'' if s['linear'] else ' (not shown linear)'}"
                                                 for p, s in strengths.items()) + ")")

# %% [markdown]
# * The growth-exponent map holds in the data: at $P = 2$ the $a = 1/4$ fits, mapped back, give the $a = 1/2$
#   fits' $\nu$ to about 0.001. The elastic model's $d_r$ is $(1 + \nu)$ times a fixed shape, so its $\nu$ is
#   the amplitude of the radial response: halving the growth strain must halve $1 + \nu_\mathrm{fit}$, and this
#   is as much a check of linearity in the growth strain as of the map. (At $P = 0.005$ it holds only roughly,
#   as a non-linear response would have it.)
# * At $P = 2$ the independent $\nu$ is about 0.77-0.81 and the fitted elastic $\nu$ about 0.74-0.80: close, but
#   on seed 1 the two differ by about four combined standard errors (z in the table). The sector errors of the
#   moduli know nothing of packing-to-packing scatter (the two seeds' moduli differ by more than their errors),
#   and the elastic model sets $\kappa = 0$ where the odd fit of seed 1 finds $\kappa r_\mathrm{out}^2$ well above 0
#   (6.2), so this is agreement at the level of a few hundredths, not a precision test.
# * At $P = 0.005$ the packings are nearly floppy ($B/G$ about 30, $\nu$ from the moduli 0.93-0.95) and the
#   fitted $\nu$ is 0.6-0.7: well below, but those fits are outside linear response (6.1), so they test nothing.
#
# ## 6.4 Probe independence
#
# The same packings (both seeds, $N = 2000$) grown at the same strength by four probes: the sphere, an
# area-preserving Gaussian bump of two widths $W$, and an inflated inclusion of radius $r_\mathrm{in}$ (notebook 5
# shows them). Per packing, the map tests whether the probes' values of each parameter agree,
# $\chi^2 = \sum_i (x_i - \bar x)^2/\sigma_i^2$ with the inverse-variance mean $\bar x$, summed over the packings;
# a fit without a finite error (a parameter at a bound of its range) is left out of the test.

# %%
for p in cfg["pressures"]:
    shown = "" if strengths[p]["linear"] else ", NOT shown linear"
    print(f"P = {p:g} (strength {strengths[p]['strength']:.2g}{shown})")
    for e in (e for e in doc["probes"] if e["pressure"] == p):
        flags = []
        if e["kappa_r_out2"] > KAPPA_HAT_MAX:
            flags.append(f"kappa r_out^2 beyond the searched range ({KAPPA_HAT_MAX:g})")
        if abs(e["nu"]) > 1 - 1e-6:
            flags.append("nu at the bound +-1")
        print(f"  seed {e['seed']} {e['probe']:20s} "
              f"kappa r_out^2 {pm(e['kappa_r_out2'], e['kappa_r_out2_stderr']):>18s}  "
              f"theta {pm(e['theta'], e['theta_stderr'], 2):>18s}  nu {pm(e['nu'], e['nu_stderr']):>16s}"
              f"  elastic nu {pm(e['elastic_nu'], e['elastic_nu_stderr']):>16s}  {'; '.join(flags)}")
print()
for c in doc["probe_consistency"]:
    print(f"P = {c['pressure']:5g} {c['parameter']:13s} chi2 = {c['chi2']:9.3g} / {c['dof']} dof, p = "
          f"{c['p_value']:.2g}: probes {'agree' if c['agree'] else 'DISAGREE'}")


def contributions(p, parameter):
    """Each probe's term of the chi-square of ``parameter`` at pressure ``p`` (per packing, about its mean)."""
    out = []
    for seed in cfg["seeds"]:
        ok = [e for e in doc["probes"] if e["pressure"] == p and e["seed"] == seed
              and math.isfinite(e[parameter]) and math.isfinite(e[parameter + "_stderr"])]
        x, s = np.array([e[parameter] for e in ok]), np.array([e[parameter + "_stderr"] for e in ok])
        mean = np.sum(x / s**2) / np.sum(1 / s**2)
        out += [(seed, e["probe"], float((xi - mean) ** 2 / si**2)) for e, xi, si in zip(ok, x, s)]
    return sorted(out, key=lambda t: -t[2])


top = contributions(2.0, "kappa_r_out2")
print("\nP = 2, kappa r_out^2: largest terms of chi2: " + ", ".join(f"seed {s} {n}: {c:.3g}" for s, n, c in top[:2]))
for seed in cfg["seeds"]:
    terms = [c for s, _, c in top if s == seed]
    print(f"  seed {seed}: chi2 = {sum(terms):.3g} on {len(terms) - 1} dof")
finite = [e for e in doc["probes"] if e["pressure"] == 2.0 and math.isfinite(e["theta_stderr"])]
print(f"P = 2, theta: largest |theta| / stderr over the probes with an error: "
      f"{max(abs(e['theta']) / e['theta_stderr'] for e in finite):.2g}")
inclusion_nu = next(c for c in doc["probe_consistency"] if c["pressure"] == 2.0 and c["parameter"] == "nu")
inclusion_nu = next(v for k, v in inclusion_nu["by_probe"].items() if k.startswith("inclusion"))
print(f"P = 2, the inclusion's odd-model nu over the two seeds, as regime_map.md averages it: "
      f"{pm(inclusion_nu['mean'], inclusion_nu['stderr'])}")

# %%
fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
probes_p2 = [e for e in doc["probes"] if e["pressure"] == 2.0]
names = sorted({e["probe"] for e in probes_p2})
for ax, key, label in zip(axes, ("kappa_r_out2", "theta", "elastic_nu"),
                          (r"$\kappa r_\mathrm{out}^2$", r"$\theta$", r"$\nu$ (elastic)")):
    for seed, marker in zip(cfg["seeds"], "os"):
        es = [e for e in probes_p2 if e["seed"] == seed]
        x = [names.index(e["probe"]) + (seed - 1.5) * 0.2 for e in es]
        ax.errorbar(x, [e[key] for e in es], np.nan_to_num([e[key + "_stderr"] for e in es]), fmt=marker,
                    ms=5, capsize=3, label=f"seed {seed}")
    ax.set_xticks(range(len(names)), [n.replace(" ", "\n") for n in names], fontsize=8)
    ax.set_title(label)
axes[0].set_yscale("log")
axes[0].axhline(KAPPA_HAT_MAX, color="0.5", ls=":", lw=0.8)
axes[1].axhline(0, color="0.5", lw=0.8)
for m in (m for m in doc["moduli"] if m["pressure"] == 2.0):
    axes[2].axhspan(m["nu"] - m["nu_err"], m["nu"] + m["nu_err"], color=f"C{cfg['seeds'].index(m['seed'])}",
                    alpha=0.15, label=f"moduli, seed {m['seed']}")
axes[2].legend(fontsize=7)
axes[0].legend(fontsize=8)
fig.suptitle("P = 2: the four probes of the same two packings (dotted: end of the searched kappa range)", y=1.02)
fig.tight_layout()
plt.show()

# %% [markdown]
# At $P = 2$:
#
# * $\theta$ agrees across the probes and is within two standard errors of 0 on both packings: no probe sees
#   chirality.
#   (The Gaussian of the smaller width returned $\theta \approx -\pi$ on seed 1, i.e. $\kappa_e < 0$, at a
#   $\kappa r_\mathrm{out}^2$ beyond the searched range and without an error; it is left out of the test, but it
#   drags the per-probe mean of `regime_map.md`, which averages the two seeds' values.)
# * The elastic $\nu$ agrees across the sphere and the two Gaussians and lies close to the moduli's (the
#   bands), seed 1's below its own band as in 6.3.
# * $\kappa$ does not agree. Apart from the fit beyond the searched range, most of the $\chi^2$ is one fit, the
#   inclusion on seed 1, several times the sphere's and the wide Gaussian's $\kappa$ (the largest terms printed
#   above). On seed 2 the probes agree (its $\chi^2$ printed). Two packings cannot say whether the inclusion
#   sees another $\kappa$ or seed 1's inclusion fit is an outlier.
# * The inclusion does not constrain $\nu$: with no growth source its unscreened response,
#   $d_r \propto \delta\, r_\mathrm{in}(r_\mathrm{out}^2/r - r)/(r_\mathrm{out}^2 - r_\mathrm{in}^2)$, has no $\nu$
#   in it, so its elastic fit has nothing to fit and its odd fit lands at a bound ($+1$ on one seed, $-1$ on the
#   other; their "mean", 0 with an error of 1, in `regime_map.md` is meaningless).
#
# At $P = 0.005$ (not shown linear) the probes disagree on everything except the elastic $\nu$.
#
# ## 6.5 System size: a length of the material or of the container?
#
# The two pictures predict different trends with $N$ at fixed pressure and strength (the size study grows the
# sphere at the probe strength of each pressure, $N = 500, 1000, 2000$, two seeds):
#
# * **dipole screening** (the paper): $\kappa$ is a material constant, so the screening length
#   $\ell = 1/\sqrt\kappa$ is fixed in grain diameters (slope 0 against $N$), and an odd response has a
#   tangential part of fixed size relative to the radial one (slope 0);
# * **no intrinsic length** (the anomaly confined to the perturbation's scale, here the whole disk: Tarjus, Ozawa
#   and Biroli): the fitted $\kappa r_\mathrm{out}^2$ stays put, so $\ell \propto r_\mathrm{out} \propto N^{1/2}$;
#   and with no odd material response the tangential profile is the disorder's noise, which falls relative to
#   the radial response as $1/\sqrt{\text{grains per ring}}$, $\propto N^{-1/2}$, when the non-affine
#   displacements are correlated over the disk, and faster when they are correlated over a few grains: $-1/2$ is
#   the slowest decay disorder gives. These are scalings, not fits.

# %%
print("predicted slopes d log / d log N:", PREDICTED_SLOPES)
print(f"\n{'P':>6s} {'N':>5s} {'seed':>4s} {'r_out':>6s} {'kappa r_out^2':>14s} {'length / diameter':>17s} "
      f"{'d_theta / d_r':>13s}")
for e in doc["size"]:
    note = f"  <- beyond the searched kappa range ({KAPPA_HAT_MAX:g})" if e["kappa_r_out2"] > KAPPA_HAT_MAX else ""
    print(f"{e['pressure']:6g} {e['N']:5d} {e['seed']:4d} {e['r_out']:6.1f} {e['kappa_r_out2']:14.3g} "
          f"{e['screening_length']:17.3g} {e['tangential_ratio']:13.2g}{note}")
print()
trends = {(t["pressure"], t["quantity"]): t for t in doc["size_trends"]}
for t in doc["size_trends"]:
    z = ", ".join(f"{v:+.2g} s.e. from {k}" for k, v in t["z_from"].items())
    print(f"P = {t['pressure']:5g} {t['quantity']:16s}: slope {t['slope']:+.2f} +- {t['slope_stderr']:.2f} "
          f"({t['n']} runs, N = {t['sizes']}); {z}")
# the map leaves fits beyond the searched kappa range out of the length slope; with them it would be:
every = [e for e in doc["size"] if e["pressure"] == 0.005 and e["screening_length"] is not None
         and math.isfinite(e["screening_length"])]
refit = stats.linregress(np.log([e["N"] for e in every]), np.log([e["screening_length"] for e in every]))
print(f"P = 0.005 screening length with the fit beyond the searched range kept: slope {refit.slope:+.2f} +- "
      f"{refit.stderr:.2f} ({len(every)} runs)")
largest = [e for e in doc["size"] if e["pressure"] == 2.0 and e["N"] == max(cfg["sizes"])]
print(f"P = 2, N = {max(cfg['sizes'])}: container radius {np.mean([e['r_out'] / e['diameter'] for e in largest]):.0f} "
      f"grain diameters; each slope has {trends[(2.0, 'screening_length')]['n'] - 2} degrees of freedom")

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
for ax, quantity, label in zip(axes, ("screening_length", "tangential_ratio"),
                               ("screening length / grain diameter", r"tangential ratio rms $d_\theta$ / rms $d_r$")):
    for i, p in enumerate(sorted(cfg["size_pressures"], reverse=True)):
        es = [e for e in doc["size"] if e["pressure"] == p]
        ax.plot([e["N"] for e in es], [e[quantity] for e in es], "o", color=f"C{i}", label=f"P = {p:g}")
        if p == 2.0:  # the slopes through the smallest N's geometric mean (P = 0.005's decide nothing: 6.5)
            t = trends[(p, quantity)]
            n_small = min(t["sizes"])
            y0 = np.exp(np.mean([np.log(e[quantity]) for e in es if e["N"] == n_small]))
            n = np.array([n_small, max(t["sizes"])], dtype=float)
            ax.plot(n, y0 * (n / n_small) ** t["slope"], "-", color=f"C{i}", lw=1, label=f"fit, slope {t['slope']:.2f}")
            for (name, slope), ls in zip(PREDICTED_SLOPES[quantity].items(), ("--", ":")):
                ax.plot(n, y0 * (n / n_small) ** slope, ls, color="k", lw=1, label=f"{name} ({slope:+g})")
    ax.set(xscale="log", yscale="log", xlabel="N", title=label)
    ax.legend(fontsize=7)
axes[0].set_ylim(1, 30)  # the fit beyond the searched range (a length of 0.01 diameter) is off this panel
fig.suptitle("system size at fixed growth strength (predicted slopes drawn through the smallest N at P = 2)", y=1.02)
fig.tight_layout()
plt.show()

# %% [markdown]
# At $P = 2$ the fitted $\kappa r_\mathrm{out}^2$ stays between 4.59 and 10.4 from $N = 500$ to 2000, so the
# screening length grows with the container: slope $0.58 \pm 0.13$, 4.6 standard errors from dipole screening's 0
# and 0.67 from the 0.5 of no intrinsic length. The tangential ratio falls, slope $-0.66 \pm 0.17$: 3.9 standard
# errors from an odd response's 0 and within one of disorder's $-0.5$. Both trends point the same way: no length
# of the material, and a tangential response that fades like the noise of disorder.
#
# What the quick mode can and cannot decide: two seeds per size and $N \le 2000$, a factor of 4 in $N$ (2 in
# $r_\mathrm{out}$), and screening lengths of about 4 to 11 diameters in a container of 25 diameters' radius. The
# slopes' standard errors come from a straight-line fit through six points and assume the seed-to-seed scatter
# is all the error there is; with 4 degrees of freedom the standard error is itself only roughly known. So the
# quick map *favours* no intrinsic length at $P = 2$ and rules out a tangential response of fixed relative size
# only as far as these six runs go; the full mode (sizes and seeds printed at the end) is the test. At $P = 0.005$ the
# slopes ($0.35 \pm 0.41$ for the length, one fit beyond the searched range left out, and $0.43 \pm 0.56$) decide
# nothing, and none of those runs is known to be linear.
#
# ## 6.6 Is this response odd, and when?
#
# The answer, assembled from the numbers above:

# %%
p2 = lin[2.0]
theta_z = max(abs(e["odd_theta"]) / e["odd_theta_stderr"] for e in inside)
theta_test = next(c for c in doc["probe_consistency"] if c["pressure"] == 2.0 and c["parameter"] == "theta")
tang = trends[(2.0, "tangential_ratio")]
length = trends[(2.0, "screening_length")]
paper_dev = max(e["profile_deviation"] for e in series if e["pressure"] == 2.0 and e["amplitude"] == 1.0)
low = lin[0.005]
print(f"1. Linear response exists at P = 2 up to s = {p2['linear_strength']:.2g} (E = {p2['linear_amplitude']:g}); "
      f"the paper's E = 1 is outside it (profile deviation up to {paper_dev:.0%}).")
print(f"2. Inside it, theta is within {theta_z:.1f} standard errors of 0 on every run (a = 1/2, both seeds), and the "
      f"four probes agree on theta (p = {theta_test['p_value']:.2f}): screened (kappa r_out^2 "
      f"{min(e['odd_kappa_r_out2'] for e in inside):.2g}-{max(e['odd_kappa_r_out2'] for e in inside):.2g}) "
      f"but even, {'not odd' if theta_z < 2 else 'odd?'}.")
calibrated = [e for e in doc["linear"] if e.get("calibrated_model") and e["pressure"] == 2.0]
odd = [e for e in calibrated if e["calibrated_model"] == "odd"]
print(f"   The calibrated odd-versus-even test prefers odd on {len(odd)} of {len(calibrated)} linear-range runs "
      f"(seeds {sorted({e['seed'] for e in odd})}, both exponents): a tangential response beyond the sector "
      "scatter, with theta within its error of 0.")
print(f"3. The tangential response falls with N as N^{tang['slope']:.2f} ({tang['z_from']['disorder only']:+.1f} s.e. "
      f"from disorder alone, {tang['z_from']['odd response']:+.1f} from a fixed odd response), and the screening "
      f"length grows as N^{length['slope']:.2f} ({length['z_from']['no intrinsic length']:+.1f} s.e. from no "
      f"intrinsic length, {length['z_from']['dipole screening']:+.1f} from a material length).")
if math.isnan(low["linear_strength"]):
    print(f"4. At P = 0.005 the question is outside linear response for N = {low['N']}: no strength down to "
          f"s = {low['smallest_strength']:.2g} (E = {low['smallest_strength'] / S_PAPER:.2g}) was shown linear, so "
          "no fitted theta there can be read as a material's chirality.")
full = MODES["full"]
print(f"(quick mode: seeds {cfg['seeds']}, N <= {max(cfg['sizes'])}; the full mode: seeds {list(full['seeds'])}, "
      f"pressures {list(full['pressures'])}, sizes {list(full['sizes'])})")

# %% [markdown]
# **Is it odd?** Not in the paper's sense where the question can be asked. Far above jamming ($P = 2$), inside
# the linear range, $\theta$ is consistent with 0 on every run and for every probe: no odd phase like the paper's
# $\pi/6$. One of the two packings does have a tangential response beyond its own sector-to-sector scatter (the
# calibrated test prefers the odd model there), of a sign that mirror symmetry makes random; what tangential
# response there is shrinks with $N$ like the noise of disorder, and the screening length tracks the container,
# not the grains. Telling a per-packing material handedness from disorder correlated over more than a sector
# needs the full mode's sizes and seeds.
#
# **When?** Only at small pushes: at $P = 2$ up to a tenth of the paper's growth amplitude. The paper's own
# amplitude already rearranges the packing there, and its fits then return a large $\kappa$ and a Poisson ratio
# at its bound. Near jamming ($P = 0.005$) there is no linear range at $N = 2000$ down to a thousandth of the
# paper's amplitude, so a fitted $\theta$ there describes a rearranging packing, not an odd material.
#
# These are the quick mode's answers: two seeds and $N \le 2000$. `oddgrowth regime-map --full` repeats the map
# with more pressures, amplitudes, seeds and sizes (printed above), which is what the system-size question needs.
