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
# # 1. From the energy functional to the Bessel solution
#
# The paper models a jammed granular disk of radius $r_\mathrm{out}$ that grows by the area factor of a
# flattened sphere of radius $R$. Its displacement $\mathbf d$ obeys
#
# $$\Delta \mathbf d + \lambda\,\nabla(\nabla\cdot\mathbf d - \phi) + \kappa\,\mathrm{Rot}(\theta)\,\mathbf d = 0,
# \qquad \mathbf d(r_\mathrm{out}) = 0,\qquad \lambda = \frac{1+\nu}{1-\nu}.$$
#
# This notebook follows the argument with `oddgrowth.derivations` (sympy). Every step is a module with a
# `derive()` function returning a `Step` (`report.STEPS` maps each step's name to it): the checks it verified
# (symbolically or at 40 digits with mpmath),
# the paper's statements it contradicts (errata, with line numbers of the paper's LaTeX source) and named
# results (sympy expressions). We run each step, then look at the expressions themselves.
#
# Order: growth metric and its curvature (`metric`) -> energy and Euler-Lagrange equations (`energy`) ->
# axisymmetric reduction (`polar`) -> eigenvalues, closed form, limits (`solution`) -> the errata.

# %%
import matplotlib.pyplot as plt
import mpmath
import numpy as np
import sympy as sp
from IPython.display import Markdown, Math, display

import oddgrowth
from oddgrowth.derivations import energy, metric, polar, report, solution
from oddgrowth.derivations.symbols import R, Y, kappa, kappa_p, lam_of_nu, nu, r, r_out, theta


def show(label, expr):
    """Display ``label = expr`` as LaTeX."""
    display(Math(label + " = " + sp.latex(expr)))


def summarize(step):
    """One line per check of a derivation step, then the totals."""
    for check in step.checks:
        print(f"{'ok ' if check.passed else 'FAIL'} [{check.method:8s}] {check.name}")
    passed = sum(c.passed for c in step.checks)
    print(f"-> {step.name}: {passed}/{len(step.checks)} checks passed, {len(step.errata)} errata, {step.seconds:.1f} s")


steps = {}

# %% [markdown]
# ## 1.1 The growth metric and its curvature (App. A)
#
# Growth prescribes the reference metric $\bar g_0 = \phi(r)\,\eta$ ($\eta$ flat). `metric` computes its
# Gaussian curvature from the general formula (Christoffel symbols, Riemann tensor,
# $K = R_{r\vartheta r\vartheta}/\det g$), checks the formula on the flat plane in polar coordinates and on the
# sphere, and only then applies it.

# %%
steps["metric"] = report.STEPS["metric"]()
summarize(steps["metric"])

# %% [markdown]
# The curvature of a conformally flat metric $e^{2\varphi(r)}\eta$ for a general $\varphi(r)$, and of the paper's
# $\phi$ with its $c = \sqrt{4 - (r_\mathrm{out}/R)^2}$:

# %%
coords = (r, metric.t_angle)
f = sp.Function("varphi")(r)
K_conformal = sp.simplify(metric.gaussian_curvature(metric.conformal_polar_metric(sp.exp(2 * f)), coords))
show(r"K\left(e^{2\varphi}\eta\right)", K_conformal)
phi = metric.phi_paper(metric.c_paper())
show(r"\phi(r)", phi)
show(r"K(\phi\,\eta)", metric.gaussian_curvature(metric.conformal_polar_metric(phi), coords))

# %% [markdown]
# So $K = -e^{-2\varphi}\Delta\varphi$. The paper (App. A, source line 206) prints $-e^{+2\varphi}\Delta\varphi$.
# Evaluated on the paper's own $\phi = e^{2\varphi}$, that printed expression is not even constant:

# %%
phi_c = metric.phi_paper()  # c left symbolic
varphi = sp.log(phi_c) / 2
lap_varphi = sp.diff(varphi, r, 2) + sp.diff(varphi, r) / r
printed_K = sp.factor(sp.cancel(-phi_c * lap_varphi))
show(r"-e^{+2\varphi}\Delta\varphi\,\big|_{\phi}", printed_K)
print("printed expression == phi^2 / R^2:", sp.cancel(printed_K - phi_c**2 / R**2) == 0)
print("correct expression  == 1 / R^2:  ", sp.cancel(-lap_varphi / phi_c - 1 / R**2) == 0)

