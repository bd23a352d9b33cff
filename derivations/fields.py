r"""Growth fields beyond the paper's sphere: the Gaussian bump and the scaled sphere (issue 28).

Builders (sympy expressions); checked in :mod:`.fields_checks` (the derivation step ``fields``).

For every area-preserving field ``phi(r)`` on the disk ``r <= r_out``:

* **curvature** of ``phi (dr^2 + r^2 dvartheta^2)`` by the general formula of :mod:`.metric` (Christoffel ->
  Riemann), applied once to a generic conformal factor ``f(r)`` and then to the field:
  ``K = (r f'^2 - f f' - r f f'')/(2 r f^3)``; its integral over the disk is
  ``int K dA = -pi r_out phi'(r_out)/phi(r_out)`` (``K phi r = -(r phi'/(2 phi))'``);
* **source** ``lam phi'(r)``, odd in ``r`` (``phi`` is a function of ``r^2``: what the spectral solver assumes);
* **elastic** (``kappa = 0``) response: ``(1 + lam) L1 d_r = lam phi'`` regular at 0 with ``d_r(r_out) = 0`` is
  ``d_r = (1 + nu)/(2 r) int_0^r s (phi(s) - 1) ds`` (the integration constant is ``-(1 + nu)/2`` because the
  reference area is ``pi r_out^2``), for both walls; clamped ``d_theta = 0``; sliding ``d_theta = B0 r``, the
  rotation of the limit ``kappa -> 0+`` fixed by the torque balance ``int_0^r_out r^2 (sin(theta) d_r + cos(theta)
  B0 r) dr = 0`` (:mod:`.sliding`: at ``kappa = 0`` itself every rotation solves the problem).

The Gaussian bump ``phi = 1 + A [exp(-r^2/(2 w^2)) - g0]``, ``g0 = E1(x)``, ``x = r_out^2/(2 w^2)``,
``E1(s) = (1 - exp(-s))/s``:

.. math::

    K = \frac{A e^{-r^2/2w^2}\,[(2w^2 - r^2)(1 - A g_0) + 2 A w^2 e^{-r^2/2w^2}]}{2 w^4 \phi^3},
    \qquad d_r = \frac{(1+\nu) A r}{4}\,[E_1(r^2/2w^2) - E_1(x)],
    \qquad B_0 = -\frac{(1+\nu) A \tan\theta}{2}\,\frac{1 - E_1(x)(1 + x/2)}{x}.

``K(0) = A/(w^2 phi(0)^2)``.  To first order in ``A``, ``K = A (1 - r^2/(2 w^2)) e^{-r^2/2w^2}/w^2``: a cap of the
sign of ``A`` inside ``r = sqrt(2) w`` and, where the disk reaches beyond it, a ring of the opposite sign; the total
``pi A (r_out/w)^2 e^{-x}/phi(r_out)`` has the sign of ``A`` and vanishes for a narrow bump.  Wide (``w -> oo`` at
``A = w^2/R^2``) the bump is the sphere's leading-order field ``1 + (r_out^2/4 - r^2/2)/R^2``, and ``d_r``, ``B0``
tend to the sphere's leading-order ones.

Uniform growth ``phi = 1 + A`` (not area-preserving: the reference area is ``(1 + A) pi r_out^2``): ``K = 0`` (a
scaled flat metric) and the source ``lam phi' = 0``, so ``d = 0`` solves the clamped problem for every ``kappa``,
``theta``, ``nu`` (the unique solution wherever the clamped problem is solvable): no material responds
coherently, which makes it the null probe of the grains' disorder.

The scaled sphere ``phi = 1 + E (phi_s - 1)`` (``phi_s`` the paper's):
``K = E phi_s^2/(R^2 phi^2) - E (1 - E) phi_s'^2/(2 phi_s phi^3)`` (``1/R^2`` at ``E = 1``), of the sign of ``E``
on the whole disk for ``0 < |E| <= 1`` and ``R >= r_out`` (to first order ``K = E/R^2``); the exact-source elastic
response ``d_r = E (1 + nu) r (r_out^2 - r^2)/(4 R^2 (c^2 + (r/R)^2))`` (the leading one is ``E`` times the paper's).
"""

from __future__ import annotations

import functools

import sympy as sp

from . import metric, polar, sliding
from .symbols import A_amp, E_amp, R, lam_of_nu, nu, r, r_out, theta, width

__all__ = [
    "BUMP_PROFILE",
    "BUMP_TORQUE",
    "B",
    "bump_profile",
    "bump_torque",
    "e1",
    "elastic_d_r",
    "gaussian_B0_blocks",
    "gaussian_B0_closed",
    "gaussian_curvature_closed",
    "gaussian_elastic_blocks",
    "gaussian_elastic_closed",
    "generic_curvature",
    "phi_gaussian",
    "phi_scaled_sphere",
    "phi_uniform",
    "rotation_limit",
    "scaled_sphere_curvature_closed",
    "sphere_exact_elastic_blocks",
    "sphere_exact_elastic_closed",
    "total_curvature",
    "with_helpers_defined",
]

