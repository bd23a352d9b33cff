"""Relaxation to mechanical equilibrium: common result type, error and dispatcher.

Three relaxers implement the same interface (a pure ``step`` on an explicit
frozen state plus a thin ``run`` driver):

* :mod:`.damped` -- Newtonian dynamics with the contact damping of the force
  law (as the paper's LAMMPS runs), velocity Verlet, optional global viscous drag;
* :mod:`.fire` -- FIRE (Bitzek et al. 2006) on the elastic energy;
* :mod:`.newton` -- Levenberg-Marquardt (trust-region) Newton on the elastic
  energy with the sparse contact Hessian.

**Convergence criterion** (all methods): ``max_i |F_i| < f_tol`` with ``F_i``
the elastic (conservative) force on disk ``i`` at the final positions, i.e.
the maximum per-disk force, not an RMS or mean (paper: ``1e-6``).  A run that
reaches ``max_iterations`` first returns ``converged=False``; the protocol
turns that into :class:`RelaxationError` and never saves it as relaxed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...theory import validate

__all__ = ["METHODS", "DEFAULT_F_TOL", "RelaxResult", "RelaxationError", "run", "state_from_arrays", "check_f_tol"]

#: Paper App. D: total force on each disk below 1e-6.
DEFAULT_F_TOL = 1e-6
METHODS = ("damped", "fire", "newton")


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
    """A relaxation ended without reaching ``f_tol`` (iteration limit)."""

    def __init__(self, message: str, result: RelaxResult | None = None):
        super().__init__(message)
        self.result = result


def check_f_tol(f_tol) -> float:
    return validate.positive("f_tol", f_tol)


def check_max_iterations(max_iterations) -> int:
    if isinstance(max_iterations, bool) or int(max_iterations) != max_iterations or max_iterations < 0:
        raise ValueError(f"max_iterations={max_iterations!r} must be an integer >= 0")
    return int(max_iterations)


def _module(method: str):
    if method == "damped":
        from . import damped as module
    elif method == "fire":
        from . import fire as module
    elif method == "newton":
        from . import newton as module
    else:
        raise ValueError(f"relax method={method!r} is not one of {list(METHODS)}")
    return module


def run(method: str, positions, disks, f_tol: float = DEFAULT_F_TOL, max_iterations: int | None = None, *,
        state=None, callback=None, **options) -> RelaxResult:
    """Relax ``positions`` ``[n, 2]`` of ``disks`` with ``method`` (see the module docstring).

    ``state`` resumes from a previous state of the same method; ``callback(state)``
    is called after every step.  ``options`` go to the method's ``run``.
    """
    module = _module(method)
    if max_iterations is None:
        max_iterations = module.DEFAULT_MAX_ITERATIONS
    return module.run(positions, disks, f_tol, max_iterations, state=state, callback=callback, **options)


def state_from_arrays(arrays):
    """Rebuild a relaxer state saved with its ``to_arrays`` (checkpoints); the kind is stored."""
    return _module(str(arrays["relax_kind"])).State.from_arrays(arrays)
