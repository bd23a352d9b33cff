"""``oddgrowth simulate`` (cli/simulate.py)."""

import json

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
        assert summary["pressure_before"] == float(f["pressure_before"])
    assert captured.err == ""


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--N", "1", "--pressure", "1"], "--N=1 must be an integer >= 2"),
        (["--N", "10", "--pressure", "-1"], "--pressure=-1.0 must be > 0"),
        (["--N", "10", "--pressure", "1", "--f-tol", "0"], "--f-tol=0.0 must be > 0"),
        (["--N", "100", "--pressure", "1", "--R", "1"], "--R=1.0 must be > r_out/2"),
        (["--N", "10"], "--pressure is required"),
        (["--N", "10", "--pressure", "1", "--relax", "bfgs"], "invalid choice"),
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
    code = main(["simulate", "--N", "40", "--pressure", "0.5", "--seed", "1", "--relax", "fire",
                 "--out", str(tmp_path / "p.npz")])
    err = capsys.readouterr().err.splitlines()
    assert code == 0
    assert err and all(line.startswith("oddgrowth simulate: ") for line in err)
    assert err[0].startswith("oddgrowth simulate: placed 40 disks")
    assert any(line.startswith("oddgrowth simulate: compress: phi") for line in err)
    assert any(line.startswith("oddgrowth simulate: grow: R") for line in err)
