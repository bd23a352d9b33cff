"""What the command line says: ``--version``, one ``oddgrowth: error:`` prefix, library advice worded as the flags.

The readers and solvers name their arguments (``frames=(A, B)``, ``after=FILE``, ``source='exact'``); the command
line shows them as its flags (``--frames A,B``, ``--after FILE``, ``--source exact``), never in Python syntax.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import oddgrowth
from oddgrowth.cli import build_parser, main

READERS = Path(__file__).resolve().parent / "data" / "readers"


def _error(capsys, argv) -> str:
    code = main(argv)
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    return lines[0]


def test_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out == f"oddgrowth {oddgrowth.__version__}\n"


@pytest.mark.parametrize("argv, expected", [
    ([], "oddgrowth: error: the following arguments are required: VERB"),
    (["--bogus"], "oddgrowth: error: the following arguments are required: VERB"),
    (["fit"], "oddgrowth: error: fit: the following arguments are required: INPUT"),
    (["demo", "--bogus"], "oddgrowth: error: unrecognized arguments: --bogus"),
])
def test_usage_errors_have_one_prefix(capsys, argv, expected):
    line = _error(capsys, argv)
    assert line.startswith(expected) and line.count("oddgrowth:") == 1


@pytest.fixture
def three_frames(tmp_path):
    path = tmp_path / "tracks.csv"
    path.write_text("frame,particle,x,y\n0,1,0,0\n1,1,1,1\n2,1,2,2\n")
    return str(path)


@pytest.mark.parametrize("extra, expected", [
    ([], "the file has 3 frames (0, 1, 2); pass --frames A,B to choose two"),
    (["--frames", "1,1"], "--frames 1,1 picks the same frame twice"),
    (["--frame", "1"], "--frame is only for LAMMPS dumps, XYZ and GSD files (use --frames A,B for a tracking CSV)"),
])
def test_tracking_csv_errors_name_the_flags(capsys, three_frames, extra, expected):
    line = _error(capsys, ["fit", three_frames, *extra])
    assert line.startswith(f"oddgrowth: error: {three_frames}: ") and expected in line
    assert "frames=" not in line and "frame=" not in line and "(A, B)" not in line


@pytest.mark.parametrize("extra, expected", [
    ([], "a LAMMPS dump needs the after-growth dump too (--after FILE), or --frames A,B to take both snapshots"),
    (["--frames", "5,0"], "the first value of --frames, 5, is out of range: the file has 2 snapshots"),
    (["--after", str(READERS / "example_after.dump"), "--frame", "5"], "--frame 5 is out of range"),
])
def test_lammps_errors_name_the_flags(capsys, extra, expected):
    line = _error(capsys, ["fit", str(READERS / "example_before.dump"), *extra])
    assert expected in line
    assert "after=" not in line and "frames=" not in line and "frames[" not in line and "frame=" not in line


def test_a_file_name_that_looks_like_an_argument_is_never_rewritten(capsys, tmp_path):
    path = tmp_path / "frames=(A, B).csv"
    path.write_text("frame,particle,x,y\n0,1,0,0\n1,1,1,1\n2,1,2,2\n")
    assert _error(capsys, ["profile", str(path)]).startswith(f"oddgrowth: error: {path}: the file has 3 frames")


def test_library_advice_is_worded_as_the_verbs_flags(capsys):
    line = _error(capsys, ["solve", "--r-out", "1", "--kappa", "1", "--theta", "0", "--nu", "0.3", "--growth",
                           "gaussian", "--amplitude", "0.1", "--width", "0.3", "--source", "leading", "--r", "0.5"])
    assert line.endswith("has no closed-form leading part; give --source exact or no --source")


@pytest.mark.parametrize("verb", ["fit", "profile", "solve"])
def test_r_out_is_the_container_radius(verb):
    parser = build_parser()
    sub = next(a for a in parser._actions if hasattr(a, "choices") and a.choices and verb in a.choices).choices[verb]
    action = next(a for a in sub._actions if "--r-out" in a.option_strings)
    assert "container radius" in action.help and "disk radius" not in action.help


def test_a_statement_is_not_taken_for_advice(capsys, tmp_path):
    # "the file does not give center" states what is missing: only "pass --center X,Y" names the flag
    path = tmp_path / "w.csv"
    path.write_text("x0,y0,x1,y1\n" + "".join(f"{k},0,{k}.1,0\n" for k in range(1, 30)))
    line = _error(capsys, ["fit", str(path), "--R", "450", "--r-out", "75"])
    assert line.endswith("the file does not give center; pass --center X,Y")
