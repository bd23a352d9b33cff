r"""The LAMMPS engine: the compression and every relaxation of the protocol run by LAMMPS on K MPI ranks.

The protocol (:mod:`.protocol`: placement, growth, checkpoints, output) is the numpy one; the compression
(:func:`compress`: the paper's App. D, the container radius set step by step to the packing fractions of the root
search of :mod:`.packing`, a damped relaxation after each, until the contact-virial pressure is within
``pressure_rtol`` of the target) and the relaxations (:func:`run`) go to LAMMPS.  Each writes the disks as a
LAMMPS data file in a temporary folder and runs
``mpiexec -n K <python> -m oddgrowth.numerics.md.lammps_worker IN.npz OUT.npz``
(:mod:`.lammps_worker`: damped dynamics with ``pair_style granular`` Hertz
contacts and ``fix wall/gran/region``, the paper's LAMMPS set-up) in a
subprocess, so a LAMMPS crash cannot kill the driver.  ``mpiexec`` is the one
of the ``mpich`` wheel beside the running Python (``sys.prefix/bin``).

**Start-up cost**: one such call (``mpiexec``, Python and oddgrowth imported on every rank, LAMMPS set up) takes
about 1.2 s on 1 rank and 2 s on 2 ranks on the 2-core test machine (measured with :func:`forces` at N = 60,
i.e. ``run 0``; ``mpiexec`` of ``python -c pass`` alone: 0.08 s and 0.16 s).  It is paid once per phase: the
whole compression, every evaluation included, is one process, and so is each relaxation (the relaxation of an
initial file, the relaxation after growth); a run from a placement pays it twice.  (The growth between them is
the protocol's, in numpy.)

Force law: LAMMPS ``hertz Kn gamma_n damping viscoelastic`` is
``F_n = sqrt(R_eff delta) (Kn delta - gamma_n m_eff v_n)`` with
``R_eff = R_i R_j/(R_i + R_j)`` (:mod:`.hertz`); the cylinder wall's effective
radius is ``2 Rc R_i/(2 Rc - R_i)``, so the engine requires
``wall_convention="lammps"`` (:mod:`.wall`).

**Converged** means the same as for the numpy engine, by the same stopping rule
(:data:`.damped.STOPPING_RULE`): LAMMPS integrates the equations of :mod:`.damped` step for step
(tests/test_engine_conformance.py compares the trajectories) and its ``fix halt`` tests, every
:data:`CHECK_EVERY` step, the largest per-disk total force against ``f_tol``; at such a step the worker computes
the elastic force with :mod:`.forces` and stops if it is below ``f_tol`` too.  The result is converged if
``max_i |F_i| < f_tol`` by :mod:`.forces` at the returned positions, as the numpy engine's (at its step limit
too).  (Until issue 29 LAMMPS stopped only when every disk's speed was below ``~2.5e-10`` as well:
with drag 0 a rattler moving freely in its cage never does, so a relaxation the numpy engine ended in 25,492
steps ran to the step limit.)

**Resumable mid-way**: with ``progress=PATH`` the worker saves the positions and velocities there
every ``save_interval`` seconds and at the step limit (:mod:`.lammps_worker`), with a key naming the
relaxation (a hash of its start and settings).  A later call for the same relaxation (same key) starts
LAMMPS from that state with the steps already done counted, so an interrupted or step-limited
relaxation continues instead of starting over; a file with another key is ignored and replaced.  The
file is removed when the relaxation converges.  A compression is saved the same way (its key from
:func:`compression_key`): after every evaluation its history and anchors, within one the positions, velocities
and steps of the evaluation in progress; a resume continues that evaluation.

Needs the optional extra ``oddgrowth[lammps]`` (the ``lammps`` and ``mpich``
wheels).
"""

from __future__ import annotations

