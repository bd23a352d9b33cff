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
# # 3. Fitting a growth response: what one packing can and cannot tell you
#
# Notebooks 1 and 2 went from parameters to a displacement field. Here we go back: from the displacements of
# the grains of one simulated packing to $(\kappa, \theta, \nu)$, with errors that mean something. The steps:
#
# 1. a growth response from our MD (`oddgrowth simulate --initial` on a stored jammed packing of 600 grains);
# 2. angle-averaged profiles of $d_r$, $d_\theta$, with naive and sector-bootstrap errors;
# 3. three nested models, each a block of the fit result: **elastic** ($\nu$; $\kappa = 0$), **even**
#    ($\kappa_e$, $\nu$: dipole screening without chirality, $\theta = 0$ or $\pi$) and **odd**
#    ($\kappa_e$, $\kappa_o$, $\nu$: $\kappa_o = \kappa\sin\theta \neq 0$ is chirality). Chirality is claimed
#    only against *even*, by a likelihood-ratio test calibrated on bootstrap replicates;
# 4. the resonance branches of the likelihood;
# 5. model-free handedness, the mirror image, and ensembles.
#
# Lengths are in grain units of the MD (radii 0.4-0.7); $\kappa$ in 1/length$^2$, reported also as
# $\kappa r_\mathrm{out}^2$ (what one compares across system sizes).

# %%
import atexit
import dataclasses
import shutil
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import oddgrowth
from oddgrowth.analysis.fit.search import KAPPA_HAT_MAX  # end of the searched kappa r_out^2 range
from oddgrowth.numerics.md import protocol
from oddgrowth.numerics.md.parameters import SimulationParameters

workdir = Path(tempfile.mkdtemp(prefix="oddgrowth_nb03_"))
atexit.register(shutil.rmtree, workdir, ignore_errors=True)  # removed when the kernel (or the script) exits
#: the folder of this notebook (its stored inputs are in data/ beside it): the script's own when run as
#: `python notebooks/03_fitting.py` from anywhere, else the kernel's working directory (Jupyter starts it there)
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
#: a jammed packing (N = 600 at P = 0.005, seed 1), stored by data/make_packing.py: jamming is the slow part of a
#: simulation and notebook 04 shows it; here we only grow and relax it
PACKING = HERE / "data" / "packing_N600_P0.005_seed1.npz"
#: fit settings kept small so that the notebook runs in about a minute (the CLI defaults are larger)
FIT = dict(bins=15, bootstrap=100, null_replicates=39, refits=20, seed=0)

start = time.perf_counter()
# the protocol of `oddgrowth simulate --initial PACKING --R-ratio 6 --out run.npz` (no --pressure: grown as stored)
with np.load(PACKING) as packing:
    n_grains = packing["radii"].size
run = protocol.simulate(SimulationParameters(N=n_grains, pressure=None, R_ratio=6.0), workdir / "run.npz",
                        initial=PACKING, checkpoint_interval=None)
with np.load(PACKING) as packing:
    print(f"stored packing: N = {packing['radii'].size}, jammed to P = {float(packing['pressure']):.4g}")
print(f"simulate --initial (relax, grow, relax): {time.perf_counter() - start:.1f} s; r_out = {run['r_out']:.3f}, "
      f"R = {run['R']:.3f}, pressure before/after growth {run['pressure_before']:.4g} / {run['pressure_after']:.4g}, "
      f"relaxation iterations before growth {run['iterations_before']}")
data = oddgrowth.read_displacements(workdir / "run.npz")
print(f"read {data.n} grains; centre {data.center}, r_out {data.r_out:.4f}, R {data.R:.4f}")

# %% [markdown]
# ## 3.1 Profiles and their errors
#
# Each grain's displacement is split into $d_r$, $d_\theta$ at its position before growth; grains are binned in
# radius. The grains touching the wall are left out by default (`r_max` = $r_\mathrm{out}$ minus one mean grain
# diameter): the wall pins them, so their scatter is small and their weight in a fit large (compare the weight
# of the outermost bin with and without them, printed below).
#
# Non-affine displacements of a jammed packing are correlated over many grains (swirls), so the naive standard
# error of a bin mean, which treats grains as independent, is too small. The sector bootstrap resamples whole
# angular sectors instead.

# %%
scene = dict(r_out=data.r_out, center=data.center, R=data.R, bins=FIT["bins"])
naive = oddgrowth.profile_data(data, bootstrap=0, **scene)
boot = oddgrowth.profile_data(data, bootstrap=FIT["bootstrap"], seed=FIT["seed"], **scene)
p = boot.profile
print(f"radial range [{boot.r_min:.3f}, {boot.r_max:.3f}] (grain diameter {boot.grain_diameter:.3f}), "
      f"{p.n_particles} grains, {len(p.r)} bins kept")
