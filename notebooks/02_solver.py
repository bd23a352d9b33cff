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
# # 2. Evaluating the solution: regimes, the printed formula, speed against error
#
# Notebook 1 derived $v(r) = s\,h_r(A)\,\mathbf e_r$ with $A = D^{-1}\Gamma$, eigenvalues
# $\omega_{m,p}^2 = \tfrac{\kappa}{4}\big[(3-\nu)\cos\theta \mp \sqrt{(3-\nu)^2\cos^2\theta - 8(1-\nu)}\big]$.
# In floating point the same formula behaves very differently across parameter space. `oddgrowth.solve`
# picks a branch (`regime`) for each case and reports a condition number; `oddgrowth.paper_formula` is the
# paper's printed App. C formula, transcribed literally; `oddgrowth.numerics.reference` is an independent
# mpmath oracle (boundary system at 40+ digits, or a power series in $r$ at the double root).
#
# Lengths are in the units of $R$ and $r_\mathrm{out}$; $\kappa$ in 1/length$^2$. The dimensionless number that
# decides the physics is $\kappa r_\mathrm{out}^2$.

# %%
import contextlib
import math
import time

import matplotlib.pyplot as plt
import numpy as np
from scipy import special

import oddgrowth
from oddgrowth.numerics.reference import reference_displacement

R, r_out, nu = 450.0, 75.0, 0.35  # the paper's odd scene (R/r_out = 6)
theta_c = math.acos(math.sqrt(8 * (1 - nu)) / (3 - nu))  # double root (notebook 1)
radii = np.linspace(0.0, r_out, 9)  # where the oracle is evaluated


def scene(kr2, theta):
    """Keyword arguments for kappa r_out^2 = kr2."""
    return dict(kappa=kr2 / r_out**2, theta=theta, nu=nu, R=R, r_out=r_out)


def oracle(kr2, theta, r=radii, **kw):
    d_r, d_t = reference_displacement(r, **scene(kr2, theta), **kw)
    return np.array([[float(x) for x in d_r], [float(x) for x in d_t]])


def rel_error(d, ref):
    """Normwise relative error max_r |d - d_ref| / max_r |d_ref| over both components (nan stays nan)."""
    d = np.asarray(d, dtype=float)
    with np.errstate(invalid="ignore"):
        return float(np.max(np.abs(d - ref)) / np.max(np.abs(ref))) if np.all(np.isfinite(d)) else float("nan")


print(f"R = {R}, r_out = {r_out}, nu = {nu}; double root at theta_c = {theta_c:.6f} rad")

# %% [markdown]
# ## 2.1 The regimes
#
# One representative per regime. `condition` times $2.2\times10^{-16}$ is the error floor of *any* float64
# evaluation at those parameters (it grows next to a resonance $J_1(\omega r_\mathrm{out}) = 0$).

# %%
cases = {
    "kappa = 0 (elastic)": (0.0, 0.0),
    "tiny kappa": (1e-9, math.pi / 6),
    "real frequencies": (146.25, 0.3),
    "double root": (146.25, theta_c),
    "complex frequencies": (146.25, math.pi / 2),
    "anti-screening, large kappa r_out^2": (1e5, 2.5),
}
r_plot = np.linspace(0.0, r_out, 301)
fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
print(f"{'case':38s} {'kappa r_out^2':>13s} {'theta':>8s}  {'regime':10s} {'condition':>10s}  {'error vs oracle':>15s}")
for label, (kr2, th) in cases.items():
    sol = oddgrowth.solve(r_plot, **scene(kr2, th))
    err = rel_error(oddgrowth.displacement(radii, **scene(kr2, th)), oracle(kr2, th))
    print(f"{label:38s} {kr2:13.4g} {th:8.4f}  {sol.regime:10s} {sol.condition:10.3g}  {err:15.2g}")
    scale = np.max(np.hypot(sol.d_r, sol.d_theta))
    axes[0].plot(r_plot / r_out, sol.d_r / scale, label=f"{label} [{sol.regime}]")
    axes[1].plot(r_plot / r_out, sol.d_theta / scale)
