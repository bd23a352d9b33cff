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
# # 4. Simulating growth in a granular packing
#
# The paper's data come from MD of frictionless Hertzian disks in a rigid circular container (App. D):
# jam a random packing to a target pressure, multiply every radius by $\phi(r_i)^{a}$ (the flattened-sphere
# area factor, $a = 1/2$ by default), relax again, and record each grain's displacement. `oddgrowth simulate`
# does exactly this with a numpy/scipy engine; here we run it on a small packing, look at what growth does
# to the pressure, and then relax *the same grown packing* with the three relaxers the engine offers to see how
# much the minimum reached depends on the algorithm. Units are the MD's (the paper's grain radii, Hertz constant
# $K_n$ and mass 1, printed below); in 2D the pressure is a force per length.
#
# Everything is written to a temporary folder.

# %%
import importlib.util
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle

import oddgrowth

workdir = Path(tempfile.mkdtemp(prefix="oddgrowth_nb04_"))
N, PRESSURE, R_RATIO, SEED = 300, 0.005, 6.0, 1  # small: the whole notebook runs in about a minute


def simulate(*args, timeout=None):
    """Run ``oddgrowth simulate ... --json --quiet`` and return its JSON summary."""
    cmd = [sys.executable, "-m", "oddgrowth", "simulate", *map(str, args), "--json", "--quiet"]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=workdir, timeout=timeout)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
    return json.loads(done.stdout)


# %% [markdown]
# ## 4.1 Jam, grow, relax
#
# One call: random placement at packing fraction 0.35 (seeded), compression to the target contact-virial
# pressure, relaxation to $\max_i |F_i| < 10^{-6}$, growth with $R = 6\,r_\mathrm{out}$, relaxation again.

# %%
start = time.perf_counter()
run = simulate("--N", N, "--pressure", PRESSURE, "--R-ratio", R_RATIO, "--seed", SEED, "--out", workdir / "run.npz")
print(f"oddgrowth simulate --N {N} --pressure {PRESSURE} --R-ratio {R_RATIO} --seed {SEED}: "
      f"{time.perf_counter() - start:.1f} s")
for phase in ("place", "compress", "grow", "relax"):
    print(f"  {phase:9s} {run[f'wall_time_{phase}']:7.2f} s")
print(f"r_out = {run['r_out']:.4f}, R = {run['R']:.4f}, c = {run['c']:.6f}, relaxer = {run['relax_method']}, "
      f"f_tol = {run['f_tol']:g}, initial packing fraction {run['initial_packing_fraction']}, Kn = {run['Kn']:g}")
print(f"{'':22s} {'before growth':>14s} {'after growth':>14s}")
for key, label in (("pressure", "contact pressure"), ("wall_pressure", "wall pressure"),
                   ("packing_fraction", "packing fraction"), ("max_force", "max |F_i|")):
    print(f"{label:22s} {run[key + '_before']:14.6g} {run[key + '_after']:14.6g}")
print(f"discrete area ratio sum R_after^2 / sum R_before^2 = {run['area_ratio']:.6f}")
print(f"pressure change during growth: {100 * (run['pressure_after'] / run['pressure_before'] - 1):+.1f} %")

# %% [markdown]
# The paper chose $c$ so that the grown disk has the same area as the container, hence (on average) the same
# pressure. Compare the printed area ratio and packing fractions with the pressure change: the packing fraction
# barely moves, yet the contact pressure of a packing this close to jamming responds strongly to the
# redistribution of grain sizes. Section 4.2 shows that how much depends on the relaxer as well.
#
# The growth response is the displacement of every grain between the two relaxed states:

# %%
data = np.load(workdir / "run.npz")
print("grain radii:", data["radius_values"], "in equal numbers; mass", float(data["mass"]))
center = data["center"]
before, after = data["positions_before"] - center, data["positions_after"] - center
r_i = np.hypot(*before.T)
e_r, e_t = before / r_i[:, None], np.column_stack([-before[:, 1], before[:, 0]]) / r_i[:, None]
disp = after - before
d_r_i, d_t_i = np.sum(disp * e_r, axis=1), np.sum(disp * e_t, axis=1)

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 5))
circles = PatchCollection([Circle(p, a) for p, a in zip(before, data["radii_before"])], cmap="coolwarm", lw=0.3,
                          edgecolor="k")
