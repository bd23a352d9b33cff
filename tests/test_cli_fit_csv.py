"""``oddgrowth fit --csv FILE`` (cli/_fit_csv.py): one row per sample and model, the JSON's numbers, safe writes."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.cli import main
from oddgrowth.cli._fit_csv import COLUMNS, MODELS

QUICK = ["--bootstrap", "0", "--null-replicates", "0", "--refits", "0"]


def _npz(path, seed):
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=2000, rng=np.random.default_rng(seed))
    np.savez(path, positions_before=data.positions_before, positions_after=data.positions_after,
             center=data.center, r_out=data.r_out, R=data.R)
    return str(path)


@pytest.fixture(scope="module")
def samples(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fitcsv")
    return [_npz(folder / "a.npz", 1), _npz(folder / "b.npz", 2)]


def _run(argv):
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(argv)
    return code, buffer.getvalue()


def _table(path):
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames) == COLUMNS
        return list(reader)


def test_one_sample_three_rows_with_the_jsons_numbers(samples, tmp_path):
    table = tmp_path / "fit.csv"
    code, out = _run(["fit", samples[0], "--json", "--csv", str(table), *QUICK])
    assert code == 0
    doc = json.loads(out)
    rows = _table(table)
    assert [(r["sample"], r["model"]) for r in rows] == [(samples[0], m) for m in MODELS]
    assert [r["model"] for r in rows if r["preferred"] == "true"] == [doc["model"]]
    odd = rows[2]
    assert float(odd["kappa_r_out2"]) == doc["odd"]["params"]["kappa_r_out2"]
    assert float(odd["theta_err"]) == doc["odd"]["stderr"]["theta"] and float(odd["nu"]) == doc["odd"]["params"]["nu"]
    assert int(odd["dof"]) == doc["odd"]["dof"] and float(odd["bic"]) == doc["odd"]["bic"]
    assert float(odd["p_odd_vs_even"]) == doc["chirality"]["p_value"] and odd["converged"] == "true"
    elastic = rows[0]
    assert elastic["kappa"] == "" and elastic["theta"] == ""  # not a parameter of the elastic model: empty
    assert elastic["nu_err"] == "inf" and "at its lower bound" in elastic["flags"]  # nu pinned: undetermined error
    assert doc["csv"] == {"path": str(table), "rows": 3}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fit.csv"]  # no temporary file left


def test_an_ensemble_has_the_joint_rows_then_each_samples(samples, tmp_path):
    table = tmp_path / "fit.csv"
    code, out = _run(["fit", *samples, "--csv", str(table), *QUICK])
    assert code == 0 and f"table: {table} (9 rows, one per sample and model)" in out
    rows = _table(table)
    assert [(r["sample"], r["model"]) for r in rows] == [(s, m) for s in ("joint", *samples) for m in MODELS]
    assert all(r["kappa_r_out2"] for r in rows if r["model"] != "elastic")
    assert sum(r["preferred"] == "true" for r in rows) == 3  # one preferred model per fit


@pytest.mark.parametrize("how", ["same", "hardlink", "symlink"])
def test_the_table_never_replaces_an_input_and_is_refused_before_the_fit(samples, tmp_path, capsys, how):
    target = tmp_path / "input.csv"
    if how == "same":
        target = samples[0]
    elif how == "hardlink":
        target.hardlink_to(samples[0])
    else:
        target.symlink_to(samples[0])
    before = Path(samples[0]).read_bytes()
    assert main(["fit", samples[0], "--csv", str(target), *QUICK]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"oddgrowth: error: --csv={str(target)!r}: is the INPUT") and err.count("\n") == 1
    assert Path(samples[0]).read_bytes() == before


def test_the_table_and_the_plot_are_two_files(samples, tmp_path, capsys):
    target = tmp_path / "out.png"
    assert main(["fit", samples[0], "--csv", str(target), "--plot", str(target), *QUICK]) == 2
    assert "is the --plot file too" in capsys.readouterr().err and not target.exists()
