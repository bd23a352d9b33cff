"""Helpers of tests/test_fuzz_cli.py: run ``oddgrowth.cli.main`` in-process under a time and memory bound.

:func:`run_main` calls the command line as a user would (``oddgrowth VERB ...``), inside the
test's process (no interpreter start-up, so hundreds of hostile inputs stay cheap), with

- a wall-clock limit per call (``signal.alarm``): a hang becomes a test failure, not a stuck run;
- optionally a ``tracemalloc`` peak: an absurd size must be refused before anything is allocated;
- always an address-space cap (current size + 2 GiB), so that a size that is *not* refused (a
  generated bin width of 1e-7, say) fails as a MemoryError here rather than exhausting the machine;
- the working folder listed before and after, so a leftover temporary or partial file is seen.

:func:`assert_clean_outcome` states the contract of issue 12 for every input: exit status 0, 2 or 3
(3 only where a relaxation can fail to converge), and on error exactly one line on stderr, no
traceback, nothing on stdout and no new file in the folder.
"""

from __future__ import annotations

import contextlib
import os
import resource
import signal
import tracemalloc
from dataclasses import dataclass, field
from pathlib import Path

#: seconds one in-process call may take before the test fails as a hang (generous: 2 loaded cores)
CALL_LIMIT = 60

#: bytes a refused absurd size may allocate while being refused (argument parsing, not the work)
REFUSAL_MEMORY = 50 * 2**20

#: extra address space a bounded call may map: an absurd size that is not refused hits this as a
#: MemoryError inside the test process instead of driving the shared machine into the OOM killer
ADDRESS_SPACE_MARGIN = 2 * 2**30


class CallTimeout(BaseException):
    """Raised by the alarm: a BaseException, so that the CLI's own error handling cannot swallow it."""


@dataclass
class Outcome:
    status: int
    out: str
    err: str
    before: list[str]
    after: list[str]
    peak: int | None = None
    argv: list[str] = field(default_factory=list)

    @property
    def new_files(self) -> list[str]:
        return sorted(set(self.after) - set(self.before))


def listing(folder: Path) -> list[str]:
    """Every entry under ``folder`` (recursively, hidden files included), relative to it."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def _mapped_bytes() -> int:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmSize in /proc/self/status")


@contextlib.contextmanager
def address_space_limit(margin: int = ADDRESS_SPACE_MARGIN):
    """Cap this process's address space at its current size plus ``margin`` for the block."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    cap = _mapped_bytes() + margin
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_AS, (cap, hard))
    try:
        yield
    finally:
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


@contextlib.contextmanager
def time_limit(seconds: int):
    def _alarm(signum, frame):
        raise CallTimeout(f"call did not finish within {seconds} s")

    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run_main(argv, capsys, folder: Path, *, limit: int = CALL_LIMIT, trace_memory: bool = False,
             entry=None) -> Outcome:
    """Run ``oddgrowth.cli.main(argv)`` (or ``entry(argv)``) with ``folder`` as the working directory."""
    from oddgrowth.cli import main as cli_main

    main = cli_main if entry is None else entry

    argv = [str(a) for a in argv]
    capsys.readouterr()  # drop anything printed before
    before = listing(folder)
    cwd = os.getcwd()
    peak = None
    os.chdir(folder)
    try:
        if trace_memory:
            tracemalloc.start()
        try:
            with address_space_limit(), time_limit(limit):
                try:
                    status = main(argv)
                except SystemExit as exc:  # argparse's --help: what a user sees is the exit status
                    status = exc.code if isinstance(exc.code, int) else 2
        finally:
            if trace_memory:
                peak = tracemalloc.get_traced_memory()[1]
                tracemalloc.stop()
    finally:
        os.chdir(cwd)
    captured = capsys.readouterr()
    return Outcome(status, captured.out, captured.err, before, listing(folder), peak, argv)


def assert_clean_outcome(o: Outcome, *, allow_3: bool = False, expected_files=()) -> None:
    """The contract of issue 12 for one input (see the module docstring)."""
    allowed = {0, 2, 3} if allow_3 else {0, 2}
    assert o.status in allowed, (o.argv, o.status, o.err)
    assert "Traceback" not in o.err, (o.argv, o.err)
    if o.status != 0:
        lines = o.err.splitlines()
        assert len(lines) == 1, (o.argv, o.err)
        assert lines[0].startswith("oddgrowth"), (o.argv, o.err)
        if o.status == 3:
            # not converged: the checkpoint is kept for --resume, and --json reports the failure as JSON
            assert all(name.endswith(".checkpoint.npz") for name in o.new_files), (o.argv, o.new_files)
            assert o.out == "" or "--json" in o.argv, (o.argv, o.out)
        else:
            assert o.out == "", (o.argv, o.out)
            assert o.new_files == [], (o.argv, o.new_files)
    else:
        assert set(o.new_files) <= set(expected_files), (o.argv, o.new_files)
        assert not any(name.endswith(".tmp") for name in o.after), (o.argv, o.after)


def assert_refused(o: Outcome, *words: str) -> None:
    """Exit 2 with the clean-error contract, the one line naming every word in ``words``."""
    assert o.status == 2, (o.argv, o.status, o.out, o.err)
    assert_clean_outcome(o)
    for word in words:
        assert word in o.err, (o.argv, word, o.err)
