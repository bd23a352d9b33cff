"""Worker processes of a sweep: at most ``workers`` at a time, dependencies between them, progress with an ETA.

Each :class:`Job` is one simulation or fit in a process of its own: the library's functions called by
:mod:`.worker` (``python -c``, the job's document on its stdin; never the command line), with its stderr in a log
file (and its stdout in a file: a fit's document).  A job may wait for another (``after``: a run that starts from
the jammed packing of another run) and fall back to its own document when that one failed
(``document_if_after_failed``).

**One writer per job.**  A job's log is its lock: it is opened, locked (``flock``) and handed to the child
as its stderr, so the lock is held for exactly as long as the child (or a process it started) has that
stderr open, even after the sweep itself was killed.  A job whose log is locked by another process (the
orphan of a killed sweep, still writing the run's checkpoint and log) is not started: it waits, saying
so once, until that process ends, and is then skipped if the other process finished its work
(``Job.done``).  So two writers never share one run's checkpoint or log.

**Stopping.**  ``KeyboardInterrupt`` (Ctrl-C, and SIGTERM as :class:`oddgrowth.cli.Terminated`) sends
SIGTERM to the running children (a simulate child keeps its checkpoint), waits for them (at most
:data:`TERMINATE_GRACE` seconds each, then kills it) and propagates.  When the sweep is killed outright
(SIGKILL), its children get SIGTERM from the kernel: on Linux each child asks for it before it starts
(``prctl(PR_SET_PDEATHSIG)``, :func:`die_with_parent`).  Elsewhere (no ``prctl``) an orphan runs on to
its end; the job lock still keeps a resumed sweep from starting a second writer of its files.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import json
import math
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..._signals import interrupts_deferred
from .worker import worker_argv

__all__ = ["PR_SET_PDEATHSIG", "TERMINATE_GRACE", "Job", "die_with_parent", "lock_log", "parent_death_setup",
           "run_jobs"]

#: Seconds a terminated child may take to write its checkpoint and exit before it is killed (a checkpoint at
#: N = 60000 is a few MB: well under a second to write; the grace only bounds a child that ignores SIGTERM).
TERMINATE_GRACE = 30.0
#: Seconds between two looks at the running children (their exit, a freed job lock): the scheduler's tick.
POLL_INTERVAL = 0.2
#: ``option`` of Linux ``prctl(2)`` that sets the signal a process receives when its parent dies.
PR_SET_PDEATHSIG = 1
#: Exit status of a child whose parent had already died before it could ask for the parent-death signal.
EXIT_ORPHANED = 128 + signal.SIGTERM


def die_with_parent(prctl: Callable[..., int], parent_pid: int) -> None:
    """Ask for SIGTERM when the parent dies (Linux ``prctl``); runs in the child between fork and exec.

    The signal is asked for after the fork, so a parent that died in between is caught by comparing
    ``os.getppid()`` with ``parent_pid``: the child then exits at once (:data:`EXIT_ORPHANED`).  The setting
    survives ``exec``; it belongs to the parent *thread* that started the child, which :func:`run_jobs`
    outlives.  A library call in a worker process (issue 29) calls it with its own parent's pid.
    """
    if prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0) != 0:
        return  # not granted: the job lock still keeps a resumed sweep from sharing this child's files
    if os.getppid() != parent_pid:
        os._exit(EXIT_ORPHANED)


@functools.cache
def _prctl() -> Callable[..., int] | None:
    """libc's ``prctl`` on Linux, else ``None``."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


def parent_death_setup() -> Callable[[], None] | None:
    """The ``preexec_fn`` of a child that is to die with this process (``None`` where there is no ``prctl``)."""
    prctl = _prctl()
    return None if prctl is None else functools.partial(die_with_parent, prctl, os.getpid())


def lock_log(path: str):
    """The log ``path`` opened for appending and locked (``flock``), or ``None`` when another process holds it.

    The caller truncates it and hands it to the child as its stderr; the lock lives as long as any
    process has it open (:mod:`.jobs`).  ``OSError`` when the log cannot be opened.
    """
    import fcntl

    fh = open(path, "ab")  # noqa: SIM115 (handed to the child, closed by the caller)
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.close()
        return None
    except BaseException:
        fh.close()
        raise
    return fh


@dataclass
class Job:
    """One worker process of a sweep (its ``document``: :mod:`.worker`); ``returncode``, ``seconds`` and ``error``
    are filled in by :func:`run_jobs`."""

    name: str
    document: dict
    log_path: str
    stdout_path: str | None = None
    after: str | None = None  # name of a job that must succeed first
    document_if_after_failed: dict | None = None
    # checked once the job's lock is held: True when another process (an earlier sweep's orphan) did the work
    done: Callable[[], bool] | None = None
    # filled in while running
    proc: Any = None
    started: float = 0.0
    seconds: float = 0.0
    returncode: int | None = None
    error: str = ""


def _last_line(path: str) -> str:
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            lines = [ln.strip() for ln in fh if ln.strip()]
    except OSError:
        return ""
    errors = [ln for ln in lines if "error" in ln.lower()]
    return (errors or lines or [""])[-1][:500]


def _fmt_seconds(s: float) -> str:
    s = max(0.0, s)
    if s < 90:
        return f"{s:.0f}s"
    if s < 5400:
        return f"{s / 60:.1f}min"
    return f"{s / 3600:.1f}h"


