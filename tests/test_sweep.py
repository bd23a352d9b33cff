"""``oddgrowth sweep`` (cli/sweep.py, cli/_run_options.py) and the public entry analysis/sweep.py.

The runner itself runs end to end in test_sweep_runner.py (which also resumes its sweep through this
command); here: the arguments, their one-line errors, and that ``--engine``/``--np``/``--workers``
reach every simulate command line (a stand-in interpreter records them; no MD runs).
"""

import json
import os

import pytest

from oddgrowth.analysis import sweep
from oddgrowth.cli import main
from oddgrowth.numerics.md import lammps_engine


def test_the_public_entry_reexports_the_pieces():
    from oddgrowth.analysis import sweep_resume, sweep_rows, sweep_runner, sweep_spec, sweep_tangential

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
])
def test_cli_bad_arguments_one_line_exit_2(tmp_path, capsys, monkeypatch, argv, match):
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    code = main(["sweep", *argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and err.startswith("oddgrowth: error:")
    assert match in err
    assert not (tmp_path / "o").exists()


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


def test_fit_workers_within_the_cores_pass(recorded, monkeypatch):
    # --workers 2 simulations, each fit with 2 null-replicate processes: 4 processes on 4 cores is allowed
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    code, calls = recorded("--workers", "2", "--fit-args=--workers 2")
    assert code == 1 and len(calls) == 2  # the runs were attempted (the stand-in runs nothing)