# %% [markdown]
# Why this $c$: the paper asks the area of the disk in the grown metric to equal the flat one,
# $\pi r_\mathrm{out}^2$, so that growth redistributes area without adding any (meant to keep the pressure
# unchanged; notebook 4 measures what happens to it in a packing). The area integral and its positive root:

# %%
c = metric.c_sym
area = sp.factor(metric.area_of_disk(metric.phi_paper()))
show(r"\int_0^{r_\mathrm{out}}\!\!\int_0^{2\pi}\phi\,r\,d\vartheta\,dr", area)
show("c", sp.solve(sp.Eq(area, sp.pi * r_out**2), c)[0])
expansion = sp.collect(sp.expand(metric.phi_expansion(6)), metric.eps)
show(r"\phi \;(\epsilon = r_\mathrm{out}/R,\ \rho = r/r_\mathrm{out})", expansion)

# %% [markdown]
# The solver of App. C keeps only the leading term of the source, $\phi'(r) \approx -r/R^2$. How good that
# is depends on $R/r_\mathrm{out}$; the paper's scene is $R/r_\mathrm{out} = 6$:

# %%
phi_num = sp.lambdify((r, R, r_out), phi, modules=["numpy"])
dphi_num = sp.lambdify((r, R, r_out), sp.diff(phi, r), modules=["numpy"])
u = np.linspace(0, 1, 201)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.6))
for ratio in (2, 4, 6):
    ax1.plot(u, phi_num(u, ratio, 1.0), label=f"$R/r_{{out}}$ = {ratio}")
    lead = -u / ratio**2
    ax2.plot(u[1:], dphi_num(u[1:], ratio, 1.0) / lead[1:] - 1, label=f"$R/r_{{out}}$ = {ratio}")
    err = np.max(np.abs(dphi_num(u, ratio, 1.0) - lead)) / np.max(np.abs(lead))
    print(f"R/r_out = {ratio}: max |phi' - (-r/R^2)| / max |r/R^2| = {err:.3g}")
ax1.axhline(1, color="0.7", lw=0.8)
ax1.set(xlabel="$r/r_{out}$", ylabel=r"$\phi(r)$", title="area factor of growth")
ax2.set(xlabel="$r/r_{out}$", ylabel=r"$\phi'/(-r/R^2) - 1$", title="error of the leading-order source")
ax1.legend()
ax2.legend()
fig.tight_layout()
plt.show()

# %% [markdown]
# ## 1.2 Energy -> Euler-Lagrange -> an equation in $\mathbf d$ alone (App. B)
#
# Fields: displacement $\mathbf d$, traceless anelastic strain $q$ and the given growth $\phi$; elastic strain
# $u_\mathrm{el} = (g - \bar g_0 - q)/2$; energy density
# $U = \tfrac12 \mathcal A u_\mathrm{el} u_\mathrm{el} - \frac{Y}{8(1+\nu)} q:q
# + \frac{\mathbf P\cdot\mathbf P}{2\kappa_p}$,
# with the dipole density $P^a = \partial_b Q^{ab}$. `energy` varies it with sympy's `euler_equations`.

# %%
steps["energy"] = report.STEPS["energy"]()
summarize(steps["energy"])

# %%
U = energy.energy_density()
print(f"U has {len(U.args)} terms after expansion")
d1, d2, q11, q12, phi_f = energy.fields()
mu = Y / (2 * (1 + nu))
EL_d1, EL_d2, EL_q11, EL_q12 = energy.euler_lagrange()
x, y = energy.x, energy.y
lhs_d1 = sp.expand(sp.cancel(sp.expand(EL_d1 / (-mu))))
lhs_q11 = sp.expand(sp.cancel(sp.expand(EL_q11 / (-mu))))
show(r"-\frac{1}{\mu}\frac{\delta U}{\delta d_1}", lhs_d1)
show(r"-\frac{1}{\mu}\frac{\delta U}{\delta q_{11}}", lhs_q11)
# regrouped: Lap d1 + lam d/dx (div d - phi) + P_1, with P = -(q11,x + q12,y, q12,x - q11,y)
lam_sym = sp.Symbol("lambda")
div_d = sp.diff(d1, x) + sp.diff(d2, y)
P_1 = -(sp.diff(q11, x) + sp.diff(q12, y))
grouped = sp.diff(d1, x, 2) + sp.diff(d1, y, 2) + lam_sym * sp.diff(div_d - phi_f, x) + P_1
print("delta U/delta d1 = -mu [Lap d1 + lam d_x(div d - phi) + P_1] with lam = (1+nu)/(1-nu): residual",
      sp.cancel(sp.expand(lhs_d1 - grouped.subs(lam_sym, lam_of_nu))))