axes[0].set(xlabel="$r/r_{out}$", ylabel=r"$d_r / \max|d|$", title="radial")
axes[1].set(xlabel="$r/r_{out}$", ylabel=r"$d_\theta / \max|d|$", title="tangential")
fig.legend(loc="lower center", ncol=3, fontsize=8, bbox_to_anchor=(0.5, -0.12))
fig.tight_layout()
plt.show()

# %% [markdown]
# The branch chosen over the whole $(\kappa r_\mathrm{out}^2, \theta)$ plane, and the condition number. The
# confluent branch is a thin band around $\theta = \pm\theta_c$ (the grid has one row exactly there). The
# lines of large condition are the resonances of real frequencies ($|\theta| < \theta_c$); in the complex regime
# ($|\theta| > \theta_c$) the frequencies leave the real axis and the condition stays low.

# %%
kr2_grid = np.logspace(-2, 4, 120)
# one row exactly at each double root
theta_grid = np.sort(np.concatenate([np.linspace(-math.pi, math.pi, 91), [-theta_c, theta_c]]))
regime_names = ["elastic", "series", "bessel", "confluent", "resonance"]
regime_map = np.zeros((theta_grid.size, kr2_grid.size))
log_condition = np.zeros_like(regime_map)
r_few = np.array([0.25, 0.5, 0.75]) * r_out
start = time.perf_counter()
for i, th in enumerate(theta_grid):
    for j, kr2 in enumerate(kr2_grid):
        try:
            sol = oddgrowth.solve(r_few, **scene(kr2, th))
            regime_map[i, j], log_condition[i, j] = regime_names.index(sol.regime), np.log10(sol.condition)
        except oddgrowth.ResonanceError as exc:
            regime_map[i, j], log_condition[i, j] = regime_names.index("resonance"), np.log10(exc.condition)
print(f"{regime_map.size} solves in {time.perf_counter() - start:.2f} s")
for k, name in enumerate(regime_names):
    print(f"  {name:10s}: {np.mean(regime_map == k):6.1%} of the grid")

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
cmap = plt.get_cmap("tab10", len(regime_names))
im = ax1.pcolormesh(kr2_grid, theta_grid, regime_map, cmap=cmap, vmin=-0.5, vmax=len(regime_names) - 0.5,
                    shading="nearest")
cbar = fig.colorbar(im, ax=ax1, ticks=range(len(regime_names)))
cbar.ax.set_yticklabels(regime_names)
im2 = ax2.pcolormesh(kr2_grid, theta_grid, log_condition, cmap="magma", shading="nearest")
fig.colorbar(im2, ax=ax2, label="log10 condition")
for ax in (ax1, ax2):
    ax.set_xscale("log")
    ax.set_xlabel(r"$\kappa r_{out}^2$")
    for sign in (1, -1):
        ax.axhline(sign * theta_c, color="w", lw=0.6, ls="--")
ax1.set_ylabel(r"$\theta$")
ax1.set_title("branch used by oddgrowth.solve")
ax2.set_title(r"condition ($\theta = \pm\theta_c$ dashed)")
fig.tight_layout()
plt.show()

# %% [markdown]
# ## 2.2 Resonance
#
# At $\theta = 0$, $A$ is diagonal: $\omega_m^2 = \kappa(1-\nu)/2$ (radial mode) and $\omega_p^2 = \kappa$
# (tangential mode). When $\omega r_\mathrm{out}$ hits a zero $j_{1,k}$ of $J_1$ the homogeneous problem has a
# non-trivial solution, so the forced one has no unique solution. `solve` raises `ResonanceError` (naming the
# mode); next to it the condition number grows like $1/|\omega r_\mathrm{out}/j_{1,k} - 1|$, and the achieved
# error follows condition $\times$ eps.

# %%
j1_zeros = special.jn_zeros(1, 3)
kr2_res = 2 * j1_zeros[0] ** 2 / (1 - nu)  # omega_m r_out = j_{1,1}
try:
    oddgrowth.solve([10.0, 40.0], **scene(kr2_res, 0.0))
