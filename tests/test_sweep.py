"""The sweep runner (analysis/sweep.py) and ``oddgrowth sweep`` (cli/sweep.py), on tiny packings.

One real sweep of two specs (N = 200, one pressure; two seeds at R/r_out = 6, and seed 1 again at
R/r_out = 4 from the same jammed packing) is run once for the module; the resume test then removes
one run and leaves a stale temporary file behind.
"""

import csv
import json
import os

import numpy as np
import pytest

from oddgrowth.analysis.sweep import (
    CSV_FIELDS,
    MAX_N,
    RunSpec,
    SweepSpec,
    fit_summary,
    run_is_complete,
    run_sweep,
    tangential_amplitude,
)
from oddgrowth.cli import main

#: Tiny but fittable: 200 disks in 6 radial bins (inside the fitter's wall cut) leave 5 bins of >= 10 disks.
TINY = {"N": 200, "pressures": (0.5,)}
SPECS = (SweepSpec(seeds=(1, 2), R_ratios=(6.0,), **TINY), SweepSpec(seeds=(1,), R_ratios=(4.0,), **TINY))
#: Fast fits: naive errors, the chirality test uncalibrated, no bootstrap refits near a resonance.
FIT_ARGS = ("--null-replicates", "0", "--refits", "0")
FIT_OPTIONS = {"bins": 6, "bootstrap": 0, "fit_options": FIT_ARGS}
WORKERS = min(2, os.cpu_count() or 1)
NAMES = ["N200_P0.5_Rr6_a0.5_s1", "N200_P0.5_Rr6_a0.5_s2", "N200_P0.5_Rr4_a0.5_s1"]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "out"
    lines = []
    result = run_sweep(SPECS, str(out), workers=WORKERS, log=lines.append, **FIT_OPTIONS)
    return out, result, lines


def test_rows_match_the_run_files_and_the_fits(sweep):
    out, result, lines = sweep
    assert [r["name"] for r in result.rows] == NAMES
    assert result.failed == [] and sorted(result.simulated) == sorted(r["name"] for r in result.rows)
    for row in result.rows:
        assert row["status"] == "ok" and row["error"] == "", row["error"]
        with np.load(out / row["run_file"]) as a:
            assert row["pressure_before"] == float(a["pressure_before"])
            assert row["pressure_after"] == float(a["pressure_after"])
            assert row["packing_fraction_before"] == float(a["packing_fraction_before"])
            assert row["R"] == pytest.approx(row["R_ratio"] * float(a["r_out"]), rel=1e-12)
            A, s = tangential_amplitude(a["positions_before"], a["positions_after"], a["center"], float(a["r_out"]))
        with open(out / row["fit_file"]) as fh:
            fit = fit_summary(json.load(fh)["document"])
        assert row["odd_nu"] == fit["odd"]["params"]["nu"] and row["elastic_nu"] == fit["elastic"]["params"]["nu"]
        assert row["model"] == fit["model"]
        if fit["tangential"][0] is None:  # until the fitter reports its own model-free amplitude
            assert (row["tangential_amplitude"], row["tangential_stderr"]) == (A, s)
        assert row["pressure_change"] == pytest.approx((row["pressure_after"] - row["pressure_before"])
                                                       / row["pressure_before"], rel=1e-12)
    # the R/r_out = 4 run started from the jammed packing of the R/r_out = 6 run of its seed
    first, second, shared = result.rows
    assert shared["initial_from"] == first["name"] and first["initial_from"] == second["initial_from"] == ""
    assert shared["packing_fraction_before"] == first["packing_fraction_before"]
    assert first["packing_fraction_before"] != second["packing_fraction_before"]
    assert any("ETA" in line for line in lines)
    # one ensemble fit per group of at least two seeds
    assert [g["group"] for g in result.groups] == ["N200_P0.5_Rr6_a0.5", "N200_P0.5_Rr4_a0.5"]
    ensemble, single = result.groups
    assert ensemble["runs"] == NAMES[:2] and ensemble["ok"], ensemble.get("error")
    assert ensemble["ensemble"]["n_plus"] + ensemble["ensemble"]["n_minus"] + ensemble["ensemble"]["n_zero"] == 2
    assert single["runs"] == NAMES[2:] and "ensemble" not in single


