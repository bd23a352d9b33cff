r"""The whole simulation of paper App. D: place, compress, relax, grow, relax, save.

Phases (each a function of its own module):

1. ``place``    -- :func:`.packing.place_random` (seeded, ``default_rng(seed)``);
2. ``compress`` -- with ``compression="barostat"`` (default) one minimisation of the enthalpy
   ``E + P* pi Rc^2`` over the disks and the container radius (:mod:`.barostat`: FIRE with the
   container as a degree of freedom, affine in the disks) from the placement to ``f_tol``, its
   ``P*`` started at the wall pressure for the target and rescaled until the contact-virial
   pressure is within ``BAROSTAT_VIRIAL_RTOL`` of the target; the result is the first (tight)
   evaluation of the root search below, which goes on only if it is not within ``pressure_rtol``.
   With ``compression="search"``: affine compression with root finding on the packing fraction
   (:mod:`.packing`: a quench to ``first_packing_fraction``, then steps along the jamming law
   ``phi = phi_J + b P^{2/3}`` fitted to the jammed evaluations), until the contact-virial
   pressure is within ``pressure_rtol`` of the target at force balance (``f_tol``).  Evaluations
   far from the target are relaxed only loosely (numpy engine): to
   ``max|F| < LOOSE_FORCE_RATIO * max(<|F_contact|>, P_target <d>)``, enough to steer the search;
   one within ``pressure_rtol`` is then relaxed to ``f_tol`` (continuing its state), and once a
   tight evaluation is within a factor 10 of the target every further one is tight (loose
   pressures creep down by tens of per cent in the tight relaxation near jamming);
3. ``grow``     -- :func:`.growth.grow` with the run's growth field placed on ``r_out``, the
   container radius after compression (:meth:`.SimulationParameters.growth_field`: the paper's sphere
   with ``R = R_ratio * r_out`` unless ``R`` is given, or the field of ``params.growth``); its factors
   are checked on the actual disks (:func:`.parameters.check_factors`);
4. ``relax``    -- relaxation of the grown packing to ``f_tol``;
5. ``save``     -- the NPZ of :data:`.output.OUTPUT_KEYS`, written atomically.

Every relaxation at fixed container runs in the engine ``params.engine`` names (:mod:`.engines`: an object
declaring its capabilities, built with the pair-force kernel given to :func:`simulate`); the protocol asks
its capabilities, never its name.  The LAMMPS engine (:mod:`.lammps_engine`) does not compress
(``capabilities.compresses`` False): the barostat compression runs in numpy with the same force law
(``wall_convention="lammps"``; LAMMPS's damped dynamics did not jam N = 2000 disks in hours, and a
LAMMPS barostat for a circular wall does not exist); everything else, including the convergence
check, is the same.  With ``initial=`` (see :mod:`.initial`) steps 1-2 are replaced by a relaxation
of the given packing under this engine's force law (zero iterations if it is
already within ``f_tol``); when ``params.pressure`` is set and the relaxed packing's
pressure is not within ``pressure_rtol`` of it, the compression of step 2 follows from
that packing (a warm start; logged, and ``initial_compressed`` in the output).
Parameters: :mod:`.parameters`; checkpoints and resume: :mod:`.checkpoint`; output keys:
:mod:`.output`.

A relaxation that hits its iteration limit raises
:class:`~oddgrowth.numerics.md.result.RelaxationError`; nothing is saved as
relaxed (the checkpoint stays, so the run can be resumed with a larger
``max_iterations``).

Progress goes to ``logging.getLogger(__name__)`` at level INFO (the command
line prints it on stderr).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import os
import time

import numpy as np

from ..._files import check_output_target, same_file
from . import barostat, fire, growth, neighbors, observables, packing
from .checkpoint import (
    RunState,
    check_not_reserved,
    default_checkpoint_path,
    lammps_progress_path,
    load_checkpoint,
    save_checkpoint,
)
from .engines import Engine, Kernel, engine_class, engine_for, mpi_ranks_phrase
from .forces import Disks, max_particle_force
from .initial import file_sha256, load_initial
from .observables import mean_contact_force
from .output import output_arrays, summary, write_npz_atomic
from .parameters import SimulationParameters, check_factors, check_growth
from .result import RelaxationError, RelaxResult

__all__ = ["ForceEnvelope", "SimulationParameters", "eta_seconds", "simulate"]

logger = logging.getLogger(__name__)

#: Loose compression evaluations stop at residual forces of this fraction of the mean contact force.
LOOSE_FORCE_RATIO = 1e-2
#: Iterations between two tolerance checks of a loose relaxation.
LOOSE_CHECK_EVERY = 100
#: The barostat compression stops when the wall-pressure residual is below this fraction of the target.
BAROSTAT_PRESSURE_RTOL = 1e-3
#: ... and is retargeted until the contact-virial pressure is within this fraction of the target.
BAROSTAT_VIRIAL_RTOL = 2e-3
BAROSTAT_RETARGETS = 4


class _Clock:
    """Checkpoint and progress timing (monotonic wall clock); ``progress_file``: the file of the relaxation in
    progress of an engine with ``capabilities.progress_file`` (:func:`.checkpoint.lammps_progress_path`), saved
    on the checkpoint interval."""

    def __init__(self, checkpoint_interval, progress_interval, progress_file=None):
        self.checkpoint_interval = checkpoint_interval
        self.progress_interval = progress_interval
        self.progress_file = progress_file
        now = time.monotonic()
        self.last_checkpoint = now
        self.last_progress = now

    def tick(self, save) -> float | None:
        """Checkpoint via ``save()`` when one is due; return the time if a progress line is due, else None."""
        now = time.monotonic()
        if self.checkpoint_interval is not None and now - self.last_checkpoint >= self.checkpoint_interval:
            save()
            self.last_checkpoint = time.monotonic()
        if now - self.progress_interval >= self.last_progress and logger.isEnabledFor(logging.INFO):
            self.last_progress = now
            return now
        return None


class _PhaseTimes:
    """Wall time of the phase in progress, added to ``run.wall_times`` at every checkpoint and at the phase's end,
    so that a resumed run's phase times include the part before the interruption (up to its last checkpoint)."""

    def __init__(self, run: RunState):
        self.run = run
        self.phase: str | None = None
        self.since = 0.0

    def start(self, phase: str) -> None:
        self.phase, self.since = phase, time.monotonic()

    def bank(self) -> None:
        """Add the time since the last call to the phase in progress."""
        if self.phase is not None:
            now = time.monotonic()
            self.run.wall_times[self.phase] += now - self.since
            self.since = now

    def stop(self) -> None:
        self.bank()
        self.phase = None

    def seconds(self, phase: str) -> float:
        """The phase's time so far, over all resumes."""
        self.bank()
        return self.run.wall_times[phase]