import collections
import hashlib
import importlib.util
import logging
import math
import os
import subprocess
import sys
import tempfile
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import neighbors
from .engines.base import EngineError, mpi_ranks_phrase
from .engines.lammps import MAX_MPI_RANKS, MISSING_EXTRA
from .forces import Disks, max_particle_force, total_force
from .lammps_worker import EVALUATION_PREFIX, PROGRESS_PREFIX
from .result import RelaxResult, check_f_tol, check_max_iterations

__all__ = [
    "DEFAULT_MAX_ITERATIONS",
    "MAX_MPI_RANKS",
    "MISSING_EXTRA",
    "CompressionOutcome",
    "LammpsError",
    "State",
    "available",
    "check_mpi_ranks",
    "compress",
    "compression_key",
    "forces",
    "mpiexec_path",
    "relaxation_key",
    "run",
]

logger = logging.getLogger(__name__)

# MAX_MPI_RANKS and MISSING_EXTRA: the engine's declaration's (engines/lammps.py); the registry of engine names is
# engines.ENGINES
DEFAULT_MAX_ITERATIONS = 5_000_000
#: Steps between two checks of the stopping rule in LAMMPS (``fix halt``): every step, as the numpy engine, so
#: both stop at the same step of the same trajectory.  The check is cheap (a pre-test on the force components,
#: :func:`.lammps_worker._pre_test`: within the noise of a step's time at N = 2000).
CHECK_EVERY = 1
#: Steps of one LAMMPS ``run`` between two looks at the state: a progress line, the progress file (a multiple of
#: :data:`CHECK_EVERY`).  The chunks do not change the trajectory (bitwise: tests/test_md_lammps.py), so this sets
#: only how often: 500 steps take ~0.2 s at N = 2000 on one rank (0.46 ms per step, issue 29) and, scaled
#: linearly, ~7 s at N = 60000, below the default ``--progress-interval`` of 10 s.
CHUNK = 500
#: The speed target of the progress reports (``report``'s ``speed_target``): the stopping rule bounds no speed.
#: The largest finite float, not ``inf``: the protocol's ETA of a report takes the logarithm of speed / target.
NO_SPEED_BOUND = sys.float_info.max
#: Lines of the worker's own output (LAMMPS, MPI) kept for the message of a failed run.
ERROR_TAIL_LINES = 3
#: Seconds an interrupted driver waits for its worker to end after SIGTERM before it kills it (``mpiexec`` ends
#: its ranks on SIGTERM within a fraction of a second; a worker that ignores it is killed).
WORKER_STOP_SECONDS = 10.0


class LammpsError(EngineError):
    """The LAMMPS worker failed (its exit status and last output lines are in the message)."""


@dataclass(frozen=True, eq=False)
class State:
    """Final state of a LAMMPS relaxation (positions, elastic forces, neighbour list, steps)."""

    positions: np.ndarray
    forces: np.ndarray
    energy: float
    nlist: neighbors.NeighborList
    iteration: int


def check_mpi_ranks(mpi_ranks) -> int:
    """``mpi_ranks`` as an int in ``[1, 64]``, else ``ValueError`` naming it.

    Examples
    --------
    >>> check_mpi_ranks(2)
    2
    >>> check_mpi_ranks(0)
    Traceback (most recent call last):
    ...
    ValueError: mpi_ranks=0 must be an integer in [1, 64]
    """
    if isinstance(mpi_ranks, bool) or int(mpi_ranks) != mpi_ranks or not 1 <= mpi_ranks <= MAX_MPI_RANKS:
        raise ValueError(f"mpi_ranks={mpi_ranks!r} must be an integer in [1, {MAX_MPI_RANKS}]")
    return int(mpi_ranks)