except oddgrowth.ResonanceError as exc:
    print("ResonanceError:", exc)
    print(f"  mode = {exc.mode}, omega r_out = {exc.omega * r_out:.12g} (j_11 = {j1_zeros[0]:.12g}), "
          f"condition = {exc.condition:.3g}")

eps = np.finfo(float).eps
print(f"\n{'relative distance':>18s} {'condition':>10s} {'condition*eps':>14s} {'max|d_r|':>10s} {'error':>10s}")
for distance in (1e-2, 1e-4, 1e-6, 1e-8, 1e-10):
    kr2 = kr2_res * (1 + distance)
    sol = oddgrowth.solve(radii, **scene(kr2, 0.0))
    err = rel_error([sol.d_r, sol.d_theta], oracle(kr2, 0.0))
    amp = np.max(np.abs(sol.d_r))
    print(f"{distance:18.0e} {sol.condition:10.3g} {sol.condition * eps:14.2g} {amp:10.3g} {err:10.2g}")

# %% [markdown]
# The response itself diverges at a resonance of a mode the growth source drives. At $\theta = 0.2$ both modes
# couple to the radial source; the resonances sit where $\omega_{m,p}^2 r_\mathrm{out}^2 = j_{1,k}^2$, i.e. at
# $\kappa r_\mathrm{out}^2 = j_{1,k}^2 / (\omega^2/\kappa)$ with the eigenvalues from `Solution.omega_sq`:

# %%
theta_scan = 0.2
kr2_scan = np.linspace(0.5, 120, 3000)
amplitude = np.full(kr2_scan.size, np.nan)
for k, kr2 in enumerate(kr2_scan):
    with contextlib.suppress(oddgrowth.ResonanceError):  # left as nan
        sol = oddgrowth.solve(r_few, **scene(kr2, theta_scan))
        amplitude[k] = np.max(np.hypot(sol.d_r, sol.d_theta))
elastic_amplitude = np.max(np.abs(oddgrowth.solve(r_few, **scene(0.0, 0.0)).d_r))
# omega^2 r_out^2 per unit kappa r_out^2
per_unit = [w.real for w in oddgrowth.solve([0.0], **scene(1.0, theta_scan)).omega_sq]
fig, ax = plt.subplots(figsize=(8, 3.2))
ax.semilogy(kr2_scan, amplitude / elastic_amplitude, lw=0.8)
for z in j1_zeros:
    for w2, mode, color in zip(per_unit, "mp", ("tab:green", "tab:red")):
        if z**2 / w2 < kr2_scan[-1]:
            ax.axvline(z**2 / w2, color=color, lw=0.6, ls="--")
            print(f"resonance omega_{mode} r_out = {z:.4f} at kappa r_out^2 = {z**2 / w2:.3f}")
ax.set(xlabel=rf"$\kappa r_{{out}}^2$ ($\theta$ = {theta_scan})", ylabel=r"$\max|d|$ / elastic",
       title=r"resonances: $\omega_m r_{out} = j_{1,k}$ (green), $\omega_p r_{out} = j_{1,k}$ (red)")
plt.show()

# %% [markdown]
# ## 2.3 Where the printed formula fails
#
# Four sweeps, each against the mpmath oracle: (a) the sign of $\theta$, (b) $\kappa \to 0$, (c) the double root,
# (d) large $\kappa r_\mathrm{out}^2$. A `nan` means the printed formula returned inf or nan.

# %%
sweeps = {
    "(a) theta (kappa r_out^2 = 50)": ("theta", np.linspace(-3.0, 3.0, 25), lambda x: (50.0, x)),
    "(b) kappa -> 0 (theta = 0.3)": ("kappa r_out^2", np.logspace(-13, 1, 15), lambda x: (x, 0.3)),
    "(c) double root (kappa r_out^2 = 146)": ("|theta/theta_c - 1|", np.logspace(-15, -1, 15),
                                              lambda x: (146.25, theta_c * (1 - x))),
    "(d) large kappa (theta = pi/2)": ("kappa r_out^2", np.logspace(2, 6.3, 18), lambda x: (x, math.pi / 2)),
}
results = {}
start = time.perf_counter()
for name, (_, xs, params) in sweeps.items():
    errors = []
    for x in xs:
        kr2, th = params(x)
        ref = oracle(kr2, th, method="series" if name.startswith("(c)") else "boundary")
        with np.errstate(all="ignore"):
            paper = oddgrowth.paper_formula(radii, **scene(kr2, th))
        errors.append((rel_error(paper, ref), rel_error(oddgrowth.displacement(radii, **scene(kr2, th)), ref)))
    results[name] = np.array(errors)
