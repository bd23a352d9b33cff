"""``oddgrowth sweep`` (cli/sweep.py, cli/_run_options.py) and the public entry experiments/sweeps/__init__.py.

The runner itself runs end to end in test_sweep_runner.py (which also resumes its sweep through this
command); here: the arguments, their one-line errors, and that ``--engine``/``--np``/``--workers``
reach every simulate command line (a stand-in interpreter records them; no MD runs).
"""

import csv
import json
import os
import select
import signal
import subprocess
import sys
import time

import pytest
from _sweep_fakes import blocking_sweep, fake_interpreter

from oddgrowth.cli import main
from oddgrowth.experiments import sweeps as sweep
from oddgrowth.experiments.sweeps.jobs import lock_log
from oddgrowth.experiments.sweeps.resume import folder_lock
from oddgrowth.numerics.md import lammps_engine


def test_the_public_entry_reexports_the_pieces():
    from oddgrowth.experiments.sweeps import resume as sweep_resume
    from oddgrowth.experiments.sweeps import rows as sweep_rows
    from oddgrowth.experiments.sweeps import runner as sweep_runner
    from oddgrowth.experiments.sweeps import spec as sweep_spec
    from oddgrowth.experiments.sweeps import tangential as sweep_tangential

    assert sweep.run_sweep is sweep_runner.run_sweep and sweep.SweepSpec is sweep_spec.SweepSpec
    assert sweep.CSV_FIELDS is sweep_rows.CSV_FIELDS and sweep.run_is_complete is sweep_resume.run_is_complete
    assert sweep.tangential_amplitude is sweep_tangential.tangential_amplitude
    assert all(hasattr(sweep, name) for name in sweep.__all__)
    assert {"engine", "mpi_ranks"} <= set(sweep.CSV_FIELDS)


