"""Which branch evaluates the modal coefficients: the eigenvalues of ``A r_out^2`` and the regime they select.

``"series"`` inside ``|X| <= SERIES_RADIUS``, ``"confluent"`` near the double root, ``"bessel"`` otherwise
(see :mod:`oddgrowth.numerics.bessel_solution` for the formulation).
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

from ..theory.material import eigenvalues_from_invariants

__all__ = [
    "CONDITION_STEP",
    "CONFLUENT_RATIO",
    "NEAR_DOUBLE_ROOT",
    "RESONANCE_CONDITION_LIMIT",
    "SERIES_RADIUS",
    "Split",
    "accurate_discriminant",
    "oriented_sqrt",
    "split_eigenvalues",
]

#: Largest ``|omega^2| r_out^2`` evaluated by power series.  At 1 the series
#: terms fall by ``1/14.68`` each (24 terms: < 1e-27), while the Bessel form
#: ``(Psi - u)/X`` beyond it loses at most a factor ~10 to cancellation.
SERIES_RADIUS = 1.0

#: Relative eigenvalue separation, ``|X1 - X2| / (2 sqrt|m|)``, below which the
#: divided difference is taken by quadrature.  ``2 sqrt|m|`` is the scale on
#: which ``H`` varies (``dX = 2 Z dZ``, ``Psi`` varies on ``dZ ~ 1``).  At 0.05
#: the subtraction loses < 20 ulps and the 8-point rule is exact to ~0.05^16.
CONFLUENT_RATIO = 0.05

#: Condition number beyond which the boundary system counts as singular: the
#: relative distance to the resonance is then below ~1e-14 (tens of ulps), and
#: the error floor ``condition * eps`` exceeds 1 %.
RESONANCE_CONDITION_LIMIT = 1e14

#: ``|tr^2 - 4 det| <= NEAR_DOUBLE_ROOT tr^2``: the discriminant is recomputed at 40 digits (cost ~20 us),
#: because below this its float64 value has lost more than ~3 of its digits to cancellation.
NEAR_DOUBLE_ROOT = 1e-3

#: Relative input step of the finite-difference condition estimate (confluent regime): small enough to stay
#: linear in the eigenvalue split, large enough that rounding is negligible in the difference.
CONDITION_STEP = 1e-9


@dataclass(frozen=True)
class Split:
    """Eigenvalues of ``A r_out^2`` and the branch they select (shared by the values and their derivatives)."""

    X1: complex
    X2: complex
    delta: complex  # X1 - X2, from the discriminant (principal root; imaginary for a complex pair)
    mean: float
    pair: bool  # complex-conjugate pair: H(conj X) = conj H(X) (real Taylor coefficients)
    regime: str  # "series", "confluent" or "bessel"


def split_eigenvalues(trace_hat: float, det_hat: float, disc_hat: float | None = None) -> Split:
    if disc_hat is None:
        disc_hat = trace_hat * trace_hat - 4.0 * det_hat
    X1, X2 = eigenvalues_from_invariants(trace_hat, det_hat, disc_hat)
    delta = complex(0.0, -math.sqrt(-disc_hat)) if disc_hat < 0 else complex(-math.sqrt(disc_hat))
    mean = trace_hat / 2.0
    if max(abs(X1), abs(X2)) <= SERIES_RADIUS:
        regime = "series"
    elif abs(delta) <= CONFLUENT_RATIO * 2.0 * math.sqrt(abs(mean)):
        regime = "confluent"
    else:
        regime = "bessel"
    return Split(X1, X2, delta, mean, X1.imag != 0.0, regime)


def oriented_sqrt(X: complex) -> complex:
    """``sqrt(X)`` with an exactly real (or exactly imaginary) result for real ``X`` (or negative ``X``)."""
    Z = cmath.sqrt(X)
    if X.imag == 0.0:
        return complex(Z.real, 0.0) if X.real > 0 else complex(0.0, Z.imag)
    return Z


def accurate_discriminant(kappa: float, theta: float, nu: float) -> float:
    """``tr(A)^2 - 4 det(A) = kappa^2 [(3 - nu)^2 cos^2(theta)/4 - 2 (1 - nu)]`` to full relative precision.

    Near the double root the bracket is a small difference of O(1) numbers, so in float64 it carries an
    absolute error ~eps, i.e. a relative error eps/|bracket|; the eigenvalue split, and next to a resonance
    the whole solution, inherit it.  Evaluated here from the exact input doubles at 40 digits (mpmath;
    only for ``|disc| <= NEAR_DOUBLE_ROOT tr^2``).
    """
    import mpmath

    with mpmath.workdps(40):
        k, t, n = mpmath.mpf(kappa), mpmath.mpf(theta), mpmath.mpf(nu)
        return float(k * k * ((3 - n) ** 2 * mpmath.cos(t) ** 2 / 4 - 2 * (1 - n)))