print(f"errors: {naive.sigma_method!r} vs {boot.sigma_method!r}")
ratio_r, ratio_t = boot.sigma_r / naive.sigma_r, boot.sigma_theta / naive.sigma_theta
print(f"bootstrap / naive error per bin: d_r median {np.median(ratio_r):.2f} (max {ratio_r.max():.2f}), "
      f"d_theta median {np.median(ratio_t):.2f} (max {ratio_t.max():.2f})")
with_wall = oddgrowth.profile_data(data, bootstrap=FIT["bootstrap"], seed=FIT["seed"], **{**scene, "r_max": data.r_out})
for label, prof in (("default r_max", boot), ("r_max = r_out (wall layer in)", with_wall)):
    weight = 1 / prof.sigma_r**2
    print(f"{label:30s}: outermost bin carries {weight[-1] / weight.sum():.1%} of the d_r weight "
          f"({len(weight)} bins, error there {prof.sigma_r[-1]:.2g} vs median {np.median(prof.sigma_r):.2g})")

fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
for ax, mean, s_naive, s_boot, label in ((axes[0], p.d_r, naive.sigma_r, boot.sigma_r, "$d_r$"),
                                         (axes[1], p.d_theta, naive.sigma_theta, boot.sigma_theta, r"$d_\theta$")):
    ax.errorbar(p.r, mean, s_boot, fmt="o", color="tab:blue", ms=4, capsize=2, label="sector bootstrap")
    ax.errorbar(p.r + 0.08, mean, s_naive, fmt="s", color="k", ms=3, capsize=2, label="naive")
    ax.axhline(0, color="0.7", lw=0.8)
    ax.set(xlabel="r", ylabel=label)
axes[0].legend(fontsize=8)
fig.suptitle("angle-averaged growth response of one packing")
fig.tight_layout()
plt.show()

# %% [markdown]
# ## 3.2 Elastic, even, odd
#
# `oddgrowth.fit_datasets` fits the three models by weighted least squares of $d_r$ and $d_\theta$ jointly,
# with the bootstrap errors. Each block reports its parameters, standard errors, $\chi^2$, AIC/BIC and
# warnings; `model` is `odd` only when the chirality test rejects *even* at $p < 0.05$, otherwise the lower
# BIC of elastic and even.

# %%
start = time.perf_counter()
fit = oddgrowth.fit_datasets([data], **FIT).to_dict()
print(f"fit: {time.perf_counter() - start:.1f} s; preferred model: {fit['model']}")
show = ("nu", "kappa_e", "kappa_o", "kappa_r_out2", "theta", "screening_length_grains")
for name in ("elastic", "even", "odd"):
    block = fit[name]
    values = ", ".join(f"{k} = {block['params'][k]:.4g} +- {block['stderr'][k]:.2g}"
                       for k in show if k in block["params"])
    print(f"{name:8s} chi2 = {block['chi2']:7.2f} (dof {block['dof']}), BIC = {block['bic']:7.2f}: {values}")
    for warning in block["warnings"]:
        print(f"{'':9s}warning: {warning}")
    if block["params"].get("kappa_r_out2", 0.0) >= KAPPA_HAT_MAX * (1 - 1e-6):
        print(f"{'':9s}note: kappa r_out^2 is at or beyond the end of the searched range ({KAPPA_HAT_MAX:g})")
chi = fit["chirality"]
print(f"chirality test: {chi['test']}\n  statistic {chi['statistic']:.3g}, p = {chi['p_value']:.3g}, "
      f"chiral = {chi['chiral']}")


# %% [markdown]
# The same fit with the naive errors (grains treated as independent): smaller errors, larger $\chi^2$, and a
# model choice and a chirality test that believe the data more than they deserve:

# %%
naive_fit = oddgrowth.fit_datasets([data], **{**FIT, "bootstrap": 0}).to_dict()
print(f"preferred model with naive errors: {naive_fit['model']}  (with bootstrap errors: {fit['model']})")
for name in ("elastic", "even", "odd"):
    print(f"{name:8s} chi2/dof naive {naive_fit[name]['chi2_dof']:6.2f}   bootstrap {fit[name]['chi2_dof']:6.2f}   "
          f"nu naive {naive_fit[name]['params']['nu']:.3f} +- {naive_fit[name]['stderr']['nu']:.2g}")
print(f"chirality p-value: naive {naive_fit['chirality']['p_value']:.3g}, bootstrap {fit['chirality']['p_value']:.3g}")
print("warnings of the naive fit:", *[w for w in naive_fit["warnings"] if "naive" in w], sep="\n  ")