circles.set_array(data["growth_factors"])
ax1.add_collection(circles)
ax1.add_patch(Circle((0, 0), float(data["r_out"]), fill=False, lw=1.5))
fig.colorbar(circles, ax=ax1, label=r"growth factor $\phi(r_i)^a$", shrink=0.8)
scale = 0.25 * float(data["r_out"]) / np.max(np.hypot(*disp.T))
ax2.add_patch(Circle((0, 0), float(data["r_out"]), fill=False, lw=1.5))
ax2.quiver(before[:, 0], before[:, 1], disp[:, 0], disp[:, 1], angles="xy", scale_units="xy", scale=1 / scale,
           width=0.003)
ax1.set_title(f"N = {N}: packing before growth")
ax2.set_title(f"displacements x {scale:.0f}")
for ax in (ax1, ax2):
    ax.set_aspect("equal")
    lim = 1.05 * float(data["r_out"])
    ax.set(xlim=(-lim, lim), ylim=(-lim, lim))
plt.show()

# %% [markdown]
# Angle-averaged (10 equal-width bins; naive standard errors, which notebook 3 shows to be too small), next to
# the elastic prediction $d_r = (1+\nu)\,r\,(r_\mathrm{out}^2 - r^2)/(16R^2)$ for two Poisson ratios, for scale:

# %%
r_out, R = float(data["r_out"]), float(data["R"])
edges = np.linspace(0.0, r_out, 11)
which = np.clip(np.digitize(r_i, edges) - 1, 0, edges.size - 2)
counts = np.bincount(which, minlength=edges.size - 1)


def binned(values):
    mean = np.bincount(which, values, minlength=counts.size) / counts
    var = np.bincount(which, values**2, minlength=counts.size) / counts - mean**2
    return mean, np.sqrt(np.maximum(var, 0) / np.maximum(counts - 1, 1))


r_mid = np.bincount(which, r_i, minlength=counts.size) / counts
r_fine = np.linspace(0.0, r_out, 200)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 3.6))
ax1.plot(r_i, d_r_i, ".", color="0.8", ms=3)
ax2.plot(r_i, d_t_i, ".", color="0.8", ms=3)
for ax, values in ((ax1, d_r_i), (ax2, d_t_i)):
    mean, err = binned(values)
    ax.errorbar(r_mid, mean, err, fmt="o", color="k", ms=4, label="binned mean")
for nu in (-0.1, 0.35):
    d_r_el, _ = oddgrowth.displacement(r_fine, kappa=0.0, theta=0.0, nu=nu, R=R, r_out=r_out)
    ax1.plot(r_fine, d_r_el, label=rf"elastic, $\nu$ = {nu}")
ax1.set(xlabel="r", ylabel="$d_r$", title="radial")
ax2.set(xlabel="r", ylabel=r"$d_\theta$", title="tangential")
ax1.legend(fontsize=8)
fig.tight_layout()
plt.show()
print(f"grain-level scatter of d_r: {np.std(d_r_i):.3g}; "
      f"largest |binned mean d_r|: {np.max(np.abs(binned(d_r_i)[0])):.3g}")

# %% [markdown]
# ## 4.2 The relaxer decides which minimum you reach
#
# A jammed packing has many nearby energy minima. Growth pushes the packing off its minimum; *which* minimum it
# relaxes into depends on the path. We take the relaxed packing before growth from the file, apply the same
# growth (`oddgrowth.numerics.md.growth.grow`) and relax it with each method of `oddgrowth.numerics.md.relax`:
#
# * `newton` (the default): FIRE, then trust-region Newton on the sparse contact Hessian;
# * `fire`: FIRE, an inertial minimiser that resets its velocity when the power $F\cdot V$ turns negative;
# * `damped`: the paper's protocol, Newtonian dynamics with contact damping only; at low pressure its soft
#   modes relax slowly, so it gets a fixed iteration budget here and we report how far it got.

# %%
from oddgrowth.numerics.md import forces, growth, packing, relax  # noqa: E402
from oddgrowth.theory.growth import field_from_json  # noqa: E402