def _run_worker(command: list[str], cwd: str, out: str, report=None, steps_offset: int = 0, evaluation=None) -> None:
    """Run the worker ``command``; pass each of its progress lines to ``report(iteration, max_force, max_speed,
    elastic_force)``
    (iteration ``steps_offset`` + the worker's steps) and each line of a compression's evaluations to
    ``evaluation(words)`` (the words after :data:`.lammps_worker.EVALUATION_PREFIX`); raise :class:`LammpsError`
    with its last output lines if it fails or writes no ``out``."""
    tail: collections.deque[str] = collections.deque(maxlen=ERROR_TAIL_LINES)
    with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=cwd) as proc:
        assert proc.stdout is not None
        try:
            _read_worker(proc.stdout, tail, report, steps_offset, evaluation)
        except BaseException:  # an interrupted driver (Ctrl-C, SIGTERM, an error in a callback) stops its worker:
            _stop_worker(proc)  # the progress file keeps the last state saved (written atomically)
            raise
        returncode = proc.wait()
    if returncode != 0 or not os.path.exists(out):
        raise LammpsError(f"LAMMPS worker failed (exit {returncode}): {' | '.join(tail)}")


def _stop_worker(proc: subprocess.Popen) -> None:
    """End the worker ``proc``: SIGTERM (``mpiexec`` passes it on to its ranks), SIGKILL after
    :data:`WORKER_STOP_SECONDS`; without this a ``with Popen`` interrupted by Ctrl-C returns leaving it running."""
    proc.terminate()
    try:
        proc.wait(WORKER_STOP_SECONDS)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


def _read_worker(stdout, tail, report, steps_offset: int, evaluation) -> None:
    """The worker's output lines: progress and evaluation lines to their callbacks, the others into ``tail``."""
    for line in stdout:
        words = line.split()
        if len(words) == 5 and words[0] == PROGRESS_PREFIX:
            if report is not None:
                report(steps_offset + int(words[1]), float(words[2]), float(words[3]), float(words[4]))
        elif words and words[0] == EVALUATION_PREFIX:
            if evaluation is not None:
                evaluation(words[1:])
        elif line.strip():
            tail.append(line.strip())


def mpiexec_path() -> str | None:
    """The ``mpiexec`` of this Python's environment (``sys.prefix/bin`` or beside ``sys.executable``)."""
    for folder in (os.path.join(sys.prefix, "bin"), os.path.dirname(sys.executable)):
        path = os.path.join(folder, "mpiexec")
        if os.access(path, os.X_OK):
            return path
    return None


def available() -> bool:
    """Whether the ``lammps`` package and an ``mpiexec`` are installed (the optional extra)."""
    return importlib.util.find_spec("lammps") is not None and mpiexec_path() is not None


def _write_data(path: str, positions, disks: Disks, velocities=None) -> None:
    half = disks.container_radius + 2.0 * float(np.max(disks.radii)) + 1.0
    lines = ["oddgrowth disks", "", f"{disks.n} atoms", "1 atom types", "",
             f"{-half!r} {half!r} xlo xhi", f"{-half!r} {half!r} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Atoms # sphere", ""]
    lines += [f"{k + 1} 1 {2.0 * r!r} 1.0 {x!r} {y!r} 0.0"
              for k, (r, (x, y)) in enumerate(zip(disks.radii.tolist(), positions.tolist()))]
    if velocities is not None:  # atom_style sphere: id vx vy vz wx wy wz (no torque: no spin)
        lines += ["", "Velocities", ""]
        lines += [f"{k + 1} {vx!r} {vy!r} 0.0 0.0 0.0 0.0" for k, (vx, vy) in enumerate(velocities.tolist())]
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


def relaxation_key(positions, disks: Disks, f_tol: float, dt: float, drag: float) -> str:
    """SHA-256 of a relaxation's start and settings: which relaxation a progress file belongs to."""
    h = hashlib.sha256()
    for a in (positions, disks.radii, [disks.container_radius, disks.kn, disks.gamma_n, disks.mass, f_tol, dt, drag]):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    return h.hexdigest()


def _load_progress(path: str, key: str, n: int):
    """``(positions, velocities, steps)`` saved for the relaxation ``key``, else None (absent, foreign, damaged)."""
    try:
        with np.load(path) as f:
            if str(f["key"]) != key:
                return None
            x, v, steps = np.array(f["positions"], dtype=float), np.array(f["velocities"], dtype=float), int(f["steps"])
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile):
        return None
    if x.shape != (n, 2) or v.shape != (n, 2) or steps < 0 or not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
        return None
    return x, v, steps


