"""Strict JSON (src/oddgrowth/_json.py): every verb's JSON parses with a parser that refuses NaN and Infinity.

Python's own parser accepts the bare words ``NaN``/``Infinity``; :func:`strict_loads` refuses them, as the
parsers of other languages do.  The sweep's readers of its own documents turn ``null`` back into NaN.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from _sweep_fakes import fake_interpreter

from oddgrowth import _json as strict_json
from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.cli import main
from oddgrowth.experiments.sweeps.rows import fit_summary


def _refuse(word):
    raise ValueError(f"not strict JSON: {word}")


def strict_loads(text: str):
    """``json.loads`` that refuses ``NaN``, ``Infinity`` and ``-Infinity`` (as JavaScript's ``JSON.parse``)."""
    return json.loads(text, parse_constant=_refuse)


def _nulls(value) -> int:
    """How many ``null`` values ``value`` holds (walked)."""
    if value is None:
        return 1
    if isinstance(value, dict):
        return sum(map(_nulls, value.values()))
    if isinstance(value, list):
        return sum(map(_nulls, value))
    return 0


def run_verb(argv):
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(argv)
    return code, buffer.getvalue()


def test_the_strict_parser_refuses_what_pythons_accepts():
    with pytest.raises(ValueError, match="not strict JSON: NaN"):
        strict_loads('{"p": NaN}')
    assert json.loads('{"p": NaN}')["p"] != 0  # Python's default parser takes it (the trap)


def test_dumps_writes_null_for_every_non_finite_number_and_numpy_values():
    doc = {"a": np.float64("nan"), "b": [1.0, math.inf, -math.inf], "c": np.array([0.5, np.nan]),
           "d": np.int64(3), "e": np.bool_(True), "f": (np.float32(2.5),)}
    assert strict_loads(strict_json.dumps(doc)) == {"a": None, "b": [1.0, None, None], "c": [0.5, None], "d": 3,
                                                    "e": True, "f": [2.5]}
    assert strict_json.dumps({"x": 1.5}, sort_keys=True, indent=1) == json.dumps({"x": 1.5}, indent=1)
    with pytest.raises(TypeError, match="allow_nan: strict JSON never allows NaN"):
        strict_json.dumps({}, allow_nan=True)
    with pytest.raises(TypeError, match="not JSON serializable"):
        strict_json.dumps({"x": object()})


@pytest.fixture(scope="module")
def odd_npz(tmp_path_factory):
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=2000, rng=np.random.default_rng(0))
    path = tmp_path_factory.mktemp("strict") / "odd.npz"
    np.savez(path, positions_before=data.positions_before, positions_after=data.positions_after,
             center=data.center, r_out=data.r_out, R=data.R)
    return path


def test_fit_json_is_strict_with_null_for_the_undetermined_errors(odd_npz):
    code, out = run_verb(["fit", str(odd_npz), "--json", "--bootstrap", "0", "--null-replicates", "0",
                          "--refits", "0"])
    assert code == 0
    doc = strict_loads(out)
    assert _nulls(doc["elastic"]["stderr"]) >= 1  # nu pinned at its bound: an infinite error, now null
    assert doc["elastic"]["params"]["nu"] == pytest.approx(-1, abs=1e-6)


@pytest.mark.parametrize("argv", [
    ["profile", "{npz}", "--json", "--bootstrap", "0"],
    ["solve", "--r-out", "1", "--kappa", "1", "--theta", "0.3", "--nu", "0.3", "--R", "6", "--r", "0,0.5,1", "--json"],
])
def test_profile_and_solve_json_are_strict(odd_npz, argv):
    code, out = run_verb([a.format(npz=odd_npz) for a in argv])
    assert code == 0
    assert isinstance(strict_loads(out), dict)


def test_simulate_json_of_a_field_without_a_sphere_radius_is_strict(tmp_path):
    # R is NaN for the Gaussian bump (no sphere radius): written as null
    code, out = run_verb(["simulate", "--N", "40", "--pressure", "0.5", "--seed", "1", "--growth", "gaussian",
                          "--amplitude", "0.2", "--width", "3", "--out", str(tmp_path / "run.npz"), "--json",
                          "--quiet"])
    assert code == 0
    doc = strict_loads(out)
    assert doc["R"] is None and doc["converged"] is True


#: The fits of the sweep tests: tiny and fast (naive errors, uncalibrated chirality test, no refits).
FAST_FIT = ["--bins", "5", "--bootstrap", "0", "--null-replicates", "0", "--refits", "0"]