def relax_all(data, budgets):
    """Grow the relaxed packing before growth of ``data`` (an output NPZ) and relax it with every method.

    Returns ``{method: (RelaxResult, pressure, seconds)}`` and ``{method: [[iteration, pressure], ...]}``.
    """
    start_positions = data["positions_before"] - data["center"]
    field = field_from_json(str(data["growth_json"]), float(data["r_out"]))  # the field as the run grew it
    grown = growth.grow(start_positions, data["radii_before"], field, growth_exponent=float(data["growth_exponent"]))
    print("growth factors identical to the CLI run:", np.array_equal(grown.radii, data["radii_after"]))
    disks = forces.Disks(grown.radii, float(data["r_out"]), kn=float(data["Kn"]), gamma_n=float(data["gamma_n"]),
                         mass=float(data["mass"]), wall_convention=str(data["wall_convention"]))
    settings = dict(dt=float(data["dt"]), drag=float(data["drag"]), skin=float(data["skin"]))
    results, traces = {}, {}
    for method, budget in budgets.items():
        trace = []

        def record(state, trace=trace, disks=disks):
            if state.iteration % 200 == 0:
                trace.append((state.iteration, packing.measure_pressure(state.positions, disks, state.nlist)[0]))

        start = time.perf_counter()
        res = relax.run(method, start_positions, disks, f_tol=float(data["f_tol"]), max_iterations=budget,
                        callback=record, **relax.method_options(method, **settings))
        seconds = time.perf_counter() - start
        p, _ = packing.measure_pressure(res.positions, disks)
        trace.append((res.iterations, p))
        results[method], traces[method] = (res, p, seconds), np.array(trace)
        print(f"{method:7s} converged={res.converged!s:5s} iterations={res.iterations:7d} max|F|={res.max_force:9.2e} "
              f"P={p:.6f} energy={res.energy:.8g}  ({seconds:.1f} s)")
    return results, traces


budgets = {"newton": None, "fire": None, "damped": 10_000}  # None: the method's default limit
results, traces = relax_all(data, budgets)
newton_cli = data["positions_after"] - center
same_as_cli = np.max(np.abs(results["newton"][0].positions - newton_cli))
print(f"\nnewton here vs the CLI run: max |x - x_cli| = {same_as_cli:.2g}")

# %% [markdown]
# How different are the end states? Each method's end positions against Newton's, relative to the size of the
# growth response itself (the rms of $\mathbf x_\mathrm{end} - \mathbf x_\mathrm{before}$ for Newton):

# %%
growth_size = np.sqrt(np.mean(np.sum((results["newton"][0].positions - before) ** 2, axis=1)))
print(f"rms growth displacement (newton): {growth_size:.3g}")
for method in ("fire", "damped"):
    diff = np.hypot(*(results[method][0].positions - results["newton"][0].positions).T)
    print(f"{method:7s} vs newton: rms |dx| / rms growth displacement = {np.sqrt(np.mean(diff**2)) / growth_size:.3g}"
          f"; grains that differ by more than 10 % of it: {np.mean(diff > 0.1 * growth_size):.1%}")
energy_newton, p_newton = results["newton"][0].energy, results["newton"][1]
for method in ("fire", "damped"):
    print(f"{method:7s}: energy / newton's = {results[method][0].energy / energy_newton:.4f}, "
          f"pressure / newton's = {results[method][1] / p_newton:.4f}")

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
for method, (res, _, _) in results.items():
    it, pr = traces[method].T
    ax1.plot(np.maximum(it, 1), pr, "-", label=f"{method} ({'converged' if res.converged else 'budget reached'})")
ax1.axhline(run["pressure_before"], color="0.5", ls=":", label="before growth")
ax1.set(xscale="log", xlabel="iteration", ylabel="contact pressure", title="relaxing the same grown packing")
ax1.legend(fontsize=8)
for method, color in (("fire", "tab:orange"), ("damped", "tab:green")):
    d_end = results[method][0].positions - before
    ax2.plot(r_i, np.sum(d_end * e_t, axis=1), ".", color=color, ms=3, label=method)
ax2.plot(r_i, np.sum((results["newton"][0].positions - before) * e_t, axis=1), "k.", ms=2, label="newton")
ax2.set(xlabel="r", ylabel=r"$d_\theta$ per grain", title="tangential response by relaxer")
ax2.legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# Read the ratios above. The two minimisers, which follow the energy downhill, can be compared with each other and
# with the budget-limited damped dynamics, which carries momentum across energy barriers and can leave the basin
# the grown packing started in: its end state (energy, pressure, per-grain $d_\theta$) is then a different packing
# altogether, even before it has converged. Grain-level displacements, and above all the tangential ones that
# carry the odd (chiral) signal, depend on the relaxer; a fit needs angle averages with honest errors, several
# packings, and one relaxer throughout a comparison (notebook 3).
#
# For contrast, the same protocol far above jamming, at $P = 2$ (the paper's quasi-elastic case), with the same
# iteration budget for damped dynamics:

# %%
high = simulate("--N", N, "--pressure", 2.0, "--R-ratio", R_RATIO, "--seed", SEED, "--out", workdir / "high.npz")
print(f"P = 2: pressure before / after growth {high['pressure_before']:.6g} / {high['pressure_after']:.6g} "
      f"({100 * (high['pressure_after'] / high['pressure_before'] - 1):+.2f} %)")
