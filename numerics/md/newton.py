r"""Trust-region (Levenberg-Marquardt) Newton minimisation of the elastic energy.

Each iteration solves, with the sparse contact Hessian ``H`` of
:func:`~oddgrowth.numerics.md.hessian.hessian` and a sparse LU factorisation (symmetric
ordering, no pivoting),

.. math::  (H + \mu I)\, p = F, \qquad F = -\nabla E,

caps the step so that no disk moves more than ``max_displacement``, and
accepts it by the trust-region ratio ``rho = (E - E') / m`` with the model
decrease ``m = F.p - p.H.p/2``: accepted if ``rho > 1e-4``; the Levenberg damping
``mu`` (``State.levenberg``; not the paper's ``lam = (1 + nu)/(1 - nu)``) is
divided by 3 when ``rho > 0.75`` and multiplied by 4 on rejection or when
``rho < 0.25``.  ``mu >= 0`` makes the step a descent direction when
``H + mu I`` is positive definite; a non-descent step (``F.p <= 0``) is
rejected.  The damping also regularises the zero modes (rattlers, the rigid
rotation of the packing in its circular container), along which ``F`` has no
component.

**Round-off.**  Near ``f_tol = 1e-6`` the model decrease (~``|F|^2/k`` ~ 1e-14)
falls below the round-off of ``E`` (``energy_rtol |E|``, see :mod:`.fire`);
there the ratio is noise, and a step is accepted when it lowers the
maximum per-disk force instead.  This is where the quadratic convergence of
Newton's method pays off.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import fire, neighbors
from .fire import ENERGY_RTOL
from .forces import Disks, max_particle_force, total_force
from .hessian import hessian
from .observables import mean_contact_force
from .result import RelaxResult, check_f_tol, check_max_iterations

__all__ = ["DEFAULT_MAX_DISPLACEMENT", "DEFAULT_MAX_ITERATIONS", "State", "init", "run", "step"]

#: FIRE pre-relaxation steps plus Newton trials, as FIRE's limit: the pre-relaxation dominates near jamming
#: (a 20,000 limit stopped the paper-size quench at N = 15000 and the relaxation after growth at
#: N = 2000, P = 0.02, both in FIRE steps).
DEFAULT_MAX_ITERATIONS = fire.DEFAULT_MAX_ITERATIONS
#: Largest displacement of any disk in one Newton step, in length units (~ a fifth of the
#: smallest radius): contacts open and close within a step only a little, so the quadratic
#: model stays meaningful.
DEFAULT_MAX_DISPLACEMENT = 0.1
#: Initial damping relative to the mean diagonal of H.
LEVENBERG_START = 1e-3
LEVENBERG_MIN = 1e-12
#: FIRE pre-relaxation until max |F| < 1e-2 x mean contact force: then Newton converges in
#: ~10-100 iterations (measured: P = 2 and 0.1, n = 500); switching earlier costs many rejected
#: Newton trials, later costs FIRE's slow final approach.
DEFAULT_SWITCH_RATIO = 1e-2
SWITCH_CHECK_EVERY = 50
#: A Newton phase stalls when this many trials in a row have not halved the best max|F| of the phase
#: (:data:`STALL_IMPROVEMENT`); it then returns to FIRE, whose next switch threshold is
#: :data:`STALL_TIGHTEN` times smaller.  Near jamming the contact network keeps rearranging after
#: the first switch, where the quadratic model has nothing to converge to (seen once, ad hoc, at
#: N = 15000, P = 0.005 after growth: 800 Newton trials of ~0.4 s while max|F| wandered between 6e-5 and
#: 2e-2).  Measured by ``benchmarks/bench_relax_growth.py`` (BENCHMARKS.md) on N = 2000 grown packings:
#: with the fallback 3.9 / 36.2 s at P = 2 / 0.02, without it 3.6 / 51.2 s, FIRE alone 13.4 / 38.8 s.
NEWTON_PATIENCE = 50
STALL_IMPROVEMENT = 0.5
STALL_TIGHTEN = 0.1


@dataclass(frozen=True, eq=False)
class State:
    """Newton state: positions, elastic forces and energy at them, the Levenberg damping ``mu`` (<= 0: unset)."""

    positions: np.ndarray
    forces: np.ndarray
    energy: float
    nlist: neighbors.NeighborList
    levenberg: float
    iteration: int = 0
    rejected: int = 0
    force_evaluations: int = 1
    prerelax_iterations: int = 0
    accepted_last: bool = True
    #: smallest max|F| of this Newton phase, trials since it last halved, the switch threshold's factor
    best_force: float = float("inf")
    stalled: int = 0
    switch_scale: float = 1.0

    def to_arrays(self) -> dict:
        out = {
            "relax_kind": np.str_("newton"),
            "relax_prerelax_iterations": np.int64(self.prerelax_iterations),
            "relax_best_force": np.float64(self.best_force),
            "relax_stalled": np.int64(self.stalled),
            "relax_switch_scale": np.float64(self.switch_scale),
            "relax_positions": self.positions,
            "relax_forces": self.forces,
            "relax_energy": np.float64(self.energy),
            "relax_levenberg": np.float64(self.levenberg),
            "relax_iteration": np.int64(self.iteration),
            "relax_rejected": np.int64(self.rejected),
            "relax_force_evaluations": np.int64(self.force_evaluations),
        }
        out.update(self.nlist.to_arrays())
        return out

    @classmethod
    def from_arrays(cls, a) -> State:
        return cls(
            positions=np.array(a["relax_positions"], dtype=float),
            forces=np.array(a["relax_forces"], dtype=float),
            energy=float(a["relax_energy"]),
            nlist=neighbors.NeighborList.from_arrays(a),
            levenberg=float(a["relax_levenberg"]),
            iteration=int(a["relax_iteration"]),
            rejected=int(a["relax_rejected"]),
            force_evaluations=int(a["relax_force_evaluations"]),
            prerelax_iterations=int(a["relax_prerelax_iterations"]),
            best_force=float(a["relax_best_force"]) if "relax_best_force" in a else float("inf"),
            stalled=int(a["relax_stalled"]) if "relax_stalled" in a else 0,
            switch_scale=float(a["relax_switch_scale"]) if "relax_switch_scale" in a else 1.0,
        )


def init(positions, disks: Disks, skin: float = neighbors.DEFAULT_SKIN) -> State:
    positions = np.array(positions, dtype=float)
    nlist = neighbors.build(positions, disks.radii, skin)
    forces, energy = total_force(positions, disks, nlist, damped=False, energy=True)
    return State(positions, forces, energy, nlist, -1.0)


def _flat(v):
    return np.concatenate((v[:, 0], v[:, 1]))


def _unflat(p, n):
    return np.column_stack((p[:n], p[n:]))


def step(state: State, disks: Disks, max_displacement: float = DEFAULT_MAX_DISPLACEMENT,
         energy_rtol: float = ENERGY_RTOL) -> State:
    """One damped-Newton trial (pure); ``accepted_last`` tells whether it was kept."""
    from scipy import sparse
    from scipy.sparse.linalg import splu

    n = disks.n
    h = hessian(state.positions, disks, state.nlist)
    diag_mean = float(np.mean(np.abs(h.diagonal()))) or 1.0
    mu = state.levenberg if state.levenberg > 0 else LEVENBERG_START * diag_mean
    mu = max(mu, LEVENBERG_MIN * diag_mean)
    f = _flat(state.forces)
    a = (h + mu * sparse.identity(2 * n, format="csr")).tocsc()
    try:
        # H + mu I is symmetric: a symmetric fill-reducing ordering without pivoting halves the factor's
        # fill and time (measured N = 2000: 0.15 vs 0.25 s; N = 15000: 5.8 vs 12 s on a loaded machine).
        # An inaccurate solve of an indefinite matrix is caught by the descent and trust-region tests.
        p = splu(a, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True}).solve(f)
    except RuntimeError:  # exactly singular factor: more damping
        return replace(state, levenberg=4.0 * mu, iteration=state.iteration + 1, rejected=state.rejected + 1,
                       accepted_last=False, stalled=state.stalled + 1)
    moves = np.sqrt(p[:n] ** 2 + p[n:] ** 2)
    biggest = float(moves.max()) if moves.size else 0.0
    if biggest > max_displacement:
        p *= max_displacement / biggest
    descent = float(f @ p)
    model = descent - 0.5 * float(p @ (h @ p))
    if not (descent > 0 and np.all(np.isfinite(p))):
        return replace(state, levenberg=4.0 * mu, iteration=state.iteration + 1, rejected=state.rejected + 1,
                       accepted_last=False, stalled=state.stalled + 1)
    x = state.positions + _unflat(p, n)
    nlist = neighbors.update(state.nlist, x, kernel=disks.kernel)
    forces, energy = total_force(x, disks, nlist, damped=False, energy=True)
    noise = energy_rtol * abs(state.energy)
    if model <= noise:
        accept = max_particle_force(forces) < max_particle_force(state.forces) and energy <= state.energy + noise
        rho = 1.0 if accept else 0.0
    else:
        rho = (state.energy - energy) / model
        accept = rho > 1e-4
    if accept:
        mu = mu / 3.0 if rho > 0.75 else (4.0 * mu if rho < 0.25 else mu)
        fmax = max_particle_force(forces)
        better = fmax < STALL_IMPROVEMENT * state.best_force
        return State(x, forces, energy, nlist, mu, state.iteration + 1, state.rejected,
                     state.force_evaluations + 1, state.prerelax_iterations, True,
                     fmax if better else state.best_force, 0 if better else state.stalled + 1, state.switch_scale)
    return replace(state, levenberg=4.0 * mu, iteration=state.iteration + 1, rejected=state.rejected + 1,
                   force_evaluations=state.force_evaluations + 1, accepted_last=False, stalled=state.stalled + 1)


def _switch_force(state, disks: Disks, switch_ratio: float) -> float:
    return switch_ratio * mean_contact_force(state.positions, disks, state.nlist)


def run(positions, disks: Disks, f_tol: float, max_iterations: int = DEFAULT_MAX_ITERATIONS, *, state=None,
        callback=None, skin: float = neighbors.DEFAULT_SKIN, max_displacement: float = DEFAULT_MAX_DISPLACEMENT,
        switch_ratio: float = DEFAULT_SWITCH_RATIO, dt: float = 0.01, dt_max: float | None = None,
        patience: int = NEWTON_PATIENCE) -> RelaxResult:
    """Minimise until ``max_i |F_i| < f_tol`` or ``max_iterations`` iterations in total.

    Far from equilibrium (after a compression step or growth) the contact network
    changes and the quadratic model is poor, so the run starts with FIRE
    (:mod:`.fire`) until ``max_i |F_i| < switch_ratio * <|F_contact|>`` (mean
    disk-disk contact force, tested every ``SWITCH_CHECK_EVERY`` steps) and then
    switches to Newton.  A Newton phase that goes ``patience`` trials (:data:`NEWTON_PATIENCE`) without
    halving its best max|F| returns to FIRE with a threshold :data:`STALL_TIGHTEN` times smaller, then
    switches again.  ``iterations`` counts FIRE steps plus Newton trials; ``state.prerelax_iterations`` is
    the iteration of the last switch to Newton.  ``dt`` and ``dt_max`` are FIRE's first and largest step
    (:meth:`.fire.FireParameters.from_steps`).

    Examples
    --------
    >>> from oddgrowth.numerics.md.forces import Disks
    >>> disks = Disks([0.5, 0.5], container_radius=2.0)
    >>> res = run([[-0.45, 0.0], [0.45, 0.0]], disks, f_tol=1e-10)
    >>> bool(res.converged)
    True
    """
    f_tol = check_f_tol(f_tol)
    max_iterations = check_max_iterations(max_iterations)
    if isinstance(patience, bool) or not isinstance(patience, (int, np.integer)) or patience < 1:
        raise ValueError(f"patience={patience!r} must be an integer >= 1")
    params = fire.FireParameters.from_steps(dt, dt_max)
    if state is None:
        state = fire.init(positions, disks, params, skin)
    evaluations = state.iteration + 1 if isinstance(state, fire.State) else state.force_evaluations
    while True:
        if isinstance(state, fire.State):
            threshold = switch_ratio * state.switch_scale
            while True:
                fmax = max_particle_force(state.forces)
                if fmax < f_tol:
                    break
                # The switch is tested only every SWITCH_CHECK_EVERY steps, from the current state
                # alone, so that a run resumed from any checkpoint switches at the same step.
                if state.iteration % SWITCH_CHECK_EVERY == 0 and fmax < _switch_force(state, disks, threshold):
                    break
                if state.iteration >= max_iterations:  # limit hit during the pre-relaxation
                    return RelaxResult(state.positions, False, state.iteration, fmax, state.energy, "newton",
                                       evaluations, state)
                state = fire.step(state, disks, params)
                evaluations += 1
                if callback is not None:
                    callback(state)
            state = State(state.positions, state.forces, state.energy, state.nlist, -1.0, state.iteration, 0,
                          evaluations, state.iteration, switch_scale=state.switch_scale)
        while max_particle_force(state.forces) >= f_tol and state.iteration < max_iterations:
            state = step(state, disks, max_displacement)
            if callback is not None:
                callback(state)
            if state.stalled >= patience:
                break
        if state.stalled < patience or max_particle_force(state.forces) < f_tol:
            break
        # Stalled: back to FIRE (at rest) with a tighter switch threshold.
        evaluations = state.force_evaluations
        state = fire.State(state.positions, np.zeros_like(state.positions), state.forces, state.energy, state.nlist,
                           params.dt_start, params.alpha_start, iteration=state.iteration,
                           switch_scale=state.switch_scale * STALL_TIGHTEN)
    max_force = max_particle_force(state.forces)
    return RelaxResult(state.positions, bool(max_force < f_tol), state.iteration, max_force, state.energy, "newton",
                       state.force_evaluations, state)
