r"""The clamped wall's closed form: the one evaluator of the leading-source solution with ``d(r_out) = 0``.

:func:`evaluate_unchecked` is the public entry (its arguments already valid); :mod:`.bessel_solution` (the
checked :func:`~.bessel_solution.solve`), :mod:`.exact_source` and :mod:`.smooth_field` all call it.  The
formulation, the branches (``"elastic"``, ``"series"``, ``"bessel"``, ``"confluent"``) and the condition number
are described in :mod:`.bessel_solution` (paper App. C).  This module imports none of the solvers that use it,
so none of them needs a function-level import to reach it.
"""

from __future__ import annotations

import cmath
import dataclasses
import math

import numpy as np

from ..theory.errors import ResonanceError
from ..theory.material import eigenvalues_from_invariants
from . import _generated as gen
from . import _special as special
from . import blocks
from .bessel_branch import mode_condition, two_j1_sum
from .modal import modal_coefficients
from .regimes import (
    CONDITION_STEP,
    NEAR_DOUBLE_ROOT,
    RESONANCE_CONDITION_LIMIT,
    SERIES_RADIUS,
    accurate_discriminant,
    split_eigenvalues,
)
from .result import ROUNDING_FACTOR, Solution

__all__ = ["assemble", "evaluate_unchecked", "input_condition"]

EPS = float(np.finfo(float).eps)


def evaluate_unchecked(r: np.ndarray, kappa: float, theta: float, nu: float, R: float, r_out: float) -> Solution:
    """:func:`solve` without argument checks, for inner loops (fitting) whose parameters are already valid.

    ``r`` must be a float array in ``[0, r_out]``, ``kappa >= 0``, ``nu`` in (-1, 1),
    ``R > r_out/2``; ``theta`` may be any finite real (only cos and sin enter).  More than
    :data:`~.blocks.BLOCK_SIZE` radii are evaluated in blocks (bounded work arrays, :mod:`.blocks`).
    """
    if r.size <= blocks.BLOCK_SIZE:
        return _evaluate_block(r, kappa, theta, nu, R, r_out)
    sol = blocks.in_blocks(_evaluate_block, r, kappa, theta, nu, R, r_out, False)
    if sol.regime != "confluent":
        return sol
    condition = max(sol.condition, input_condition(r, kappa, theta, nu, R, r_out, sol.d_r, sol.d_theta))
    return dataclasses.replace(sol, condition=condition, error_bound=ROUNDING_FACTOR * condition * EPS)


def _evaluate_block(r: np.ndarray, kappa: float, theta: float, nu: float, R: float, r_out: float,
                    with_input_condition: bool = True) -> Solution:
    """:func:`evaluate_unchecked` of one block; without ``with_input_condition`` the confluent branch's condition is
    the modes' alone (the caller adds :func:`input_condition` of the whole field)."""
    trace, det = (float(x) for x in gen.screening_invariants(kappa, theta, nu))
    disc = trace * trace - 4.0 * det
    omega_sq = eigenvalues_from_invariants(trace, det, disc)

    if kappa == 0.0:
        d_r = np.asarray(gen.elastic_displacement(r, nu, R, r_out), dtype=float) + 0.0
        return Solution(r, d_r, np.zeros_like(r), "elastic", 1.0, omega_sq, error_bound=ROUNDING_FACTOR * EPS)

    r2 = r_out * r_out
    disc_hat = disc * r2 * r2
    if abs(disc) <= NEAR_DOUBLE_ROOT * trace * trace:
        disc_hat = accurate_discriminant(kappa, theta, nu) * r2 * r2
    trace_hat, det_hat = trace * r2, det * r2 * r2
    split = split_eigenvalues(trace_hat, det_hat, disc_hat)
    if (split.regime == "bessel" and not split.pair and split.X1.real > SERIES_RADIUS
            and split.X2.real > SERIES_RADIUS):  # real frequencies: the printed formula's two j1 calls
        conditions = (mode_condition(split.X1), mode_condition(split.X2))
        condition = max(conditions)
        if not condition <= RESONANCE_CONDITION_LIMIT:
            _raise_resonance(conditions, omega_sq, kappa, theta, nu, r_out)
        d_r, d_theta = _real_positive_pair(r, split.X1.real, split.X2.real, split.delta.real, trace_hat, det_hat,
                                           kappa, theta, nu, R, r_out)
        return Solution(r, d_r, d_theta, "bessel", condition, omega_sq, error_bound=ROUNDING_FACTOR * condition * EPS)
    u = r / r_out
    alpha, beta, regime, conditions = modal_coefficients(u, trace_hat, det_hat, disc_hat)
    condition = max(conditions)
    if not condition <= RESONANCE_CONDITION_LIMIT:
        _raise_resonance(conditions, omega_sq, kappa, theta, nu, r_out)

    d_r, d_theta = assemble(alpha, beta, kappa, theta, nu, R, r_out)
    if regime == "confluent" and with_input_condition:
        condition = max(condition, input_condition(r, kappa, theta, nu, R, r_out, d_r, d_theta))
    # "+ 0.0" turns -0.0 into 0.0 (tidier tables and JSON; values unchanged)
    d_r, d_theta = np.asarray(d_r, dtype=float), np.asarray(d_theta, dtype=float)
    d_r += 0.0  # in place (fresh arrays): -0.0 -> 0.0
    d_theta += 0.0
    return Solution(r, d_r, d_theta, regime, condition, omega_sq, error_bound=ROUNDING_FACTOR * condition * EPS)