B = sliding.B
s_var = sp.Symbol("s", positive=True)  # integration variable
x_bump = r_out**2 / (2 * width**2)  # x = r_out^2/(2 w^2)


def e1(arg: sp.Expr) -> sp.Expr:
    """``E1(s) = (1 - exp(-s))/s`` (``= 1 - s/2 + ...``, entire); the bump's ``g0`` is ``E1(r_out^2/(2 w^2))``."""
    return (1 - sp.exp(-arg)) / arg


def phi_gaussian() -> sp.Expr:
    """``1 + A [exp(-r^2/(2 w^2)) - g0]``, ``g0 = (2 w^2/r_out^2)(1 - exp(-r_out^2/(2 w^2)))``."""
    g0 = 2 * width**2 / r_out**2 * (1 - sp.exp(-(r_out**2) / (2 * width**2)))
    return 1 + A_amp * (sp.exp(-(r**2) / (2 * width**2)) - g0)


def phi_uniform() -> sp.Expr:
    """``1 + A``: uniform growth, the null probe (:class:`oddgrowth.theory.growth.Uniform`)."""
    return 1 + A_amp + 0 * r


def phi_scaled_sphere() -> sp.Expr:
    """``1 + E (phi_s - 1)`` with the paper's area-preserving ``phi_s`` (:func:`.metric.phi_paper` at ``c``)."""
    return 1 + E_amp * (metric.phi_paper(metric.c_paper()) - 1)


@functools.cache
def generic_curvature() -> sp.Expr:
    """``K`` of ``f(r) (dr^2 + r^2 dvartheta^2)`` for a generic ``f`` by the general formula (Christoffel ->
    Riemann, :func:`.metric.gaussian_curvature`)."""
    f = sp.Function("f")(r)
    return metric.gaussian_curvature(metric.conformal_polar_metric(f), (r, metric.t_angle))


def curvature_of(phi: sp.Expr) -> sp.Expr:
    """:func:`generic_curvature` with ``f = phi``."""
    f = sp.Function("f")(r)
    return generic_curvature().subs(f, phi).doit()


def total_curvature(phi: sp.Expr) -> sp.Expr:
    """``int K dA = -pi r_out phi'(r_out)/phi(r_out)`` (the antiderivative of ``2 pi K phi r`` is ``-pi r phi'/phi``,
    zero at ``r = 0``)."""
    return (-sp.pi * r * sp.diff(phi, r) / phi).subs(r, r_out)


def gaussian_curvature_closed() -> sp.Expr:
    """``A e [(2w^2 - r^2)(1 - A g0) + 2 A w^2 e] / (2 w^4 phi^3)``, ``e = exp(-r^2/(2 w^2))``."""
    e = sp.exp(-(r**2) / (2 * width**2))
    g0 = e1(x_bump)
    return (A_amp * e * ((2 * width**2 - r**2) * (1 - A_amp * g0) + 2 * A_amp * width**2 * e)
            / (2 * width**4 * phi_gaussian() ** 3))


def scaled_sphere_curvature_closed() -> sp.Expr:
    """``E phi_s^2/(R^2 phi^2) - E (1 - E) phi_s'^2/(2 phi_s phi^3)``."""
    p = metric.phi_paper(metric.c_paper())
    phi = phi_scaled_sphere()
    return E_amp * p**2 / (R**2 * phi**2) - E_amp * (1 - E_amp) * sp.diff(p, r) ** 2 / (2 * p * phi**3)


def elastic_d_r(phi: sp.Expr) -> sp.Expr:
    """``(1 + nu)/(2 r) int_0^r s (phi(s) - 1) ds``: the regular ``kappa = 0`` solution with ``d_r(r_out) = 0`` of an
    area-preserving field (see the module docstring)."""
    integrand = (phi.subs(r, s_var) - 1) * s_var
    return (1 + nu) / (2 * r) * sp.integrate(integrand, (s_var, 0, r))


def rotation_limit(d_r: sp.Expr) -> sp.Expr:
    """``B0`` of the sliding wall as ``kappa -> 0+``: the torque balance ``int r^2 (sin d_r + cos B r) dr = 0``."""
    torque = sp.integrate(r**2 * sp.sin(theta) * d_r, (r, 0, r_out)) + sp.cos(theta) * B * r_out**4 / 4
    (solution,) = sp.solve(sp.Eq(torque, 0), B)
    return solution


def gaussian_elastic_closed() -> sp.Expr:
    """``(1 + nu) A r/4 [E1(r^2/(2 w^2)) - E1(r_out^2/(2 w^2))]``."""
    return (1 + nu) * A_amp * r / 4 * (e1(r**2 / (2 * width**2)) - e1(x_bump))


