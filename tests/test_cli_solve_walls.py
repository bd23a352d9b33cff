"""``oddgrowth solve --wall/--source/--tol``: same JSON keys plus the model used, errors name the flags."""

from __future__ import annotations

import json

import numpy as np

from oddgrowth import cli
from oddgrowth.numerics.bessel_solution import solve

ARGS = ["solve", "--kappa", "0.026", "--theta", "0.5236", "--nu", "0.35", "--R", "450", "--r-out", "75", "--n", "5"]
KEYS = {"r", "d_r", "d_theta", "regime", "condition", "params"}


def _run(capsys, *extra):
    code = cli.main([*ARGS, *extra, "--json"])
    captured = capsys.readouterr()
    return code, (json.loads(captured.out) if code == 0 else captured.err)


def test_defaults_are_the_paper_model(capsys):
    code, out = _run(capsys)
    assert code == 0 and set(out) >= KEYS
    assert (out["wall"], out["source"], out["evaluator"]) == ("clamped", "leading", "closed form")


def test_sliding_exact_matches_the_library(capsys):
    code, out = _run(capsys, "--wall", "sliding", "--source", "exact")
    assert code == 0 and out["wall"] == "sliding" and out["source"] == "exact"
    ref = solve(out["r"], kappa=0.026, theta=0.5236, nu=0.35, R=450.0, r_out=75.0, wall="sliding", source="exact")
    np.testing.assert_array_equal(out["d_theta"], ref.d_theta)


def test_tol_reports_the_choice_and_its_bound(capsys):
    code, loose = _run(capsys, "--tol", "0.05")
    assert code == 0 and loose["source"] == "leading" and loose["error_bound"] <= 0.05
    code, tight = _run(capsys, "--tol", "1e-8", "--wall", "sliding")
    assert code == 0 and tight["source"] == "exact" and tight["error_bound"] <= 1e-8


def test_errors_name_the_flags(capsys):
    code, err = _run(capsys, "--tol", "-1")
    assert code == 2 and "--tol='-1' must be > 0" in err
    code, err = _run(capsys, "--tol", "1e-3", "--source", "leading")
    assert code == 2 and "--tol chooses the source" in err
    code, err = _run(capsys, "--wall", "glued")
    assert code == 2 and "invalid choice" in err


def test_human_output_names_the_model(capsys):
    assert cli.main([*ARGS, "--wall", "sliding"]) == 0
    out = capsys.readouterr().out
    assert "# wall=sliding source=leading evaluator=closed form" in out
