r"""One relaxation of a run at fixed container in its engine (:func:`relax_phase`): progress lines, checkpoints,
the loose relaxations of the compression search, and the error of a relaxation that does not converge.

The phases of :mod:`.protocol` and the compression driver (:mod:`.compression`) call it; :func:`run_disks` builds
the disks of a run in its engine; :func:`finish_before` records the jammed packing before growth.
"""

from __future__ import annotations

import math
import time

from . import observables
from .engines import Engine, force_phrase, force_waits, mpi_ranks_phrase, speed_phrase
from .forces import Disks, max_particle_force
from .progress import ForceEnvelope, logger
from .result import RelaxationError
from .run_state import RunState

__all__ = ["LOOSE_CHECK_EVERY", "finish_before", "relax_phase", "run_disks"]

#: Iterations between two tolerance checks of a loose relaxation.
LOOSE_CHECK_EVERY = 100


def run_disks(run: RunState, engine: Engine, radii=None) -> Disks:
    p = run.params
    radii = run.radii if radii is None else radii
    assert radii is not None  # set at placement
    return engine.disks(radii, run.container_radius, p.Kn, p.gamma_n, p.mass, p.wall_convention)



def relax_phase(run: RunState, engine: Engine, disks, positions, label, clock, save, loose=None, keep_state=False):
    """Relax with the run's method in ``engine``, resuming ``run.relax_state`` if set; checkpoints via ``save``.

    ``loose(positions, disks)``: the tolerance of a loose relaxation (see :func:`loose_tolerance`),
    else ``f_tol``.  ``keep_state``: leave the relaxer's final state in ``run.relax_state`` (a tight
    relaxation continues it).
    """
    p = run.params
    t0 = time.monotonic()
    envelope = ForceEnvelope()
    start: list[int] = []  # the iteration this call started from
    goal = [p.f_tol]  # the tolerance of the current chunk (a loose relaxation's changes)

    def callback(state):
        if not start:
            start.append(state.iteration - 1)
        run.relax_state = state
        now = clock.tick(save)
        if now is not None:
            p_now, _pw = observables.pressures(state.positions, disks, state.nlist)
            fmax = max_particle_force(state.forces)
            rate = (state.iteration - start[0]) / max(now - t0, 1e-9)  # since this call (a resume starts later)
            eta = envelope.eta(now, fmax, goal[0])
            logger.info("%s: iteration %d, max|F| %.3e (target %.1e%s), P %.4g, %.0f it/s, %s",
                        label, state.iteration, fmax, goal[0], "" if loose is None else ", loose", p_now, rate,
                        "ETA unknown" if eta is None else f"ETA {eta:.0f} s")

    speeds = ForceEnvelope()  # the same estimate for the speed of an engine whose stop test bounds it too
    seen: list[tuple[int, float]] = []  # the first progress of a report (its iteration and time)

    def report(iteration, max_force, force_target, max_speed, speed_target, elastic_force=math.nan):
        # an engine in another process (LAMMPS): its stop test's force and speed, no positions to take P from
        now = clock.tick(save)
        if not seen:
            seen.append((iteration, time.monotonic() if now is None else now))
        if now is not None:
            first, since = seen[0]
            rate = "it/s unknown" if now <= since else f"{(iteration - first) / (now - since):.0f} it/s"
            eta_force = envelope.eta(now, max_force, force_target)
            eta_speed = speeds.eta(now, max_speed, speed_target)
            # a test already met needs no time; a total force below target whose elastic one is not: unknown
            etas = [None if force_waits(max_force, force_target, elastic_force)
                    else 0.0 if max_force < force_target else eta_force,
                    0.0 if max_speed < speed_target else eta_speed]
            eta = None if None in etas else max(e for e in etas if e is not None)
            logger.info("%s: iteration %d, %s, %s, %s, %s, %s", label, iteration,
                        force_phrase(max_force, force_target, engine.title, elastic_force),
                        speed_phrase(max_speed, speed_target), rate,
                        "ETA unknown" if eta is None else f"ETA {eta:.0f} s", mpi_ranks_phrase(engine.mpi_ranks))

    caps = engine.capabilities
    # an engine with a progress file of its own (LAMMPS) saves it on the checkpoint interval and resumes from it
    interval = math.inf if clock.checkpoint_interval is None else clock.checkpoint_interval
    dt_max = p.fire_parameters().dt_max if caps.fire_step else None
    limit = engine.default_max_iterations(p.relax) if p.max_iterations is None else p.max_iterations
    if not caps.loose_relaxations:
        loose = None
    while True:
        # A loose relaxation runs in chunks that end at multiples of LOOSE_CHECK_EVERY iterations;
        # its tolerance is recomputed from the state at every chunk's start (deterministic on resume).
        f_tol = p.f_tol
        chunk_limit = limit
        if loose is not None:
            f_tol = goal[0] = loose(positions if run.relax_state is None else run.relax_state.positions, disks)
            done = 0 if run.relax_state is None else run.relax_state.iteration
            chunk_limit = min(limit, (done // LOOSE_CHECK_EVERY + 1) * LOOSE_CHECK_EVERY)
        state = run.relax_state if caps.state_in_checkpoint else None
        result = engine.relax(p.relax, positions, disks, f_tol, chunk_limit, state=state,
                              callback=callback, dt=p.dt, dt_max=dt_max, drag=p.drag, skin=p.skin,
                              progress=clock.progress_file, save_interval=interval, report=report)
        # the engine's state goes into the checkpoint only if it says so (LAMMPS resumes from its progress file)
        run.relax_state = result.state if caps.state_in_checkpoint else None
        if loose is None or result.iterations >= limit:
            break
        if result.converged and result.max_force < loose(result.positions, disks):
            break
    if not result.converged:
        save()
        if caps.stops_on_speed and result.max_force < p.f_tol:  # its stop test bounds the speeds too
            raise RelaxationError(
                f"{label}: {engine.title} reached its step limit ({result.iterations} steps) with disks still moving "
                f"(max|F| = {result.max_force:.3e} < f_tol = {p.f_tol:.1e}, speeds above its stop test's); "
                + ("with drag 0 vibrations and rattlers are damped only by contacts: the checkpoint is kept: "
                   "resume with a larger max_iterations, or run with drag > 0 (e.g. --drag 0.3)" if p.drag == 0 else
                   f"with drag {p.drag:g} the slowest disks have not come to rest yet: the checkpoint is kept: "
                   "resume with a larger max_iterations"), result)
        raise RelaxationError(
            f"{label}: relaxation ({p.relax}) did not converge in {result.iterations} iterations "
            f"(max|F| = {result.max_force:.3e} >= f_tol = {p.f_tol:.1e}); the checkpoint is kept: resume "
            "with a larger max_iterations", result)
    if not keep_state:
        run.relax_state = None
    return result



def finish_before(run: RunState, disks, res):
    pressure, p_wall = observables.pressures(res.positions, disks, res.state.nlist)
    run.before = {
        "positions_before": res.positions.copy(),
        "pressure_before": pressure,
        "wall_pressure_before": p_wall,
        "max_force_before": res.max_force,
        "converged_before": bool(res.converged),
        "packing_fraction_before": disks.packing_fraction(),
    }
    run.phase = "grow"

