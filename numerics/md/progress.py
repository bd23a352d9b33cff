r"""The clock of a run: when to checkpoint and print progress (:class:`Clock`), the wall time of each phase over
resumes (:class:`PhaseTimes`), and the time left of a relaxation (:func:`eta_seconds`, :class:`ForceEnvelope`).

Used by the phases of :mod:`.protocol` (:mod:`.relaxation`, :mod:`.compression`); no physics here.
"""

from __future__ import annotations

import logging
import math
import time

from .run_state import RunState

__all__ = ["Clock", "ForceEnvelope", "PhaseTimes", "eta_seconds"]

#: The progress lines of a run go to the protocol's logger (the command line prints it on stderr).
logger = logging.getLogger(__name__.rsplit(".", 1)[0] + ".protocol")


class Clock:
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


class PhaseTimes:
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

