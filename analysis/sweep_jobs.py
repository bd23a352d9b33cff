"""Subprocesses of a sweep: at most ``workers`` at a time, dependencies between them, progress with an ETA.

Each :class:`Job` is one ``python -m oddgrowth VERB ...`` (simulate or fit) with its stderr in a log
file (and its stdout in a file, for ``--json``).  A job may wait for another (``after``: a run that
starts from the jammed packing of another run) and fall back to its own command when that one failed
(``argv_if_after_failed``).  ``KeyboardInterrupt`` terminates the running children before it propagates.
"""

from __future__ import annotations

import contextlib
import math
import subprocess
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["Job", "run_jobs"]


@dataclass
class Job:
    """One subprocess of a sweep; ``returncode``, ``seconds`` and ``error`` are filled in by :func:`run_jobs`."""

    name: str
    argv: list[str]
    log_path: str
    stdout_path: str | None = None
    after: str | None = None  # name of a job that must succeed first
    argv_if_after_failed: list[str] | None = None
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

    def start(job: Job):
        argv = job.argv
        dep = by_name.get(job.after) if job.after else None
        if dep is not None and dep.returncode != 0 and job.argv_if_after_failed is not None:
            argv = job.argv_if_after_failed
        with contextlib.ExitStack() as stack:
            out: Any = stack.enter_context(open(job.stdout_path, "wb")) if job.stdout_path else subprocess.DEVNULL
            err = stack.enter_context(open(job.log_path, "wb"))
            job.proc = subprocess.Popen([python, "-m", "oddgrowth", *argv], stdout=out, stderr=err,
                                        stdin=subprocess.DEVNULL, env=env)
        job.started = time.monotonic()
        running.append(job)

    def ready(job: Job) -> bool:
        dep = by_name.get(job.after) if job.after else None
        return dep is None or dep.returncode is not None

    if not jobs:
        return
    report(force=True)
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
            while len(running) < workers:
                nxt = next((j for j in waiting if ready(j)), None)
                if nxt is None:
                    break
                dep = by_name.get(nxt.after) if nxt.after else None
                waiting.remove(nxt)
                if dep is not None and dep.returncode != 0 and nxt.argv_if_after_failed is None:
                    nxt.returncode, nxt.error = -1, f"not run: {dep.name} failed"
                    finished.append(nxt)
                    continue
                start(nxt)
            report()
            if running:
                time.sleep(0.2)
    except BaseException:
        for job in running:
            with contextlib.suppress(OSError):
                job.proc.terminate()
        for job in running:
            with contextlib.suppress(Exception):
                job.proc.wait(timeout=30)
        raise