high_data = np.load(workdir / "high.npz")
high_results, high_traces = relax_all(high_data, {"newton": None, "damped": 10_000})
high_before = high_data["positions_before"] - high_data["center"]
high_growth = np.sqrt(np.mean(np.sum((high_results["newton"][0].positions - high_before) ** 2, axis=1)))
high_diff = np.hypot(*(high_results["damped"][0].positions - high_results["newton"][0].positions).T)
print(f"damped vs newton at P = 2: rms |dx| / rms growth displacement = "
      f"{np.sqrt(np.mean(high_diff**2)) / high_growth:.3g}; "
      f"pressure / newton's = {high_results['damped'][1] / high_results['newton'][1]:.4f}")

fig, ax = plt.subplots(figsize=(6.5, 3.6))
for label, tr_, p0 in (("P = 0.005", traces, run["pressure_before"]), ("P = 2", high_traces, high["pressure_before"])):
    for method, ls in (("newton", "-"), ("damped", "--")):
        it, pr = tr_[method].T
        ax.plot(np.maximum(it, 1), pr / p0, ls, label=f"{label}, {method}")
ax.axhline(1, color="0.5", ls=":")
ax.set(xscale="log", xlabel="iteration", ylabel="pressure / pressure before growth",
       title="low against high pressure")
ax.legend(fontsize=8)
plt.show()

# %% [markdown]
# Compare the two printed pressure changes: far above jamming growth leaves the pressure nearly unchanged and the
# relaxers end at the same pressure (the printed ratio), whereas near jamming both depend on the path. The
# damped run's positions still differ from Newton's at $P = 2$ because it has not converged within the budget
# (compare its max $|F|$ with the tolerance).
#
# ## 4.3 numpy and LAMMPS engines from the same packing
#
# The paper used LAMMPS. With the optional extra (`pip install "oddgrowth[lammps]"`), `simulate --engine lammps
# --initial FILE` starts LAMMPS from a given packing with the same force law. The LAMMPS engine relaxes by damped
# dynamics only and uses LAMMPS's wall convention (`--wall-convention lammps`), so we compare it with the numpy
# engine under that wall convention and with the same relaxer (damped dynamics with a small drag), at $P = 2$.

# %%
LAMMPS_TIMEOUT = 300  # seconds: a run that takes longer is a failure of this notebook (it takes ~10 s)
DRAG = 0.3  # the same small viscous drag for both engines shortens the damped relaxations ~20x
engines = {}
has_lammps = importlib.util.find_spec("lammps") is not None
if not has_lammps:
    print("The lammps Python package is not installed (it is the optional extra `oddgrowth[lammps]`):\n"
          "the numpy/LAMMPS comparison is not run here. Install it and re-run this cell.")
else:
    for engine in ("numpy", "lammps"):
        start = time.perf_counter()
        summary = simulate("--engine", engine, "--relax", "damped", "--drag", DRAG, "--wall-convention", "lammps",
                           "--initial", workdir / "high.npz", "--R-ratio", R_RATIO, "--out", workdir / f"{engine}.npz",
                           timeout=LAMMPS_TIMEOUT)
        out = np.load(workdir / f"{engine}.npz")
        x0 = out["positions_before"] - out["center"]
        d = out["positions_after"] - out["center"] - x0
        r0 = np.hypot(*x0.T)
        d_r_engine = np.sum(d * x0 / r0[:, None], axis=1)
        bins = np.clip(np.digitize(r0, edges) - 1, 0, edges.size - 2)
        engines[engine] = (summary, np.bincount(bins, d_r_engine, minlength=edges.size - 1) / np.bincount(
            bins, minlength=edges.size - 1))
        print(f"{engine:6s}: {time.perf_counter() - start:5.1f} s, relaxer {summary['relax_method']}, "
              f"pressure before / after growth {summary['pressure_before']:.6g} / {summary['pressure_after']:.6g}")
if len(engines) == 2:
    mean_numpy, mean_lammps = engines["numpy"][1], engines["lammps"][1]
    scale = np.max(np.abs(mean_numpy))
    print("binned d_r, (lammps - numpy) / max|numpy|:", np.round((mean_lammps - mean_numpy) / scale, 3))
    fig, ax = plt.subplots(figsize=(6, 3.5))
    centres = 0.5 * (edges[1:] + edges[:-1])
    ax.plot(centres, mean_numpy, "ko-", label="numpy engine (damped)")
    ax.plot(centres, mean_lammps, "s--", color="tab:purple", label="LAMMPS engine (damped)")
    ax.set(xlabel="r (bin centre)", ylabel="binned $d_r$", title="same packing (P = 2), two engines")
    ax.legend()
    plt.show()
