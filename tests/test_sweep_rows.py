"""Rows of a sweep (experiments/sweeps/rows.py): the fit documents they read, and the run file's engine and ranks."""

import numpy as np
import pytest

from oddgrowth.experiments.sweeps.rows import CSV_FIELDS, fit_summary, make_row, run_values
from oddgrowth.experiments.sweeps.spec import RunSpec
from oddgrowth.experiments.sweeps.tangential import tangential_amplitude


def test_fit_summary_reads_the_newer_fit_format():
    doc = {"model": "even", "elastic": {"params": {"nu": 0.1}, "stderr": {"nu": 0.01}},
           "even": {"params": {"kappa_e": 0.02, "nu": 0.2}, "stderr": {}, "chi2_dof": 1.1},
           "odd": {"params": {"kappa": 0.02, "theta": 0.1, "nu": 0.2}, "stderr": {}, "warnings": ["w"]},
           "samples": [{"tangential": {"amplitude": -1e-3, "stderr": 2e-4, "handedness": -1}}],
           "ensemble": {"chiral": False, "p_value": 0.5, "test": "sign-flip", "n_plus": 1, "n_minus": 2, "n_zero": 0},
           "chirality": {"p_value": 0.98, "chiral": False, "test": "likelihood ratio"}}
    s = fit_summary(doc)
    assert s["odd_vs_even"] == {"p_value": 0.98, "chiral": False, "test": "likelihood ratio"}
    assert s["model"] == "even" and s["even"]["params"]["kappa_e"] == 0.02 and s["odd"]["warnings"] == ["w"]
    assert s["tangential"] == [{"amplitude": -1e-3, "stderr": 2e-4, "handedness": -1}]
    assert s["ensemble"]["basis"] == "model-free" and s["ensemble"]["p_value"] == 0.5
    old = fit_summary({"ensemble": {"n_positive": 2, "n_negative": 0, "n_unsigned": 1, "sign_test_p": 0.5,
                                    "supports_nonzero_theta": False}})
    assert old["ensemble"]["basis"] == "model-based" and old["ensemble"]["n_plus"] == 2


def _run_file(path, **extra):
    rng = np.random.default_rng(1)
    before = rng.uniform(-9, 9, (400, 2))
    after = before + rng.normal(0, 1e-3, before.shape)
    np.savez(path, positions_before=before, positions_after=after, center=np.zeros(2), r_out=np.float64(10.0),
             R=np.float64(60.0), pressure_before=np.float64(0.5), pressure_after=np.float64(0.51),
             packing_fraction_before=np.float64(0.84), area_ratio=np.float64(1.2), **extra)
    return before, after


def test_a_row_records_the_engine_and_ranks_its_run_file_was_made_with(tmp_path):
    run = RunSpec(N=400, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5, engine="lammps")
    path = tmp_path / "run.npz"
    before, after = _run_file(path, engine=np.str_("lammps"), mpi_ranks=np.int64(2))
    row = make_row(run, "ok", "", "", run_values(str(path)), None, mpi_ranks=4)  # the file, not the request
    assert set(CSV_FIELDS) <= set(row)
    assert (row["engine"], row["mpi_ranks"]) == ("lammps", 2)
    assert row["pressure_change"] == pytest.approx(0.02, rel=1e-12)
    assert (row["tangential_amplitude"], row["tangential_stderr"]) == tangential_amplitude(before, after,
                                                                                           [0.0, 0.0], 10.0)


def test_a_row_without_a_run_file_records_the_request(tmp_path):
    default = RunSpec(N=400, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5)
    failed = make_row(default, "failed", "simulate exited 3", "", None, None, mpi_ranks=1)
    assert (failed["status"], failed["engine"], failed["mpi_ranks"]) == ("failed", "", 1)
    path = tmp_path / "old.npz"
    _run_file(path)  # written before simulate recorded its engine: the request stands
    row = make_row(default, "ok", "", "", run_values(str(path)), None, mpi_ranks=1)
    assert (row["engine"], row["mpi_ranks"]) == ("", 1)


def test_a_row_records_the_growth_field_of_its_run_file_or_request(tmp_path):
    import json

    from oddgrowth.theory.growth import GaussianBump

    field = GaussianBump(0.01, 3.0)
    run = RunSpec(N=400, pressure=0.5, seed=1, R_ratio=None, growth_exponent=0.5,
                  growth=tuple(sorted(field.to_dict().items())))
    failed = make_row(run, "failed", "simulate exited 3", "", None, None, mpi_ranks=1)
    assert (failed["growth"], json.loads(failed["growth_params"]), failed["R_ratio"]) == \
        ("gaussian", {"amplitude": 0.01, "width": 3.0}, None)
    path = tmp_path / "g.npz"
    _run_file(path, growth=np.str_("gaussian"), growth_json=np.str_(field.to_json()))
    with np.load(path) as a:
        arrays = dict(a)
    arrays["R"] = np.float64(np.nan)  # simulate's R of a field without a sphere radius
    np.savez(path, **arrays)
    row = make_row(run, "ok", "", "", run_values(str(path)), None, mpi_ranks=1)
    assert (row["growth"], json.loads(row["growth_params"]), row["R"]) == \
        ("gaussian", {"amplitude": 0.01, "width": 3.0}, None)
    old = tmp_path / "old.npz"
    _run_file(old)  # no growth keys: the paper's sphere of the file's R
    paper = RunSpec(N=400, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5)
    row = make_row(paper, "ok", "", "", run_values(str(old)), None, mpi_ranks=1)
    assert (row["growth"], json.loads(row["growth_params"])) == ("sphere", {"R": 60.0, "amplitude": 1.0})


def test_the_sweep_table_shows_the_preferred_models_parameters_and_dropped_grains(capsys):
    """Issue 32: the sweep's kappa/theta columns were the odd model's even when the model column said elastic, and
    the table did not show how many grains the bins dropped."""
    from oddgrowth.cli.sweep import print_table

    doc = {"model": "elastic", "dropped_fraction": 0.0,
           "elastic": {"params": {"nu": 0.41}, "stderr": {"nu": 0.05}, "chi2_dof": 1.0},
           "even": {"params": {"kappa": 0.02, "kappa_e": -0.02, "nu": 0.2}, "stderr": {}, "chi2_dof": 1.0},
           "odd": {"params": {"kappa": 0.77, "theta": 2.5, "nu": 0.9}, "stderr": {}, "chi2_dof": 1.0},
           "samples": [{"tangential": {"amplitude": 1e-3, "stderr": 1e-3, "handedness": 0}}]}
    run = RunSpec(N=400, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5)
    row = make_row(run, "ok", "", "", None, fit_summary(doc))
    assert row["dropped_fraction"] == 0.0 and row["even_kappa_e"] == -0.02
    print_table([row])
    line = capsys.readouterr().out.splitlines()[-1].split()
    assert line[4] == "elastic" and line[5] == "0" and line[6] == "-" and line[7] == "0.41" and line[-1] == "0%"
    print_table([{**row, "model": "even"}])
    line = capsys.readouterr().out.splitlines()[-1].split()
    assert line[5] == "-0.02" and line[6] == "3.14" and line[7] == "0.2"