def _raise_resonance(conditions, omega_sq, kappa, theta, nu, r_out):
    mode = "omega_m" if conditions[0] >= conditions[1] else "omega_p"
    omega = cmath.sqrt(omega_sq[0] if mode == "omega_m" else omega_sq[1])
    condition = max(conditions)
    raise ResonanceError(
        f"resonance: J1({mode} r_out) = 0 to working precision ({mode} r_out = {omega * r_out:.15g}, "
        f"condition {condition:.3g} > {RESONANCE_CONDITION_LIMIT:.0e}); the boundary-value problem "
        f"has no unique solution at kappa={kappa!r}, theta={theta!r}, nu={nu!r}, r_out={r_out!r}",
        mode=mode,
        omega=omega,
        condition=condition,
    )


def _real_positive_pair(r, X1, X2, delta, trace_hat, det_hat, kappa, theta, nu, R, r_out):
    """The ``"bessel"`` branch for real eigenvalues ``X1, X2 > SERIES_RADIUS``: ``d = a J1(z1 u) + b J1(z2 u) + c u``.

    The same algebra as :func:`assemble` of the modal coefficients, with ``Psi_i = J1(z_i u)/J1(z_i)`` and
    ``H_i = (Psi_i - u)/X_i``:

    ``alpha = (Psi_1/X_1 + Psi_2/X_2)/2 - u T/(2 D)``,  ``beta = (Psi_1/X_1 - Psi_2/X_2)/delta + u/D``

    (``T = X1 + X2``, ``D = X1 X2``, ``delta = X1 - X2``: the ``u`` parts of the divided difference combine
    exactly, ``-(1/X1 - 1/X2)/delta = 1/D``).  The ``Psi`` difference cancels as in ``(H1 - H2)/delta`` (at most
    ``1/CONFLUENT_RATIO``); every scalar factor is gathered first, so the arrays see two ``j1`` calls and a few
    in-place passes.  ``d(0) = 0`` holds exactly (``J1(0) = 0``), ``d(r_out) = 0`` is imposed exactly (the sum
    vanishes there only to rounding): :func:`~.bessel_branch.two_j1_sum`.  ``r`` is any float array in
    ``[0, r_out]``; returns fresh arrays shaped like it.
    """
    r2 = r_out * r_out
    s = float(gen.response_prefactor(nu, R, r_out)) * r2
    col_r, col_t = (float(x) for x in gen.screening_column_centered(kappa, theta, nu))
    c_r, c_t = col_r * r2, col_t * r2  # (A - m I) e_r in units of 1/r_out^2
    z1, z2 = math.sqrt(X1), math.sqrt(X2)
    p1 = s / (X1 * float(special.j1(z1)))  # s Psi_1/X_1 = p1 J1(z1 u)
    p2 = s / (X2 * float(special.j1(z2)))
    # d_r = s (alpha + beta c_r), d_theta = s beta c_t: coefficients of J1(z1 u), J1(z2 u) and of r
    a_r1, a_r2 = p1 * (0.5 + c_r / delta), p2 * (0.5 - c_r / delta)
    a_t1, a_t2 = p1 * (c_t / delta), -p2 * (c_t / delta)
    u_r = s * (c_r - trace_hat / 2.0) / det_hat / r_out  # -T/2 + c_r = -kappa r_out^2 cos(theta): no cancellation
    u_t = s * c_t / det_hat / r_out
    return two_j1_sum(r, z1 / r_out, z2 / r_out, (a_r1, a_r2, u_r), (a_t1, a_t2, u_t), wall=r_out)


