r"""The general evaluator: any growth field with a smooth body force, from its ``dphi_dr`` alone.

The problem is ``D L1 v + Gamma v = lam phi'(r) e_r`` on ``[0, r_out]`` with the clamped (``d(r_out) = 0``) or
sliding (``d_r(r_out) = 0``, zero shear traction) wall, for any field ``phi`` that is smooth in ``r^2`` (a Gaussian
bump, the scaled sphere, a field added later).  Registered in :mod:`.fields` for
:class:`~oddgrowth.theory.growth.GrowthField` itself, so every field with a body force and no evaluator of its own
is solved here.  Nothing of the field is used but ``field.dphi_dr`` (and, for ``source="leading"``, the
closed-form part ``field.leading_source() r`` of a field that has one).

Method
------
The Chebyshev collocation of :func:`~.chebyshev.solve_source` in ``t = (r/r_out)^2`` (the source enters as
``phi'(r)/r``, smooth in ``t``), ``N`` doubled from 16 until the coefficients' tail meets ``tol``.

* **Condition and resonances** come from the wall's homogeneous boundary problem, which does not depend on the
  source: the closed form of the same wall (leading source, a few probe radii) gives its condition number, and
  raises :class:`~oddgrowth.theory.errors.ResonanceError` at a resonance (condition above
  :data:`~.regimes.RESONANCE_CONDITION_LIMIT`).  Its ``regime`` (``"elastic"``, ``"series"``, ``"bessel"``,
  ``"confluent"``) is reported: the branch of the homogeneous problem, not of this evaluator (``evaluator`` names
  it: ``"spectral (N=...)"``).
* **Error bound**: :data:`~.exact_source.SPECTRAL_SAFETY` times the truncation estimate (twice the tail plus the
  dropped coefficients) plus the rounding floor ``N^2 eps condition``, made relative to ``max |d|`` over the disk
  (:meth:`~.chebyshev.SpectralSolution.relative_error_bound`).
* **Resolution.**  Beyond ``Re(omega) r_out = 1100`` (:data:`~.chebyshev.MAX_OMEGA_R_OUT`) the oscillation, and for a
  source that :data:`~.chebyshev.N_MAX` points do not resolve (a Gaussian bump narrower than about
  ``r_out/150``: it needs about ``5 r_out/w`` points) the source itself, are beyond the solver:
  :class:`~.chebyshev.SpectralResolutionError` names the cause and the limit, before any large system is solved.
* ``kappa = 0``, sliding wall: the rigid rotation is undetermined; the torque row of the spectral system selects
  the limit ``kappa -> 0+`` (as the closed forms do; :mod:`oddgrowth.derivations.sliding`).
"""

from __future__ import annotations

import math

import numpy as np

from ..theory.errors import ResonanceError
from ..theory.growth import GrowthField
from ..theory.material import Material
from . import blocks
from .chebyshev import (
    N_MAX,
    TRUNCATION_SHARE,
    SpectralResolutionError,
    SpectralSolution,
    solve_source,
    source_resolution,
)
from .clamped import evaluate_unchecked
from .exact_source import SPECTRAL_SAFETY
from .fields import register_solver
from .regimes import RESONANCE_CONDITION_LIMIT
from .result import Solution
from .sliding import evaluate_sliding_unchecked

__all__ = ["DEFAULT_TOL", "MIN_TOL", "PROBE_RADII", "solve_smooth_field", "wall_condition"]

#: spectral tolerance without ``tol``: a few ulps above the rounding floor (as the sphere's exact source)
DEFAULT_TOL = 1e-13
#: smallest spectral target: below it the coefficients' tail sits on the rounding floor (``~1e-16`` relative, times
#: ``N``), so a smaller target would only double ``N`` to :data:`~.chebyshev.N_MAX` in vain; the reported
#: ``error_bound`` says what was reached
MIN_TOL = 1e-14
#: ``r/r_out`` of the radii at which the wall's closed form is evaluated for its condition number (the sliding
#: wall's estimate uses these four points itself; the clamped one's depends on the radii only near the double root)
PROBE_RADII = (0.25, 0.5, 0.75, 1.0)
#: any valid sphere radius for the closed form that gives the condition (the homogeneous problem has none; the
#: leading source's scale ``1/R^2`` cancels in the condition number): ``R = r_out``
_PROBE_R_OVER_R_OUT = 1.0


def wall_condition(material: Material, r_out: float, wall: str) -> Solution:
    """The closed form of ``wall`` (leading source) at :data:`PROBE_RADII`: its ``condition``, ``regime`` and
    ``omega_sq`` are the homogeneous boundary problem's; raises ``ResonanceError`` at a resonance."""
    probe = r_out * np.array(PROBE_RADII)
    probe[-1] = r_out
    evaluate = evaluate_sliding_unchecked if wall == "sliding" else evaluate_unchecked
    return evaluate(probe, material.kappa, material.theta, material.nu, _PROBE_R_OVER_R_OUT * r_out, r_out)


def _source_function(field: GrowthField, source: str | None):
    if source != "leading":
        return field.dphi_dr
    leading = getattr(field, "leading_source", None)
    if leading is None:
        raise ValueError(f"source='leading': the growth field {field.describe()} has no closed-form leading part; "
                         "give source='exact' or no source")
    slope = float(leading())
    return lambda r: slope * r