print(f"oracle sweeps: {time.perf_counter() - start:.1f} s")

fig, axes = plt.subplots(2, 2, figsize=(11, 7))
for ax, (name, (xlabel, xs, _)) in zip(axes.flat, sweeps.items()):
    paper_err, stable_err = results[name].T
    floor = np.finfo(float).eps
    ax.plot(xs, np.maximum(paper_err, floor), "o-", color="tab:red", ms=3, label="paper_formula")
    ax.plot(xs, np.maximum(stable_err, floor), "s-", color="k", ms=3, label="oddgrowth.displacement")
    failed = ~np.isfinite(paper_err)
    if failed.any():
        ax.plot(xs[failed], np.full(failed.sum(), 1.0), "x", color="tab:red", ms=8, label="paper: inf/nan")
    ax.set_yscale("log")
    if not name.startswith("(a)"):
        ax.set_xscale("log")
    ax.set(xlabel=xlabel, ylabel="relative error", title=name)
axes[0, 0].legend(fontsize=8)
axes[1, 1].legend(fontsize=8)
fig.tight_layout()
plt.show()

with np.errstate(all="ignore"):
    at_zero = oddgrowth.paper_formula(radii[1:4], **scene(0.0, 0.3))
print("paper_formula at kappa = 0 exactly:", at_zero)
for name, (xlabel, xs, _) in sweeps.items():
    paper_err, stable_err = results[name].T
    finite = np.isfinite(paper_err)
    worst = np.argmax(np.where(finite, paper_err, -1.0))
    line = f"{name}: paper worst finite error {paper_err[worst]:.3g} at {xlabel} = {xs[worst]:.3g}"
    if not finite.all():
        line += f", inf/nan from {xlabel} = {xs[~finite][0]:.3g} on"
    print(line + f"; stable worst {np.max(stable_err):.2g}")

# %% [markdown]
# Read the four panels against notebook 1:
#
# * (a) for $\theta < 0$ the printed $d_\theta$ has the wrong sign (the principal square root returns
#   $|\sin\theta|$), an error of order 1;
# * (b) the printed formula divides brackets of order $\kappa^2$ by $C \sim 1/\kappa^3$: the error grows as
#   $\kappa \to 0$ (0/0, i.e. nan, at $\kappa = 0$); the stable solver sums the series of $h$ instead;
# * (c) it divides by $\omega_m^2 - \omega_p^2$, which vanishes at the double root; the stable solver takes
#   the divided difference by quadrature of $h'$ there;
# * (d) unscaled $J_1$ of a complex argument overflows for large $|\omega| r_\mathrm{out}$; the stable solver
#   works with exponentially scaled Bessel ratios.
#
# Mirror symmetry, the physical content of (a): $\theta \to -\theta$ must flip $d_\theta$ and keep $d_r$.

# %%
d_plus = np.array(oddgrowth.displacement(r_plot, **scene(146.25, math.pi / 6)))
d_minus = np.array(oddgrowth.displacement(r_plot, **scene(146.25, -math.pi / 6)))
p_minus = np.array(oddgrowth.paper_formula(r_plot, **scene(146.25, -math.pi / 6)))
print("stable: max|d_r(+) - d_r(-)| =", np.max(np.abs(d_plus[0] - d_minus[0])),
      "  max|d_theta(+) + d_theta(-)| =", np.max(np.abs(d_plus[1] + d_minus[1])))
print("paper:  max|d_theta(+) + d_theta_paper(-)| / max|d_theta| =",
      f"{np.max(np.abs(d_plus[1] + p_minus[1])) / np.max(np.abs(d_plus[1])):.3g}")