def test_csv_and_json_hold_the_same_rows(sweep):
    out, result, _ = sweep
    with open(out / "sweep.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert tuple(table[0]) == CSV_FIELDS and len(table) == len(result.rows)
    with open(out / "sweep.json") as fh:
        doc = json.load(fh)
    assert doc["format"] == "oddgrowth-sweep" and doc["specs"][0]["pressures"] == [0.5]
    for line, row, stored in zip(table, result.rows, doc["runs"]):
        assert stored == json.loads(json.dumps(row))
        for key in ("pressure_before", "odd_nu", "tangential_amplitude"):
            assert float(line[key]) == row[key]  # repr round-trips floats exactly
    assert not [f for f in os.listdir(out) if f.endswith(".tmp")]


def test_resume_after_an_interruption(sweep):
    out, first, _ = sweep
    runs = out / "runs"
    victim = runs / (first.rows[2]["name"] + ".npz")
    kept = runs / (first.rows[0]["name"] + ".npz")
    kept_mtime = kept.stat().st_mtime_ns
    victim.unlink()  # killed before it was written ...
    stale = runs / f".{victim.name}.12345.deadbeef.tmp"
    stale.write_bytes(b"PK\x03\x04 half a zip")  # ... with the temporary file of the dead writer left behind
    lines = []
    again = run_sweep(SPECS, str(out), workers=WORKERS, log=lines.append, **FIT_OPTIONS)
    assert again.skipped == NAMES[:2] and again.simulated == [NAMES[2]]
    assert kept.stat().st_mtime_ns == kept_mtime and not stale.exists()
    assert any("stale temporary" in line for line in lines)
    assert again.rows[:2] == first.rows[:2]  # untouched runs: identical rows, fits read from their cache
    redone, before = again.rows[2], first.rows[2]
    assert redone["pressure_after"] == before["pressure_after"]  # deterministic: the same physics again
    assert redone["odd_nu"] == before["odd_nu"]


def test_partial_or_foreign_files_never_count(tmp_path):
    broken = tmp_path / "run.npz"
    broken.write_bytes(b"PK\x03\x04 truncated")
    assert run_is_complete(str(broken)) is False
    np.savez(broken, positions_before=np.zeros((3, 2)), positions_after=np.zeros((3, 2)),
             converged_before=np.bool_(True), converged_after=np.bool_(False))
    assert run_is_complete(str(broken)) is False  # the growth relaxation did not finish
    np.savez(broken, positions_before=np.zeros((3, 2)), positions_after=np.zeros((3, 2)),
             converged_before=np.bool_(True), converged_after=np.bool_(True), N=np.int64(3), seed=np.int64(7))
    assert run_is_complete(str(broken)) is True
    with pytest.raises(ValueError, match="seed=7"):
        run_is_complete(str(broken), RunSpec(N=3, pressure=1.0, seed=1, R_ratio=6.0, growth_exponent=0.5))


def test_tangential_amplitude_mirror_and_recovery():
    rng = np.random.default_rng(3)
    x0 = rng.uniform(-10, 10, (6000, 2))
    x0 = x0[np.hypot(*x0.T) < 10]
    r = np.hypot(*x0.T)
    e_theta = np.stack([-x0[:, 1], x0[:, 0]], 1) / r[:, None]
    true = 2e-3
    x1 = x0 + true * (4 * (r / 10) * (1 - r / 10))[:, None] * e_theta + rng.normal(0, 1e-3, x0.shape)
    A, s = tangential_amplitude(x0, x1, [0.0, 0.0], 10.0)
    assert abs(A - true) < 4 * s and 0 < s < 1e-4
    flip = np.array([1.0, -1.0])
    A_m, s_m = tangential_amplitude(x0 * flip, x1 * flip, [0.0, 0.0], 10.0)
    assert A_m == pytest.approx(-A, rel=1e-12) and s_m == pytest.approx(s, rel=1e-9)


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


@pytest.mark.parametrize("kwargs, match", [
    ({"pressures": (), "seeds": (1,)}, "pressures: the list is empty"),
    ({"pressures": (1.0, -2.0), "seeds": (1,)}, "pressures: -2.0 must be finite and > 0"),
    ({"pressures": (1.0, 1.0), "seeds": (1,)}, "pressures: .* repeated"),
    ({"pressures": (1.0,), "seeds": (-1,)}, "seeds: -1 must be an integer >= 0"),
    ({"pressures": (1.0,), "seeds": (1,), "R_ratios": (0.5,)}, "R_ratios: 0.5 must be finite and > 0.5"),
    ({"pressures": (1.0,), "seeds": (1,), "N": 10}, "N=10 must be an integer in"),
    ({"pressures": (1.0,), "seeds": (1,), "N": MAX_N + 1}, "N=.* must be an integer in"),
    ({"pressures": (1.0,), "seeds": (1,), "engine": "gromacs"}, "engine='gromacs'"),
    ({"pressures": tuple(range(1, 65)), "seeds": tuple(range(9))}, "runs; at most"),
    ({"pressures": tuple(range(1, 66)), "seeds": (1,)}, "pressures: 65 values; at most 64"),
])
def test_spec_errors_name_the_field(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SweepSpec(**kwargs)


def test_runner_argument_errors(tmp_path):
    spec = SweepSpec(pressures=(1.0,), seeds=(1,), N=200)
    with pytest.raises(ValueError, match="workers=0"):
        run_sweep(spec, str(tmp_path / "o"), workers=0)
    with pytest.raises(ValueError, match=r"workers=.* cores"):
        run_sweep(spec, str(tmp_path / "o"), workers=(os.cpu_count() or 1) + 1)
    with pytest.raises(ValueError, match="does not exist"):
        run_sweep(spec, str(tmp_path / "no" / "such"))
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="not a folder"):
        run_sweep(spec, str(tmp_path / "file"))


@pytest.mark.parametrize("argv, match", [
    (["--pressures", "2,-1", "--seeds", "1"], "--pressures: -1.0 must be finite and > 0"),
    (["--pressures", "2,", "--seeds", "1"], "--pressures='2,': empty item"),
    (["--pressures", "2", "--seeds", "1.5"], "--seeds='1.5': not all integers"),
    (["--pressures", "2", "--seeds", "1", "--N", "5"], "--N=5 must be an integer in"),
    (["--pressures", "2", "--seeds", "1", "--workers", "999"], "--workers=999 exceeds"),
    (["--pressures", "x", "--seeds", "1"], "--pressures='x' is not a number"),
    (["--pressures", "2", "--seeds", "1", "--engine", "x"], "invalid choice"),
])
def test_cli_bad_arguments_one_line_exit_2(tmp_path, capsys, argv, match):
    code = main(["sweep", *argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and err.startswith("oddgrowth: error:")
    assert match in err
    assert not (tmp_path / "o").exists()


def test_cli_resumes_a_finished_sweep_and_prints_json(sweep, capsys):
    out, result, _ = sweep
    code = main(["sweep", "--pressures", "0.5", "--seeds", "1,2", "--R-ratios", "6", "--N", "200", "--bins", "6",
                 "--bootstrap", "0", "--fit-args=" + " ".join(FIT_ARGS), "--out", str(out), "--json", "--quiet"])
    captured = capsys.readouterr()
    assert code == 0 and captured.err == ""
    doc = json.loads(captured.out)
    assert doc["simulated"] == [] and doc["skipped"] == NAMES[:2]
    assert [r["odd_nu"] for r in doc["runs"]] == [r["odd_nu"] for r in result.rows[:2]]