@pytest.mark.parametrize("argv, match", [
    (["--pressures", "2,-1", "--seeds", "1"], "--pressures: -1.0 must be finite and > 0"),
    (["--pressures", "2,", "--seeds", "1"], "--pressures='2,': empty item"),
    (["--pressures", "2", "--seeds", "1.5"], "--seeds='1.5': not all integers"),
    (["--pressures", "2", "--seeds", "1", "--N", "5"], "--N=5 must be an integer in"),
    (["--pressures", "2", "--seeds", "1", "--workers", "999"], "--workers=999 exceeds"),
    (["--pressures", "x", "--seeds", "1"], "--pressures='x' is not a number"),
    (["--pressures", "2", "--seeds", "1", "--engine", "x"], "invalid choice"),
    (["--pressures", "2", "--seeds", "1", "--np", "2"], "--np=2 is the number of MPI ranks of the LAMMPS engine"),
    (["--pressures", "2", "--seeds", "1", "--engine", "numpy", "--np", "1"], "give --engine lammps with it"),
    (["--pressures", "2", "--seeds", "1", "--engine", "lammps", "--np", "0"], "--np=0 must be an integer in [1, 64]"),
    (["--pressures", "2", "--seeds", "1", "--engine", "lammps", "--np", "65"], "--np=65 must be an integer in"),
    (["--pressures", "2", "--seeds", "1", "--engine", "lammps", "--np", "two"], "--np='two' must be an integer"),
    (["--pressures", "2", "--seeds", "1", "--engine", "lammps", "--np", "3", "--workers", "2"],
     "--workers=2 x --np=3 = 6 processes exceed the 4 cores of this machine"),
    (["--pressures", "2", "--seeds", "1", "--fit-args=--bins '6"], "--fit-args"),
    (["--pressures", "2", "--seeds", "1", "--workers", "2", "--fit-args=--workers 3"],
     "--workers=2 x --fit-args' --workers 3 = 6 processes exceed the 4 cores of this machine"),
    (["--pressures", "2", "--seeds", "1", "--workers", "4", "--fit-args=--bins 20 --workers=2"],
     "--workers=4 x --fit-args' --workers 2 = 8 processes exceed the 4 cores"),
    (["--pressures", "2", "--seeds", "1", "--fit-args=--workers x"],
     "--fit-args: --workers 'x' must be an integer >= 1"),
    # every fit would fail the same way: checked by the fit verb's own parser and limits, before any folder
    (["--pressures", "2", "--seeds", "1", "--fit-args=--bogus-flag"],
     "--fit-args='--bogus-flag': unrecognized arguments: --bogus-flag"),
    (["--pressures", "2", "--seeds", "1", "--bins", "100000"], "--bins=100000 must be an integer in [1, 10000]"),
    (["--pressures", "2", "--seeds", "1", "--bootstrap", "100000"], "--bootstrap=100000 must be an integer in"),
    (["--pressures", "2", "--seeds", "1", "--fit-args=--null-replicates many"],
     "--fit-args='--null-replicates many': --null-replicates='many' must be an integer in [0, 10000]"),
    (["--pressures", "2", "--seeds", "1", "--fit-args=--wall rough"], "--fit-args='--wall rough': fit: "
     "argument --wall: invalid choice: 'rough'"),
    (["--pressures", "2", "--seeds", "1", "--fit-args=other.npz"],
     "--fit-args='other.npz': 'other.npz' is an input file; --fit-args gives options only"),
    (["--pressures", "2", "--seeds", "1", "--fit-args=--help"],
     "--fit-args='--help': --help is not an option of a sweep's fits"),
    # every run is checked as simulate checks it (its SimulationParameters), naming the sweep's flag
    (["--pressures", "2,1e5", "--seeds", "1"], "--pressures: run N2000_P100000_Rr6_a0.5_s1: pressure=100000.0 must "
     "be <= 0.03 Kn = 60"),
    # the growth fields and their lists (issue 28)
    (["--pressures", "2", "--seeds", "1", "--growth", "sphere,bump"], "--growth: 'bump' is not one of gaussian"),
    (["--pressures", "2", "--seeds", "1", "--growth", "sphere,"], "--growth='sphere,': empty item"),
    (["--pressures", "2", "--seeds", "1", "--widths", "3"], "--widths: no field of growths (sphere) has the "
     "parameter width"),
    (["--pressures", "2", "--seeds", "1", "--growth", "gaussian", "--amplitudes", "0.1"],
     "--widths: growths has 'gaussian', which needs width values"),
    (["--pressures", "2", "--seeds", "1", "--growth", "gaussian", "--amplitudes", "0.1", "--widths", "3",
      "--R-ratios", "4"], "--R-ratios: no field of growths (gaussian) has a sphere radius"),
    (["--pressures", "2", "--seeds", "1", "--amplitudes", "0.5,x"], "--amplitudes='x' is not a number"),
    (["--pressures", "2", "--seeds", "1", "--amplitudes", "0"], "--amplitudes: growth 'sphere': amplitude=0.0 must "
     "be non-zero"),
    (["--pressures", "2", "--seeds", "1", "--growth", "inclusion", "--r-ins", "100", "--deltas", "1"],
     "--r-ins: run N2000_P2_inclusion_rin100_D1_a0.5_s1: r_in=100.0 must be < r_out="),
])
def test_cli_bad_arguments_one_line_exit_2(tmp_path, capsys, monkeypatch, argv, match):
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    code = main(["sweep", *argv, "--out", str(tmp_path / "o")])
    captured = capsys.readouterr()
    err = captured.err
    assert code == 2 and err.count("\n") == 1 and err.startswith("oddgrowth: error:")
    assert match in err and captured.out == ""
    assert not (tmp_path / "o").exists()