# %% [markdown]
# ## 2.4 The model of the scene: wall and growth source
#
# Two approximations of App. C are options of `solve`:
#
# * `wall="clamped"` is the paper's $\mathbf d(r_\mathrm{out}) = 0$; the MD container is frictionless, so
#   `wall="sliding"` imposes $d_r = 0$ and zero shear traction $d_\theta' - d_\theta/r = 0$ instead;
# * `source="leading"` is the paper's $\lambda\phi' \approx -\lambda r/R^2$; `source="exact"` uses the exact
#   flattened-sphere $\phi$ (closed form plus a Chebyshev remainder with an error estimate).
#
# `tol=` asks for the cheapest evaluator whose error bound against the exact-source model meets the tolerance;
# the result says which one it chose (`source`, `evaluator`, `error_bound`). The oracle for these is
# `oddgrowth.numerics.reference_walls` (mpmath power series in $r$, both walls, both sources).

# %%
from oddgrowth.numerics.reference_walls import reference_displacement_walls  # noqa: E402


def oracle_walls(kr2, theta, wall, source, r=radii):
    d_r, d_t = reference_displacement_walls(r, **scene(kr2, theta), wall=wall, source=source)
    return np.array([[float(x) for x in d_r], [float(x) for x in d_t]])


fig, axes = plt.subplots(1, 2, figsize=(11, 3.6))
for wall, style in (("clamped", "-"), ("sliding", "--")):
    for source, color in (("leading", "k"), ("exact", "tab:blue")):
        sol = oddgrowth.solve(r_plot, **scene(146.25, 0.3), wall=wall, source=source)
        axes[0].plot(r_plot / r_out, sol.d_r, style, color=color, label=f"{wall}, {source}")
        axes[1].plot(r_plot / r_out, sol.d_theta, style, color=color)
        err = rel_error(oddgrowth.displacement(radii, **scene(146.25, 0.3), wall=wall, source=source),
                        oracle_walls(146.25, 0.3, wall, source))
        print(f"{wall:8s} {source:8s} d_theta(r_out) = {sol.d_theta[-1]:+.3e}   error vs oracle {err:.2g}")
axes[0].set(xlabel="$r/r_{out}$", ylabel="$d_r$", title=r"$\kappa r_{out}^2$ = 146, $\theta$ = 0.3")
axes[1].set(xlabel="$r/r_{out}$", ylabel=r"$d_\theta$")
axes[0].legend(fontsize=8)
fig.tight_layout()
plt.show()

# %% [markdown]
# The leading-order source is an expansion in $(r_\mathrm{out}/R)^2$; how far it is from the exact one depends on
# the scene, and `tol` decides per scene whether the difference matters:

# %%
print(f"{'R/r_out':>8s} {'max|exact - leading| / max|d|':>30s} {'(r_out/R)^2':>12s}")
for ratio in (2.0, 4.0, 6.0, 12.0):
    kw = dict(kappa=0.0, theta=0.0, nu=nu, R=ratio * r_out, r_out=r_out)
    lead = np.array(oddgrowth.displacement(r_plot, **kw, source="leading"))
    exact = np.array(oddgrowth.displacement(r_plot, **kw, source="exact"))
    print(f"{ratio:8.1f} {np.max(np.abs(exact - lead)) / np.max(np.abs(exact)):30.3g} {ratio**-2:12.4g}")
print()
for tol in (1e-1, 2e-2, 1e-3, 1e-8):
    sol = oddgrowth.solve(radii, **scene(146.25, 0.3), tol=tol)
    print(f"tol = {tol:7.0e}: source = {sol.source:8s} evaluator = {sol.evaluator!r}, "
          f"error bound = {sol.error_bound:.2g}")

# %% [markdown]
# ## 2.5 Speed against error
#
# Each evaluator on $10^5$ radii (best of 3), and its error against the oracle of its own model at the 9 radii
# above, for three scenes. "two j1 calls" is the floor of any float64 evaluation with real frequencies: the two
# Bessel functions the answer is made of, and nothing else (no error: it is not a solution by itself).