# %%
def model_curves(block_name, block, r, R, r_out):
    """``(d_r, d_theta)`` of one fitted block, evaluated with the solver."""
    params = block["params"]
    if block_name == "elastic":
        kappa, theta = 0.0, 0.0
    else:
        kappa, theta = params["kappa"], params["theta"]
    return oddgrowth.displacement(r, kappa=kappa, theta=theta, nu=params["nu"], R=R, r_out=r_out)


r_fine = np.linspace(0.0, boot.r_max, 200)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
axes[0].errorbar(p.r, p.d_r, boot.sigma_r, fmt="ko", ms=4, capsize=2, label="data")
axes[1].errorbar(p.r, p.d_theta, boot.sigma_theta, fmt="ko", ms=4, capsize=2)
for name, color in (("elastic", "tab:blue"), ("even", "tab:green"), ("odd", "tab:red")):
    d_r, d_t = model_curves(name, fit[name], r_fine, data.R, data.r_out)
    axes[0].plot(r_fine, d_r, color=color, label=f"{name} (chi2 {fit[name]['chi2']:.1f})")
    axes[1].plot(r_fine, d_t, color=color)
axes[0].set(xlabel="r", ylabel="$d_r$")
axes[1].set(xlabel="r", ylabel=r"$d_\theta$")
axes[0].legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# Read the three $\chi^2$ against their degrees of freedom and the warnings: on one small packing the extra
# parameters of even and odd buy little $\chi^2$, and an optimum at a bound of $\nu$ or beyond the searched
# range of $\kappa r_\mathrm{out}^2$ says the data do not constrain them, whatever the printed standard error.
#
# ## 3.3 Resonance branches
#
# Between two resonances $J_1(\omega r_\mathrm{out}) = 0$ the model is smooth, across one it diverges, so the
# likelihood has one branch per interval. The fitter searches every branch up to $\kappa r_\mathrm{out}^2 = 2000$
# and reports the best point of each (`branches`), so one can see how much better the global optimum really is:

# %%
fig, axes = plt.subplots(1, 2, figsize=(11, 3.6), sharey=True)
for ax, name in zip(axes, ("even", "odd")):
    branches = fit[name]["branches"]
    x = [b["params"]["kappa_r_out2"] for b in branches]
    y = [b["chi2"] for b in branches]
    ax.plot(x, y, "o", color="tab:green" if name == "even" else "tab:red", ms=5)
    best = int(np.argmin(y))
    ax.plot(x[best], y[best], "k*", ms=14, label=f"best: branch {branches[best]['branch']}")
    ax.axhline(fit["elastic"]["chi2"], color="tab:blue", ls="--", lw=1, label="elastic chi2")
    ax.set(xscale="log", xlabel=r"$\kappa r_{out}^2$ of the branch optimum", title=f"{name}: {len(branches)} branches")
    ax.legend(fontsize=8)
    print(f"{name}: {len(branches)} branches; best three:",
          "; ".join(f"branch {b['branch']} chi2 {b['chi2']:.2f} at kappa r_out^2 {b['params']['kappa_r_out2']:.4g}"
                    for b in branches[:3]))
axes[0].set_ylabel(r"$\chi^2$")
fig.tight_layout()
plt.show()

# %% [markdown]
# ## 3.4 Handedness without a model, and the mirror image
#
# The sign of a fitted $\kappa_o$ is not a measure of handedness: across a resonance the same tangential data are
# fitted with either sign. The best points of the odd branches above:

# %%
signs = np.sign([b["params"]["kappa_o"] for b in fit["odd"]["branches"]])
print(f"odd branches with kappa_o > 0: {np.sum(signs > 0)}, < 0: {np.sum(signs < 0)}, = 0: {np.sum(signs == 0)}")

# %% [markdown]
# Each sample
# instead gets a model-free amplitude $A$: the weighted projection of its angle-averaged $d_\theta$ on a fixed
# positive shape, with a sector-jackknife error $s$; `handedness` is $\pm1$ only where $|A| > t\,s$, $t = 2.365$ the
# Student quantile of the jackknife's 7 degrees of freedom (5 % false positives; `t['cut']`).
#
# By mirror symmetry the mirror image of a packing is an equally valid packing of the same material. Reflecting
# every position ($x \to -x$ through the centre) must flip $A$ exactly and leave $d_r$ alone:

# %%
def mirrored(d, cx):
    """``d`` reflected through the vertical line ``x = cx``."""
    flip = lambda xy: np.column_stack([2 * cx - xy[:, 0], xy[:, 1]])  # noqa: E731
    return dataclasses.replace(d, source=d.source + " (mirror)", positions_before=flip(d.positions_before),
                               positions_after=flip(d.positions_after))


mirror = mirrored(data, float(data.center[0]))
boot_m = oddgrowth.profile_data(mirror, bootstrap=FIT["bootstrap"], seed=FIT["seed"], **scene)
for label, sample in (("packing", boot), ("mirror ", boot_m)):
    t = sample.tangential
    print(f"{label}: A = {t['amplitude']:+.4g} +- {t['stderr']:.2g}, handedness {t['handedness']:+d}  ({t['shape']})")