# %% [markdown]
# The first line is $\Delta d_1 + \lambda\,\partial_1(\nabla\cdot\mathbf d - \phi) + P_1$ with
# $\lambda = (1+\nu)/(1-\nu)$. Eliminating $q$ gives $\Delta(\mathbf P - \mu\kappa_p\mathbf d) = 0$, so (in the gauge
# $\mathbf P = \mu\kappa_p\mathbf d$) the constant in front of $\mathbf d$ is:

# %%
show(r"P/d\ (\text{derived})", energy.P_over_d())
paper_constant = 2 * kappa_p * (1 + nu) / Y
show(r"P/d\ (\text{paper, line 325})", paper_constant)
show(r"\text{ratio derived/paper}", sp.factor(energy.P_over_d() / paper_constant))

# %% [markdown]
# The main text (line 105) writes $u_\mathrm{el} = u - (\phi - 1)I - q$, without the factors $1/2$. With that
# strain the growth term doubles. The $\phi$-coefficient of the $d_1$ equation for both choices:

# %%
half = sp.Rational(1, 2)
for label, factors in (("App. B, u_el = (g - g0 - q)/2", (half, half)), ("main text, u - (phi-1) I - q", (1, 1))):
    eq = sp.expand(energy.euler_lagrange(*factors)[0] / (-mu))
    coefficient = sp.factor(eq.coeff(sp.Derivative(phi_f, energy.x)))
    print(f"{label:32s}: coefficient of d(phi)/dx = {coefficient}   (-lam = {sp.factor(-lam_of_nu)})")

# %% [markdown]
# Finally the odd extension replaces $\mu\kappa_p I$ by $\Gamma = \kappa\,\mathrm{Rot}(\theta)$
# ($\kappa_e = \kappa\cos\theta$ even, $\kappa_o = \kappa\sin\theta$ odd screening):

# %%
show(r"\Gamma", steps["energy"].results["Gamma"])

# %% [markdown]
# ## 1.3 Axisymmetric reduction
#
# With $\mathbf d = d_r(r)\,\mathbf e_r + d_\theta(r)\,\mathbf e_\theta$ the Cartesian operator, projected on
# $\mathbf e_r, \mathbf e_\theta$, loses every dependence on the polar angle (`polar` proves it with an exact
# rational parametrisation of the angle) and becomes
# $D\,L_1[v] + \Gamma v = \lambda\phi'(r)\,\mathbf e_r$, $D = \mathrm{diag}(1+\lambda, 1)$,
# $L_1 = \partial_r^2 + r^{-1}\partial_r - r^{-2}$ (here $\lambda$ is kept as a symbol):

# %%
steps["polar"] = report.STEPS["polar"]()
summarize(steps["polar"])
F_r, F_theta, angle_free, *_ = polar.polar_operator()  # cached by derive()
show("F_r", sp.collect(F_r, [polar.lam, kappa]))
show(r"F_\theta", sp.collect(F_theta, kappa))
print("independent of the polar angle:", angle_free)

# %% [markdown]
# ## 1.4 The Bessel solution (App. C)
#
# $L_1 J_1(\omega r) = -\omega^2 J_1(\omega r)$, so Bessel modes solve the homogeneous system when $\omega^2$ is an
# eigenvalue of $A = D^{-1}\Gamma$:

# %%
steps["solution"] = report.STEPS["solution"]()
summarize(steps["solution"])