def gaussian_B0_closed() -> sp.Expr:
    """``-(1 + nu) A tan(theta)/2 * (1 - E1(x)(1 + x/2))/x``, ``x = r_out^2/(2 w^2)``."""
    return -(1 + nu) * A_amp * sp.tan(theta) / 2 * (1 - e1(x_bump) * (1 + x_bump / 2)) / x_bump


def sphere_exact_elastic_closed() -> sp.Expr:
    """``E (1 + nu) r (r_out^2 - r^2)/(4 R^2 (c^2 + (r/R)^2))``, ``c^2 = 4 - (r_out/R)^2`` (exact source)."""
    c2 = 4 - (r_out / R) ** 2
    return E_amp * (1 + nu) * r * (r_out**2 - r**2) / (4 * R**2 * (c2 + (r / R) ** 2))


# --- the numeric building blocks of the bump (series where the closed form cancels) ---------------------------
def bump_profile(y: sp.Expr, x: sp.Expr) -> sp.Expr:
    """``E1(y) - E1(x)``: the elastic bump's profile, ``d_r = (1 + nu) A r/4 * bump_profile(r^2/(2w^2), x)``."""
    return e1(y) - e1(x)


def bump_profile_series_coeffs(n: int) -> tuple:
    """``c_k`` (``k = 1 .. n``) with ``E1(y) - E1(x) = (x - y) sum_k c_k h_{k-1}(x, y)``, ``h_m = sum_{j <= m}
    x^j y^(m-j)`` (complete symmetric): ``c_k = -e_k`` for ``E1(s) = sum_k e_k s^k``, ``e_k = (-1)^k/(k+1)!``."""
    s = sp.Symbol("s")
    series = sp.series(e1(s), s, 0, n + 1).removeO()
    return tuple(-series.coeff(s, k) for k in range(1, n + 1))


def bump_torque(x: sp.Expr) -> sp.Expr:
    """``(1 - E1(x)(1 + x/2))/x`` (``= x/12 - x^2/24 + ...``): ``B0 = -(1 + nu) A tan(theta)/2 * bump_torque(x)``."""
    return (1 - e1(x) * (1 + x / 2)) / x


def bump_torque_series_coeffs(n: int) -> tuple:
    """Taylor coefficients ``t_k`` (``k = 0 .. n-1``) of :func:`bump_torque`."""
    s = sp.Symbol("s")
    series = sp.series(bump_torque(s), s, 0, n).removeO()
    return tuple(series.coeff(s, k) for k in range(n))


#: placeholders of the generated helpers (their numpy code is written by :mod:`.codegen`; their definitions are
#: :func:`bump_profile` and :func:`bump_torque`)
BUMP_PROFILE = sp.Function("_bump_profile")
BUMP_TORQUE = sp.Function("_bump_torque")


def gaussian_elastic_blocks() -> sp.Expr:
    """The bump's elastic ``d_r`` as generated: ``(1 + nu) A r/4 * _bump_profile(y, x, delta)``, ``y = r^2/(2w^2)``,
    ``x = r_out^2/(2w^2)``, ``delta = x - y = (r_out - r)(r_out + r)/(2w^2)`` (given as a product: exact)."""
    y = r**2 / (2 * width**2)
    delta = (r_out - r) * (r_out + r) / (2 * width**2)
    return (1 + nu) * A_amp * r / 4 * BUMP_PROFILE(y, x_bump, delta)


def gaussian_B0_blocks() -> sp.Expr:
    """The bump's ``B0`` as generated: ``-(1 + nu) A tan(theta)/2 * _bump_torque(x)``."""
    return -(1 + nu) * A_amp * sp.tan(theta) / 2 * BUMP_TORQUE(x_bump)


def with_helpers_defined(expr: sp.Expr) -> sp.Expr:
    """``expr`` with the placeholders replaced by their definitions (what the generated code must compute)."""
    return expr.replace(BUMP_PROFILE, lambda y, x, delta: bump_profile(y, x)).replace(BUMP_TORQUE, bump_torque)


def sphere_exact_elastic_blocks() -> sp.Expr:
    """The paper's sphere's exact-source elastic ``d_r`` as generated (``E = 1``), written without cancellation:
    ``(1 + nu) r (r_out - r)(r_out + r) / (4 (4 R^2 - (r_out - r)(r_out + r)))``."""
    gap = (r_out - r) * (r_out + r)
    return (1 + nu) * r * gap / (4 * (4 * R**2 - gap))


def source(phi: sp.Expr) -> sp.Expr:
    """``lam phi'(r)`` of :mod:`.polar`'s equation ``D L1 v + Gamma v = lam phi' e_r``."""
    return lam_of_nu * sp.diff(phi, r)


def elastic_residual(d_r: sp.Expr, phi: sp.Expr) -> sp.Matrix:
    """``D L1 v - lam phi' e_r`` at ``kappa = 0`` for ``v = (d_r, 0)`` (zero for the elastic solution)."""
    return polar.ode_residual(sp.Matrix([d_r, 0]), sp.diff(phi, r), lam_value=lam_of_nu, Gamma=sp.zeros(2, 2))