def _disks(run: RunState, engine: Engine, radii=None) -> Disks:
    p = run.params
    radii = run.radii if radii is None else radii
    assert radii is not None  # set at placement
    return engine.disks(radii, run.container_radius, p.Kn, p.gamma_n, p.mass, p.wall_convention)


def eta_seconds(elapsed: float, first_force: float, force: float, f_tol: float) -> float | None:
    """Time left of a relaxation, extrapolating the mean rate of ``log max|F|``: from ``first_force`` to
    ``force`` in ``elapsed`` seconds, on to ``f_tol``.

    Returns None while the force has not decreased (no rate yet).

    Examples
    --------
    >>> eta_seconds(10.0, 1e-2, 1e-4, 1e-6)  # two decades in 10 s, two more to go
    10.0
    >>> eta_seconds(10.0, 1e-2, 2e-2, 1e-6) is None
    True
    """
    if not (force < first_force and force > 0 and first_force > 0):
        return None
    done = math.log(first_force / force)
    todo = max(math.log(force / f_tol), 0.0)
    return elapsed * todo / done


class ForceEnvelope:
    """The ETA of a relaxation from the envelope of its ``max|F|``: the rate of the least force since the largest.

    FIRE's ``max|F|`` is far from monotonic (restarts, rearrangements), so the rate since the first progress line
    is often undefined (the force rose) or far off; measured from the peak to the least force since it, the
    estimate is defined more often and nearer the iterations left (``benchmarks/bench_progress_eta.py``).

    Examples
    --------
    >>> env = ForceEnvelope()
    >>> env.eta(0.0, 1e-3, 1e-6) is None, env.eta(5.0, 1e-2, 1e-6) is None  # no decrease yet; a new peak
    (True, True)
    >>> round(env.eta(15.0, 1e-4, 1e-6), 9), round(env.eta(20.0, 1e-3, 1e-6), 9)  # 2 decades in 10 s; a bump
    (10.0, 15.0)
    """

    def __init__(self) -> None:
        self.peak = -math.inf
        self.peak_time = 0.0
        self.least = math.inf

    def eta(self, now: float, force: float, f_tol: float) -> float | None:
        if force >= self.peak:
            self.peak, self.peak_time, self.least = force, now, force
        self.least = min(self.least, force)
        return eta_seconds(now - self.peak_time, self.peak, self.least, f_tol)


