r"""Damped Newtonian dynamics (the paper's relaxation): velocity Verlet with contact damping.

Equation of motion ``m dv/dt = F_contact(x, v) - eta m v`` with the
viscoelastic Hertz force of :mod:`.forces` (damping ``-gamma_n m_eff v_n``
inside every contact) and an optional global viscous drag ``eta`` (LAMMPS
``fix viscous``; 0 by default, as in the paper).  One step (LAMMPS
``run_style verlet`` with ``fix nve``):

.. math::

    v_{1/2} = v + \tfrac{\Delta t}{2m} F, \quad
    x' = x + \Delta t\, v_{1/2}, \quad
    F' = F(x', v_{1/2}), \quad
    v' = v_{1/2} + \tfrac{\Delta t}{2m} F'.

Like LAMMPS, the velocity-dependent force is evaluated with the half-step
velocity.  Stopped and converged by :data:`STOPPING_RULE`, the rule of every engine's damped dynamics
(the LAMMPS engine's too, :mod:`.lammps_worker`).

Default time step ``dt = 0.01``: the stiffest mode of a jammed packing at ``P = 2`` (the largest Hessian
eigenvalue, unit mass) has ``omega_max = 2 / 0.054 ~ 37`` at N = 2000 and 15000 (``benchmarks/bench_fire_step.py``,
BENCHMARKS.md; :func:`.fire.stable_step` estimates it from the pressure), so ``omega dt ~ 0.37`` is well inside
the Verlet stability limit 2 of the undamped dynamics.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import neighbors
from .forces import Disks, max_particle_force, total_force
from .result import RelaxResult, check_f_tol, check_max_iterations

__all__ = ["DEFAULT_DT", "DEFAULT_MAX_ITERATIONS", "STOPPING_RULE", "State", "init", "run", "step"]

#: The stopping rule of damped dynamics, in every engine (the one place it is stated; :func:`run` and
#: :func:`.lammps_worker.relax` implement it, tests/test_engine_conformance.py checks that both engines stop at the
#: same step of the same trajectory).
STOPPING_RULE = (
    "After every step (and before the first), the relaxation stops when the largest per-disk total force it "
    "integrates (elastic, contact damping and drag) is below f_tol and then the largest per-disk elastic force "
    "(oddgrowth's conservative Hertz law of numerics/md/forces.py, disk-disk and wall, no damping) at the same "
    "positions is below f_tol as well; converged means the elastic test held (not the step limit).  No speed "
    "enters: a rattler moving freely in its cage (drag 0) carries no force and does not delay the stop.  The "
    "total-force test is the cheap pre-test (that force is computed by the step anyway); at rest the two forces "
    "are equal."
)

DEFAULT_DT = 0.01
#: Enough for the P = 0.005 growth relaxation at N = 2000 (LAMMPS needs ~4.4e5 steps).
DEFAULT_MAX_ITERATIONS = 5_000_000


@dataclass(frozen=True, eq=False)
class State:
    """Damped-dynamics state; ``forces`` are the total forces at ``positions``."""

    positions: np.ndarray
    velocities: np.ndarray
    forces: np.ndarray
    nlist: neighbors.NeighborList
    dt: float
    drag: float
    iteration: int = 0
    force_evaluations: int = 0

    def to_arrays(self) -> dict:
        out = {
            "relax_kind": np.str_("damped"),
            "relax_positions": self.positions,
            "relax_velocities": self.velocities,
            "relax_forces": self.forces,
            "relax_dt": np.float64(self.dt),
            "relax_drag": np.float64(self.drag),
            "relax_iteration": np.int64(self.iteration),
            "relax_force_evaluations": np.int64(self.force_evaluations),
        }
        out.update(self.nlist.to_arrays())
        return out

    @classmethod
    def from_arrays(cls, a) -> State:
        return cls(
            positions=np.array(a["relax_positions"], dtype=float),
            velocities=np.array(a["relax_velocities"], dtype=float),
            forces=np.array(a["relax_forces"], dtype=float),
            nlist=neighbors.NeighborList.from_arrays(a),
            dt=float(a["relax_dt"]),
            drag=float(a["relax_drag"]),
            iteration=int(a["relax_iteration"]),
            force_evaluations=int(a["relax_force_evaluations"]),
        )


def _force(positions, velocities, disks, nlist, drag):
    f = total_force(positions, disks, nlist, velocities, damped=True)
    if drag:
        f = f - (drag * disks.mass) * velocities
    return f


def init(positions, disks: Disks, velocities=None, dt: float = DEFAULT_DT, drag: float = 0.0,
         skin: float = neighbors.DEFAULT_SKIN) -> State:
    """Initial state at ``positions`` (velocities zero unless given)."""
    positions = np.array(positions, dtype=float)
    velocities = np.zeros_like(positions) if velocities is None else np.array(velocities, dtype=float)
    if not dt > 0:
        raise ValueError(f"dt={dt!r} must be > 0")
    if not drag >= 0:
        raise ValueError(f"drag={drag!r} must be >= 0")
    nlist = neighbors.build(positions, disks.radii, skin)
    return State(positions, velocities, _force(positions, velocities, disks, nlist, drag), nlist, float(dt),
                 float(drag), 0, 1)


def step(state: State, disks: Disks) -> State:
    """One velocity-Verlet step (pure: returns a new state)."""
    half = 0.5 * state.dt / disks.mass
    v_half = state.velocities + half * state.forces
    x_new = state.positions + state.dt * v_half
    nlist = neighbors.update(state.nlist, x_new, kernel=disks.kernel)
    f_new = _force(x_new, v_half, disks, nlist, state.drag)
    return replace(state, positions=x_new, velocities=v_half + half * f_new, forces=f_new, nlist=nlist,
                   iteration=state.iteration + 1, force_evaluations=state.force_evaluations + 1)


def elastic_max_force(state: State, disks: Disks) -> float:
    return max_particle_force(total_force(state.positions, disks, state.nlist, damped=False))


def run(positions, disks: Disks, f_tol: float, max_iterations: int = DEFAULT_MAX_ITERATIONS, *, state=None,
        callback=None, dt: float = DEFAULT_DT, drag: float = 0.0, skin: float = neighbors.DEFAULT_SKIN) -> RelaxResult:
    """Integrate until :data:`STOPPING_RULE` holds (``max_i |F_i| < f_tol``, elastic force) or ``max_iterations``
    steps in total.

    Examples
    --------
    >>> import numpy as np
    >>> from oddgrowth.numerics.md.forces import Disks
    >>> disks = Disks([0.5, 0.5], container_radius=2.0)
    >>> res = run([[-0.45, 0.0], [0.45, 0.0]], disks, f_tol=1e-8)
    >>> bool(res.converged), res.max_force < 1e-8
    (True, True)
    """
    f_tol = check_f_tol(f_tol)
    max_iterations = check_max_iterations(max_iterations)
    if state is None:
        state = init(positions, disks, dt=dt, drag=drag, skin=skin)
    extra_evals = 0
    max_force = np.inf
    while True:
        if max_particle_force(state.forces, disks.kernel) < f_tol:
            max_force = elastic_max_force(state, disks)
            extra_evals += 1
            if max_force < f_tol:
                break
        if state.iteration >= max_iterations:
            max_force = elastic_max_force(state, disks)
            break
        state = step(state, disks)
        if callback is not None:
            callback(state)
    _f, energy = total_force(state.positions, disks, state.nlist, damped=False, energy=True)
    return RelaxResult(state.positions, bool(max_force < f_tol), state.iteration, float(max_force), float(energy),
                       "damped", state.force_evaluations + extra_evals, state)