# %%
r_many = np.linspace(0.0, r_out, 100_000)


def best_time(fn, repeat=3):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def two_j1_calls(kr2, theta):
    w = np.sqrt(np.array(oddgrowth.solve([0.0], **scene(kr2, theta)).omega_sq, dtype=complex))
    if np.all(w.imag == 0):
        return special.j1(w[0].real * r_many), special.j1(w[1].real * r_many)
    return special.jv(1, w[0] * r_many)  # one complex call per conjugate pair


speed_scenes = {"real frequencies": (146.25, 0.3), "complex frequencies": (146.25, math.pi / 2),
                "tiny kappa": (1e-6, 0.3)}
#: name -> (function of (kappa r_out^2, theta, r), the (wall, source) of the model it evaluates)
evaluators = {
    "clamped, leading": (lambda kr2, th, r: oddgrowth.displacement(r, **scene(kr2, th)), ("clamped", "leading")),
    "paper_formula": (lambda kr2, th, r: oddgrowth.paper_formula(r, **scene(kr2, th)), ("clamped", "leading")),
    "sliding, leading": (lambda kr2, th, r: oddgrowth.displacement(r, **scene(kr2, th), wall="sliding"),
                         ("sliding", "leading")),
    "clamped, exact": (lambda kr2, th, r: oddgrowth.displacement(r, **scene(kr2, th), source="exact"),
                       ("clamped", "exact")),
    "sliding, exact": (
        lambda kr2, th, r: oddgrowth.displacement(r, **scene(kr2, th), wall="sliding", source="exact"),
        ("sliding", "exact"),
    ),
}
timing = {}
print(f"{'scene':22s} {'evaluator':22s} {'ms / 1e5 radii':>15s} {'error':>9s}")
for sname, (kr2, th) in speed_scenes.items():
    refs = {model: oracle_walls(kr2, th, *model) for model in {m for _, m in evaluators.values()}}
    for ename, (fn, model) in evaluators.items():
        seconds = best_time(lambda fn=fn, kr2=kr2, th=th: fn(kr2, th, r_many))
        with np.errstate(all="ignore"):
            err = rel_error(fn(kr2, th, radii), refs[model])
        timing[sname, ename] = (seconds, err)
        print(f"{sname:22s} {ename:22s} {1e3 * seconds:15.2f} {err:9.2g}")
    seconds = best_time(lambda kr2=kr2, th=th: two_j1_calls(kr2, th))
    timing[sname, "two j1 calls"] = (seconds, float("nan"))
    print(f"{sname:22s} {'two j1 calls (floor)':22s} {1e3 * seconds:15.2f} {'-':>9s}")
start = time.perf_counter()
oracle(146.25, 0.3, r=np.linspace(0.0, r_out, 100))
oracle_seconds = (time.perf_counter() - start) * 1000  # extrapolated from 100 to 1e5 radii
print(f"{'real frequencies':22s} {'mpmath oracle (x1000)':22s} {1e3 * oracle_seconds:15.0f} {'40 digits':>9s}")

fig, ax = plt.subplots(figsize=(7, 4))
markers = {"real frequencies": "o", "complex frequencies": "s", "tiny kappa": "^"}
colors = dict(zip(evaluators, ("k", "tab:red", "tab:green", "tab:blue", "tab:purple")))
for (sname, ename), (seconds, err) in timing.items():
    if ename in colors:
        ax.loglog(1e3 * seconds, max(err, np.finfo(float).eps), markers[sname], color=colors[ename], ms=7,
                  label=f"{ename}, {sname}")
    else:
        ax.axvline(1e3 * seconds, color="0.6", lw=0.8, ls=":")
ax.set(xlabel="ms per 1e5 radii (dotted: two j1 calls)", ylabel="relative error vs oracle",
       title="speed against error")
ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5))
plt.show()

# %% [markdown]
# Next: [03_fitting](03_fitting.py) turns the solver around: given measured displacements, which
# $(\kappa, \theta, \nu)$, and how sure can one be?