def forces(positions, disks: Disks, *, mpi_ranks: int = 1, skin: float = neighbors.DEFAULT_SKIN) -> np.ndarray:
    """The elastic forces ``[n, 2]`` LAMMPS computes on ``positions`` (``run 0``: ``pair granular`` + the wall).

    Raises
    ------
    ModuleNotFoundError
        The optional extra is not installed.
    LammpsError
        LAMMPS failed.
    """
    mpi_ranks = check_mpi_ranks(mpi_ranks)
    mpiexec = mpiexec_path()
    if not available() or mpiexec is None:
        raise ModuleNotFoundError(MISSING_EXTRA)
    positions = np.array(positions, dtype=float)
    with tempfile.TemporaryDirectory(prefix="oddgrowth-lammps-") as tmp:
        data, cfg, out = (os.path.join(tmp, name) for name in ("disks.data", "in.npz", "out.npz"))
        _write_data(data, positions, disks)
        np.savez(cfg, data_file=np.str_(data), container_radius=np.float64(disks.container_radius),
                 kn=np.float64(disks.kn), gamma_n=np.float64(disks.gamma_n), mass=np.float64(disks.mass),
                 dt=np.float64(0.01), drag=np.float64(0.0), skin=np.float64(skin), f_tol=np.float64(0.0),
                 radii=disks.radii, max_iterations=np.int64(0), check_every=np.int64(CHECK_EVERY))
        command = [mpiexec, "-n", str(mpi_ranks), sys.executable, "-m", "oddgrowth.numerics.md.lammps_worker", cfg, out]
        _run_worker(command, tmp, out)
        with np.load(out) as res:
            return np.array(res["forces"], dtype=float)


def _checked(disks: Disks, f_tol, max_iterations, mpi_ranks) -> tuple[float, int, int, str]:
    """``(f_tol, max_iterations, mpi_ranks, mpiexec)`` checked for a LAMMPS run or compression: the wall convention
    LAMMPS computes, the extra installed (:data:`MISSING_EXTRA` otherwise)."""
    f_tol = check_f_tol(f_tol)
    max_iterations = check_max_iterations(max_iterations)
    mpi_ranks = check_mpi_ranks(mpi_ranks)
    if disks.wall_convention != "lammps":
        raise ValueError(f"wall_convention={disks.wall_convention!r}: the LAMMPS engine computes the wall "
                         "with the 'lammps' convention; set wall_convention='lammps'")
    mpiexec = mpiexec_path()
    if not available() or mpiexec is None:
        raise ModuleNotFoundError(MISSING_EXTRA)
    return f_tol, max_iterations, mpi_ranks, mpiexec


