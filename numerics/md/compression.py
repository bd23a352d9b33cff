r"""The compression phase of a run (:func:`compress`): the placement (or a relaxed initial packing) jammed to the
target pressure, by the barostat (:func:`barostat_compress`) or the root search on the packing fraction, or by
an engine that compresses by itself (:meth:`.engines.Engine.compress`).

See :mod:`.protocol` (step 2 of its docstring) for the protocol; the anchors (:func:`update_anchors`,
:func:`nearest_anchor`) are the relaxed packings the search rescales from.
"""

from __future__ import annotations

import math
import time

import numpy as np

from . import barostat, neighbors, observables, packing
from .engines import Engine, force_phrase, force_waits, mpi_ranks_phrase, speed_phrase
from .forces import max_particle_force
from .observables import mean_contact_force
from .parameters import SimulationParameters
from .progress import Clock, ForceEnvelope, PhaseTimes, logger
from .relaxation import finish_before, relax_phase, run_disks
from .result import RelaxationError, RelaxResult
from .run_state import RunState

__all__ = ["BAROSTAT_PRESSURE_RTOL", "BAROSTAT_RETARGETS", "BAROSTAT_VIRIAL_RTOL", "LOOSE_FORCE_RATIO",
           "barostat_compress", "compress", "engine_compress", "loose_tolerance", "nearest_anchor", "update_anchors"]

#: Loose compression evaluations stop at residual forces of this fraction of the mean contact force.
LOOSE_FORCE_RATIO = 1e-2
#: The barostat compression stops when the wall-pressure residual is below this fraction of the target.
BAROSTAT_PRESSURE_RTOL = 1e-3
#: ... and is retargeted until the contact-virial pressure is within this fraction of the target.
BAROSTAT_VIRIAL_RTOL = 2e-3
BAROSTAT_RETARGETS = 4


def compress(run: RunState, engine: Engine, clock: Clock, save, times: PhaseTimes) -> None:
    """The phase ``compress`` of :mod:`.protocol` (its step 2), from ``run.compression``'s history on; leaves
    ``run.phase == "grow"`` and the packing before growth in ``run.before``, or raises
    :class:`~.result.RelaxationError` (the checkpoint kept)."""
    p = run.params
    comp = run.compression
    assert comp is not None  # set at placement, restored from the checkpoint
    if engine.capabilities.compresses and engine_compress(run, engine, clock, save, times):
        return
    loose = loose_tolerance(p, run.radii) if engine.capabilities.loose_relaxations else None
    if p.compression == "barostat" and not comp.phis:
        res = barostat_compress(run, engine, clock, save, times)
        if comp.converged():
            run.relax_state = None
            run.iterations_before = res.iterations
            finish_before(run, run_disks(run, engine), res)
        else:  # outside pressure_rtol after the retargets: the root search goes on from this packing
            run.current_phi = packing.next_packing_fraction(comp)
        save()
    while run.phase == "compress":
        disks = run_disks(run, engine)
        # A loose evaluation within pressure_rtol is followed by a tight relaxation at the same
        # packing fraction, continuing its relaxer state.
        refine = bool(comp.phis) and not comp.tight[-1] and comp.within_rtol() and \
            comp.phis[-1] == run.current_phi
        if run.relax_state is None:  # a new evaluation: rescale the nearest relaxed packing (in phi)
            run.positions, run.container_radius = nearest_anchor(run, run.current_phi)
            disks = run_disks(run, engine)
            start, disks = packing.rescale(run.positions, disks, run.current_phi)
        else:
            disks = disks.with_container_radius(packing.container_radius_for(run.radii, run.current_phi))
            start = None
        tight = loose is None or refine or comp.final_digits()
        res = relax_phase(run, engine, disks, start, f"compress phi={run.current_phi:.6f}", clock, save,
                          loose=None if tight else loose, keep_state=not tight)
        new_iterations = res.iterations - (comp.iterations[-1] if refine else 0)
        run.iterations_compress += new_iterations
        pressure, _pw = observables.pressures(res.positions, disks, res.state.nlist)
        comp.record(run.current_phi, pressure, new_iterations, tight)
        run.positions, run.container_radius = res.positions, disks.container_radius
        update_anchors(run, comp, res.positions, disks.container_radius, pressure, tight)
        law = packing.jamming_law(comp)
        logger.info("compress: phi %.6f -> P %.5g (target %g; %s, max|F| %.2e), %d iterations, "
                    "%.0f s in this phase%s", run.current_phi, pressure, comp.target,
                    "tight" if tight else "loose", res.max_force, new_iterations,
                    times.seconds("compress"),
                    "" if law is None else f"; jamming law phi_J {law[0]:.6f}, phi(target) "
                    f"{law[0] + law[1] * comp.target ** (2 / 3):.6f}")
        if comp.converged():
            run.relax_state = None
            run.iterations_before = res.iterations
            finish_before(run, disks, res)
            break
        if len(comp.phis) >= p.max_compression_steps:
            run.relax_state = None
            save()
            raise RelaxationError(f"compression did not reach P={comp.target:g} within rtol "
                                  f"{p.pressure_rtol:g} in {len(comp.phis)} steps (last P={pressure:.5g})")
        try:
            run.current_phi = packing.next_packing_fraction(comp)
        except ValueError as exc:  # the bracket collapsed
            run.relax_state = None
            save()
            raise RelaxationError(f"compression: {exc}") from None
        if not (comp.within_rtol() and not tight):
            run.relax_state = None  # the next evaluation starts afresh from run.positions
        if not 0 < run.current_phi < 1:
            raise RelaxationError(f"compression asked for packing fraction {run.current_phi:.4g} outside (0, 1)")
        save()
    times.stop()
    save()