# %%
A = solution.A_matrix()
show("A = D^{-1}\\Gamma", A)
trace_A, det_A = solution.screening_invariants()
show(r"\operatorname{tr}A", trace_A)
show(r"\det A", det_A)
w_m, w_p = solution.omega_sq()
show(r"\omega_{m,p}^2", sp.Matrix([w_m, w_p]))

# %% [markdown]
# The two frequencies are real for $(3-\nu)^2\cos^2\theta > 8(1-\nu)$, complex conjugate otherwise, and
# coincide on the *double root* $(3-\nu)^2\cos^2\theta = 8(1-\nu)$. For the paper's odd scene ($\nu = 0.35$):

# %%
disc = sp.expand(((w_p - w_m) * 4 / kappa) ** 2)  # (3 - nu)^2 cos^2 theta - 8 (1 - nu)
cos_c = next(sol for sol in sp.solve(disc, sp.cos(theta)) if sol.subs(nu, 0).is_positive)
show(r"\cos\theta_c", cos_c)
theta_c = float(sp.acos(cos_c.subs(nu, sp.Rational(35, 100))))
print(f"double root at |theta| = {theta_c:.6f} rad = {np.degrees(theta_c):.3f} deg")
print(f"paper's theta = pi/6 = {np.pi / 6:.6f} rad = 30 deg")
for th in (0.0, np.pi / 6, theta_c, np.pi / 2):
    values = [complex(sp.N(e.subs({kappa: 1, nu: sp.Rational(35, 100), theta: th}))) for e in (w_m, w_p)]
    print(f"theta = {th:.4f}: omega^2 / kappa = {values[0]:.4f}, {values[1]:.4f}")

# %% [markdown]
# Compare the paper's $\theta = \pi/6$ with $\theta_c$ printed above: the paper's odd scene lies just on the
# real side of the double root, where the two frequencies nearly coincide and a formula that divides by
# $\omega_p^2 - \omega_m^2$ loses digits.
#
# The closed form found here is $v(r) = s\,h_r(A)\,\mathbf e_r$ with $s = (1+\nu)r_\mathrm{out}/(2R^2)$ and the
# scalar function $h_r(x) = \big(J_1(\sqrt x\,r)/J_1(\sqrt x\,r_\mathrm{out}) - r/r_\mathrm{out}\big)/x$, evaluated
# on the matrix $A$ (Sylvester's formula for distinct eigenvalues). Written out:

# %%
d_r_closed, d_theta_closed = solution.closed_form()
show("s", solution.response_prefactor())
show(r"d_\theta", d_theta_closed)

# %% [markdown]
# Because $h_r$ is entire in $x$ (away from the resonances $J_1(\omega r_\mathrm{out}) = 0$), nothing is singular
# at $\kappa \to 0$ or at the double root. The expansion in $\kappa$ starts with classical elasticity:

# %%
(dr0, dr1, dr2), (dt0, dt1, dt2) = solution.small_kappa_series(3)
show(r"d_r^{(0)}", dr0)
show(r"d_r^{(1)}/\kappa", dr1)
show(r"d_\theta^{(1)}/\kappa", dt1)

# %% [markdown]
# ## 1.5 Where the printed solution goes wrong
#
# The paper prints $d_\theta = C\sqrt{(\kappa^2 - \omega_m^4)(\kappa^2-\omega_p^4)}\,\{\dots\}$. The radicand is a
# perfect square:

# %%
radicand = (kappa**2 - w_m**2) * (kappa**2 - w_p**2)
square = (kappa**2 + w_m * w_p) ** 2 * sp.sin(theta) ** 2
print("radicand - (kappa^2 + w_m^2 w_p^2)^2 sin^2(theta) =",
      sp.expand(sp.expand(radicand - square).subs(sp.sin(theta) ** 2, 1 - sp.cos(theta) ** 2)))
show(r"\kappa^2 + \omega_m^2\omega_p^2", sp.factor(sp.expand(kappa**2 + w_m * w_p)))

# %% [markdown]
# A principal square root returns $|\sin\theta|$: the printed $d_\theta$ has the wrong sign for $\theta < 0$, i.e.
# the paper's formula cannot represent the mirror image of its own scene. At 30 digits (mpmath, the printed
# formula and the closed form of this notebook) on the paper's odd scene and its mirror image:

# %%
scene = dict(kappa=0.026, nu=0.35, R=450.0, r_out=75.0)
radii = np.linspace(0.0, 75.0, 41)[1:-1]
curves = {}
with mpmath.workdps(30):
    for th in (np.pi / 6, -np.pi / 6):
        args = [mpmath.mpf(v) for v in (scene["kappa"], th, scene["nu"], scene["R"], scene["r_out"])]
        closed, printed = (
            np.array([[float(mpmath.re(x)) for x in formula(mpmath.mpf(ri), *args)] for ri in radii])
            for formula in (solution.closed_form_mp, solution.paper_solution_mp)
        )
        curves[th] = closed, printed
        print(f"theta = {th:+.4f}: max|d_theta printed - closed| / max|d_theta| = "
              f"{np.max(np.abs(printed[:, 1] - closed[:, 1])) / np.max(np.abs(closed[:, 1])):.3g};  "
              f"printed d_theta / closed d_theta at r = 37.5: {printed[19, 1] / closed[19, 1]:+.6f}")

fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
for ax, th in zip(axes, curves):
    closed, printed = curves[th]
    ax.plot(radii, closed[:, 1], "k-", label=r"closed form $d_\theta$")
    ax.plot(radii, printed[:, 1], "r--", label=r"printed $d_\theta$")
    ax.plot(radii, closed[:, 0], "b-", lw=0.8, label=r"$d_r$ (both agree)")
    ax.set(xlabel="r", title=rf"$\theta$ = {th:+.3f}")
axes[0].set_ylabel("displacement")
axes[0].legend()
fig.tight_layout()
plt.show()

# %% [markdown]
# The same derived expression is what the float64 solver evaluates: `oddgrowth.displacement` against the 30-digit
# closed form on the mirror-image scene:

# %%
d_r_float, d_theta_float = oddgrowth.displacement(radii, theta=-np.pi / 6, **scene)
closed = curves[-np.pi / 6][0]
worst = max(np.max(np.abs(d_r_float - closed[:, 0])), np.max(np.abs(d_theta_float - closed[:, 1])))
print(f"max |oddgrowth.displacement - closed form| / max|d| = {worst / np.max(np.abs(closed)):.2g}")

# %% [markdown]
# ## 1.6 All errata
#
# Every step recorded the paper's statements it contradicts (`error`) or leaves undetermined (`ambiguity`),
# with the 1-based line of the paper's LaTeX source and the checks that are the evidence. `report` collects
# them (this is what `oddgrowth derive` prints and `docs/ERRATA.md` holds).

# %%
rep = report.Report(tuple(steps.values()), sum(s.seconds for s in steps.values()))
n_checks, n_passed = len(rep.checks), sum(c.passed for c in rep.checks)
kinds = [e.kind for e in rep.errata]
print(f"{n_passed}/{n_checks} checks passed in {rep.seconds:.1f} s; all required results present: {rep.passed}")
print(f"{len(rep.errata)} errata: {kinds.count('error')} errors, {kinds.count('ambiguity')} ambiguities")
rows = ["| line | kind | the paper | correct |", "|---:|---|---|---|"]
for e in rep.errata:
    cut = lambda text: ((text[:140] + " ...") if len(text) > 140 else text).replace("|", "\\|")  # noqa: E731
    rows.append(f"| {e.line} | {e.kind} | `{cut(e.paper)}` | `{cut(e.correct)}` |")
display(Markdown("\n".join(rows)))

# %%
fig, ax = plt.subplots(figsize=(7, 2.8))
names = list(steps)
ax.barh(names, [steps[n].seconds for n in names], color="tab:blue")
for i, n in enumerate(names):
    ax.text(steps[n].seconds, i, f"  {len(steps[n].checks)} checks, {len(steps[n].errata)} errata", va="center")
ax.set(xlabel="seconds", title="derivation steps")
ax.invert_yaxis()
ax.set_xlim(0, 1.6 * max(s.seconds for s in steps.values()))
fig.tight_layout()
plt.show()

# %% [markdown]
# Next: [02_solver](02_solver.py) evaluates this closed form in floating point, in every regime, and shows the
# printed formula failing where the algebra above says it must.
