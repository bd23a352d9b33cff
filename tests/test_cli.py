"""The command line: solve and demo, their output formats and their errors."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.numerics.bessel_solution import displacement

HERE = Path(__file__).resolve().parent


def run_cli(*args, cwd=HERE):
    # run outside the repository root, so that the installed package (not the source folder) is imported
    return subprocess.run([sys.executable, "-m", "oddgrowth", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=120)


SCENE = ["--kappa", "0.026", "--theta", repr(math.pi / 6), "--nu", "0.35", "--R", "450", "--r-out", "75"]


def test_solve_json_matches_the_library():
    out = run_cli("solve", *SCENE, "--r", "0,10,37.5,75", "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert set(doc) >= {"r", "d_r", "d_theta", "regime"}
    d_r, d_t = displacement(np.array([0, 10, 37.5, 75.0]), kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0)
    assert doc["r"] == [0.0, 10.0, 37.5, 75.0]
    np.testing.assert_array_equal(doc["d_r"], d_r)
    np.testing.assert_array_equal(doc["d_theta"], d_t)
    assert doc["regime"] == "bessel"


def test_solve_default_grid_and_table():
    out = run_cli("solve", *SCENE)
    assert out.returncode == 0, out.stderr
    rows = [line for line in out.stdout.splitlines() if not line.startswith("#")]
    assert len(rows) == 51  # header + 50 radii
    assert "regime=bessel" in out.stdout
    doc = json.loads(run_cli("solve", *SCENE, "--n", "7", "--json").stdout)
    assert len(doc["r"]) == 7 and doc["r"][-1] == 75.0


@pytest.mark.parametrize("change, message", [
    (("--nu", "1.5"), "nu=1.5 is outside (-1, 1)"),
    (("--kappa", "-2"), "kappa=-2.0 must be >= 0"),
    (("--kappa", "inf"), "--kappa='inf' is not finite"),
    (("--theta", "abc"), "--theta='abc' is not a number"),
    (("--R", "10"), "R=10.0 must be > r_out/2 = 37.5"),
    (("--r", "1,2,x"), "--r='x' is not a number"),
    (("--r", "1,,2"), "--r='1,,2' is not a comma-separated list"),
    (("--r", "0,76"), "r=76.0 is outside [0, r_out] = [0, 75.0]"),
    (("--n", "1"), "--n=1 must be an integer in [2, 10000000]"),
    (("--n", "1e12"), "--n='1e12' must be an integer in [2, 10000000]"),
    (("--n", "1000000000000"), "--n=1000000000000 must be an integer in [2, 10000000]"),
    (("--kappa", "0.002610128114155359", "--theta", "0"), "resonance: J1(omega_p r_out) = 0"),
])
def test_solve_bad_input_is_one_line_exit_2(change, message):
    args = list(SCENE)
    for flag, value in zip(change[::2], change[1::2]):
        if flag in args:
            args[args.index(flag) + 1] = value
        else:
            args += [flag, value]
    out = run_cli("solve", *args)
    assert out.returncode == 2
    assert out.stdout == ""
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr
    assert message in lines[0]


def test_missing_arguments_and_unknown_verb():
    out = run_cli("solve", "--kappa", "1")
    assert out.returncode == 2 and "required" in out.stderr and len(out.stderr.strip().splitlines()) == 1
    out = run_cli("frobnicate")
    assert out.returncode == 2 and "invalid choice" in out.stderr


def test_demo_writes_png_and_summary(tmp_path):
    out = run_cli("demo", "--out", str(tmp_path / "demo.png"), "--json")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert [s["regime"] for s in doc["scenes"]] == ["elastic", "bessel"]
    elastic = doc["scenes"][0]
    # elastic maximum at r = r_out / sqrt(3): (1 + nu) r (r_out^2 - r^2) / (16 R^2)
    r_star = 75 / math.sqrt(3)
    assert elastic["max_abs_d_r"] == pytest.approx(0.9 * r_star * (75**2 - r_star**2) / (16 * 450**2), rel=1e-3)
    assert elastic["max_abs_d_theta"] == 0.0 and doc["scenes"][1]["max_abs_d_theta"] > 0.05
    png = tmp_path / "demo.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.png"]  # no temporary file left


def test_demo_default_path_and_bad_directory(tmp_path):
    out = run_cli("demo", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "oddgrowth_demo.png").exists() and "plot:" in out.stdout
    out = run_cli("demo", "--out", str(tmp_path / "missing" / "x.png"))
    assert out.returncode == 2 and "does not exist" in out.stderr


def test_negative_numbers_in_any_notation_are_option_values():
    for theta in ("-0.5", "-4.3e-08", "-.5", "-1E-3"):
        args = ["--kappa", "0.026", "--theta", theta, "--nu", "0.35", "--R", "450", "--r-out", "75", "--n", "3"]
        out = run_cli("solve", *args, "--json")
        assert out.returncode == 0, (theta, out.stderr)
        assert json.loads(out.stdout)["params"]["theta"] == float(theta)


def test_every_verb_help_states_its_defaults():
    from oddgrowth.cli import build_parser

    parser = build_parser()
    verbs = next(a for a in parser._actions if a.choices and "solve" in a.choices).choices
    for name, sub in verbs.items():
        formatter = sub.formatter_class(prog=sub.prog)
        for action in sub._actions:
            if action.option_strings and action.default not in (None, False, "==SUPPRESS=="):
                assert "default" in formatter._get_help_string(action).lower(), (name, action.dest)


def test_library_field_names_become_the_verbs_flags():
    from oddgrowth.cli import build_parser, flag_message

    solve = build_parser()._subparsers._group_actions[0].choices["solve"]
    assert flag_message("r_out=0.0 must be > 0", solve) == "--r-out=0.0 must be > 0"
    assert flag_message("nu=1.5 is outside (-1, 1)", solve) == "--nu=1.5 is outside (-1, 1)"
    assert flag_message("run.npz: bad file", solve) == "run.npz: bad file"  # not a field
    assert flag_message("colour=3 is wrong", solve) == "colour=3 is wrong"  # not one of this verb's fields


def test_overflow_is_one_line_exit_2():
    out = run_cli("solve", "--kappa", "1e300", "--theta", "0.5", "--nu", "0.3", "--R", "450", "--r-out", "75")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_closed_output_pipe_is_quiet():
    # the reader closes the pipe after the first line; no "Broken pipe" message, no traceback
    proc = subprocess.Popen([sys.executable, "-m", "oddgrowth", "solve", *SCENE, "--n", "100000"], cwd=HERE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.readline()
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) in (0, 141)
    assert err == ""


def _old_json(sol, params):
    """What ``solve --json`` printed before it wrote in blocks (commit 06e7d63): one ``json.dumps``."""
    return json.dumps({
        "r": [float(x) for x in sol.r],
        "d_r": [float(x) for x in sol.d_r],
        "d_theta": [float(x) for x in sol.d_theta],
        "regime": sol.regime,
        "condition": float(sol.condition),
        "params": params,
        "wall": sol.wall,
        "source": sol.source,
        "evaluator": sol.evaluator,
        "error_bound": float(sol.error_bound),
    }) + "\n"


def _old_table(sol, p):
    """What ``solve`` printed before it wrote in blocks (commit 06e7d63): one ``print`` per row."""
    lines = [f"# kappa={p['kappa']!r} /length^2 (kappa r_out^2 = {p['kappa'] * p['r_out'] ** 2:.6g})  "
             f"theta={p['theta']!r} rad  nu={p['nu']!r}  R={p['R']!r}  r_out={p['r_out']!r}  "
             "(lengths in the input's units)",
             f"# wall={sol.wall} source={sol.source} evaluator={sol.evaluator} "
             f"error_bound={sol.error_bound:.2g} (relative to max|d|)",
             f"# regime={sol.regime} condition={sol.condition:.3g} (float64 error floor = condition x 2.2e-16)",
             f"{'r [length]':>14s} {'d_r [length]':>24s} {'d_theta [length]':>24s}"]
    lines += [f"{r_i:14.8g} {a:24.16e} {b:24.16e}" for r_i, a, b in zip(sol.r, sol.d_r, sol.d_theta)]
    return "\n".join(lines) + "\n"


#: scenes of every branch (and both walls, both sources) for the output checks
OUTPUT_SCENES = [
    ["--kappa", "0.026", "--theta", repr(math.pi / 6), "--nu", "0.35", "--R", "450", "--r-out", "75"],
    ["--kappa", "0", "--theta", "0", "--nu", "-0.1", "--R", "450", "--r-out", "75"],
    ["--kappa", "1e-4", "--theta", "0.5", "--nu", "0.35", "--R", "450", "--r-out", "75"],
    ["--kappa", "0.026", "--theta", "2.5", "--nu", "0.35", "--R", "450", "--r-out", "75", "--wall", "sliding"],
    ["--kappa", "0.026", "--theta", "0.5345268686", "--nu", "0.35", "--R", "450", "--r-out", "75"],
    ["--kappa", "0.026", "--theta", "-0.3", "--nu", "0.35", "--R", "450", "--r-out", "75", "--source", "exact"],
    ["--kappa", "0.026", "--theta", "-0.3", "--nu", "0.35", "--R", "100", "--r-out", "75", "--tol", "1e-6"],
]


@pytest.mark.parametrize("scene", OUTPUT_SCENES, ids=lambda a: " ".join(a[1::2][:2] + a[10:]))
@pytest.mark.parametrize("as_json", [False, True], ids=["table", "json"])
def test_solve_writes_in_blocks_what_it_printed_at_once(monkeypatch, capsys, scene, as_json):
    """The output, written a few rows at a time, is byte for byte the old one-piece output of the same solution."""
    import oddgrowth.cli as cli
    import oddgrowth.cli.solve as solve_verb
    from oddgrowth.numerics.bessel_solution import solve
    from oddgrowth.theory.scene import Scene

    monkeypatch.setattr(solve_verb, "WRITE_BLOCK", 7)  # many blocks, a ragged last one
    values = dict(zip(scene[0:10:2], scene[1:10:2]))
    params = {name: float(values[flag]) for name, flag in (("kappa", "--kappa"), ("theta", "--theta"),
                                                          ("nu", "--nu"), ("R", "--R"), ("r_out", "--r-out"))}
    options = dict(zip(scene[10::2], scene[11::2]))
    kwargs = {"wall": options.get("--wall", "clamped"), "source": options.get("--source")}
    if "--tol" in options:
        kwargs["tol"] = float(options["--tol"])
    scene_ = Scene.from_params(**params)
    for grid in (["--n", "1001"], ["--r", "0,1e-300,0.5,37.5,74.99999999999999,75"]):
        assert cli.main(["solve", *scene, *grid] + (["--json"] if as_json else [])) == 0
        out = capsys.readouterr().out
        r = scene_.grid(1001) if grid[0] == "--n" else [float(x) for x in grid[1].split(",")]
        sol = solve(r, scene=scene_, **kwargs)
        assert out == (_old_json(sol, scene_.params()) if as_json else _old_table(sol, scene_.params()))


def _peak_rss_bytes(*args) -> float:
    """Peak resident memory of ``python -m oddgrowth solve ARGS`` (its own, by wait4; output discarded)."""
    proc = subprocess.Popen([sys.executable, "-m", "oddgrowth", "solve", *args], cwd=HERE,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    assert proc.returncode == 0, proc.stderr.read().decode() if proc.stderr else ""
    return usage.ru_maxrss * 1024.0  # kilobytes on Linux


#: radii of the memory check (a few seconds of formatting), and the allowance for one block's work arrays and
#: output buffers on top of the radii and the two displacements (24 bytes per radius)
N_MEMORY = 1_000_000
BLOCK_ALLOWANCE = 48e6


@pytest.mark.parametrize("scene, as_json", [(OUTPUT_SCENES[0], True), (OUTPUT_SCENES[2], False)],
                         ids=["bessel json", "series table"])
def test_solve_memory_is_the_radii_plus_one_block(scene, as_json):
    """Peak RSS over the same command at ``--n 2``: 24 bytes per radius plus one block.

    Before: ``--json`` built the lists of Python floats and one string (~260 bytes per radius, 2.7 GB at 1e7),
    and the series branch held ~400 bytes per radius of work arrays.
    """
    fmt = ["--json"] if as_json else []
    floor = _peak_rss_bytes(*scene, "--n", "2", *fmt)
    peak = _peak_rss_bytes(*scene, "--n", str(N_MEMORY), *fmt)
    assert peak - floor <= 24 * N_MEMORY + BLOCK_ALLOWANCE, f"{(peak - floor) / 1e6:.0f} MB above the floor"


def test_interrupt_anywhere_in_main_is_one_line_exit_130(monkeypatch, capsys):
    import oddgrowth.cli as cli

    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)  # e.g. SIGINT while the verbs are imported
    assert cli.main(["solve"]) == 130
    err = capsys.readouterr().err
    assert err == ("oddgrowth: interrupted before the command started: nothing was done, nothing to resume; rerun "
                   "the same command\n")


def test_a_short_verb_interrupted_says_only_so(monkeypatch, capsys):
    """Verbs without an ``on_interrupt`` (solve, derive, demo, profile: nothing to resume) say only the word."""
    import oddgrowth.cli.solve as solve
    from oddgrowth.cli import main

    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(solve, "run", interrupted)
    assert main(["solve", "--kappa", "1", "--theta", "0", "--nu", "0.3", "--R", "6", "--r-out", "1"]) == 130
    assert capsys.readouterr().err == "oddgrowth: interrupted\n"


def test_a_bug_is_not_disguised_as_a_user_error(monkeypatch):
    import oddgrowth.cli as cli

    def broken():
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(cli, "build_parser", broken)
    with pytest.raises(ZeroDivisionError):
        cli.main(["solve"])


def test_interrupt_inside_an_import_is_still_an_interrupt(monkeypatch, capsys):
    import oddgrowth.cli as cli

    def import_interrupted():
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise ImportError("numpy failed to import") from exc

    monkeypatch.setattr(cli, "build_parser", import_interrupted)
    assert cli.main(["solve"]) == 130
    assert capsys.readouterr().err == f"oddgrowth: interrupted{cli.BEFORE_START}\n"

    def import_broken():
        raise ImportError("no module named nonsense")

    monkeypatch.setattr(cli, "build_parser", import_broken)
    with pytest.raises(ImportError):
        cli.main(["solve"])


def test_derive_checks_the_errata_target_before_deriving(tmp_path):
    out = run_cli("derive", "--write-errata", str(tmp_path))
    assert out.returncode == 2 and "--write-errata" in out.stderr and "directory" in out.stderr
    out = run_cli("derive", "--write-errata", str(tmp_path / "errata.txt"))
    assert out.returncode == 2 and ".md" in out.stderr
    assert list(tmp_path.iterdir()) == []
