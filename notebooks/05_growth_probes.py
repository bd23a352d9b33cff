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
# # 5. Three probes of one packing: does the material depend on how you push it?
#
# If $(\kappa, \theta, \nu)$ describe the *material*, then pushing the same packing with differently shaped growth
# fields must return the same values, and halving the push must halve the response (linear response). This
# notebook grows one jammed packing in four ways and compares what comes back:
#
# * the paper's sphere field, `Sphere(R)`: $\phi = 4c^2/(c^2 + (r/R)^2)^2$;
# * the same field scaled down, `Sphere(R, amplitude=0.25)`: $\phi = 1 + 0.25\,(\phi_\mathrm{sphere} - 1)$, the
#   direct test of linear response (the theory's response is exactly 0.25 times the paper's);
# * an area-preserving Gaussian bump, `GaussianBump(A, w)`: $\phi = 1 + A\,[e^{-r^2/2w^2} - g_0]$, a second shape
#   with no closed-form solution (solved and fitted by the spectral evaluator);
# * an inflated central inclusion, `Inclusion(r_in, delta)`: no growth source; the grains within $r_\mathrm{in}$
#   grow so that the inclusion's radius grows by $\delta$ (the particle-inflation protocol the paper generalises).
#
# Every run starts from the same relaxed packing (`simulate --initial`), so the only difference is the probe.
# Lengths are in the MD's units (grain radii 0.4-0.7).

# %%
import atexit
import shutil
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import oddgrowth
from oddgrowth.numerics.md import protocol
from oddgrowth.numerics.md.parameters import SimulationParameters

workdir = Path(tempfile.mkdtemp(prefix="oddgrowth_nb05_"))
atexit.register(shutil.rmtree, workdir, ignore_errors=True)  # removed when the kernel (or the script) exits
N, PRESSURE, R_RATIO, SEED = 600, 2.0, 6.0, 1  # far above jamming, where linear response has a chance

start = time.perf_counter()
base = protocol.simulate(SimulationParameters(N=N, pressure=PRESSURE, R_ratio=R_RATIO, seed=SEED),
                         workdir / "sphere.npz", checkpoint_interval=None)
r_out = base["r_out"]
print(f"jam N = {N} at P = {PRESSURE}, grow with the paper's sphere (R = {base['R']:.2f} = {R_RATIO} r_out), relax: "
      f"{time.perf_counter() - start:.1f} s; r_out = {r_out:.3f}")

# %% [markdown]
# The other three probes, each grown from the relaxed packing before growth of that run:

# %%
probes = {
    "sphere x 0.25": {"name": "sphere", "amplitude": 0.25},
    "gaussian": oddgrowth.GaussianBump(amplitude=0.02, width=r_out / 3),
    "inclusion": oddgrowth.Inclusion(r_in=r_out / 6, delta=0.05),
}
files = {"sphere": workdir / "sphere.npz"}
for name, field in probes.items():
    files[name] = workdir / f"{name.replace(' ', '_')}.npz"
    run = protocol.simulate(SimulationParameters(N=N, pressure=None, R_ratio=R_RATIO, growth=field), files[name],
                            initial=workdir / "sphere.npz", checkpoint_interval=None)
    print(f"{name:14s} pressure before / after growth {run['pressure_before']:.5g} / {run['pressure_after']:.5g}")
data = {name: oddgrowth.read_displacements(path) for name, path in files.items()}
for name, d in data.items():
    print(f"{name:14s} growth field: {d.growth.describe()}")

# %% [markdown]
# ## 5.1 Linear response: a quarter of the push, a quarter of the response?
#
# The binned profiles of the paper's field and of the scaled one, the latter divided by 0.25. In linear response
# the two coincide; the printed ratio of their radial amplitudes says how far from it the packing is.

# %%
BINS = 10


def profile(d):
    """The binned profile of one run (naive errors; the fit below uses the sector bootstrap)."""
    R = d.R if d.R is not None and np.isfinite(d.R) else None  # a field without a sphere radius records NaN
    return oddgrowth.profile_data(d, r_out=d.r_out, center=d.center, R=R, growth=d.growth, bins=BINS,
                                  bootstrap=0).profile


profiles = {name: profile(d) for name, d in data.items()}
full, quarter = profiles["sphere"], profiles["sphere x 0.25"]
ratio = np.sum(quarter.d_r * full.d_r) / np.sum(full.d_r**2)  # least-squares amplitude of one profile on the other
print(f"scaled / paper radial response: {ratio:.3f} (linear response: 0.25)")

fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
for ax, part in zip(axes, ("d_r", "d_theta")):
    ax.errorbar(full.r, getattr(full, part), getattr(full, "se_" + part.split("_")[1]), fmt="o-", ms=4,
                label="paper's sphere")
    ax.errorbar(quarter.r, getattr(quarter, part) / 0.25, getattr(quarter, "se_" + part.split("_")[1]) / 0.25,
                fmt="s--", ms=4, label="sphere x 0.25, divided by 0.25")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set(xlabel="r (MD length unit)", ylabel=f"${part.replace('theta', chr(92) + 'theta')}$ (MD length unit)")