def test_a_seed_simulate_cannot_record_is_refused_before_any_run(tmp_path, capsys, subprocess_recorder):
    # simulate stores the seed as int64 (it failed writing its NPZ at the very end); SimulationParameters refuses
    # such seeds (issue 27, numerics/md/parameters.py), and so does the sweep, up front (the recorder stands in
    # for the subprocesses: no MD runs even where a seed is not refused)
    code = main(["sweep", "--pressures", "2", "--seeds", "1,9223372036854775808", "--N", "200", "--out",
                 str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("oddgrowth: error: --seeds: run N200_P2_Rr6_a0.5_s9223372036854775808: seed=")
    assert subprocess_recorder() == [] and not (tmp_path / "o").exists()


def test_every_limit_of_simulate_applies_to_a_sweep_with_no_limit_restated(tmp_path, capsys, monkeypatch):
    # a limit added to SimulationParameters (here: seeds below 10, R/r_out below 8) refuses sweeps at once
    from oddgrowth.numerics.md import parameters

    checks = parameters.SimulationParameters.__post_init__

    def stricter(self):
        checks(self)
        if self.seed >= 10:
            raise ValueError(f"seed={self.seed} must be < 10")
        if self.R_ratio >= 8:
            raise ValueError(f"R_ratio={self.R_ratio} must be < 8")

    monkeypatch.setattr(parameters.SimulationParameters, "__post_init__", stricter)
    for argv, match in ((["--seeds", "1,10"], "--seeds: run N2000_P2_Rr6_a0.5_s10: seed=10 must be < 10"),
                        (["--seeds", "1", "--R-ratios", "6,8"], "--R-ratios: run N2000_P2_Rr8_a0.5_s1: R_ratio=8.0 "
                                                                "must be < 8")):
        code = main(["sweep", "--pressures", "2", *argv, "--out", str(tmp_path / "o")])
        err = capsys.readouterr().err
        assert code == 2 and err == f"oddgrowth: error: {match}\n"
        assert not (tmp_path / "o").exists()
    code = main(["reproduce", "--R-ratios", "6,8", "--out", str(tmp_path / "o")])
    assert code == 2 and "--R-ratios: run N2000_P0.005_Rr8_a0.5_s1: R_ratio=8.0 must be < 8" in capsys.readouterr().err


@pytest.mark.parametrize("make, match", [
    (lambda o: (o.mkdir(), (o / "runs").write_text("x")), "{o}/runs' is not a folder (a file is in its place)"),
    (lambda o: (o.mkdir(), (o / "logs").write_text("x")), "{o}/logs' is not a folder (a file is in its place)"),
    (lambda o: (o.mkdir(), (o / "fits").symlink_to("/nonexistent")), "{o}/fits' is not a folder"),
    (lambda o: (o.mkdir(), (o / "sweep.csv").mkdir()), "{o}/sweep.csv' is not a regular file"),
    (lambda o: (o.mkdir(), (o / ".sweep.lock").mkdir()), "{o}/.sweep.lock' is not a regular file"),
    (lambda o: o.write_text("x"), "--out='{o}' exists and is not a folder"),
])
def test_an_out_that_cannot_hold_a_sweep_is_one_line_naming_it(tmp_path, capsys, make, match):
    out = tmp_path / "o"
    make(out)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code = main(["sweep", "--pressures", "2", "--seeds", "1", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and err.startswith(f"oddgrowth: error: --out='{out}'"), err
    assert match.format(o=out) in err and "Errno" not in err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before  # nothing made


def test_an_empty_or_unwritable_out_is_one_line_naming_it(tmp_path, capsys, monkeypatch):
    code = main(["sweep", "--pressures", "2", "--seeds", "1", "--out", "", "--quiet"])
    assert (code, capsys.readouterr().err) == (2, "oddgrowth: error: --out='': the path is empty; give a folder\n")
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o555)
    out = locked / "o"
    real_mkdir = os.mkdir

    def refused(path, *args, **kwargs):  # the kernel refuses a non-root user; root is refused here alike
        if str(path).startswith(str(locked)):
            raise PermissionError(13, "Permission denied", str(path))
        return real_mkdir(path, *args, **kwargs)

    monkeypatch.setattr(os, "mkdir", refused)
    code = main(["sweep", "--pressures", "2", "--seeds", "1", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    head = f"oddgrowth: error: --out='{out}': "
    # refused up front (a user without write permission), or when the folder is made (root, here)
    assert code == 2 and err in (f"{head}folder '{locked}' is not writable\n",
                                 f"{head}cannot create the folder '{out}' (Permission denied)\n"), err
    assert not out.exists()


def test_a_missing_lammps_extra_is_one_line_before_any_run(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(lammps_engine, "available", lambda: False)
    code = main(["sweep", "--pressures", "2", "--seeds", "1", "--engine", "lammps", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and 'pip install "oddgrowth[lammps]"' in err
    assert err.startswith("oddgrowth: error: --engine='lammps'") and not (tmp_path / "o").exists()


@pytest.fixture
def recorded(tmp_path, subprocess_recorder):
    """Run ``oddgrowth sweep ...`` with every subprocess replaced by the recorder; return its argv lists."""

    def run(*argv):
        code = main(["sweep", "--pressures", "0.5", "--seeds", "1,2", "--N", "200", "--quiet", "--json",
                     "--out", str(tmp_path / "out"), *argv])
        return code, subprocess_recorder()

    return run


def test_engine_np_and_workers_reach_every_simulate_command(recorded, capsys):
    code, calls = recorded("--engine", "lammps", "--np", "2", "--workers", "2")
    doc = json.loads(capsys.readouterr().out)
    assert code == 1 and len(calls) == 2  # both runs "failed" (the stand-in runs nothing), so no fits
    for argv in calls:
        assert argv[:3] == ["-m", "oddgrowth", "simulate"]
        assert argv[argv.index("--engine") + 1] == "lammps" and argv[argv.index("--np") + 1] == "2"
    assert [(r["engine"], r["mpi_ranks"]) for r in doc["runs"]] == [("lammps", 2)] * 2
    assert doc["specs"][0]["engine"] == "lammps"


def test_without_engine_simulate_keeps_its_defaults(recorded, capsys):
    code, calls = recorded()
    doc = json.loads(capsys.readouterr().out)
    assert code == 1 and len(calls) == 2
    assert all("--engine" not in argv and "--np" not in argv for argv in calls)
    assert [(r["engine"], r["mpi_ranks"]) for r in doc["runs"]] == [("", 1)] * 2


def test_growth_lists_reach_every_simulate_command(recorded, capsys):
    code, calls = recorded("--growth", "sphere,gaussian", "--amplitudes", "0.25,1", "--widths", "3",
                           "--no-share-packings")
    doc = json.loads(capsys.readouterr().out)
    assert code == 1 and len(calls) == 8  # 2 spheres and 2 bumps x 2 seeds; the stand-in runs nothing
    fields = sorted({tuple(a[a.index("--seed") + 2:a.index("--growth-exponent")]) for a in calls})
    assert fields == [("--R-ratio", "6.0"), ("--R-ratio", "6.0", "--growth", "sphere", "--amplitude", "0.25"),
                      ("--growth", "gaussian", "--amplitude", "0.25", "--width", "3.0"),
                      ("--growth", "gaussian", "--amplitude", "1.0", "--width", "3.0")]
    assert doc["specs"][0]["growths"] == ["sphere", "gaussian"] and doc["specs"][0]["amplitudes"] == [0.25, 1.0]
    assert {r["growth"] for r in doc["runs"]} == {"sphere", "gaussian"}


def test_fit_workers_within_the_cores_pass(recorded, monkeypatch):
    # --workers 2 simulations, each fit with 2 null-replicate processes: 4 processes on 4 cores is allowed
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    code, calls = recorded("--workers", "2", "--fit-args=--workers 2")
    assert code == 1 and len(calls) == 2  # the runs were attempted (the stand-in runs nothing)


@pytest.fixture
def fake_runs(tmp_path, monkeypatch):
    """The sweep's subprocesses replaced by :mod:`_sweep_fakes` (run files at once, the real fit); its calls."""
    python, env, calls = fake_interpreter(tmp_path, real_fit=True)
    monkeypatch.setattr(sys, "executable", python)
    for key in ("ODDGROWTH_TEST_ARGV", "FAKE_FIT"):
        monkeypatch.setenv(key, env[key])
    return calls


def test_a_failed_fit_is_a_failed_row_counted_in_the_summary_and_the_exit_status(tmp_path, capsys, fake_runs):
    # a fitted range of radius 0.5 holds no 10 particles, even with its bins merged (sparse bins are merged, not
    # dropped, since issue 32), so every fit fails (it cannot be known up front)
    out = tmp_path / "out"
    code = main(["sweep", "--pressures", "0.5", "--seeds", "1,2", "--N", "100", "--bins", "50", "--bootstrap", "0",
                 "--fit-args=--null-replicates 0 --refits 0 --r-max 0.5", "--out", str(out), "--quiet"])
    printed = capsys.readouterr().out
    assert code == 1
    assert printed.splitlines()[-1] == (f"wrote {out}/sweep.csv and sweep.json: 2 simulated, 0 resumed, 2 failed "
                                        "(2 in the fit), 1 ensemble fit failed")
    doc = sweep.load_sweep(out)
    names = ["N100_P0.5_Rr6_a0.5_s1", "N100_P0.5_Rr6_a0.5_s2"]
    assert doc["failed"] == names and doc["failed_groups"] == ["N100_P0.5_Rr6_a0.5"]
    for row in doc["runs"]:
        assert row["status"] == "failed" and row["error"].startswith("fit failed: oddgrowth: error: ")
        assert "bin(s) with >= 10 particles" in row["error"]
        assert row["pressure_before"] == 0.5 and row["model"] is None  # what the run file says stays in its row
    assert doc["groups"][0]["ok"] is False and "bin(s) with >= 10 particles" in doc["groups"][0]["error"]
    assert len(fake_runs("fit")) == 3  # both runs and their ensemble were fitted
    with open(out / "sweep.csv", newline="") as fh:
        assert [line["status"] for line in csv.DictReader(fh)] == ["failed", "failed"]
    assert main(["sweep", "--pressures", "0.5", "--seeds", "1,2", "--N", "100", "--bins", "50", "--bootstrap", "0",
                 "--fit-args=--null-replicates 0 --refits 0 --r-max 0.5", "--out", str(out), "--quiet", "--json"]) == 1
    assert json.loads(capsys.readouterr().out)["failed"] == names  # a cached failed fit stays a failed row


#: Guard of the signal tests: a run that never reaches the awaited event fails the test instead of hanging
#: it.  Never the synchronisation itself (that is the event), so a slow machine only takes longer.
HANG_GUARD = 600.0
#: The sweep of the signal tests: one run, fast fits.
SIGNALLED = ["sweep", "--pressures", "0.5", "--seeds", "1", "--N", "200", "--bins", "6", "--bootstrap", "0",
             "--fit-args=--null-replicates 0 --refits 0", "--quiet"]
SIGNALLED_RUN = "N200_P0.5_Rr6_a0.5_s1"


def _await(path, process):
    """Wait for the file ``path`` to appear (polling); fail at once if ``process`` ended first."""
    deadline = time.monotonic() + HANG_GUARD
    while not path.exists():
        if process.poll() is not None:
            pytest.fail(f"the sweep ended (status {process.returncode}) before {path.name}: "
                        f"{process.stderr.read().decode()}")
        if time.monotonic() > deadline:
            process.kill()
            pytest.fail(f"no {path.name} after {HANG_GUARD:g} s")
        time.sleep(0.05)


def _start_blocked_sweep(tmp_path):
    """A sweep whose one simulate child waits, after its first checkpoint, for a signal: ``(sweep, out, child)``."""
    driver, env = blocking_sweep(tmp_path)
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, driver, *SIGNALLED, "--out", str(out)], env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    _await(tmp_path / "child.checkpointed", process)
    return process, out, json.loads((tmp_path / "child.checkpointed").read_text())


def _stopped_keeping_its_checkpoint(tmp_path, out, child, *, by_the_sweep):
    """The child was signalled (by the sweep, or by the kernel as its parent died), kept its checkpoint, ended
    as simulate does, and no longer holds its job lock."""
    assert json.loads((tmp_path / "child.signalled").read_text()) == {"parent_alive": by_the_sweep}
    checkpoint = out / "runs" / f"{SIGNALLED_RUN}.npz.checkpoint.npz"
    assert child["checkpoint"] == str(checkpoint) and checkpoint.is_file()
    log = out / "logs" / f"{SIGNALLED_RUN}.simulate.log"
    assert log.read_text().splitlines()[-1] == (f"oddgrowth: terminated; checkpoint {checkpoint} kept: rerun with "
                                                "--resume")
    held = lock_log(str(log))  # free: no process has the log open any more
    assert held is not None
    held.close()
    # released; removed by a sweep that was stopped (issue 32), left by one killed outright (SIGKILL: no clean-up
    # runs), but free, and removed by the next sweep in the folder
    assert (out / ".sweep.lock").exists() is not by_the_sweep
    with folder_lock(str(out / ".sweep.lock")):  # free
        pass
    assert not (out / "sweep.csv").exists() and not (out / "runs" / f"{SIGNALLED_RUN}.npz").exists()


def test_sigterm_stops_the_simulations_keeping_their_checkpoints_one_line(tmp_path):
    process, out, child = _start_blocked_sweep(tmp_path)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=HANG_GUARD)
    assert process.returncode == 143
    assert err.decode() == (f"oddgrowth: terminated: the running simulations and fits were stopped, checkpoints kept "
                            f"in {out}/runs; rerun the same command to resume\n")
    _stopped_keeping_its_checkpoint(tmp_path, out, child, by_the_sweep=True)


@pytest.mark.skipif(not sys.platform.startswith("linux"),
                    reason="the parent-death signal is Linux's prctl; elsewhere the job lock is the guard "
                           "(tests/test_sweep_jobs.py)")
def test_a_killed_sweeps_simulation_ends_with_it_and_the_same_command_resumes_it(tmp_path):
    process, out, child = _start_blocked_sweep(tmp_path)
    try:
        pidfd = os.pidfd_open(child["pid"])
    except ProcessLookupError:  # pragma: no cover (it waits for a signal: it cannot have ended)
        pytest.fail("the child ended before it was signalled")
    process.kill()  # SIGKILL: the sweep stops nothing; the kernel sends the child SIGTERM
    process.communicate(timeout=HANG_GUARD)
    ready, _, _ = select.select([pidfd], [], [], HANG_GUARD)  # the child's exit (not a child of this process)
    os.close(pidfd)
    assert ready, f"the orphan of the killed sweep was still running after {HANG_GUARD:g} s"
    _stopped_keeping_its_checkpoint(tmp_path, out, child, by_the_sweep=False)
    # the same command continues the run from the orphan's checkpoint, in a log of its own
    code = main([*SIGNALLED, "--out", str(out)])
    assert code == 0 and sweep.load_sweep(out)["runs"][0]["status"] == "ok"
    log = (out / "logs" / f"{SIGNALLED_RUN}.simulate.log").read_text()
    assert "resuming from" in log and "terminated" not in log
    assert not (out / ".sweep.lock").exists()


def _no_sigint_ignored():
    """A child's SIGINT at its default (a shell without job control starts background jobs with it ignored), so
    that Python raises ``KeyboardInterrupt`` for it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


#: A sweep of two seeds: two run fits, then one ensemble fit (the fake interpreter's ``block`` fit waits in it).
TWO_SEEDS = ["sweep", "--pressures", "0.5", "--seeds", "1,2", "--N", "200", "--bins", "5", "--bootstrap", "0",
             "--quiet"]


@pytest.mark.parametrize("sig, status, word", [(signal.SIGTERM, 143, "terminated"),
                                               (signal.SIGINT, 130, "interrupted")])
def test_an_interrupt_in_the_fits_leaves_no_lock_nor_raw_output_and_keeps_the_finished_fits(tmp_path, monkeypatch,
                                                                                           sig, status, word):
    """Issue 32: after Ctrl-C a sweep left ``.sweep.lock`` and the partial ``fits/*.json.out`` of its running fit.
    Now the lock file is removed on release, the raw output of the stopped fit too, and the fits that finished
    before the interrupt are kept as records (the resumed sweep does not redo them).  The signal is sent once the
    ensemble fit has written part of its output and waits (``fit.blocked``), after both run fits ended."""
    from _sweep_fakes import SWEEP_DRIVER

    python, env, calls = fake_interpreter(tmp_path, fit="block")
    driver = tmp_path / "driver.py"
    driver.write_text(SWEEP_DRIVER)
    out = tmp_path / "out"
    process = subprocess.Popen([sys.executable, str(driver), *TWO_SEEDS, "--out", str(out)],
                               env={**env, "BLOCKING_CHILD": python, "MARKER_DIR": str(tmp_path)},
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, preexec_fn=_no_sigint_ignored)
    _await(tmp_path / "fit.blocked", process)
    # the case: the raw outputs of the finished run fits (complete) and of the ensemble fit (partial, running)
    assert sorted(p.name for p in (out / "fits").glob("*.out")) == [
        "N200_P0.5_Rr6_a0.5.ensemble.json.out", "N200_P0.5_Rr6_a0.5_s1.fit.json.out",
        "N200_P0.5_Rr6_a0.5_s2.fit.json.out"]
    process.send_signal(sig)
    _, err = process.communicate(timeout=HANG_GUARD)
    assert process.returncode == status
    assert err.decode() == (f"oddgrowth: {word}: the running simulations and fits were stopped, checkpoints kept "
                            f"in {out}/runs; rerun the same command to resume\n")
    assert not (out / ".sweep.lock").exists()
    assert [p.name for p in out.rglob("*") if p.name.endswith((".out", ".tmp"))] == []
    runs = ["N200_P0.5_Rr6_a0.5_s1", "N200_P0.5_Rr6_a0.5_s2"]
    assert sorted(p.name for p in (out / "fits").iterdir()) == sorted(
        [f"{r}.fit.json" for r in runs] + [f"{r}.profile.json" for r in runs])
    # the same command resumes: no simulate, and only the stopped ensemble fit is made again
    monkeypatch.setattr(sys, "executable", python)
    for key in ("ODDGROWTH_TEST_ARGV", "FAKE_FIT"):
        monkeypatch.setenv(key, env[key])
    monkeypatch.setenv("FAKE_FIT", "empty")
    fits_before, simulations = len(calls("fit")), len(calls("simulate"))
    main([*TWO_SEEDS, "--out", str(out)])  # (the empty fit documents are failed rows: exit 1)
    assert len(calls("simulate")) == simulations
    assert [len([a for a in argv if a.endswith(".npz")]) for argv in calls("fit")[fits_before:]] == [2]
    assert not (out / ".sweep.lock").exists()


def test_a_raw_fit_output_of_a_killed_sweep_is_removed_by_the_next(tmp_path, capsys):
    """A sweep killed outright (SIGKILL: no clean-up runs) leaves its running fit's raw output; the next sweep in
    the folder removes it under the lock, saying so, and leaves no lock file when done."""
    python, env, _ = fake_interpreter(tmp_path)
    out = tmp_path / "out"
    (out / "fits").mkdir(parents=True)
    raw = out / "fits" / "N200_P0.5_Rr6_a0.5_s1.fit.json.out"
    raw.write_text('{"samples": [')
    (out / ".sweep.lock").write_text("")  # the killed sweep's lock file (no longer held: its process is gone)
    lines: list[str] = []
    sweep.run_sweep(sweep.SweepSpec(pressures=(0.5,), seeds=(1,), N=200), str(out), python=python, env=env,
                    log=lines.append, bins=5, bootstrap=0)
    assert not raw.exists() and not (out / ".sweep.lock").exists()
    assert f"sweep: removed 1 stale temporary file(s) in {out / 'fits'}" in lines


@pytest.mark.parametrize("stage, expected", [
    ("build_spec", "oddgrowth: interrupted: before the sweep started, nothing was simulated or fitted; rerun the "
                   "same command to run it\n"),
    ("print_table", "oddgrowth: interrupted: the sweep is complete ({out}/sweep.csv written); rerun the same command "
                    "to print its table (nothing is redone)\n"),
])
def test_an_interrupt_outside_the_sweeps_work_says_what_to_do(tmp_path, monkeypatch, capsys, stage, expected):
    """Issue 32: only an interrupt inside ``run_sweep`` said "rerun the same command"; one while the library was
    imported or the table printed said just ``oddgrowth: interrupted``."""
    import oddgrowth.cli.sweep as cli_sweep

    python, env, _ = fake_interpreter(tmp_path)
    monkeypatch.setattr(sys, "executable", python)
    for key in ("ODDGROWTH_TEST_ARGV", "FAKE_FIT"):
        monkeypatch.setenv(key, env[key])

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_sweep, stage, interrupted)
    out = tmp_path / "out"
    assert main([*TWO_SEEDS, "--out", str(out)]) == 130
    assert capsys.readouterr().err == expected.format(out=out)
    assert not (out / ".sweep.lock").exists()


# -- the relaxer options of simulate (issue 29) --

def test_the_relaxer_reaches_every_simulate_command_and_names_the_runs(recorded, capsys):
    code, calls = recorded("--relax", "damped", "--drag", "0.1", "--dt", "0.005", "--gamma-n", "50", "--f-tol", "1e-7",
                           "--compression", "search")
    doc = json.loads(capsys.readouterr().out)
    assert code == 1 and len(calls) == 2  # the stand-in runs nothing
    for argv in calls:
        flags = ("--relax", "--drag", "--dt", "--gamma-n", "--f-tol", "--compression")
        assert [argv[argv.index(f) + 1] for f in flags] == ["damped", "0.1", "0.005", "50.0", "1e-07", "search"]
    spec = doc["specs"][0]
    assert (spec["relax"], spec["drag"], spec["dt"], spec["gamma_n"], spec["f_tol"], spec["compression"]) == \
        ("damped", 0.1, 0.005, 50.0, 1e-7, "search")
    assert [r["name"] for r in doc["runs"]] == [f"N200_P0.5_Rr6_a0.5_s{s}_damped_drag0.1_dt0.005_gn50_ftol1e-07_search"
                                                for s in (1, 2)]


@pytest.mark.parametrize("argv, match", [
    (["--drag", "-1"], "--drag: run N2000_P2_Rr6_a0.5_s1_drag-1: --drag=-1.0 must be >= 0"),
    (["--drag", "x"], "--drag='x' is not a number"),
    (["--relax", "bogus"], "--relax: run N2000_P2_Rr6_a0.5_s1_bogus: --relax='bogus' is not one of"),
    (["--relax", "damped", "--dt", "1"], "--dt: run N2000_P2_Rr6_a0.5_s1_damped_dt1: --dt=1.0 is above the stable "
     "step of damped dynamics"),
    (["--gamma-n", "-2"], "--gamma-n: run N2000_P2_Rr6_a0.5_s1_gn-2: --gamma-n=-2.0 must be >= 0"),
    (["--f-tol", "0.1"], "--pressures: run N2000_P2_Rr6_a0.5_s1_ftol0.1: pressure=2.0 is below what --f-tol=0.1 can "
     "resolve"),
    (["--compression", "squeeze"], "--compression: run N2000_P2_Rr6_a0.5_s1_squeeze: --compression='squeeze' is not "
     "one of"),
    (["--engine", "lammps", "--relax", "fire"], "--relax: run N2000_P2_Rr6_a0.5_s1_lammps_fire: --relax='fire': the "
     "LAMMPS engine relaxes by damped dynamics only"),
])
def test_bad_relaxer_options_one_line_exit_2_nothing_written(tmp_path, capsys, monkeypatch, argv, match):
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    code = main(["sweep", "--pressures", "2", "--seeds", "1", *argv, "--out", str(tmp_path / "o")])
    captured = capsys.readouterr()
    assert code == 2 and captured.err.count("\n") == 1 and captured.err.startswith("oddgrowth: error:")
    assert match in captured.err and captured.out == ""
    assert not (tmp_path / "o").exists()


def test_sweep_relax_damped_drag_0_runs_and_another_relaxer_is_another_spec(tmp_path, capsys, fake_runs):
    """``sweep --relax damped --drag 0`` runs (simulate stand-ins, the real fit); its folder is refused to a sweep of
    other relaxer settings (nothing written), and a sweep folder made without the options refuses it too."""
    base = ["sweep", "--pressures", "0.5", "--seeds", "1", "--N", "100", "--bins", "6", "--bootstrap", "0",
            "--fit-args=--null-replicates 0 --refits 0", "--quiet"]
    damped, plain = tmp_path / "damped", tmp_path / "plain"
    assert main([*base, "--relax", "damped", "--drag", "0", "--out", str(damped)]) == 0
    capsys.readouterr()
    simulate, = fake_runs("simulate")
    assert simulate[simulate.index("--relax") + 1] == "damped"
    doc = sweep.load_sweep(damped)
    assert [r["name"] for r in doc["runs"]] == ["N100_P0.5_Rr6_a0.5_s1_damped"] and doc["runs"][0]["status"] == "ok"
    assert doc["specs"][0]["relax"] == "damped" and "drag" not in doc["specs"][0]  # drag 0: numpy's own default
    assert main([*base, "--out", str(plain)]) == 0
    capsys.readouterr()
    for out, other in ((damped, []), (damped, ["--relax", "fire"]), (plain, ["--relax", "damped"])):
        before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
        assert main([*base, *other, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "holds a finished sweep of another spec" in err and "relax" in err
        assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    assert main([*base, "--relax", "damped", "--drag", "0", "--out", str(damped)]) == 0  # the same spec: resumed
    assert len(fake_runs("simulate")) == 2  # one per folder: nothing simulated again
