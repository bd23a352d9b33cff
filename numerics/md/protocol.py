r"""The whole simulation of paper App. D: place, compress, relax, grow, relax, save.

Phases (the compression in :mod:`.compression`, one relaxation in :mod:`.relaxation`, the clock of
checkpoints, progress lines and ETA in :mod:`.progress`):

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
its capabilities, never its name.  An engine that compresses by itself (:meth:`.engines.Engine.compress`) runs
step 2 in its own way: the LAMMPS engine (:mod:`.lammps_engine`) by the paper's protocol, the container radius
set step by step to the packing fractions of the root search above (every evaluation tight: LAMMPS runs no
loose relaxations, and no barostat for a circular wall exists there), a damped relaxation after each, all in one
LAMMPS process; ``compression`` selects the numpy engine's protocol only.  The output's ``engine_compress`` and
``engine_relax`` name the engine of each phase; the convergence check (our own force law) is the same for all.
With ``initial=`` (see :mod:`.initial`) steps 1-2 are replaced by a relaxation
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

import numpy as np

from ..._files import check_output_target, same_file
from . import compression, fire, growth, neighbors, observables, packing
from .checkpoint import (
    RunState,
    check_not_reserved,
    default_checkpoint_path,
    lammps_progress_path,
    load_checkpoint,
    save_checkpoint,
)
from .engines import Engine, Kernel, engine_class, engine_for
from .forces import Disks
from .initial import file_sha256, load_initial
from .output import output_arrays, summary, write_npz_atomic
from .parameters import SimulationParameters, check_factors, check_growth
from .progress import Clock, ForceEnvelope, PhaseTimes, eta_seconds
from .relaxation import finish_before, relax_phase, run_disks

__all__ = ["ForceEnvelope", "SimulationParameters", "eta_seconds", "simulate"]

logger = logging.getLogger(__name__)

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
    clock = Clock(checkpoint_interval, progress_interval, progress_file if engine.capabilities.progress_file else None)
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
    times = PhaseTimes(run)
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


def _run(run: RunState, engine: Engine, out: str, checkpoint: str, initial, clock: Clock, times: PhaseTimes) -> dict:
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
            run_disks(run, engine)  # validates radii and container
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
        logger.info("%s %d disks in a container of radius %.4g%s",
                    "read" if run.initial_file else "placed", p.N, run.container_radius, engine.describe())
        save()

    if run.phase == "initial_relax":
        times.start("compress")
        disks = run_disks(run, engine)
        res = relax_phase(run, engine, disks, run.positions, "initial packing", clock, save)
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
            compression.update_anchors(run, start_comp, res.positions, disks.container_radius, pressure, True)
            run.current_phi = packing.next_packing_fraction(start_comp)
            run.phase = "compress"
        else:
            if p.pressure is not None:
                logger.info("initial packing: P %.5g is within pressure_rtol %g of the target %g: growing it as is",
                            pressure, p.pressure_rtol, p.pressure)
            run.iterations_before = res.iterations
            finish_before(run, disks, res)
        times.stop()
        save()

    if run.phase == "compress":
        times.start("compress")
        compression.compress(run, engine, clock, save, times)
        times.stop()
        save()

    if run.phase == "grow":
        times.start("grow")
        r_out = run.container_radius
        try:
            field = p.growth_field(r_out)  # the field's own checks at the container radius (the sphere: R > r_out/2)
            g = growth.grow(run.positions, run.radii, field, p.growth_exponent)
            run_disks(run, engine, g.radii)  # the grown disks must fit their container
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
        disks = run_disks(run, engine, run.before["radii_after"])
        res = relax_phase(run, engine, disks, run.positions, "relax after growth", clock, save)
        times.stop()
        pressure, p_wall = observables.pressures(res.positions, disks, res.state.nlist)
        arrays = output_arrays(run, disks, res, pressure, p_wall)
        if bool(arrays["unjammed_after"]):
            logger.warning("relax after growth: the pressure fell from %.4g to %.3g, below what f_tol = %.1e "
                           "resolves: the packing unjammed on growth, and its displacements are a rearrangement, not "
                           "an elastic response", float(arrays["pressure_before"]), pressure, p.f_tol)
        write_npz_atomic(out, arrays)
        for done in (checkpoint, lammps_progress_path(checkpoint)):
            if os.path.exists(done):
                os.unlink(done)
        result = summary(arrays)
        result["out"] = out
        return result
    raise ValueError(f"checkpoint {checkpoint!r}: unknown phase {run.phase!r}")