def engine_compress(run: RunState, engine: Engine, clock: Clock, save, times: PhaseTimes) -> bool:
    """The compression of an engine that compresses by itself (:meth:`.engines.Engine.compress`, e.g. LAMMPS in one
    process): False if the engine leaves it to the protocol.  Progress lines (the evaluation in progress, its
    iteration, forces, speeds, ETA and the MPI ranks) on the clock; on success the history goes into
    ``run.compression`` and the packing into ``run.before``; otherwise :class:`~.result.RelaxationError` (the
    checkpoint and the engine's progress file kept: a resume continues the compression where it stopped)."""
    p = run.params
    comp = run.compression
    assert comp is not None and run.radii is not None
    disks = run_disks(run, engine)
    limit = engine.default_max_iterations(p.relax) if p.max_iterations is None else p.max_iterations
    interval = math.inf if clock.checkpoint_interval is None else clock.checkpoint_interval
    label = f"compress ({engine.title})"
    now_at = {"index": len(comp.phis), "phi": run.current_phi, "since": time.monotonic()}
    envelopes = [ForceEnvelope(), ForceEnvelope()]  # the force's and the speed's, of the evaluation in progress

    def evaluation(words):
        if words[0] == "start":
            now_at.update(index=int(words[1]), phi=float(words[2]), since=time.monotonic())
            envelopes[:] = [ForceEnvelope(), ForceEnvelope()]  # a new relaxation: new envelopes
        elif words[0] == "done":
            logger.info("%s: evaluation %d, phi %.6f -> P %.5g (target %g), %d steps, %.0f s in this phase, %s",
                        label, int(words[1]), float(words[2]), float(words[3]), comp.target, int(words[4]),
                        times.seconds("compress"), mpi_ranks_phrase(engine.mpi_ranks))

    def report(iteration, max_force, force_target, max_speed, speed_target, elastic_force=math.nan):
        now = clock.tick(save)
        if now is None:
            return
        eta_force = (None if force_waits(max_force, force_target, elastic_force)
                     else 0.0 if max_force < force_target else envelopes[0].eta(now, max_force, force_target))
        eta_speed = 0.0 if max_speed < speed_target else envelopes[1].eta(now, max_speed, speed_target)
        eta = None if eta_force is None or eta_speed is None else max(eta_force, eta_speed)
        logger.info("%s: evaluation %d at phi %.6f: iteration %d, %s, %s, %s of this evaluation, %s", label,
                    now_at["index"], now_at["phi"], iteration,
                    force_phrase(max_force, force_target, engine.title, elastic_force),
                    speed_phrase(max_speed, speed_target),
                    "ETA unknown" if eta is None else f"ETA {eta:.0f} s", mpi_ranks_phrase(engine.mpi_ranks))

    outcome = engine.compress(run.positions, disks, comp, run.anchors, run.current_phi, p.f_tol, limit, dt=p.dt,
                              drag=p.drag, skin=p.skin, max_steps=p.max_compression_steps,
                              progress=clock.progress_file, save_interval=interval, report=report,
                              evaluation=evaluation)
    if outcome is None:
        return False
    if not outcome.converged:
        save()
        if outcome.status == "converged":  # on target, but not at force balance by our own force law
            why = (f"the pressure is on target but max|F| = {outcome.max_force:.3e} >= f_tol = {p.f_tol:.1e} by "
                   "oddgrowth's force law")
        elif outcome.status == "step_limit":
            why = (f"{outcome.message}: the checkpoint and the progress file are kept: resume with a larger "
                   "max_iterations")
        elif outcome.status == "max_steps":
            why = f"did not reach P={comp.target:g} within rtol {p.pressure_rtol:g} in {outcome.message}"
        else:
            why = outcome.message
        raise RelaxationError(f"{label}: not converged: {why}", outcome.result)
    known = len(comp.phis)
    run.iterations_compress += int(sum(outcome.iterations[known:]))
    comp.phis, comp.pressures = list(outcome.phis), list(outcome.pressures)
    comp.iterations, comp.tight = list(outcome.iterations), comp.tight[:known] + [True] * (len(outcome.phis) - known)
    run.positions, run.container_radius = outcome.positions, outcome.container_radius
    run.current_phi = comp.phis[-1]
    run.relax_state = None
    run.iterations_before = outcome.result.iterations
    finish_before(run, disks.with_container_radius(outcome.container_radius), outcome.result)
    logger.info("%s: P %.6g within pressure_rtol %g of the target %g after %d evaluations, %d steps, %.0f s", label,
                run.before["pressure_before"], p.pressure_rtol, comp.target, len(comp.phis) - known,
                run.iterations_compress, times.seconds("compress"))
    return True