def run_jobs(jobs: list[Job], *, workers: int, python: str, log: Callable[[str], None], label: str,
              progress_interval: float, env: dict | None) -> None:
    """Run ``jobs`` with at most ``workers`` at a time; dependencies by ``after``; progress with an ETA."""
    by_name = {j.name: j for j in jobs}
    waiting = list(jobs)
    running: list[Job] = []
    finished: list[Job] = []
    t0 = time.monotonic()
    last_report = -math.inf

    def report(force=False):
        nonlocal last_report
        now = time.monotonic()
        if not force and now - last_report < progress_interval:
            return
        last_report = now
        done = [j for j in finished if j.returncode == 0]
        failed = len(finished) - len(done)
        if done:
            mean = sum(j.seconds for j in done) / len(done)
            left = mean * len(waiting) + sum(max(mean - (now - j.started), 0.0) for j in running)
            eta = "ETA ~" + _fmt_seconds(left / max(1, min(workers, len(waiting) + len(running))))
        else:
            eta = "ETA unknown"
        log(f"{label}: {len(finished)}/{len(jobs)} done" + (f" ({failed} failed)" if failed else "")
            + f", {len(running)} running, {len(waiting)} waiting; elapsed {_fmt_seconds(now - t0)}, {eta}")

    def start(job: Job) -> bool:
        """Start ``job`` (or finish it: no log, done elsewhere); False when another process holds its lock."""
        document = job.document
        dep = by_name.get(job.after) if job.after else None
        if dep is not None and dep.returncode != 0 and job.document_if_after_failed is not None:
            document = job.document_if_after_failed
        data = json.dumps(document).encode()
        try:
            err = lock_log(job.log_path)
        except OSError as exc:
            finish(job, -1, f"cannot write its log {job.log_path}: {exc.strerror or exc}")
            return True
        if err is None:
            return False
        with contextlib.ExitStack() as stack:
            stack.enter_context(err)
            if job.done is not None and job.done():
                finish(job, 0, "")
                log(f"{label}: {job.name} was finished by another process")
                return True
            err.truncate(0)
            try:
                out: Any = stack.enter_context(open(job.stdout_path, "wb")) if job.stdout_path \
                    else subprocess.DEVNULL
            except OSError as exc:
                finish(job, -1, f"cannot write its output {job.stdout_path}: {exc.strerror or exc}")
                return True
            # interrupts held across the fork (a preexec_fn runs Python's at-fork hooks, where an interrupt's
            # exception would be dropped) until the child is in `running`, which the clean-up below stops
            with interrupts_deferred():
                try:
                    job.proc = subprocess.Popen(worker_argv(python), stdout=out, stderr=err, stdin=subprocess.PIPE,
                                                env=env, preexec_fn=parent_death_setup())
                except (OSError, subprocess.SubprocessError) as exc:
                    finish(job, -1, f"cannot start {python}: {exc}")
                    return True
                with contextlib.suppress(OSError):  # a child that died at once: its exit status says why
                    job.proc.stdin.write(data)
                with contextlib.suppress(OSError):
                    job.proc.stdin.close()
                job.started = time.monotonic()
                running.append(job)
        return True

    def finish(job: Job, returncode: int, error: str) -> None:
        job.returncode, job.error = returncode, error
        if returncode != 0:
            log(f"{label}: {job.name} failed: {error}")
        finished.append(job)

    def ready(job: Job) -> bool:
        dep = by_name.get(job.after) if job.after else None
        return dep is None or dep.returncode is not None

    if not jobs:
        return
    report(force=True)
    said_busy: set[str] = set()
    try:
        while waiting or running:
            for job in list(running):
                rc = job.proc.poll()
                if rc is None:
                    continue
                job.returncode, job.seconds = rc, time.monotonic() - job.started
                if rc != 0:
                    job.error = _last_line(job.log_path) or f"exit status {rc}"
                    log(f"{label}: {job.name} failed: {job.error}")
                running.remove(job)
                finished.append(job)
                last_report = -math.inf
            for nxt in [j for j in waiting if ready(j)]:
                if len(running) >= workers:
                    break
                dep = by_name.get(nxt.after) if nxt.after else None
                if dep is not None and dep.returncode != 0 and nxt.document_if_after_failed is None:
                    waiting.remove(nxt)
                    nxt.returncode, nxt.error = -1, f"not run: {dep.name} failed"
                    finished.append(nxt)
                    continue
                if start(nxt):
                    waiting.remove(nxt)
                elif nxt.name not in said_busy:
                    said_busy.add(nxt.name)
                    log(f"{label}: {nxt.name}: its log {nxt.log_path} is held by another process (a child of an "
                        "earlier sweep that was killed?); waiting for it to end")
            report()
            if running or waiting:
                time.sleep(POLL_INTERVAL)
    except BaseException:
        _stop([j for j in jobs if j.proc is not None and j.returncode is None])
        raise


def _stop(jobs: list[Job]) -> None:
    """SIGTERM to the children of ``jobs`` (checkpoints kept), then wait; a child that outlasts the grace is killed."""
    for job in jobs:
        with contextlib.suppress(OSError):
            job.proc.terminate()
    for job in jobs:
        try:
            job.proc.wait(timeout=TERMINATE_GRACE)
        except subprocess.TimeoutExpired:
            with contextlib.suppress(OSError):
                job.proc.kill()
            with contextlib.suppress(Exception):
                job.proc.wait(timeout=TERMINATE_GRACE)