def run(positions, disks: Disks, f_tol: float, max_iterations: int = DEFAULT_MAX_ITERATIONS, *, state=None,
        callback=None, dt: float = 0.01, drag: float = 0.0, skin: float = neighbors.DEFAULT_SKIN,
        mpi_ranks: int = 1, progress: str | None = None, save_interval: float = 60.0,
        report: Callable[..., None] | None = None) -> RelaxResult:
    """Relax ``positions`` of ``disks`` in LAMMPS on ``mpi_ranks`` ranks (see the module docstring).

    ``state`` (a previous :class:`State`) only supplies the starting positions;
    ``callback`` is not called (LAMMPS runs in its own process).  A packing already
    within ``f_tol`` (our force law) is returned after 0 steps without starting LAMMPS.
    ``progress``: the file to save the relaxation's state to and resume it from (module docstring),
    every ``save_interval`` seconds.  ``report(iteration, max_force, force_target, max_speed, speed_target,
    elastic_force=...)``: called after every :data:`CHUNK` steps while LAMMPS runs, with the iterations so far,
    LAMMPS's largest total force (elastic plus damping) and the stop test's bound on it (``f_tol``), the largest
    speed and its bound (:data:`NO_SPEED_BOUND`: the stopping rule bounds no speed), and the largest elastic force
    where the total one is below ``f_tol`` (NaN elsewhere; the rule's second test); it does not change the result.
    ``converged`` is True if ``max_i |F_i| < f_tol`` by :mod:`.forces` at the returned positions, as the numpy
    engine's (:data:`.damped.STOPPING_RULE`).

    Raises
    ------
    ModuleNotFoundError
        The optional extra is not installed (:data:`MISSING_EXTRA`).
    ValueError
        ``disks.wall_convention`` is not ``"lammps"``; bad ``mpi_ranks``.
    LammpsError
        LAMMPS failed (its last output lines in the message).
    """
    del callback
    f_tol, max_iterations, mpi_ranks, mpiexec = _checked(disks, f_tol, max_iterations, mpi_ranks)
    start = np.array(state.positions if state is not None else positions, dtype=float)
    previous = 0 if state is None else state.iteration
    steps = 0
    halted = True  # LAMMPS stopped by the stopping rule, not by the step limit
    nlist = neighbors.build(start, disks.radii, skin)
    already = max_particle_force(total_force(start, disks, nlist, damped=False)) < f_tol
    key = relaxation_key(start, disks, f_tol, dt, drag)
    saved = None if progress is None or already else _load_progress(progress, key, disks.n)
    velocities = None
    if saved is not None:  # continue the relaxation this file saved (module docstring)
        start, velocities, steps = saved
        logger.info("LAMMPS relaxation: resuming at step %d from %s", steps, progress)
    if max_iterations > previous + steps and not already:  # like the numpy relaxers: 0 steps if within f_tol
        with tempfile.TemporaryDirectory(prefix="oddgrowth-lammps-") as tmp:
            data, cfg, out = (os.path.join(tmp, name) for name in ("disks.data", "in.npz", "out.npz"))
            _write_data(data, start, disks, velocities)
            np.savez(cfg, data_file=np.str_(data), container_radius=np.float64(disks.container_radius),
                     kn=np.float64(disks.kn), gamma_n=np.float64(disks.gamma_n), mass=np.float64(disks.mass),
                     dt=np.float64(dt), drag=np.float64(drag), skin=np.float64(skin),
                     f_tol=np.float64(f_tol), radii=disks.radii,
                     max_iterations=np.int64(max_iterations - previous - steps),
                     check_every=np.int64(CHECK_EVERY), chunk=np.int64(CHUNK),
                     progress_file=np.str_("" if progress is None else os.path.abspath(progress)),
                     save_interval=np.float64(save_interval), key=np.str_(key), steps_before=np.int64(steps),
                     report=np.bool_(report is not None))
            command = [mpiexec, "-n", str(mpi_ranks), sys.executable, "-m", "oddgrowth.numerics.md.lammps_worker",
                       cfg, out]
            lines = None if report is None else (
                lambda iteration, force, speed, elastic: report(iteration, force, f_tol, speed, NO_SPEED_BOUND,
                                                            elastic_force=elastic))
            _run_worker(command, tmp, out, lines, previous)
            with np.load(out) as res:
                start = np.array(res["positions"], dtype=float)
                steps += int(res["steps"])
                halted = bool(res["halted"])  # stopped by the stopping rule, not by the step limit
    elif saved is not None:  # the saved state already used up max_iterations
        halted = False
    nlist = neighbors.build(start, disks.radii, skin)
    forces, energy = total_force(start, disks, nlist, damped=False, energy=True)
    max_force = max_particle_force(forces)
    converged = bool(max_force < f_tol)  # the numpy engine's verdict (damped.STOPPING_RULE), at the step limit too
    if converged and progress is not None and os.path.exists(progress):
        os.unlink(progress)
    final = State(start, forces, energy, nlist, previous + steps)
    logger.debug("LAMMPS relaxation on %s: %d steps, max|F| %.3e", mpi_ranks_phrase(mpi_ranks), steps, max_force)
    if not halted:
        logger.warning("LAMMPS relaxation hit its step limit (%d steps; max|F| %.3e): %s", max_iterations, max_force,
                       "converged" if converged else "not converged")
    return RelaxResult(start, converged, final.iteration, max_force, energy, "lammps",
                       steps, final)


