"""The result of every evaluator: the displacement field and how it was computed."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ROUNDING_FACTOR", "Solution"]


#: Reported rounding error of the closed forms, in units of ``condition x eps`` (normwise relative).  Measured on
#: the 182 + 209 value cases of tests/data/solver_reference.json and wall_reference.json: at most 53 (``kappa
#: r_out^2 ~ 5``, just outside the series disk, where ``(Psi - u)/X`` loses a factor ~10 to cancellation), 44
#: for the clamped wall; 64 covers them (tests/test_bessel_solution.py checks every case against its bound).
ROUNDING_FACTOR = 64.0


@dataclass(frozen=True)
class Solution:
    """Displacement field and how it was computed.

    Attributes
    ----------
    r, d_r, d_theta : ndarray
        Radii and displacement components (length), all shaped like the input ``r``.
    regime : str
        ``"elastic"``, ``"series"``, ``"bessel"`` or ``"confluent"`` (see the evaluator's module doc).
    condition : float
        Condition number of the boundary problem; ``condition * 2.2e-16`` is
        the relative error floor of any float64 evaluation.
    omega_sq : tuple of complex
        ``(omega_m^2, omega_p^2)`` (1/length^2).
    wall : str
        ``"clamped"`` (``d(r_out) = 0``, the paper) or ``"sliding"`` (``d_r(r_out) = 0``, zero shear traction).
    source : str
        ``"leading"`` (``-lam r/R^2``, paper App. C) or ``"exact"`` (``lam phi'(r)``, exact flattened sphere);
        ``"none"`` for a scene without body force (the inclusion, :mod:`oddgrowth.numerics.inclusion`).
    evaluator : str
        What computed it: ``"closed form"``, ``"closed form + spectral remainder (N=...)"`` or, for a field without
        a closed form, ``"spectral (N=...)"`` (:mod:`oddgrowth.numerics.smooth_field`).
    error_bound : float
        Estimated normwise relative error ``max |d - d_true| / max |d_true|`` (for the closed forms
        :data:`ROUNDING_FACTOR` ``x condition x eps``) against the model named by
        ``wall`` and ``source``; when ``solve(..., tol=...)`` chose the leading source for an exact-source
        request, it includes the model error (``~0.5 (r_out/R)^2``, see ``leading_order_error_bound``).
    """

    r: np.ndarray
    d_r: np.ndarray
    d_theta: np.ndarray
    regime: str
    condition: float
    omega_sq: tuple
    wall: str = "clamped"
    source: str = "leading"
    evaluator: str = "closed form"
    error_bound: float = math.nan