def _relax(run: RunState, engine: Engine, disks, positions, label, clock, save, loose=None, keep_state=False):
    """Relax with the run's method in ``engine``, resuming ``run.relax_state`` if set; checkpoints via ``save``.

    ``loose(positions, disks)``: the tolerance of a loose relaxation (see :func:`_loose_tolerance`),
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

    def report(iteration, max_force, force_target, max_speed, speed_target):
        # an engine in another process (LAMMPS): its stop test's force and speed, no positions to take P from
        now = clock.tick(save)
        if not seen:
            seen.append((iteration, time.monotonic() if now is None else now))
        if now is not None:
            first, since = seen[0]
            rate = "it/s unknown" if now <= since else f"{(iteration - first) / (now - since):.0f} it/s"
            eta_force = envelope.eta(now, max_force, force_target)
            eta_speed = speeds.eta(now, max_speed, speed_target)
            etas = [0.0 if max_force < force_target else eta_force,  # a test already met needs no time
                    0.0 if max_speed < speed_target else eta_speed]
            eta = None if None in etas else max(e for e in etas if e is not None)
            logger.info("%s: iteration %d, max|F| %.3e (%s total force, target %.1e), max speed %.3e (target %.1e), "
                        "%s, %s, %s", label, iteration, max_force, engine.title, force_target, max_speed, speed_target,
                        rate, "ETA unknown" if eta is None else f"ETA {eta:.0f} s", mpi_ranks_phrase(engine.mpi_ranks))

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


def _loose_tolerance(params: SimulationParameters, radii):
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


def simulate(params: SimulationParameters, out, *, resume: bool = False, initial=None, checkpoint=None,
             checkpoint_interval: float | None = 60.0, progress_interval: float = 10.0,
             kernel: Kernel | str | None = None) -> dict:
    """Run the protocol and write ``out`` (NPZ); return a summary dict (JSON-serialisable).

    Parameters
    ----------
    params : SimulationParameters
    out : path
    resume : bool
        Continue from ``checkpoint`` if it exists (else start afresh).
    initial : path, optional
        Relaxed packing to start from (skips placement; compressed to ``params.pressure`` first when
        that is set and the packing's pressure differs by more than ``pressure_rtol``).
    checkpoint : path, optional
        Default ``out + ".checkpoint.npz"``.
    checkpoint_interval : float or None
        Seconds of wall time between checkpoints (None: only at phase boundaries).
    progress_interval : float
        Seconds between progress lines (logged at INFO).
    kernel : Kernel or str, optional
        The pair-force kernel of our own forces (:mod:`.kernel`: ``NUMPY``, ``NUMBA`` or ``"numpy"``, ``"numba"``,
        ``"auto"``; default :func:`~.kernel.default_kernel`, numba when installed); the same results either way.

    Raises
    ------
    RelaxationError
        A relaxation hit ``max_iterations``.
    ValueError
        Bad ``out`` or ``checkpoint`` target (checked before any work: a new or regular file in a writable
        folder, neither the ``initial`` file nor, by its name or content, another run's checkpoint, see
        :func:`.checkpoint.check_not_reserved`), damaged ``initial`` file or one that is no packing
        (:func:`.initial.load_initial`), a growth that cannot be done (:func:`.parameters.check_growth`),
        a checkpoint that is damaged or belongs to another run (:class:`~.checkpoint.CheckpointError`),
        a placement that fails (:class:`~.packing.PlacementError`).
    KeyboardInterrupt
        Passed on after the last consistent state was written to the checkpoint.

    Examples
    --------
    >>> import os, tempfile
    >>> out = os.path.join(tempfile.mkdtemp(), "tiny.npz")
    >>> result = simulate(SimulationParameters(N=12, pressure=1.0, relax="fire"), out, checkpoint_interval=None)
    >>> result["converged_after"], result["max_force_after"] < 1e-6, os.path.exists(out)
    (True, True, True)
    """
    protect = {"initial file": initial}
    out = check_output_target(out, what="out", suffixes=(".npz",), protect=protect)
    check_not_reserved(out, what="out")
    checkpoint = check_output_target(default_checkpoint_path(out) if checkpoint is None else checkpoint,
                                     what="checkpoint", protect={"out": out})
    for path, role in ((checkpoint, "checkpoint"), (lammps_progress_path(checkpoint), "LAMMPS progress file")):
        if initial is not None and same_file(path, initial):
            raise ValueError(f"out={out!r}: its {role} {path!r} is the initial file {os.fspath(initial)!r}, which "
                             "it would overwrite (give another out)")
    if initial is None and params.pressure is None:
        raise ValueError("pressure=None: a target pressure (> 0) is required unless initial is given")
    initial_sha256 = ""
    if initial is not None:
        packed = load_initial(initial)  # refuses a damaged or foreign file, or one that is no packing, first
        params = _with_initial_step(params, initial, *packed)
        if not params.growth_scale_free:  # grown in the file's own container when no compression can follow
            check_growth(params, packed[1], packed[2] if params.pressure is None else None)
        initial_sha256 = file_sha256(initial)
    elif not params.growth_scale_free:
        check_growth(params)
    engine = engine_for(params.engine, kernel=kernel, mpi_ranks=params.mpi_ranks)
    progress_file = lammps_progress_path(checkpoint)
    clock = _Clock(checkpoint_interval, progress_interval, progress_file if engine.capabilities.progress_file else None)
    if not resume and os.path.exists(progress_file):  # a fresh run continues no earlier LAMMPS relaxation
        os.unlink(progress_file)
    run = None
    if resume and os.path.exists(checkpoint):
        run = load_checkpoint(checkpoint, params, initial_sha256)
        logger.info("resuming from %s (phase %s)", checkpoint, run.phase)
    elif resume:
        logger.info("no checkpoint %s; starting afresh", checkpoint)
    if run is None:
        run = RunState(params, initial_sha256=initial_sha256)
    times = _PhaseTimes(run)
    try:
        return _run(run, engine, out, checkpoint, initial, clock, times)
    except KeyboardInterrupt:
        # Leave the last consistent state (the relaxer's state after its last completed step) as the
        # checkpoint; atomic_write removes its temporary file if a second interrupt lands in this write.
        if run.phase != "place":
            times.bank()
            save_checkpoint(checkpoint, run)
        raise


def _with_initial_step(params: SimulationParameters, initial, positions, radii, container_radius, center
                       ) -> SimulationParameters:
    """``params`` with FIRE's largest step from the initial packing's own pressure when no target is given.

    Without ``pressure`` the step rule (:meth:`.SimulationParameters.fire_parameters`) has no pressure to
    start from: an output of :func:`simulate` gives the step it was made with (its ``fire_dt_max``), so the
    packing grows as in that run; another packing's contact-virial pressure stands in for the target (one
    without contacts keeps Bitzek's ``10 dt``).  The value goes into the parameters, so a resumed run checks
    the same one.
    """
    if params.pressure is not None or params.fire_dt_max is not None or \
            not engine_class(params.engine).capabilities.fire_step:
        return params
    with np.load(initial, allow_pickle=False) as f:
        recorded = float(f["fire_dt_max"]) if "fire_dt_max" in f.files and f["fire_dt_max"].shape == () else math.nan
    if math.isfinite(recorded) and recorded > 0:
        return dataclasses.replace(params, fire_dt_max=recorded)
    local = np.asarray(positions, dtype=float) - center
    disks = Disks(radii, container_radius, params.Kn, params.gamma_n, params.mass, params.wall_convention)
    pressure, _wall = observables.pressures(local, disks, neighbors.build(local, disks.radii, params.skin))
    if not pressure > 0:
        return params
    return dataclasses.replace(params, fire_dt_max=fire.dt_max_for_pressure(pressure, radii, params.Kn, params.mass))


def _run(run: RunState, engine: Engine, out: str, checkpoint: str, initial, clock: _Clock, times: _PhaseTimes) -> dict:
    """The phases from ``run.phase`` on (see the module docstring), relaxations in ``engine``."""

    def save():
        times.bank()
        save_checkpoint(checkpoint, run)

    p = run.params
    if run.phase == "place":
        times.start("place")
        if initial is not None:
            positions, radii, rc, center = load_initial(initial)
            if positions.shape[0] != p.N:
                raise ValueError(f"N={p.N} differs from the {positions.shape[0]} disks in "
                                 f"initial={os.fspath(initial)!r}")
            run.positions, run.radii, run.container_radius = positions - center, radii, rc
            run.center, run.initial_file = center, os.fspath(initial)
            _disks(run, engine)  # validates radii and container
            run.phase = "initial_relax"
        else:
            assert p.pressure is not None  # checked above
            run.radii = packing.radii_cycle(p.N, p.radius_values)
            rng = np.random.default_rng(p.seed)
            run.positions, run.container_radius = packing.place_random(run.radii, p.initial_packing_fraction, rng,
                                                                       field="initial_packing_fraction")
            run.compression = packing.CompressionState(p.pressure, p.pressure_rtol, p.bracket_step, kn=p.Kn,
                                                       first=p.first_packing_fraction)
            run.current_phi = float(np.sum(run.radii**2) / run.container_radius**2)
            run.phase = "compress"
        times.stop()
        logger.info("placed %d disks in a container of radius %.4g%s", p.N, run.container_radius, engine.describe())
        save()

    if run.phase == "initial_relax":
        times.start("compress")
        disks = _disks(run, engine)
        res = _relax(run, engine, disks, run.positions, "initial packing", clock, save)
        run.positions = res.positions
        pressure, _pw = observables.pressures(res.positions, disks, res.state.nlist)
        if p.pressure is not None and abs(pressure - p.pressure) > p.pressure_rtol * p.pressure:
            # Another pressure: compress (or decompress) the relaxed packing to the target from here.
            logger.info("initial packing: P %.5g is not within pressure_rtol %g of the target %g: compressing "
                        "it to the target (a warm start from the jammed packing)", pressure, p.pressure_rtol,
                        p.pressure)
            start_comp = packing.CompressionState(p.pressure, p.pressure_rtol, p.bracket_step, kn=p.Kn)
            start_comp.record(disks.packing_fraction(), pressure, res.iterations, True)
            run.compression = start_comp
            run.iterations_compress += res.iterations
            run.current_phi = disks.packing_fraction()
            _update_anchors(run, start_comp, res.positions, disks.container_radius, pressure, True)
            run.current_phi = packing.next_packing_fraction(start_comp)
            run.phase = "compress"
        else:
            if p.pressure is not None:
                logger.info("initial packing: P %.5g is within pressure_rtol %g of the target %g: growing it as is",
                            pressure, p.pressure_rtol, p.pressure)
            run.iterations_before = res.iterations
            _finish_before(run, disks, res)
        times.stop()
        save()

    if run.phase == "compress":
        times.start("compress")
        comp = run.compression
        assert comp is not None  # set at placement, restored from the checkpoint
        loose = _loose_tolerance(p, run.radii) if engine.capabilities.loose_relaxations else None
        if p.compression == "barostat" and not comp.phis:
            res = _barostat(run, engine, clock, save, times)
            if comp.converged():
                run.relax_state = None
                run.iterations_before = res.iterations
                _finish_before(run, _disks(run, engine), res)
            else:  # outside pressure_rtol after the retargets: the root search goes on from this packing
                run.current_phi = packing.next_packing_fraction(comp)
            save()
        while run.phase == "compress":
            disks = _disks(run, engine)
            # A loose evaluation within pressure_rtol is followed by a tight relaxation at the same
            # packing fraction, continuing its relaxer state.
            refine = bool(comp.phis) and not comp.tight[-1] and comp.within_rtol() and \
                comp.phis[-1] == run.current_phi
            if run.relax_state is None:  # a new evaluation: rescale the nearest relaxed packing (in phi)
                run.positions, run.container_radius = _nearest_anchor(run, run.current_phi)
                disks = _disks(run, engine)
                start, disks = packing.rescale(run.positions, disks, run.current_phi)
            else:
                disks = disks.with_container_radius(packing.container_radius_for(run.radii, run.current_phi))
                start = None
            tight = loose is None or refine or comp.final_digits()
            res = _relax(run, engine, disks, start, f"compress phi={run.current_phi:.6f}", clock, save,
                         loose=None if tight else loose, keep_state=not tight)
            new_iterations = res.iterations - (comp.iterations[-1] if refine else 0)
            run.iterations_compress += new_iterations
            pressure, _pw = observables.pressures(res.positions, disks, res.state.nlist)
            comp.record(run.current_phi, pressure, new_iterations, tight)
            run.positions, run.container_radius = res.positions, disks.container_radius
            _update_anchors(run, comp, res.positions, disks.container_radius, pressure, tight)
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
                _finish_before(run, disks, res)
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

    if run.phase == "grow":
        times.start("grow")
        r_out = run.container_radius
        try:
            field = p.growth_field(r_out)  # the field's own checks at the container radius (the sphere: R > r_out/2)
            g = growth.grow(run.positions, run.radii, field, p.growth_exponent)
            _disks(run, engine, g.radii)  # the grown disks must fit their container
            check_factors(field, g.factors, p.growth_exponent, run.positions)
        except ValueError as exc:
            # Checked before the run as far as the container is known there (parameters.check_growth); what is
            # left (a handful of disks grown near the bound) cannot be resumed with these parameters either.
            for stale in (checkpoint, lammps_progress_path(checkpoint)):
                if os.path.exists(stale):
                    os.unlink(stale)
            raise ValueError(f"{exc} (the growth of the compressed packing, r_out = {r_out:.6g}; the checkpoint is "
                             "removed: it cannot be resumed with other growth parameters)") from None
        R = float(field.params().get("R", math.nan))  # the sphere's radius; NaN for a field without one
        run.before.update(R=R, c=g.c, area_ratio=g.area_ratio, growth_factors=g.factors, radii_after=g.radii,
                          growth_json=field.to_json())
        run.phase = "relax"
        times.stop()
        if p.growth is None:  # the paper's field: the line of every earlier run
            logger.info("grow: R %.5g, r_out %.5g, c %.6f, area ratio %.6f", R, r_out, g.c, g.area_ratio)
        else:
            logger.info("grow: %s, r_out %.5g%s, area ratio %.6f, %d disks grown", field.describe(), r_out,
                        f", R {R:.5g}, c {g.c:.6f}" if math.isfinite(R) else "", g.area_ratio,
                        int(np.count_nonzero(g.factors != 1.0)))
        save()

    if run.phase == "relax":
        times.start("relax")
        disks = _disks(run, engine, run.before["radii_after"])
        res = _relax(run, engine, disks, run.positions, "relax after growth", clock, save)
        times.stop()
        pressure, p_wall = observables.pressures(res.positions, disks, res.state.nlist)
        arrays = output_arrays(run, disks, res, pressure, p_wall)
        write_npz_atomic(out, arrays)
        for done in (checkpoint, lammps_progress_path(checkpoint)):
            if os.path.exists(done):
                os.unlink(done)
        result = summary(arrays)
        result["out"] = out
        return result
    raise ValueError(f"checkpoint {checkpoint!r}: unknown phase {run.phase!r}")


def _barostat(run: RunState, engine: Engine, clock: _Clock, save, times: _PhaseTimes) -> RelaxResult:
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
    disks = _disks(run, engine)  # the numpy barostat, on the engine's kernel and force law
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
    _update_anchors(run, comp, state.positions, state.container_radius, pressure, True)
    run.relax_state = None
    energy = state.enthalpy - state.pressure * np.pi * state.container_radius**2  # H = E + P* pi Rc^2
    return RelaxResult(state.positions, True, res.iterations, res.max_force, energy, "barostat", res.iterations,
                       state)


def _update_anchors(run: RunState, comp, positions, container_radius, pressure, tight) -> None:
    """Keep the relaxed packings closest to the target from below and from above (their ``phi``).

    In the final digits a loose packing above the target is no anchor (its pressure is biased
    high, see :func:`.packing.next_packing_fraction`)."""
    phi = run.current_phi
    side = "above" if pressure > comp.target else "below"
    if comp.final_digits():
        for key in [k for k, a in run.anchors.items() if not a["tight"] and comp.is_jammed(a["pressure"])]:
            del run.anchors[key]
    old = run.anchors.get(side)
    closer = old is not None and (phi >= old["phi"] if side == "below" else phi <= old["phi"])
    better = old is None or closer or (tight and not old["tight"])
    if side == "above" and comp.final_digits() and not tight:
        better = False
    if better:
        run.anchors[side] = {"positions": np.array(positions), "container_radius": float(container_radius),
                             "phi": float(phi), "pressure": float(pressure), "tight": bool(tight)}


def _nearest_anchor(run: RunState, phi: float):
    """``(positions, container_radius)`` of the anchor nearest to ``phi`` (below on a tie), else the last packing."""
    anchors = sorted(run.anchors.items(), key=lambda kv: (abs(kv[1]["phi"] - phi), kv[0] != "below"))
    if not anchors:
        return run.positions, run.container_radius
    a = anchors[0][1]
    return a["positions"], a["container_radius"]


def _finish_before(run: RunState, disks, res):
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
