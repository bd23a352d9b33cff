r"""Resonances and branches of the screened response: where ``J1(omega r_out) = 0`` splits the likelihood.

The response ``H(X) = (J1(Z u)/J1(Z) - u)/X`` (``X = omega^2 r_out^2``, ``Z = sqrt(X)``; see
:mod:`oddgrowth.numerics.bessel_solution`) has a pole at every ``X = j_{1,k}^2``, ``j_{1,k}`` the
``k``-th positive zero of ``J1``.  Between two poles the model is smooth: that interval is a
*branch*.  A fitted eigenvalue's branch is the number of zeros below its ``Z`` (``0``: below the first
resonance ``j_{1,1}^2 = 14.68``); a negative eigenvalue (``Z`` imaginary, ``I1``: no resonance) has branch
``"i"``; a complex pair has branch ``"c"``.  The odd model's branch is the pair of its two eigenvalues'
branches (``"0,2"``, ``"i,i"``, ``"c"``); the even model has one relevant eigenvalue.

Examples
--------
>>> branch_of(10.0), branch_of(20.0), branch_of(-3.0)
('0', '1', 'i')
>>> pair_branch(10.0 + 0j, 20.0 + 0j), pair_branch(5 + 2j, 5 - 2j)
('0,1', 'c')
>>> round(resonance_distance(14.6819706), 6)
0.0
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

__all__ = [
    "J1_ZEROS",
    "NEAR_RESONANCE_CONDITION",
    "NEAR_RESONANCE_REL",
    "branch_of",
    "condition_of",
    "near_resonance",
    "pair_branch",
    "resonance_distance",
]

#: Positive zeros of J1 (``Z = omega r_out`` up to ~300, far beyond ``kappa r_out^2 = 2000``).
J1_ZEROS = special.jn_zeros(1, 100)
#: An eigenvalue with ``|Z/j_{1,k} - 1|`` below this is "next to a resonance" (issue 9).
NEAR_RESONANCE_REL = 1e-3
#: ... and so is an optimum whose boundary problem has a condition number above this.
NEAR_RESONANCE_CONDITION = 1e6


def branch_of(X: float) -> str:
    """Branch label of one real eigenvalue ``X = omega^2 r_out^2``: zeros below ``sqrt(X)``, or ``"i"``."""
    if X < 0:
        return "i"
    return str(int(np.searchsorted(J1_ZEROS, math.sqrt(X))))


def pair_branch(X1: complex, X2: complex) -> str:
    """Branch label of an eigenvalue pair: ``"c"`` for a complex pair, else the two labels, lower first."""
    if abs(complex(X1).imag) > 0 or abs(complex(X2).imag) > 0:
        return "c"
    labels = sorted((branch_of(complex(X1).real), branch_of(complex(X2).real)),
                    key=lambda b: -1 if b == "i" else int(b))
    return ",".join(labels)


def resonance_distance(X: complex) -> float:
    """``min_k |Z/j_{1,k} - 1|`` for ``Z = sqrt(X)`` (``inf`` for negative or complex ``X``)."""
    X = complex(X)
    if X.imag != 0 or X.real <= 0:
        return math.inf
    Z = math.sqrt(X.real)
    return float(np.min(np.abs(Z / J1_ZEROS - 1.0)))


def condition_of(X: complex) -> float:
    """``1 + |Z J0(Z)/J1(Z)|`` at ``Z = sqrt(X)``: the sensitivity of ``H(X)`` (1 for ``|X| <= 1``, no pole there)."""
    X = complex(X)
    if abs(X) <= 1.0:
        return 1.0
    Z = np.sqrt(X)
    if X.imag == 0 and X.real < 0:
        y = abs(Z.imag)
        return float(1 + y * special.i0e(y) / special.i1e(y))
    with np.errstate(divide="ignore", invalid="ignore"):
        value = 1 + abs(Z * special.jve(0, Z) / special.jve(1, Z))
    return float(value) if math.isfinite(value) else math.inf


def near_resonance(eigenvalues, condition: float) -> bool:
    """True when an eigenvalue is within :data:`NEAR_RESONANCE_REL` of a resonance or the condition is large."""
    return (min(resonance_distance(X) for X in eigenvalues) < NEAR_RESONANCE_REL
            or not condition <= NEAR_RESONANCE_CONDITION)
