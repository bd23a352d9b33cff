"""What every relaxer returns, its error, and the argument checks they share.

The relaxers (:mod:`.damped`, :mod:`.fire`, :mod:`.newton`) import this module
and nothing of :mod:`.relax`, the dispatcher that imports them (no circle).

**Convergence criterion** (all methods): ``max_i |F_i| < f_tol`` with ``F_i``
the elastic (conservative) force on disk ``i`` at the final positions, i.e.
the maximum per-disk force, not an RMS or mean (paper: ``1e-6``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...theory import validate

__all__ = ["DEFAULT_F_TOL", "NonFiniteForceError", "RelaxResult", "RelaxationError", "check_f_tol",
           "check_max_iterations"]

#: Paper App. D: total force on each disk below 1e-6.
DEFAULT_F_TOL = 1e-6


@dataclass(frozen=True, eq=False)
class RelaxResult:
    """Outcome of a relaxation.

    Attributes
    ----------
    positions : ndarray [n, 2]
    converged : bool
        ``max_force < f_tol`` was reached within ``max_iterations``.
    iterations : int
        Steps (damped, FIRE) or Newton iterations used, cumulative over resumes.
    max_force : float
        ``max_i |F_i|`` of the elastic force at ``positions``.
    energy : float
        Elastic energy at ``positions``.
    method : str
    force_evaluations : int
    state : object
        The relaxer's final state (resumable).
    """

    positions: np.ndarray
    converged: bool
    iterations: int
    max_force: float
    energy: float
    method: str
    force_evaluations: int
    state: Any


class RelaxationError(ArithmeticError):
    """A relaxation (or the compression) ended without reaching its tolerance (iteration limit)."""

    def __init__(self, message: str, result: RelaxResult | None = None):
        super().__init__(message)
        self.result = result


class NonFiniteForceError(ValueError):
    """Forces that are not finite: two disks at the same centre (the direction of their contact force is undefined,
    ``(z_i - z_j) / 0``), or centres that are not finite or beyond float64's squares (a diverged integration).
    Raised by every force evaluation (:func:`.forces.hertz_neighbor_list`) and neighbour-list build, so that a
    relaxation stops at once with this error instead of iterating on NaN (packings with coincident centres are
    refused when they are read: :func:`.initial.load_initial`; time steps above the stability limit before the
    run: :class:`.parameters.SimulationParameters`)."""


def check_f_tol(f_tol) -> float:
    """``f_tol`` as a float > 0, else ``ValueError`` naming it.

    Examples
    --------
    >>> check_f_tol(1e-6)
    1e-06
    """
    return validate.positive("f_tol", f_tol)


def check_max_iterations(max_iterations) -> int:
    """``max_iterations`` as an int >= 0, else ``ValueError`` naming it.

    Examples
    --------
    >>> check_max_iterations(10.0)
    10
    """
    if isinstance(max_iterations, bool) or int(max_iterations) != max_iterations or max_iterations < 0:
        raise ValueError(f"max_iterations={max_iterations!r} must be an integer >= 0")
    return int(max_iterations)