def loose_tolerance(params: SimulationParameters, radii):
    """``max|F|`` tolerance of a loose compression evaluation: ``(positions, disks) -> float``.

    ``max(f_tol, LOOSE_FORCE_RATIO * max(<|F_contact|>, P_target <d>))``: residual forces of a
    per cent of the mean contact force (or of the contact force scale ``P_target <d>`` at the target,
    ``<d>`` the mean diameter, when the packing is unjammed) leave the pressure within about a per
    cent of its relaxed value, enough to steer the root search.
    """
    assert params.pressure is not None
    scale = params.pressure * 2.0 * float(np.mean(radii))

    def tolerance(positions, disks):
        nlist = neighbors.build(positions, disks.radii, skin=0.0)
        return max(params.f_tol, LOOSE_FORCE_RATIO * max(mean_contact_force(positions, disks, nlist), scale))

    return tolerance



def barostat_compress(run: RunState, engine: Engine, clock: Clock, save, times: PhaseTimes) -> RelaxResult:
    """Compress the placement to the target pressure by :mod:`.barostat`, to ``f_tol``; record it in the search.

    The barostat balances the wall pressure; the target is the contact-virial pressure, smaller by
    about ``<R_i>/Rc``, so the enthalpy starts at :func:`.barostat.wall_pressure_for` the target and,
    after each converged run, its pressure is scaled by ``P_target / P_virial`` and the run continued
    until ``P_virial`` is within ``BAROSTAT_VIRIAL_RTOL`` of the target (at most
    :data:`BAROSTAT_RETARGETS` times; usually none is needed).  The result is a tight evaluation of the
    compression history at its packing fraction.  Progress lines give phi, P and the residuals.
    """
    p = run.params
    comp = run.compression
    assert comp is not None and p.pressure is not None and run.radii is not None
    params = p.fire_parameters()
    disks = run_disks(run, engine)  # the numpy barostat, on the engine's kernel and force law
    state = run.relax_state
    if not isinstance(state, barostat.State):  # start at the wall pressure whose virial pressure is the target
        state = barostat.init(run.positions, disks, barostat.wall_pressure_for(p.pressure, run.radii), params, p.skin)
    limit = barostat.DEFAULT_MAX_ITERATIONS if p.max_iterations is None else p.max_iterations
    pressure_tol = BAROSTAT_PRESSURE_RTOL * p.pressure
    envelope = ForceEnvelope()

    def callback(st):
        run.relax_state = st
        now = clock.tick(save)
        if now is not None:
            here = disks.with_container_radius(st.container_radius)
            fmax = max_particle_force(st.forces)
            eta = envelope.eta(now, fmax, p.f_tol)
            logger.info("compress (barostat): iteration %d, phi %.6f, P %.4g (target %g), max|F| %.3e (target "
                        "%.1e), wall-pressure residual %.1e, %s", st.iteration, here.packing_fraction(),
                        observables.pressures(st.positions, here, st.nlist)[0], p.pressure, fmax, p.f_tol,
                        st.pressure_residual(), "ETA unknown" if eta is None else f"ETA {eta:.0f} s")

    for retarget in range(BAROSTAT_RETARGETS + 1):
        res = barostat.run(None, disks, state.pressure, p.f_tol, pressure_tol, limit, state=state,
                           callback=callback, params=params)
        state = res.state
        run.relax_state = state
        if not res.converged:
            save()
            raise RelaxationError(
                f"compress (barostat): did not converge in {res.iterations} iterations (max|F| = {res.max_force:.3e}, "
                f"f_tol = {p.f_tol:.1e}; wall-pressure residual {res.pressure_residual:.2e}); the checkpoint is "
                "kept: resume with a larger max_iterations")
        here = disks.with_container_radius(state.container_radius)
        pressure, p_wall = observables.pressures(state.positions, here, state.nlist)
        logger.info("compress (barostat): converged after %d iterations at phi %.6f: P %.6g, P_wall %.6g "
                    "(enthalpy pressure %.6g), %.0f s in this phase", res.iterations, here.packing_fraction(),
                    pressure, p_wall, state.pressure, times.seconds("compress"))
        if abs(pressure - p.pressure) <= BAROSTAT_VIRIAL_RTOL * p.pressure or retarget == BAROSTAT_RETARGETS:
            break
        state = barostat.retarget(state, here, state.pressure * p.pressure / pressure, params)
        run.relax_state = state
        save()
    run.positions, run.container_radius = state.positions, state.container_radius
    run.current_phi = here.packing_fraction()
    run.iterations_compress += res.iterations
    comp.record(run.current_phi, pressure, res.iterations, True)
    update_anchors(run, comp, state.positions, state.container_radius, pressure, True)
    run.relax_state = None
    energy = state.enthalpy - state.pressure * np.pi * state.container_radius**2  # H = E + P* pi Rc^2
    return RelaxResult(state.positions, True, res.iterations, res.max_force, energy, "barostat", res.iterations,
                       state)


def update_anchors(run: RunState, comp, positions, container_radius, pressure, tight) -> None:
    """:func:`.packing.update_anchors` of ``run.anchors`` at ``run.current_phi``."""
    packing.update_anchors(run.anchors, comp, run.current_phi, positions, container_radius, pressure, tight)


def nearest_anchor(run: RunState, phi: float):
    """:func:`.packing.nearest_anchor` of ``run.anchors``, else the run's last packing."""
    return packing.nearest_anchor(run.anchors, phi, run.positions, run.container_radius)