#: The data file's box around a compression: this factor times the largest container it starts from, so that a
#: decompression (an evaluation above the target) stays inside (``boundary f f``: a disk outside is lost).
COMPRESSION_BOX_FACTOR = 1.5


@dataclass(frozen=True, eq=False)
class CompressionOutcome:
    """How a LAMMPS compression ended (:func:`compress`): its final packing, history and status.

    ``status``: one of :data:`.lammps_worker.COMPRESSION_STATUSES`; ``converged`` only if the status is
    ``"converged"`` and ``max_i |F_i| < f_tol`` by :mod:`.forces` at the returned positions in their container
    (``max_force``).  ``phis``, ``pressures``, ``iterations``: the whole history (the evaluations passed in, then
    this call's); ``result``: the last evaluation as a :class:`~.result.RelaxResult` (its state with our
    neighbour list).
    """

    positions: np.ndarray
    container_radius: float
    status: str
    message: str
    converged: bool
    max_force: float
    phis: list
    pressures: list
    iterations: list
    result: RelaxResult


def compression_key(positions, disks: Disks, f_tol: float, dt: float, drag: float, target: float, settings) -> str:
    """SHA-256 of a compression's start and settings (``settings``: floats of the search), which compression a
    progress file belongs to; it differs from every :func:`relaxation_key` (a prefix)."""
    h = hashlib.sha256(b"compress")
    for a in (positions, disks.radii, [disks.container_radius, disks.kn, disks.gamma_n, disks.mass, f_tol, dt, drag,
                                       target, *settings]):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    return h.hexdigest()


