"""Modal coefficients ``alpha(u)``, ``beta(u)`` of ``H(A r_out^2) e_r`` and their derivatives (used by the fitter).

``H(A) e_r = alpha e_r + beta (A - m I) e_r`` (see :mod:`oddgrowth.numerics.bessel_solution`); the branch is
chosen by :func:`~.regimes.split_eigenvalues`.
"""

from __future__ import annotations

import numpy as np

from .bessel_branch import h_and_dh, h_at, mode_condition
from .confluent import confluent_divided_difference
from .regimes import RESONANCE_CONDITION_LIMIT, split_eigenvalues
from .series_branch import series_alpha_beta, series_alpha_beta_derivatives

__all__ = ["modal_coefficients", "modal_derivatives", "wall_profile"]


def modal_coefficients(u: np.ndarray, trace_hat: float, det_hat: float, disc_hat: float | None = None):
    """``alpha(u)``, ``beta(u)`` of ``H(A r_out^2) e_r = alpha e_r + beta (A - m I) r_out^2 e_r``.

    Parameters
    ----------
    u : ndarray
        ``r / r_out`` in ``[0, 1]``.
    trace_hat, det_hat : float
        Trace and determinant of ``A r_out^2`` (``det_hat > 0`` unless ``kappa = 0``).
    disc_hat : float, optional
        ``trace_hat^2 - 4 det_hat`` if known more accurately than that float difference (near the double
        root it is a small difference of large numbers; see :func:`accurate_discriminant`).

    Returns
    -------
    alpha, beta : ndarray shaped like ``u``
    regime : str
        ``"series"``, ``"bessel"`` or ``"confluent"``.
    conditions : tuple of two floats
        ``1 + |Z J0(Z)/J1(Z)|`` for ``omega_m``, ``omega_p`` (1 in the series branch); the caller
        decides what counts as resonant.  At an exact zero of ``J1`` the values are inf/nan.
    """
    sp = split_eigenvalues(trace_hat, det_hat, disc_hat)
    if sp.regime == "series":
        alpha, beta = series_alpha_beta(u, trace_hat, det_hat)
        return alpha, beta, "series", (1.0, 1.0)
    conditions = (mode_condition(sp.X1), mode_condition(sp.X2))
    if not max(conditions) <= RESONANCE_CONDITION_LIMIT:
        return None, None, "resonant", conditions
    H1 = h_at(u, sp.X1)
    H2 = None if sp.pair else h_at(u, sp.X2)
    if sp.pair:
        alpha = H1.real
    else:
        alpha = H1 + H2
        alpha *= 0.5
    if sp.regime == "confluent":
        beta = confluent_divided_difference(u, sp.mean, sp.delta, sp.pair)
    elif sp.pair:  # (H1 - conj H1) / (X1 - conj X1) = Im H1 / Im X1
        beta = H1.imag / sp.X1.imag
    else:  # real pair: real split; H1 is not used after this (in place)
        beta = H1
        beta -= H2
        beta /= sp.delta.real
    return np.real(alpha), np.real(beta), sp.regime, conditions


def modal_derivatives(u: np.ndarray, trace_hat: float, det_hat: float):
    """``(alpha, beta, alpha_T, alpha_D, beta_T, beta_D)``: :func:`modal_coefficients` and its derivatives in
    trace and determinant (the values come along because the derivatives need them anyway).

    Series branch: the recurrences differentiated exactly.  Separated eigenvalues (``delta = X1 - X2``),
    from ``dX1 = (X1 dT - dD)/delta``, ``dX2 = (dD - X2 dT)/delta``:

    ``alpha_T = (X1 H1' - X2 H2')/(2 delta)``,  ``alpha_D = -(H1' - H2')/(2 delta)``,
    ``beta_T = (X1 H1' + X2 H2' - T beta)/delta^2``,  ``beta_D = -(H1' + H2' - 2 beta)/delta^2``

    (the divided differences ``H[X1, X1, X2]`` etc. written out).  Near the double root
    (the ``"confluent"`` regime) these lose ``(scale/delta)^2`` digits, so ``None`` is returned and the
    caller differentiates numerically.
    """
    sp = split_eigenvalues(trace_hat, det_hat)
    if sp.regime == "series":
        return (*series_alpha_beta(u, trace_hat, det_hat), *series_alpha_beta_derivatives(u, trace_hat, det_hat))
    if sp.regime == "confluent":
        return None
    X1, X2, delta = sp.X1, sp.X2, sp.delta
    H1, dH1 = h_and_dh(u, X1)
    H2, dH2 = (np.conj(H1), np.conj(dH1)) if sp.pair else h_and_dh(u, X2)
    beta = (H1 - H2) / delta
    alpha_T = (X1 * dH1 - X2 * dH2) / (2.0 * delta)
    alpha_D = -(dH1 - dH2) / (2.0 * delta)
    beta_T = (X1 * dH1 + X2 * dH2 - trace_hat * beta) / (delta * delta)
    beta_D = -(dH1 + dH2 - 2.0 * beta) / (delta * delta)
    alpha = 0.5 * (H1 + H2)
    return tuple(np.real(x) for x in (alpha, beta, alpha_T, alpha_D, beta_T, beta_D))


def wall_profile(u: np.ndarray, kappa_e_hat: float, kappa_o_hat: float, nu: float, *, wall: str = "clamped"):
    """Response of either wall in units of ``S = (1 + nu) r_out^3/(2 R^2)``: ``d_r = S f_r``, ``d_theta = S f_t``.

    The fitter's building block for both walls (leading source), in Cartesian screening
    ``(kappa_e_hat, kappa_o_hat) = kappa r_out^2 (cos theta, sin theta)``:

    * ``"clamped"``: ``f_r = alpha + beta c_r``, ``f_t = beta c_t`` from :func:`modal_coefficients` and the
      generated ``screening_cartesian``;
    * ``"sliding"``: :func:`~oddgrowth.numerics.sliding.sliding_profile`.  At ``kappa_e_hat = kappa_o_hat = 0``
      the direction (hence the rotation ``B0``) is undefined; the elastic ``d_r`` and ``f_t = 0`` (``theta = 0``)
      are returned.

    Returns
    -------
    f_r, f_t : ndarray shaped like ``u``, or None at a resonance
    regime : str
        ``"series"``, ``"bessel"``, ``"confluent"`` or ``"resonant"``.
    condition : float

    Examples
    --------
    >>> u = np.array([0.5])
    >>> [round(float(wall_profile(u, 1e-9, 0.0, 0.3, wall=w)[0][0]), 6) for w in ("clamped", "sliding")]
    [0.046875, 0.046875]
    """
    from . import _generated as gen
    from .sliding import sliding_profile

    if wall == "clamped":
        trace, det, c_r, c_t = (float(v) for v in gen.screening_cartesian(kappa_e_hat, kappa_o_hat, nu))
        alpha, beta, regime, conditions = modal_coefficients(u, trace, det)
        if alpha is None:
            return None, None, "resonant", max(conditions)
        return alpha + beta * c_r, beta * c_t, regime, max(conditions)
    if wall != "sliding":
        raise ValueError(f"wall={wall!r} is not one of clamped, sliding")
    if kappa_e_hat == 0.0 and kappa_o_hat == 0.0:
        return u * (1.0 - u * u) / 8.0, np.zeros_like(u), "series", 1.0
    f_r, f_t, regime, condition = sliding_profile(u, kappa_e_hat, kappa_o_hat, nu)
    if not condition <= RESONANCE_CONDITION_LIMIT:
        return None, None, "resonant", condition
    return f_r, f_t, regime, condition
