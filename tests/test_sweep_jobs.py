"""The subprocesses of a sweep (experiments/sweeps/jobs.py): one writer per job, children that end with the sweep.

A job's log is its lock: here a test holds it as the orphan of a killed sweep would, and the sweep waits
for it, saying so, then runs the job, or skips it when the other process finished the work.  The release
happens in the sweep's own progress callback, on the line saying it waits: an event, never a time.  The
parent-death signal is checked end to end on a killed sweep in tests/test_sweep.py; here its set-up.
"""

import os
import signal

import numpy as np
import pytest
from _sweep_fakes import fake_interpreter

from oddgrowth.experiments.sweeps import SweepSpec, run_sweep
from oddgrowth.experiments.sweeps import jobs as sweep_jobs
from oddgrowth.experiments.sweeps.jobs import PR_SET_PDEATHSIG, die_with_parent, lock_log, parent_death_setup

SPEC = SweepSpec(pressures=(0.5,), seeds=(1, 2), N=100)
NAMES = [r.name for r in SPEC.runs()]


def _held_logs(out, names):
    """The simulate logs of ``names`` opened and locked by this test (a second writer, as an orphan would be)."""
    (out / "logs").mkdir(parents=True)
    held = {name: lock_log(str(out / "logs" / f"{name}.simulate.log")) for name in names}
    assert all(held.values())
    return held


def _started(calls):
    """The runs whose simulate the stand-in interpreter was started for, in order."""
    return [os.path.basename(c[c.index("--out") + 1])[:-4] for c in calls("simulate")]


@pytest.mark.parametrize("finished_meanwhile", [False, True])
def test_a_job_whose_log_another_process_holds_waits_for_it(tmp_path, finished_meanwhile):
    python, env, calls = fake_interpreter(tmp_path)
    out = tmp_path / "out"
    held = _held_logs(out, NAMES[:1])
    lines, released_at = [], []

    def log(line):
        lines.append(line)
        if "is held by another process" in line:  # the other writer ends (having finished the run, or not)
            if finished_meanwhile:
                disks = np.random.default_rng(1).uniform(-5, 5, (100, 2))
                np.savez(out / "runs" / f"{NAMES[0]}.npz", positions_before=disks, positions_after=disks,
                         converged_before=True, converged_after=True, N=100, seed=1, pressure_target=0.5,
                         R_ratio=6.0, growth_exponent=0.5, r_out=10.0, center=np.zeros(2))
            released_at.append(_started(calls))
            held.pop(NAMES[0]).close()

    result = run_sweep(SPEC, str(out), python=python, env=env, log=log, bins=6, bootstrap=0)
    waiting = [line for line in lines if "is held by another process" in line]
    assert waiting == [f"sweep simulate: {NAMES[0]}: its log {out}/logs/{NAMES[0]}.simulate.log is held by another "
                       "process (a child of an earlier sweep that was killed?); waiting for it to end"]
    started = _started(calls)
    if finished_meanwhile:  # never a second writer: the run is taken as the other process left it
        assert started == NAMES[1:] and f"sweep simulate: {NAMES[0]} was finished by another process" in lines
    else:  # started only once the other writer let go of the log
        assert sorted(started) == NAMES and released_at == [[]]  # nothing ran before the log was let go
    assert [(r["name"], r["status"]) for r in result.rows] == [(NAMES[0], "ok"), (NAMES[1], "ok")]


def test_a_log_that_cannot_be_written_fails_its_job_not_the_sweep(tmp_path):
    python, env, calls = fake_interpreter(tmp_path)
    out = tmp_path / "out"
    (out / "logs" / f"{NAMES[0]}.simulate.log").mkdir(parents=True)  # a folder where the log goes
    result = run_sweep(SPEC, str(out), python=python, env=env, log=lambda line: None, bins=6, bootstrap=0)
    assert result.failed == NAMES[:1] and result.rows[0]["error"].startswith(
        f"cannot write its log {out}/logs/{NAMES[0]}.simulate.log: Is a directory")
    assert result.rows[1]["status"] == "ok" and len(calls("simulate")) == 1


def test_the_children_ask_to_die_with_the_sweep():
    asked = []

    def prctl(*args):
        asked.append(args)
        return 0

    die_with_parent(prctl, os.getppid())  # the parent is alive: the child goes on to exec
    assert asked == [(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)]
    if sweep_jobs._prctl() is not None:  # Linux: every child of the sweep gets it between fork and exec
        setup = parent_death_setup()
        assert setup.func is die_with_parent and setup.args[1] == os.getpid()