@pytest.fixture(scope="module")
def canned_fits(tmp_path_factory):
    """Real ``fit --json`` documents of a run and of an ensemble of two (``fit1.json``, ``fit2.json``), made once from
    two run files of the stand-in simulate, for the sweeps' stand-in fits to print.

    The sweeps then hold real fit documents (their nulls included) in their caches, tables and claims, as with the
    real fit in every subprocess, which took 90 s of this file; each fit is tested for strictness itself above."""
    from oddgrowth.experiments.sweeps import SweepSpec
    from oddgrowth.experiments.sweeps.runner import simulate_document

    folder = tmp_path_factory.mktemp("canned")
    python, env, _ = fake_interpreter(folder)
    runs = []
    for seed in (1, 2):  # the stand-in reads a sweep worker's job document on its stdin, as a sweep gives it
        runs.append(str(folder / f"run{seed}.npz"))
        run = SweepSpec(pressures=(0.5,), seeds=(seed,), N=400, R_ratios=(6,), growth_exponents=(0.5,)).runs()[0]
        subprocess.run([python], input=json.dumps(simulate_document(run, runs[-1])).encode(), env=env, check=True,
                       timeout=120)
    for n in (1, 2):
        code, out = run_verb(["fit", *runs[:n], "--json", *FAST_FIT])
        assert code == 0
        (folder / f"fit{n}.json").write_text(out)
    return folder


@pytest.fixture
def fake_runs(tmp_path, monkeypatch, canned_fits):
    """The sweep's subprocesses replaced by :mod:`_sweep_fakes` (run files at once, the real fit documents of
    :func:`canned_fits`)."""
    python, env, calls = fake_interpreter(tmp_path, fit="canned")
    monkeypatch.setattr(sys, "executable", python)
    for key in ("ODDGROWTH_TEST_ARGV", "FAKE_FIT"):
        monkeypatch.setenv(key, env[key])
    monkeypatch.setenv("FAKE_FIT_DOCS", str(canned_fits))
    return calls


def _every_json_file_is_strict(folder) -> int:
    """Parse every ``*.json`` below ``folder`` strictly; the number of nulls in all of them."""
    nulls = 0
    files = sorted(folder.rglob("*.json"))
    assert files
    for path in files:
        nulls += _nulls(strict_loads(path.read_text()))
    return nulls


def test_sweep_json_its_table_and_its_fit_caches_are_strict(tmp_path, fake_runs):
    out = tmp_path / "out"
    code, printed = run_verb(["sweep", "--pressures", "0.5", "--seeds", "1,2", "--N", "400", "--bins", "5",
                              "--bootstrap", "0", "--fit-args=--null-replicates 0 --refits 0", "--out", str(out),
                              "--json", "--quiet"])
    assert code == 0
    doc = strict_loads(printed)
    assert [row["status"] for row in doc["runs"]] == ["ok", "ok"]
    assert _every_json_file_is_strict(out) > 0  # sweep.json, fits/*.fit.json, *.ensemble.json, *.profile.json
    # and the sweep reads its strict caches back: a resume gives the same rows (null read back as NaN, as before)
    code, again = run_verb(["sweep", "--pressures", "0.5", "--seeds", "1,2", "--N", "400", "--bins", "5",
                            "--bootstrap", "0", "--fit-args=--null-replicates 0 --refits 0", "--out", str(out),
                            "--json", "--quiet"])
    assert code == 0 and strict_loads(again)["runs"] == doc["runs"]


def test_reproduce_json_and_claims_json_are_strict(tmp_path, fake_runs):
    out = tmp_path / "out"
    code, printed = run_verb(["reproduce", "--N", "400", "--seeds", "1", "--bins", "5", "--bootstrap", "0",
                              "--fit-args=--null-replicates 0 --refits 0", "--out", str(out), "--json", "--quiet",
                              "--workers", "1", "--no-figures"])
    assert code == 0
    doc = strict_loads(printed)
    assert doc["runs"]["failed"] == [] and len(fake_runs("fit")) == doc["runs"]["total"] == 8  # every run fitted
    assert strict_loads((out / "claims.json").read_text()) == doc
    assert _every_json_file_is_strict(out) > 0


def test_the_sweep_reads_null_back_as_nan_where_it_read_nan():
    doc = {"model": "even", "r_out": 10.0, "R": 60.0,
           "odd": {"params": {"kappa": None, "theta": 0.1, "nu": 0.3}, "stderr": {"kappa": None, "nu": 0.1},
                   "chi2_dof": None, "converged": True},
           "chirality": {"p_value": None, "chiral": False, "test": "chi2(1)"},
           "samples": [{"source": "a.npz", "tangential": {"amplitude": 1e-3, "stderr": None, "handedness": 0}}]}
    s = fit_summary(doc)
    assert math.isnan(s["odd"]["params"]["kappa"]) and math.isnan(s["odd"]["stderr"]["kappa"])
    assert math.isnan(s["odd"]["chi2_dof"]) and math.isnan(s["odd_vs_even"]["p_value"])
    assert math.isnan(s["tangential"][0]["stderr"]) and s["odd"]["params"]["nu"] == 0.3
    assert s["even"] is None  # a missing block stays missing
