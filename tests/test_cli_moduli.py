"""``oddgrowth moduli`` end to end: JSON keys, the table, --state, errors (one line, exit status 2)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.cli import main
from oddgrowth.numerics.md import moduli as md

HERE = Path(__file__).resolve().parent
PACKING = HERE / "data" / "fits" / "md_N500_P2_R6_s1.npz"


@pytest.fixture(scope="module")
def crystal_npz(tmp_path_factory):
    """A crystal patch as simulate would write it (both states, radii, Kn, pressures), off-centre."""
    pos, radii, r_out = md._crystal(9, 1e-2)
    center = np.array([3.0, -2.0])
    path = tmp_path_factory.mktemp("moduli") / "crystal.npz"
    np.savez(path, positions_before=pos + center, positions_after=pos + center, radii_before=radii,
             radii_after=radii, center=center, r_out=np.float64(r_out), Kn=np.float64(2000.0),
             pressure_before=np.float64(1.75), pressure_after=np.float64(1.75))
    return path


def test_json_has_the_moduli_and_their_errors_beside_them(capsys):
    assert main(["moduli", str(PACKING), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("B", "B_err", "G", "G_err", "nu", "nu_err"):
        assert isinstance(doc[key], float) and np.isfinite(doc[key]), key
    assert list(doc)[:6] == ["B", "B_err", "G", "G_err", "nu", "nu_err"]
    assert doc["nu"] == pytest.approx((doc["B"] - doc["G"]) / (doc["B"] + doc["G"]))
    assert doc["method"] == md.METHOD and doc["n_grains"] == 500 and doc["state"] == "before"
    assert doc["n_rattlers"] >= 0 and doc["pressure"] == pytest.approx(2.0, rel=0.1)  # a P = 2 packing
    assert doc["pressure_file"] is None and doc["Kn"] == 2000.0  # the reduced test file keeps neither key
    assert len(doc["sectors"]["B"]) == 8 and len(doc["annuli"]["G"]) == 4
    assert 0 < doc["G"] < doc["G_affine"] and 0 < doc["B"] < doc["B_affine"] and doc["warnings"] == []


def test_the_crystal_through_the_cli_both_states(crystal_npz, capsys):
    overlap = 1e-2
    k, f = 1.5 * 2000 * np.sqrt(0.25 * overlap), 2000 * np.sqrt(0.25 * overlap) * overlap
    bulk, shear, _ = md.triangular_crystal_moduli(k, f, 1 - overlap)
    for state in ("before", "after"):
        assert main(["moduli", str(crystal_npz), "--state", state, "--clamp-depth", "2", "--sectors", "4",
                     "--json"]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert doc["B"] == pytest.approx(bulk, rel=1e-9) and doc["G"] == pytest.approx(shear, rel=1e-9)
        assert doc["state"] == state and doc["pressure_file"] == 1.75


def test_table_output(crystal_npz, capsys):
    assert main(["moduli", str(crystal_npz), "--clamp-depth", "2", "--sectors", "4"]) == 0
    out = capsys.readouterr().out
    assert "B   " in out and "G   " in out and "nu  " in out and "rattlers removed" in out
    assert "errors: standard error over 4 sectors" in out and "# annuli" in out and "warning" not in out


def test_finite_strain_method(crystal_npz, capsys):
    assert main(["moduli", str(crystal_npz), "--clamp-depth", "2", "--sectors", "4", "--method", "finite-strain",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["method"] == "finite-strain" and doc["n_rattlers"] == 0


@pytest.mark.parametrize("argv, match", [
    (["--sectors", "1"], r"--sectors=1 must be an integer in \[2, 64\]"),
    (["--sectors", "x"], r"--sectors='x' must be an integer in \[2, 64\]"),
    (["--annuli", "100"], r"--annuli=100 must be an integer in \[1, 64\]"),
    (["--clamp-depth", "0"], r"--clamp-depth='0' must be > 0"),
    (["--exclude-depth", "nan"], r"--exclude-depth='nan' is not finite"),
    (["--clamp-depth", "2", "--exclude-depth", "1"], r"--exclude-depth=1 must be >= --clamp-depth=2"),
    (["--exclude-depth", "30"], r"leaves no interior to measure"),
    (["--min-contacts", "-1"], r"--min-contacts=-1 must be an integer in \[0, 6\]"),
    (["--state", "middle"], r"argument --state: invalid choice: 'middle'"),
    (["--method", "x"], r"argument --method: invalid choice: 'x'"),
])
def test_bad_flags_are_one_line_and_status_2(argv, match, capsys):
    assert main(["moduli", str(PACKING), *argv]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert re.search(match, err), err


def _npz(path, **arrays):
    np.savez(path, **arrays)
    return str(path)


def test_bad_files_are_one_line_and_status_2(tmp_path, capsys):
    pos = np.zeros((4, 2))
    cases = [
        (str(PACKING), ["--state", "after"], r"--state after needs the key radii_after"),
        (_npz(tmp_path / "no_r.npz", positions_before=pos, positions_after=pos, radii_before=np.ones(4)),
         [], r"the file has no r_out"),
        (_npz(tmp_path / "kn.npz", positions_before=pos, positions_after=pos, radii_before=np.ones(4),
              r_out=np.float64(5.0), Kn=np.float64(-1.0)), [], r"Kn=-1.0 must be a number > 0"),
        (_npz(tmp_path / "radii.npz", positions_before=pos, positions_after=pos, radii_before=np.ones(3),
              r_out=np.float64(5.0)), [], r"radii_before has shape \(3,\), expected \[4\]"),
        (str(tmp_path / "missing.npz"), [], r"missing.npz"),
    ]
    (tmp_path / "text.npz").write_text("not an archive")
    cases.append((str(tmp_path / "text.npz"), [], r"text.npz"))
    raw = PACKING.read_bytes()
    (tmp_path / "half.npz").write_bytes(raw[: len(raw) // 2])  # a truncated archive
    cases.append((str(tmp_path / "half.npz"), [], r"half.npz"))
    before = sorted(p.name for p in tmp_path.iterdir())
    for path, argv, match in cases:
        assert main(["moduli", path, *argv]) == 2, path
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
        assert re.search(match, err), err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing left behind