axes[0].legend(fontsize=8)
axes[0].set_title("radial")
axes[1].set_title("tangential")
fig.tight_layout()
plt.show()

# %% [markdown]
# ## 5.2 The material constants from each probe
#
# Each run is fitted with its own field (the file records it): the elastic model ($\nu$), the even model
# ($\kappa_e$, $\nu$) and the odd model ($\kappa_e$, $\kappa_o$, $\nu$). Small settings keep the notebook quick:
# 10 bins, 50 sector-bootstrap replicates, and no null replicates, so the chirality test is uncalibrated and
# the verdict never claims chirality here (notebook 3 shows the calibrated test). The inclusion is profiled but
# not fitted in this notebook.

# %%
FIT = dict(bins=BINS, bootstrap=50, null_replicates=0, refits=10, seed=0)
fits = {}
for name in ("sphere", "sphere x 0.25", "gaussian"):
    start = time.perf_counter()
    fits[name] = oddgrowth.fit_datasets([data[name]], **FIT).to_dict()
    fits[name]["seconds"] = time.perf_counter() - start


def value(model, key):
    """``model``'s parameter ``key`` with its error, as text."""
    return f"{model['params'][key]:.3g} +- {model['stderr'][key]:.2g}"


print(f"{'probe':14s} {'preferred':9s} {'elastic nu':>16s} {'even kappa_e r_out^2':>24s} {'even nu':>16s} "
      f"{'odd theta':>16s} {'seconds':>8s}")
for name, f in fits.items():
    print(f"{name:14s} {f['model']:9s} {value(f['elastic'], 'nu'):>16s} {value(f['even'], 'kappa_r_out2'):>24s} "
          f"{value(f['even'], 'nu'):>16s} {value(f['odd'], 'theta'):>16s} {f['seconds']:8.1f}")
nus = np.array([f["elastic"]["params"]["nu"] for f in fits.values()])
errs = np.array([f["elastic"]["stderr"]["nu"] for f in fits.values()])
spread = (nus.max() - nus.min()) / np.hypot(errs[nus.argmax()], errs[nus.argmin()])
print(f"elastic nu over the three probes: {nus.min():.3g} ... {nus.max():.3g}, largest difference = "
      f"{spread:.2g} combined standard errors")

# %% [markdown]
# Read the table: a material constant is a number that does not depend on the probe within its errors. The
# printed spread of the elastic $\nu$ says whether that holds for this packing; the even and odd parameters of a
# single packing of 600 grains have errors too large to tell (compare their errors with their values), and an
# odd $\theta$ is only meaningful with a calibrated test over several packings (notebook 3,
# `benchmarks/bench_growth_fields.py --fit` for the same comparison at N = 2000).
#
# ## 5.3 The inflated inclusion
#
# Without a growth source the response is driven from the inner wall alone. At $\kappa = 0$ the theory gives
# $d_r = \delta\, r_\mathrm{in} (r_\mathrm{out}^2/r - r)/(r_\mathrm{out}^2 - r_\mathrm{in}^2)$ for either outer wall
# and no tangential response; screening bends this into Bessel $J_1$/$Y_1$ structure. The imposed $\delta$ is
# the inclusion's growth; the grains rearrange, so the displacement the annulus feels at $r_\mathrm{in}$ need not
# be the imposed one (printed: the least-squares amplitude of the elastic shape).

# %%
inc = data["inclusion"].growth
prof = profiles["inclusion"]
r = np.linspace(inc.r_in, r_out, 200)
shape = inc.r_in * (r_out**2 / r - r) / (r_out**2 - inc.r_in**2)  # per unit delta
shape_bins = inc.r_in * (r_out**2 / prof.r - prof.r) / (r_out**2 - inc.r_in**2)
w = 1 / np.maximum(prof.se_r, 1e-12) ** 2
delta_eff = np.sum(w * shape_bins * prof.d_r) / np.sum(w * shape_bins**2)
print(f"imposed delta = {inc.delta:g}; effective delta of the elastic shape = {delta_eff:.3g} "
      f"({delta_eff / inc.delta:.2f} of the imposed)")
fig, ax = plt.subplots(figsize=(6.5, 3.6))
ax.errorbar(prof.r, prof.d_r, prof.se_r, fmt="o", color="k", ms=4, label="MD, binned $d_r$")
ax.errorbar(prof.r, prof.d_theta, prof.se_theta, fmt="s", color="tab:red", ms=4, label=r"MD, binned $d_\theta$")
ax.plot(r, inc.delta * shape, "-", label=r"$\kappa = 0$, imposed $\delta$")
ax.plot(r, delta_eff * shape, "--", label=r"$\kappa = 0$, effective $\delta$")
ax.axhline(0, color="0.6", lw=0.8)
ax.set(xlabel="r (MD length unit)", ylabel="displacement (MD length unit)",
       title=f"inclusion r_in = {inc.r_in:.2f}, delta = {inc.delta:g}")
ax.legend(fontsize=8)
plt.show()