print("A(mirror) == -A(packing):", boot_m.tangential["amplitude"] == -boot.tangential["amplitude"])
print(f"max |d_r(mirror) - d_r|  = {np.max(np.abs(boot_m.profile.d_r - p.d_r)):.2g}")
print(f"max |d_theta(mirror) + d_theta| = {np.max(np.abs(boot_m.profile.d_theta + p.d_theta)):.2g}")

# %% [markdown]
# A packing and its mirror image together are exactly achiral. Fitted as an ensemble (shared material
# parameters, each sample its own scene), the tool must not find chirality:

# %%
start = time.perf_counter()
pair = oddgrowth.fit_datasets([data, mirror], per_sample=False, **FIT).to_dict()
ens = pair["ensemble"]
print(f"ensemble fit of packing + mirror: {time.perf_counter() - start:.1f} s")
print(f"model = {pair['model']}; odd theta = {pair['odd']['params']['theta']:.4g} "
      f"+- {pair['odd']['stderr']['theta']:.2g}; kappa_o = {pair['odd']['params']['kappa_o']:.3g}")
print(f"ensemble test: {ens['test']}")
print(f"  n_plus {ens['n_plus']}, n_minus {ens['n_minus']}, n_zero {ens['n_zero']}, "
      f"mean A {ens['mean_amplitude']:.3g}, p = {ens['p_value']:.3g}, chiral = {ens['chiral']}")

# %% [markdown]
# ## 3.5 Ensembles: how many packings does a claim of chirality need?
#
# Independent packings of an achiral material have no preferred handedness, so a claim of chirality is a claim
# about an ensemble: do the amplitudes $A_i$ of many packings agree in sign more than chance allows? The tool's
# test is an exact sign-flip randomisation test of the mean amplitude; with $n$ samples its smallest possible
# p-value is $2/2^n$, whatever the data. To see the test at work we use synthetic packings from the theory with
# correlated swirl noise (`oddgrowth.synthetic_particles`), with a chiral material ($\theta = \pi/6$), for growing
# ensembles, and each ensemble together with its mirror images:

# %%
rng = np.random.default_rng(2)
chiral_material = dict(kappa=0.026, theta=np.pi / 6, nu=0.35)  # the paper's odd scene, R = 450, r_out = 75
synthetic = [oddgrowth.synthetic_particles(**chiral_material, n=3000, swirl=0.5, rng=rng) for _ in range(8)]
ensemble_fit = dict(bins=15, bootstrap=50, null_replicates=0, refits=0, seed=0, per_sample=False)
print(f"{'samples':>8s} {'n_plus':>6s} {'n_minus':>7s} {'n_zero':>6s} {'p':>8s} {'min p':>8s} {'chiral':>6s}  model")
rows = []
for n in (3, 5, 8):
    for label, sets in (("", synthetic[:n]), (" + mirrors", synthetic[:n] + [mirrored(d, 0.0) for d in synthetic[:n]])):
        out = oddgrowth.fit_datasets(sets, **ensemble_fit).to_dict()
        e = out["ensemble"]
        rows.append((n, label, e))
        print(f"{str(n) + label:>18s} {e['n_plus']:6d} {e['n_minus']:7d} {e['n_zero']:6d} {e['p_value']:8.3g} "
              f"{e['min_possible_p']:8.3g} {e['chiral']!s:>6s}  {out['model']}")

fig, ax = plt.subplots(figsize=(7, 3.5))
for k, d in enumerate(synthetic):
    t = oddgrowth.profile_data(d, r_out=75.0, center=(0.0, 0.0), R=450.0, bins=15, bootstrap=0).tangential
    ax.errorbar(k, t["amplitude"], 2 * t["stderr"], fmt="o", color="tab:red", capsize=3)
    ax.errorbar(k + 0.2, -t["amplitude"], 2 * t["stderr"], fmt="s", color="0.5", capsize=3)
ax.axhline(0, color="k", lw=0.8)
ax.set(xlabel="synthetic packing", ylabel=r"tangential amplitude $A \pm 2s$",
       title=r"chiral material ($\theta = \pi/6$, red) and mirror images (grey)")
plt.show()

# %% [markdown]
# What one packing can tell you: $\nu$ and whether screening ($\kappa_e$) improves the fit, with errors that
# respect the swirls; the sign and size of its own tangential amplitude. What it cannot: whether the *material*
# is chiral. That needs an ensemble whose handedness agrees beyond chance (and more samples than the smallest
# attainable p-value allows: compare the `min p` column with 0.05), and a packing plus its mirror image is, by
# construction, never chiral.