def compress(positions, disks: Disks, target: float, f_tol: float, max_iterations: int = DEFAULT_MAX_ITERATIONS, *,
             current_phi: float, phis=(), pressures=(), iterations=(), anchors=None, pressure_rtol: float = 1e-2,
             bracket_step: float = 0.02, first_packing_fraction: float | None = None,
             max_compression_steps: int = 200, dt: float = 0.01, drag: float = 0.0,
             skin: float = neighbors.DEFAULT_SKIN, mpi_ranks: int = 1, progress: str | None = None,
             save_interval: float = 60.0, report=None, evaluation=None) -> CompressionOutcome:
    """Compress ``positions`` of ``disks`` to the contact-virial pressure ``target`` in one LAMMPS process.

    The paper's protocol (App. D): the container radius is set step by step to the packing fractions of the root
    search (:mod:`.packing`), from ``current_phi`` on, each followed by a damped relaxation in LAMMPS (the
    relaxation of :func:`run`: same dynamics, same stopping test, at most ``max_iterations`` steps each), until
    the pressure at force balance is within ``pressure_rtol`` of ``target`` (:func:`.lammps_worker.compress`).
    One ``mpiexec`` for the whole compression: its start-up (about 1 s, :func:`run`) is paid once, not per step.
    ``phis``/``pressures``/``iterations`` and ``anchors`` (side -> packing, :func:`.packing.update_anchors`):
    the search's history so far (a warm start from a relaxed packing).  ``progress``: the file the compression
    is saved to every ``save_interval`` seconds, after every evaluation and at a step limit, and resumed from
    when its key (:func:`compression_key`) matches; removed when the compression converges.
    ``report(iteration, max_force, force_target, max_speed, speed_target, elastic_force=...)`` as in :func:`run`
    (the iteration of the evaluation in progress); ``evaluation(words)``: each start (``["start", index, phi]``) and end
    (``["done", index, phi, pressure, steps]``) of an evaluation.

    Raises
    ------
    ModuleNotFoundError
        The optional extra is not installed.
    ValueError
        ``disks.wall_convention`` is not ``"lammps"``; bad ``mpi_ranks``, ``f_tol`` or ``max_iterations``.
    LammpsError
        LAMMPS failed.
    """
    f_tol, max_iterations, mpi_ranks, mpiexec = _checked(disks, f_tol, max_iterations, mpi_ranks)
    anchors = {} if anchors is None else anchors
    start = np.array(positions, dtype=float)
    first = math.nan if first_packing_fraction is None else float(first_packing_fraction)
    settings = [current_phi, pressure_rtol, bracket_step, first, *phis, *pressures]
    key = compression_key(start, disks, f_tol, dt, drag, target, settings)
    largest = max([disks.container_radius] + [float(a["container_radius"]) for a in anchors.values()])
    with tempfile.TemporaryDirectory(prefix="oddgrowth-lammps-") as tmp:
        data, cfg, out = (os.path.join(tmp, name) for name in ("disks.data", "in.npz", "out.npz"))
        _write_data(data, start, disks.with_container_radius(COMPRESSION_BOX_FACTOR * largest))
        arrays: dict[str, Any] = {f"anchor_{side}_positions": np.asarray(a["positions"], dtype=float)
                                  for side, a in anchors.items()}
        arrays.update({f"anchor_{side}_values": np.array([a["container_radius"], a["phi"], a["pressure"],
                                                          float(a["tight"])]) for side, a in anchors.items()})
        arrays.update(mode=np.str_("compress"), data_file=np.str_(data),
                 container_radius=np.float64(disks.container_radius), radii=disks.radii,
                 kn=np.float64(disks.kn), gamma_n=np.float64(disks.gamma_n), mass=np.float64(disks.mass),
                 dt=np.float64(dt), drag=np.float64(drag), skin=np.float64(skin),
                 f_tol=np.float64(f_tol),
                 max_iterations=np.int64(max_iterations), check_every=np.int64(CHECK_EVERY), chunk=np.int64(CHUNK),
                 progress_file=np.str_("" if progress is None else os.path.abspath(progress)),
                 save_interval=np.float64(save_interval), key=np.str_(key), report=np.bool_(report is not None),
                 target=np.float64(target), pressure_rtol=np.float64(pressure_rtol),
                 bracket_step=np.float64(bracket_step), first_packing_fraction=np.float64(first),
                 max_compression_steps=np.int64(max_compression_steps), current_phi=np.float64(current_phi),
                 compress_phis=np.array(phis, dtype=float), compress_pressures=np.array(pressures, dtype=float),
                 compress_iterations=np.array(iterations, dtype=np.int64))
        np.savez(cfg, **arrays)
        command = [mpiexec, "-n", str(mpi_ranks), sys.executable, "-m", "oddgrowth.numerics.md.lammps_worker", cfg, out]
        lines = None if report is None else (
            lambda iteration, force, speed, elastic: report(iteration, force, f_tol, speed, NO_SPEED_BOUND,
                                                            elastic_force=elastic))
        _run_worker(command, tmp, out, lines, 0, evaluation)
        with np.load(out) as res:
            final = np.array(res["positions"], dtype=float)
            rc = float(res["container_radius"])
            status, message = str(res["status"]), str(res["message"])
            history = ([float(v) for v in res["compress_phis"]], [float(v) for v in res["compress_pressures"]],
                       [int(v) for v in res["compress_iterations"]])
            steps = int(res["steps"])
    here = disks.with_container_radius(rc)
    nlist = neighbors.build(final, here.radii, skin)
    forces, energy = total_force(final, here, nlist, damped=False, energy=True)
    max_force = max_particle_force(forces)
    converged = status == "converged" and max_force < f_tol
    if converged and progress is not None:  # and the temporary file of a save an interrupt may have cut short
        for done in (progress, progress + ".part.npz"):
            if os.path.exists(done):
                os.unlink(done)
    result = RelaxResult(final, converged, steps, max_force, energy, "lammps", steps,
                         State(final, forces, energy, nlist, steps))
    return CompressionOutcome(final, rc, status, message, converged, max_force, *history, result)
