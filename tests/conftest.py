"""Test configuration: hypothesis runs derandomized, so that every run (and CI) explores the same examples.

A property failure is then reproducible by rerunning the test; to explore new examples locally, run
``pytest --hypothesis-profile=explore``.

Every test runs as at a terminal, where Ctrl-C raises KeyboardInterrupt (:func:`_sigint_as_at_a_terminal`).
"""

import json
import os
import signal
import sys

import pytest
from _sweep_fakes import JOB_AS_ARGV
from hypothesis import settings

settings.register_profile("default", derandomize=True, database=None, print_blob=True)
settings.register_profile("explore", derandomize=False, print_blob=True)
settings.load_profile("default")


@pytest.fixture(autouse=True)
def _sigint_as_at_a_terminal():
    """SIGINT as a user's terminal delivers it, whatever started pytest.  A command started in the background by a
    shell without job control (``cmd &`` in a script, as CI harnesses do) inherits SIGINT ignored (POSIX), and
    Python then installs no KeyboardInterrupt handler; the interrupt tests (and their subprocesses, which inherit
    the disposition) would see nothing delivered and wait for a child that never stops.  A handler, unlike an
    ignored signal, is reset to the default in a child at exec, so subprocesses start as at a terminal too."""
    previous = signal.getsignal(signal.SIGINT)
    if previous == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    if previous == signal.SIG_IGN:
        signal.signal(signal.SIGINT, previous)


#: A stand-in for the interpreter of the worker processes: records each job as the ``-m oddgrowth VERB ...`` command
#: line it stands for (tests/_sweep_fakes.py's ``job_as_argv``), runs nothing, fails (exit 3).
RECORDER = """#!{python}
import json, os, sys
job = json.load(sys.stdin)
""" + JOB_AS_ARGV + """
with open(os.environ["ODDGROWTH_TEST_ARGV"], "a") as fh:
    fh.write(json.dumps(["-m", "oddgrowth", *job_as_argv(job)]) + "\\n")
sys.exit(3)
"""


@pytest.fixture
def subprocess_recorder(tmp_path, monkeypatch):
    """Replace the interpreter of the sweep/reproduce subprocesses by :data:`RECORDER` (4 CPUs, LAMMPS
    reported available); returns a function giving the argv lists recorded so far."""
    from oddgrowth.numerics.md import lammps_engine

    recorder = tmp_path / "python"
    recorder.write_text(RECORDER.format(python=sys.executable))
    recorder.chmod(0o755)
    record = tmp_path / "argv.jsonl"
    monkeypatch.setattr(sys, "executable", str(recorder))
    monkeypatch.setenv("ODDGROWTH_TEST_ARGV", str(record))
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    return lambda: [json.loads(line) for line in record.read_text().splitlines()] if record.exists() else []


@pytest.fixture
def no_work(monkeypatch):
    """Any start of the simulation (its phases, a placement) fails the test: a refusal must come before the work."""
    from oddgrowth.numerics.md import packing, protocol

    def started(*args, **kwargs):
        raise AssertionError("the simulation started: the refusal came too late")

    monkeypatch.setattr(protocol, "_run", started)
    monkeypatch.setattr(packing, "place_random", started)