@register_solver(GrowthField)
def solve_smooth_field(r: np.ndarray, material: Material, field: GrowthField, *, wall: str, source: str | None,
                       tol: float | None) -> Solution:
    """Any field with a smooth body force (arguments valid, see :mod:`.fields` and the module docstring).

    ``source``: ``None`` or ``"exact"`` (the field's ``lam phi'``), ``"leading"`` (the closed-form leading part of a
    field that has one, e.g. :class:`~oddgrowth.theory.growth.Sphere`; ``ValueError`` naming the field otherwise).
    ``tol``: the error bound to reach (the spectral target is chosen so that ``error_bound <= tol``, unless the
    rounding floor, :data:`~.chebyshev.ROUNDING_FACTOR` ``N eps condition``, is above it; targets below
    :data:`MIN_TOL` are :data:`MIN_TOL`); without it the spectral target is :data:`DEFAULT_TOL`.

    Examples
    --------
    >>> from oddgrowth.theory.growth import GaussianBump
    >>> bump = GaussianBump(0.01, 20.0, r_out=75.0)
    >>> sol = solve_smooth_field(np.array([0.0, 20.0, 75.0]), Material(nu=0.3, kappa=0.01, theta=0.5), bump,
    ...                          wall="clamped", source=None, tol=None)
    >>> sol.source, sol.evaluator, bool(sol.error_bound < 1e-11), float(sol.d_r[-1])
    ('exact', 'spectral (N=32)', True, 0.0)
    """
    dphi_dr = _source_function(field, source)
    r_out = float(field._placed())
    homogeneous = wall_condition(material, r_out, wall)
    if not homogeneous.condition <= RESONANCE_CONDITION_LIMIT:  # (the closed forms raise at kappa > 0 themselves)
        raise ResonanceError(
            f"the {wall} wall's boundary problem is singular to working precision (condition "
            f"{homogeneous.condition:.3g} > {RESONANCE_CONDITION_LIMIT:.0e}) at kappa={material.kappa!r}, "
            f"theta={material.theta!r}, nu={material.nu!r} for the growth field {field.describe()}"
            + (": at kappa = 0 the sliding wall's rigid rotation B0 ~ tan(theta) is unbounded" if material.kappa == 0
               else ""), mode=wall, omega=complex(math.nan), condition=homogeneous.condition)
    # without tol: the spectral target DEFAULT_TOL; with it, the target whose bound (SPECTRAL_SAFETY x (2 tail + the
    # dropped coefficients <= (2 + TRUNCATION_SHARE) target), relative to max |d|) meets tol
    target = DEFAULT_TOL if tol is None else max(tol / (SPECTRAL_SAFETY * (2.0 + TRUNCATION_SHARE)), MIN_TOL)
    kappa, theta, nu = material.kappa, material.theta, material.nu
    tail, n_start = source_resolution(nu, r_out, dphi_dr, target)
    if not tail <= target:
        raise SpectralResolutionError(
            f"the growth source of {field.describe()} on r_out={r_out!r} is not resolved by the spectral solver: "
            f"{N_MAX} Chebyshev points in t = (r/r_out)^2 leave a relative tail {tail:.2g} > tol {target:g} (the "
            "field varies on a scale below the solver's resolution, about r_out/150 for 1e-13)")
    spectral = _solve(kappa, theta, nu, r_out, dphi_dr, wall, target, homogeneous.condition, field, n_start)
    bound = spectral.relative_error_bound(SPECTRAL_SAFETY)
    if tol is not None and bound > tol and target > MIN_TOL:  # max |d| smaller than r_out max |w|: once more, tighter
        target = max(target * 0.5 * tol / bound, MIN_TOL)
        spectral = _solve(kappa, theta, nu, r_out, dphi_dr, wall, target, homogeneous.condition, field, spectral.n)
        bound = spectral.relative_error_bound(SPECTRAL_SAFETY)
    d_r, d_theta = _evaluate(spectral, r)
    if not math.isfinite(bound):
        bound = math.inf
    return Solution(r, d_r, d_theta, homogeneous.regime, homogeneous.condition, homogeneous.omega_sq, wall,
                    "leading" if source == "leading" else "exact", f"spectral (N={spectral.n})", bound)


def _solve(kappa, theta, nu, r_out, dphi_dr, wall, target, condition, field, n_start) -> SpectralSolution:
    """:func:`~.chebyshev.solve_source` to ``target``; :class:`~.chebyshev.SpectralResolutionError` if ``N_MAX``
    points do not reach it."""
    spectral = solve_source(kappa, theta, nu, r_out, dphi_dr, wall=wall, tol=target, condition=condition,
                            advice=f"no evaluator resolves the growth field {field.describe()} there", n_start=n_start)
    if not spectral.converged:
        raise SpectralResolutionError(
            f"the spectral solution for the growth field {field.describe()} at kappa r_out^2="
            f"{kappa * r_out * r_out:.6g}, theta={theta!r}, nu={nu!r} does not reach tol {target:g} with {N_MAX} "
            f"Chebyshev points (estimate {spectral.error_estimate:.2g})")
    return spectral


def _evaluate(spectral: SpectralSolution, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``spectral.evaluate(r)`` in blocks of :data:`~.blocks.BLOCK_SIZE` radii (bounded Clenshaw work arrays)."""
    if r.size <= blocks.BLOCK_SIZE:
        d_r, d_theta = spectral.evaluate(r)
    else:
        flat = r.reshape(-1)
        d_r, d_theta = np.empty(flat.size), np.empty(flat.size)
        for part in blocks.block_slices(flat.size):
            d_r[part], d_theta[part] = spectral.evaluate(flat[part])
        d_r, d_theta = d_r.reshape(r.shape), d_theta.reshape(r.shape)
    d_r += 0.0  # -0.0 -> 0.0
    d_theta += 0.0
    return d_r, d_theta
