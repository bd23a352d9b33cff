r"""Exact growth source ``lam phi'(r)``: the leading-order closed form plus a spectral remainder.

``lam phi'(r) = -lam r/R^2 + lam (phi'(r) + r/R^2)``; the first part is the closed form of the chosen wall
(:mod:`.bessel_solution`, :mod:`.sliding`), the second, ``O((r_out/R)^2)`` smaller, is solved by the Chebyshev
method of :mod:`.chebyshev` (same wall).  The remainder's relative truncation estimate only needs to reach
``tol / (its relative size)``, and the closed form keeps every guarantee of the leading part (``kappa -> 0``,
double root, resonances).  The condition number is the wall's (the same boundary problem).

Limit: the remainder oscillates like the modes ``J1(omega r)``; beyond ``Re(omega) r_out = 1100``
(:data:`~.chebyshev.MAX_OMEGA_R_OUT`, ``kappa r_out^2 ~ 1.2e6`` at ``theta = 0``) the spectral solver does not resolve
it and :class:`~.chebyshev.SpectralResolutionError` is raised.  Validated against the 30-digit oracle up to
``kappa r_out^2 = 1e5`` (``tests/data/wall_reference.json``), by the closed form up to ``1e6``.
"""

from __future__ import annotations

import math

import numpy as np

from ..theory.growth.sphere import leading_order_error_bound  # the field's model error (one definition)
from . import blocks
from .chebyshev import solve_spectral
from .clamped import evaluate_unchecked
from .result import Solution
from .sliding import evaluate_sliding_unchecked

__all__ = ["evaluate_exact_unchecked", "leading_order_error_bound"]

EPS = float(np.finfo(float).eps)
#: The spectral remainder's truncation estimate is not a bound; measured errors on the wall table reach a few
#: times it at ``kappa r_out^2 = 1e5`` (complex omega), so the reported bound takes 10 times it.
SPECTRAL_SAFETY = 10.0


def evaluate_exact_unchecked(r: np.ndarray, kappa: float, theta: float, nu: float, R: float, r_out: float, *,
                             wall: str, tol: float = 1e-13) -> Solution:
    """Exact-source solution (arguments already valid): closed form + spectral remainder to ``tol``."""
    leading = (evaluate_sliding_unchecked if wall == "sliding" else evaluate_unchecked)(r, kappa, theta, nu, R, r_out)
    # the remainder is ~0.5 (r_out/R)^2 of the total or less: its own relative tolerance can be that much looser
    relative_size = max(leading_order_error_bound(R, r_out), 1e-300)
    spectral = solve_spectral(kappa, theta, nu, R, r_out, wall=wall, source="remainder",
                              tol=min(max(tol / relative_size, 1e-14), 1e-2), condition=leading.condition)
    d_r, d_t = leading.d_r, leading.d_theta  # fresh arrays of the closed form: the remainder added in place
    if r.size <= blocks.BLOCK_SIZE:
        rem_r, rem_t = spectral.evaluate(r)
        norm_rem = max(_max_abs(rem_r), _max_abs(rem_t))
        d_r += rem_r
        d_t += rem_t
    else:  # in blocks (bounded work arrays); the closed form's arrays are then C-ordered, their flat views writable
        flat_r, flat_dr, flat_dt = r.reshape(-1), d_r.reshape(-1), d_t.reshape(-1)
        block_norms = []
        for block in blocks.block_slices(flat_r.size):
            rem_r, rem_t = spectral.evaluate(flat_r[block])
            block_norms.append(max(_max_abs(rem_r), _max_abs(rem_t)))
            flat_dr[block] += rem_r
            flat_dt[block] += rem_t
        norm_rem = max(block_norms)
        d_r, d_t = flat_dr.reshape(r.shape), flat_dt.reshape(r.shape)
    d_r += 0.0  # -0.0 -> 0.0
    d_t += 0.0
    norm_total = max(_max_abs(d_r), _max_abs(d_t))
    ratio = norm_rem / norm_total if norm_total > 0 else 1.0
    # the spectral estimate (the dropped trailing coefficients) times SPECTRAL_SAFETY, plus the closed form's bound
    bound = SPECTRAL_SAFETY * spectral.error_estimate * ratio + leading.error_bound
    if not math.isfinite(bound):
        bound = math.inf
    return Solution(leading.r, d_r, d_t, leading.regime, leading.condition, leading.omega_sq, wall, "exact",
                    f"closed form + spectral remainder (N={spectral.n})", bound)


def _max_abs(values: np.ndarray) -> float:
    """``max |values|`` (0 for an empty array) without an ``abs`` temporary."""
    if values.size == 0:
        return 0.0
    return max(float(values.max()), -float(values.min()))
