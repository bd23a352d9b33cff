"""Numeric building blocks of the Bessel solution (paper App. C).

PLACEHOLDER, hand-written: to be replaced by the output of
``python -m oddgrowth.derivations.codegen`` (issue 3), which keeps these names
and signatures.  Every function broadcasts over numpy arrays.

Notation: ``A = D^{-1} Gamma`` with ``D = diag(1 + lam, 1)``,
``Gamma = kappa Rot(theta)``, ``lam = (1 + nu)/(1 - nu)``; written in ``nu``
so that nothing overflows as ``nu -> 1``.
"""

import numpy as np

#: Taylor coefficients of g(w) = J1(sqrt(w)) / (sqrt(w)/2) = sum_k c_k w^k,
#: c_k = (-1/4)^k / (k! (k+1)!).
BESSEL_SERIES_COEFFS = tuple(
    float((-0.25) ** k / (np.prod(np.arange(1, k + 1, dtype=float)) * np.prod(np.arange(1, k + 2, dtype=float))))
    for k in range(24)
)


def screening_invariants(kappa, theta, nu):
    """Trace and determinant of ``A``: ``kappa cos(theta) (3 - nu)/2``, ``kappa^2 (1 - nu)/2``."""
    return kappa * np.cos(theta) * (3 - nu) / 2, kappa**2 * (1 - nu) / 2


def screening_column(kappa, theta, nu):
    """First column ``A e_r = kappa ((1 - nu)/2 cos(theta), sin(theta))``."""
    return kappa * (1 - nu) * np.cos(theta) / 2, kappa * np.sin(theta)


def response_prefactor(nu, R, r_out):
    """``s = lam r_out / ((1 + lam) R^2) = (1 + nu) r_out / (2 R^2)``."""
    return (1 + nu) * r_out / (2 * R**2)


def elastic_displacement(r, nu, R, r_out):
    """Elastic (``kappa = 0``) ``d_r = (1 + nu) r (r_out^2 - r^2) / (16 R^2)``."""
    return (1 + nu) * r * (r_out - r) * (r_out + r) / (16 * R**2)


def screening_column_centered(kappa, theta, nu):
    """``(A - tr(A)/2 I) e_r = kappa (-(1 + nu) cos(theta)/4, sin(theta))``, exact (no cancellation)."""
    return -kappa * (1 + nu) * np.cos(theta) / 4, kappa * np.sin(theta)
