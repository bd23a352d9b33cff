"""``oddgrowth simulate`` (cli/simulate.py)."""

import json
import os

import numpy as np
import pytest

from oddgrowth.cli import main


def test_json_output_and_file(tmp_path, capsys):
    out = tmp_path / "run.npz"
    code = main(["simulate", "--N", "60", "--pressure", "0.5", "--seed", "1", "--relax", "fire", "--out", str(out),
                 "--json", "--quiet", "--wall-convention", "lammps", "--growth-exponent", "1.0"])
    captured = capsys.readouterr()
    assert code == 0
    summary = json.loads(captured.out)
    assert summary["converged"] is True and summary["N"] == 60 and summary["wall_convention"] == "lammps"
    with np.load(out) as f:
        assert float(f["growth_exponent"]) == 1.0 and str(f["wall_convention"]) == "lammps"
        assert float(f["drag"]) == 0.0  # the numpy engine's default (the LAMMPS engine's: tests/test_md_lammps.py)
        assert summary["pressure_before"] == float(f["pressure_before"])
    assert captured.err == ""


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--N", "1", "--pressure", "1"], "--N=1 must be an integer in [2, 2000000]"),
        (["--N", "10", "--pressure", "-1"], "--pressure=-1.0 must be > 0"),
        (["--N", "10", "--pressure", "1", "--f-tol", "0"], "--f-tol=0.0 must be > 0"),
        (["--N", "100", "--pressure", "1", "--R", "1"], "--R=1.0 must be > r_out/2"),
        (["--N", "10"], "--pressure is required"),
        (["--N", "10", "--pressure", "1", "--relax", "bfgs"], "invalid choice"),
        (["--N", "10", "--pressure", "1e300"], "--pressure=1e+300 must be <= 0.03 Kn = 60"),
        (["--N", "10", "--pressure", "1", "--progress-interval", "nan"], "--progress-interval=nan must be a finite"),
        (["--N", "10", "--pressure", "1", "--checkpoint-interval", "-1"], "--checkpoint-interval=-1.0 must be"),
        (["--N", "10", "--pressure", "1", "--drag", "-0.1"], "--drag=-0.1 must be >= 0"),
    ],
)
def test_user_errors_are_one_line_exit_2(tmp_path, capsys, argv, match):
    code = main(["simulate", *argv, "--out", str(tmp_path / "x.npz")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("oddgrowth: error:")
    assert match in err


def test_not_converged_exit_3(tmp_path, capsys):
    code = main(["simulate", "--N", "60", "--pressure", "0.5", "--relax", "fire", "--max-iterations", "20",
                 "--out", str(tmp_path / "x.npz"), "--quiet", "--json"])
    captured = capsys.readouterr()
    assert code == 3
    assert json.loads(captured.out)["converged"] is False
    assert "not converged" in captured.err and not (tmp_path / "x.npz").exists()


def test_missing_initial_file(tmp_path, capsys):
    code = main(["simulate", "--initial", str(tmp_path / "none.npz"), "--out", str(tmp_path / "x.npz")])
    assert code == 2 and "does not exist" in capsys.readouterr().err


def test_progress_lines_on_stderr(tmp_path, capsys):
    code = main(["simulate", "--N", "60", "--pressure", "0.5", "--seed", "1", "--relax", "fire",
                 "--out", str(tmp_path / "p.npz")])
    err = capsys.readouterr().err.splitlines()
    assert code == 0
    assert err and all(line.startswith("oddgrowth simulate: ") for line in err)
    assert err[0].startswith("oddgrowth simulate: placed 60 disks")
    assert any(line.startswith("oddgrowth simulate: compress (barostat): converged after") for line in err)
    assert any(line.startswith("oddgrowth simulate: grow: R") for line in err)


def _one_line_error(capsys, argv):
    code = main(["simulate", *argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("oddgrowth: error:") and "Traceback" not in err
    return err


def test_damaged_initial_file_is_one_line_naming_it(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"\x93NUMPY garbage" * 20)
    err = _one_line_error(capsys, ["--initial", str(bad), "--out", str(tmp_path / "x.npz")])
    assert f"--initial='{bad}'" in err and "allow_pickle" not in err


def test_unplaceable_initial_packing_fraction(tmp_path, capsys):
    err = _one_line_error(capsys, ["--N", "60", "--pressure", "0.5", "--initial-packing-fraction", "0.59",
                                   "--out", str(tmp_path / "x.npz"), "--quiet"])
    assert "--initial-packing-fraction=0.59" in err and "random placement placed only" in err
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("target", ["directory", "/dev/null", "missing/x.npz"])
def test_out_target_refused_before_the_simulation(tmp_path, capsys, target):
    out = {"directory": str(tmp_path), "/dev/null": "/dev/null", "missing/x.npz": str(tmp_path / "missing" / "x.npz")}
    # N = 200000 would take minutes to place and compress: the refusal comes first.
    err = _one_line_error(capsys, ["--N", "200000", "--pressure", "0.5", "--out", out[target], "--quiet"])
    assert "--out=" in err and ("directory" in err or "not a regular file" in err or "does not exist" in err)
    assert not [p for p in tmp_path.iterdir() if p.is_file()]


def test_n_is_bounded_before_any_allocation(tmp_path, capsys):
    err = _one_line_error(capsys, ["--N", "1000000000", "--pressure", "0.5", "--out", str(tmp_path / "x.npz")])
    assert "--N=1000000000 must be an integer in [2, 2000000]" in err
    help_text = build_parser_help()
    assert "2000000" in help_text


def build_parser_help():
    from oddgrowth.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices["simulate"].format_help()


def test_sigint_leaves_a_checkpoint_and_no_partial_file(tmp_path):
    import os
    import signal
    import subprocess
    import sys

    out = tmp_path / "int.npz"
    argv = [sys.executable, "-m", "oddgrowth", "simulate", "--N", "300", "--pressure", "0.05", "--seed", "3",
            "--relax", "fire", "--out", str(out), "--checkpoint-interval", "1000", "--progress-interval", "0.2"]
    # SIGINT restored in the child: a shell without job control starts background jobs with it ignored
    proc = subprocess.Popen(argv, cwd=tmp_path, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        for line in proc.stderr:  # synchronise on the first progress line of the compression
            if line.startswith("oddgrowth simulate: compress (barostat): iteration"):
                proc.send_signal(signal.SIGINT)
                break
        proc.wait(timeout=60)  # before reading the rest: a child that ignored the signal fails here, not hangs
        rest = proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.stderr.close()
    assert proc.returncode == 130, rest
    assert "interrupted; checkpoint" in rest and "--resume" in rest and "Traceback" not in rest
    names = sorted(os.listdir(tmp_path))
    assert names == ["int.npz.checkpoint.npz"], names  # no output, no temporary file
    from oddgrowth.numerics.md import checkpoint, parameters

    params = parameters.SimulationParameters(N=300, pressure=0.05, seed=3, relax="fire")
    state = checkpoint.load_checkpoint(tmp_path / names[0], params)
    assert state.phase == "compress"
    assert state.wall_times["compress"] > 0.0  # the interrupted phase's time so far is kept for the resume


def test_out_must_be_an_npz(tmp_path, capsys):
    for name in ("run.txt", "run"):
        err = _one_line_error(capsys, ["--N", "10", "--pressure", "1", "--out", str(tmp_path / name)])
        assert "the file type must be one of .npz" in err
    assert list(tmp_path.iterdir()) == []


def test_initial_at_another_pressure_is_compressed(tmp_path, capsys):
    first = tmp_path / "p05.npz"
    assert main(["simulate", "--N", "60", "--pressure", "0.5", "--seed", "2", "--relax", "fire", "--out", str(first),
                 "--quiet"]) == 0
    capsys.readouterr()
    out = tmp_path / "p02.npz"
    code = main(["simulate", "--initial", str(first), "--pressure", "0.2", "--relax", "fire", "--out", str(out),
                 "--json", "--progress-interval", "0"])
    captured = capsys.readouterr()
    assert code == 0
    summary = json.loads(captured.out)
    assert summary["initial_compressed"] is True and abs(summary["pressure_before"] - 0.2) <= 1e-2 * 0.2
    assert "compressing it to the target" in captured.err


def test_first_packing_fraction_is_checked(tmp_path, capsys):
    code = main(["simulate", "--N", "10", "--pressure", "1", "--first-packing-fraction", "1.5",
                 "--out", str(tmp_path / "x.npz")])
    err = capsys.readouterr().err
    assert code == 2 and "--first-packing-fraction=1.5 is outside (0, 1)" in err


@pytest.mark.parametrize("preset, expected", [(None, "1"), ("3", "3")])
def test_md_verbs_run_with_one_blas_thread_unless_the_user_says(preset, expected, tmp_path, monkeypatch):
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        monkeypatch.setenv(name, "0")  # recorded, so that teardown restores the original environment
        monkeypatch.delenv(name)
    if preset is not None:
        monkeypatch.setenv("OPENBLAS_NUM_THREADS", preset)
    code = main(["simulate", "--N", "12", "--pressure", "1", "--out", str(tmp_path / "t.npz"), "--quiet"])
    assert code == 0
    assert os.environ["OPENBLAS_NUM_THREADS"] == expected and os.environ["OMP_NUM_THREADS"] == "1"
