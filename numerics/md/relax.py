"""Relaxation to mechanical equilibrium: the dispatcher over the three relaxers.

Three relaxers implement the same interface (a pure ``step`` on an explicit
frozen state plus a thin ``run`` driver returning a
:class:`~.result.RelaxResult`):

* :mod:`.damped` -- Newtonian dynamics with the contact damping of the force
  law (as the paper's LAMMPS runs), velocity Verlet, optional global viscous drag;
* :mod:`.fire` -- FIRE (Bitzek et al. 2006) on the elastic energy;
* :mod:`.newton` -- Levenberg-Marquardt (trust-region) Newton on the elastic
  energy with the sparse contact Hessian.

**Convergence criterion** (all methods): ``max_i |F_i| < f_tol``, the maximum
per-disk elastic force (see :mod:`.result`).  A run that reaches
``max_iterations`` first returns ``converged=False``; the protocol turns that
into :class:`~.result.RelaxationError` and never saves it as relaxed.

Each relaxer's ``run`` takes its own keyword options and raises ``TypeError`` on
any other; :func:`method_options` picks, from a set of run-wide settings, the
ones a method takes.
"""

from __future__ import annotations

import inspect

from . import barostat, damped, fire, newton
from .result import DEFAULT_F_TOL, RelaxationError, RelaxResult, check_f_tol, check_max_iterations

__all__ = ["DEFAULT_F_TOL", "METHODS", "RelaxResult", "RelaxationError", "check_f_tol", "check_max_iterations",
           "default_max_iterations", "method_options", "run", "state_from_arrays"]

#: method name -> relaxer module
_MODULES = {"damped": damped, "fire": fire, "newton": newton}
METHODS = tuple(_MODULES)
#: keyword arguments of every relaxer's ``run`` that are not options
_DRIVER_ARGUMENTS = {"state", "callback"}


def _module(method: str):
    try:
        return _MODULES[method]
    except (KeyError, TypeError):
        raise ValueError(f"relax method={method!r} is not one of {list(METHODS)}") from None


def method_options(method: str, **settings) -> dict:
    """The subset of ``settings`` that ``method``'s ``run`` takes as keyword options.

    Examples
    --------
    >>> sorted(method_options("fire", dt=0.01, drag=0.5, skin=0.15))
    ['dt', 'skin']
    >>> sorted(method_options("damped", dt=0.01, drag=0.5, skin=0.15))
    ['drag', 'dt', 'skin']
    """
    parameters = inspect.signature(_module(method).run).parameters
    accepted = {name for name, p in parameters.items()
                if p.kind is inspect.Parameter.KEYWORD_ONLY and name not in _DRIVER_ARGUMENTS}
    return {name: value for name, value in settings.items() if name in accepted}


def run(method: str, positions, disks, f_tol: float = DEFAULT_F_TOL, max_iterations: int | None = None, *,
        state=None, callback=None, **options) -> RelaxResult:
    """Relax ``positions`` ``[n, 2]`` of ``disks`` with ``method`` (see the module docstring).

    ``state`` resumes from a previous state of the same method; ``callback(state)``
    is called after every step.  ``options`` go to the method's ``run``; one it
    does not take raises ``TypeError``.

    Examples
    --------
    >>> from oddgrowth.numerics.md.forces import Disks
    >>> disks = Disks([0.5, 0.5], container_radius=2.0)
    >>> res = run("fire", [[-0.45, 0.0], [0.45, 0.0]], disks, f_tol=1e-8)
    >>> res.method, bool(res.converged)
    ('fire', True)
    >>> run("fire", [[-0.45, 0.0], [0.45, 0.0]], disks, drag=1.0)
    Traceback (most recent call last):
    ...
    TypeError: run() got an unexpected keyword argument 'drag'
    """
    module = _module(method)
    if max_iterations is None:
        max_iterations = default_max_iterations(method)
    return module.run(positions, disks, f_tol, max_iterations, state=state, callback=callback, **options)


def default_max_iterations(method: str) -> int:
    """The iteration limit of ``method`` when none is given.

    Examples
    --------
    >>> default_max_iterations("newton")
    2000000
    """
    return int(_module(method).DEFAULT_MAX_ITERATIONS)


def state_from_arrays(arrays):
    """Rebuild a relaxer state saved with its ``to_arrays`` (checkpoints); the kind is stored.

    The kinds are the methods plus ``"barostat"`` (the compression's :mod:`.barostat`)."""
    kind = str(arrays["relax_kind"])
    if kind == "barostat":
        return barostat.State.from_arrays(arrays)
    return _module(kind).State.from_arrays(arrays)