def assemble(alpha, beta, kappa, theta, nu, R, r_out):
    """``d = s r_out^2 [alpha e_r + beta (A - tr/2) r_out^2 e_r]`` from the modal coefficients."""
    r2 = r_out * r_out
    s = float(gen.response_prefactor(nu, R, r_out)) * r2
    col_r, col_t = (float(x) for x in gen.screening_column_centered(kappa, theta, nu))
    d_r = beta * (col_r * r2)  # = s (alpha + beta c_r), s beta c_t with fewer temporaries
    d_r += alpha
    d_r *= s
    d_theta = s * beta
    d_theta *= col_t * r2
    return d_r, d_theta


def input_condition(r, kappa, theta, nu, R, r_out, d_r, d_theta) -> float:
    """Relative condition number w.r.t. relative perturbations of ``kappa``, ``theta``, ``nu``.

    Used in the confluent regime, where the per-mode measure misses an effect: near the double root the
    split ``delta^2 = tr^2 - 4 det`` is a small difference of large numbers, so a relative change ``e`` of
    an input moves it by ``~ e tr^2``; next to a resonance (pole distance ``d``) the coefficients react to
    ``delta^2`` like ``1/d^2``, so the floor grows like ``(X/d)^2 e`` rather than ``(X/d) e``.  Estimated by
    one-sided differences with relative step :data:`CONDITION_STEP` (3 extra confluent evaluations), over
    the radii ``r`` (any shape, ``d_r`` and ``d_theta`` shaped like it) in blocks of
    :data:`~.blocks.BLOCK_SIZE`; the maxima combine exactly, so the blocks do not change the result.
    """
    if r.size <= blocks.BLOCK_SIZE:
        parts: list = [Ellipsis]  # one block: the arrays as they are
    else:
        r, d_r, d_theta = r.reshape(-1), d_r.reshape(-1), d_theta.reshape(-1)
        parts = list(blocks.block_slices(r.size))
    norm = max(max(max(np.max(np.abs(d_r[b])), np.max(np.abs(d_theta[b]))) for b in parts), np.finfo(float).tiny)
    r2 = r_out * r_out
    worst = 0.0
    base = (kappa, theta, nu)
    for which in range(3):
        # relative step (absolute where the input is 0, e.g. nu = 0: then rounding scales with 1, not |p|)
        p = list(base)
        p[which] += CONDITION_STEP * (abs(base[which]) if base[which] != 0 else 1.0)
        if not -1 < p[2] < 1:
            continue
        k_p, t_p, n_p = p
        trace, det = (float(x) for x in gen.screening_invariants(k_p, t_p, n_p))
        disc_hat = accurate_discriminant(k_p, t_p, n_p) * r2 * r2
        changes = []
        for b in parts:
            alpha, beta, _, _ = modal_coefficients(r[b] / r_out, trace * r2, det * r2 * r2, disc_hat)
            if alpha is None:  # the step reached a resonance: singular to this precision
                return math.inf
            e_r, e_t = assemble(alpha, beta, k_p, t_p, n_p, R, r_out)
            changes.append(max(np.max(np.abs(e_r - d_r[b])), np.max(np.abs(e_t - d_theta[b]))))
        change = max(changes) / norm
        worst = max(worst, change / CONDITION_STEP)
    return 1.0 + worst
