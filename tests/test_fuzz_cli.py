"""Hostile and careless input to ``oddgrowth <verb>`` (issue 12): the command line never crashes.

For every input, the contract of :func:`_cli_hostile.assert_clean_outcome`: exit status 0 or 2
(3 only for ``simulate``, a relaxation that did not converge), on error exactly one line on stderr
naming the argument or file, no traceback, nothing on stdout and no new (temporary or partial) file
in the working folder. Absurd sizes are refused before anything is allocated (a ``tracemalloc``
peak bound, under an address-space cap so that a regression fails here instead of exhausting the
machine). Most calls run ``oddgrowth.cli.main`` in-process (no interpreter start-up); signals and
closed pipes need a real process.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from oddgrowth.analysis.data.synthetic import synthetic_particles

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _cli_hostile import REFUSAL_MEMORY, CallTimeout, assert_clean_outcome, assert_refused, run_main

HERE = Path(__file__).resolve().parent
READERS = HERE / "data" / "readers"

#: a scene in the Bessel regime (the paper's Fig. 2 numbers)
SCENE = ["--kappa", "0.026", "--theta", "0.5", "--nu", "0.35", "--R", "450", "--r-out", "75"]

#: the cheapest fit: naive errors, uncalibrated chirality test, no refits
QUICK_FIT = ["--bootstrap", "0", "--null-replicates", "0", "--refits", "0"]

#: hypothesis: few examples (each one is a CLI call); no deadline, the per-call alarm bounds time
FEW = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def data_dir(tmp_path_factory):
    """Input files (outside the per-test output folder): odd-model data, pure noise, the reader examples."""
    folder = tmp_path_factory.mktemp("inputs")
    odd = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=3000, rng=np.random.default_rng(0))
    np.savez(folder / "odd.npz", positions_before=odd.positions_before, positions_after=odd.positions_after,
             center=odd.center, r_out=odd.r_out, R=odd.R)
    rng = np.random.default_rng(1)
    # pure noise, 1e6 r_out: no signal in any bin (the sigma 7.5e7 case)
    noisy = odd.positions_before + rng.normal(0.0, 7.5e7, odd.positions_before.shape)
    np.savez(folder / "scrambled.npz", positions_before=odd.positions_before, positions_after=noisy,
             center=odd.center, r_out=odd.r_out, R=odd.R)
    for name in ("example.npz", "example_tracks.csv", "example_wide.csv", "example_before.dump",
                 "example_after.dump"):
        shutil.copy(READERS / name, folder / name)
    return folder


@pytest.fixture(scope="module", autouse=True)
def _warm_imports():
    """Import the verbs' heavy modules once, so that no call's memory peak or time limit counts imports."""
    import oddgrowth.analysis.data.readers
    import oddgrowth.analysis.fit.datasets
    import oddgrowth.numerics.md.protocol
    import oddgrowth.paper_figs.fit_plot  # noqa: F401


@pytest.fixture
def out_dir(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    return folder


# ----------------------------------------------------------------------------------------------
# the harness itself: its bounds do fail


def test_harness_sees_allocation_hang_and_exhaustion(out_dir, capsys):
    def allocates(argv):
        return int(np.ones(10 * 2**20).sum() * 0)  # 80 MiB

    o = run_main([], capsys, out_dir, trace_memory=True, entry=allocates)
    assert o.status == 0 and o.peak > REFUSAL_MEMORY

    def exhausts(argv):
        np.empty(2**30)  # 8 GiB, untouched (harmless if the cap were missing): beyond the address-space cap
        return 0

    with pytest.raises(MemoryError):
        run_main([], capsys, out_dir, entry=exhausts)

    def hangs(argv):
        time.sleep(10)
        return 0

    with pytest.raises(CallTimeout):
        run_main([], capsys, out_dir, limit=1, entry=hangs)


# ----------------------------------------------------------------------------------------------
# absurd sizes: refused at once, naming the flag, before any allocation


def _size_cases(data):
    npz = data / "odd.npz"
    return [
        (["solve", *SCENE, "--n", "1e12"], "--n"),
        (["solve", *SCENE, "--n", "1000000000000"], "--n"),
        (["profile", npz, "--bins", "1e9"], "--bins"),
        (["profile", npz, "--bootstrap", "1e9"], "--bootstrap"),
        (["simulate", "--N", "1e9", "--pressure", "1", "--out", "s.npz"], "--N"),
        (["simulate", "--N", "1000000000", "--pressure", "1", "--out", "s.npz"], "--N"),
        (["sweep", "--out", "sw", "--pressures", "1", "--seeds", "1", "--N", "1000000000"], "--N"),
        (["reproduce", "--out", "rp", "--N", "1000000000"], "--N"),
    ]


SIZE_IDS = ["solve-n-1e12", "solve-n-int", "profile-bins-1e9", "profile-bootstrap-1e9", "simulate-N-1e9",
            "simulate-N-int", "sweep-N", "reproduce-N"]


@pytest.mark.parametrize("index", range(len(SIZE_IDS)), ids=SIZE_IDS)
def test_absurd_sizes_are_refused_before_allocation(index, data_dir, out_dir, capsys):
    argv, flag = _size_cases(data_dir)[index]
    o = run_main(argv, capsys, out_dir, trace_memory=True)
    assert_refused(o, flag)
    assert o.peak < REFUSAL_MEMORY, (argv, o.peak)


# ----------------------------------------------------------------------------------------------
# numbers: non-finite, huge, negative values of options


@pytest.mark.parametrize("flag, value", [
    ("--R", "1e300"), ("--kappa", "1e300"), ("--kappa", "nan"), ("--kappa", "inf"), ("--theta", "-inf"),
    ("--nu", "nan"), ("--r-out", "inf"), ("--R", "-1e300"), ("--kappa", "1e-400x"),
])
def test_solve_non_finite_and_huge_numbers(flag, value, out_dir, capsys):
    args = list(SCENE)
    args[args.index(flag) + 1] = value
    o = run_main(["solve", *args], capsys, out_dir)
    assert_refused(o)
    assert flag in o.err or "overflow" in o.err, o.err


@pytest.mark.parametrize("theta", ["-0.5", "-4.3e-08", "-3.1415", "-.5", "-1E-3"])
def test_negative_option_values_are_values_not_flags(theta, out_dir, capsys):
    args = list(SCENE)
    args[args.index("--theta") + 1] = theta
    o = run_main(["solve", *args, "--n", "3", "--json"], capsys, out_dir)
    assert o.status == 0, o.err
    assert_clean_outcome(o)
    assert len(json.loads(o.out)["r"]) == 3


finite_or_not = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["1e300", "-1e300", "1e-320", "0", "-0", "nan", "inf", "-inf", "", " ", "1,2", "0x10", "1e"]),
    st.text(max_size=6),
)


@FEW
@given(flag=st.sampled_from(["--kappa", "--theta", "--nu", "--R", "--r-out", "--n", "--tol", "--r"]),
       value=finite_or_not)
def test_solve_any_value_of_any_option(flag, value, tmp_path, capsys):
    options = dict(zip(SCENE[::2], SCENE[1::2]))
    if flag != "--r":
        options["--n"] = "5"
    options[flag] = value
    folder = tmp_path / "solve"
    folder.mkdir(exist_ok=True)
    # `=` form: a value such as "-inf" or "" is then always the option's value
    o = run_main(["solve", *(f"{k}={v}" for k, v in options.items())], capsys, folder)
    assert_clean_outcome(o)


@FEW
@given(flag=st.sampled_from(["--R", "--r-out", "--center", "--r-min", "--r-max", "--bins", "--bin-width",
                             "--bootstrap", "--frames"]),
       value=st.one_of(finite_or_not, st.integers(-5, 40).map(str)))
def test_profile_any_value_of_any_option(flag, value, data_dir, tmp_path, capsys):
    folder = tmp_path / "profile"
    folder.mkdir(exist_ok=True)
    argv = ["profile", data_dir / "odd.npz", "--json"]
    if flag != "--bootstrap":
        argv += ["--bootstrap", "0"]
    if flag == "--bootstrap":
        value = value if len(value) < 3 else "0"  # at most 99 replicates: each example stays cheap
    argv.append(f"{flag}={value}")
    o = run_main(argv, capsys, folder)
    assert_clean_outcome(o)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(flag=st.sampled_from(["--R", "--r-out", "--center", "--r-min", "--r-max", "--bins", "--bin-width",
                             "--null-replicates", "--refits"]),
       value=st.one_of(finite_or_not, st.integers(-3, 6).map(str)))
def test_fit_any_value_of_any_option(flag, value, data_dir, tmp_path, capsys):
    folder = tmp_path / "fit"
    folder.mkdir(exist_ok=True)
    options = {"--bootstrap": "0", "--null-replicates": "0", "--refits": "0"}
    if flag in ("--null-replicates", "--refits") and value.lstrip("-").isdigit() and int(value) > 6:
        value = "6"  # replicates are refits: keep each example cheap
    options[flag] = value
    argv = ["fit", data_dir / "odd.npz", "--json", *(f"{k}={v}" for k, v in options.items())]
    o = run_main(argv, capsys, folder)
    assert_clean_outcome(o)
    if o.status == 0:
        assert json.loads(o.out)["model"] in ("elastic", "even", "odd")


def test_bad_counts_name_their_flag(data_dir, out_dir, capsys):
    for flag, value in (("--null-replicates", "-1"), ("--refits", "-3"), ("--bootstrap", "1"), ("--bins", "0")):
        o = run_main(["fit", data_dir / "odd.npz", *QUICK_FIT, flag, value], capsys, out_dir)
        assert_refused(o, flag)


# ----------------------------------------------------------------------------------------------
# output targets


def _fifo(folder: Path) -> Path:
    path = folder / "pipe.csv"
    os.mkfifo(path)
    return path


@pytest.mark.parametrize("target", ["/dev/full", "fifo", "directory", "missing-folder"])
def test_profile_csv_target_refused_before_writing(target, data_dir, out_dir, capsys):
    targets = {"/dev/full": Path("/dev/full"), "directory": out_dir, "missing-folder": out_dir / "no" / "x.csv"}
    path = targets.get(target)
    if target == "fifo":
        path = _fifo(out_dir)
    # the CLI must refuse the target without opening it: nothing here opens the pipe, so a CLI that
    # tried to write to it would block until the alarm fires (a test failure, not a hang)
    o = run_main(["profile", data_dir / "odd.npz", "--bootstrap", "0", "--csv", path], capsys, out_dir, limit=30)
    assert_refused(o, "--csv")
    if target == "fifo":
        assert path.is_fifo()
    if target == "/dev/full":
        assert path.is_char_device()


@pytest.mark.parametrize("points_to", ["/dev/full", "directory", "fifo"])
def test_profile_csv_symlink_to_a_non_file_is_refused(points_to, data_dir, out_dir, capsys):
    target = {"/dev/full": Path("/dev/full"), "directory": out_dir / "sub"}.get(points_to)
    if points_to == "directory":
        out_dir.joinpath("sub").mkdir()
    if points_to == "fifo":
        target = _fifo(out_dir)
    link = out_dir / "link.csv"
    link.symlink_to(target)
    o = run_main(["profile", data_dir / "odd.npz", "--bootstrap", "0", "--csv", link], capsys, out_dir, limit=30)
    assert_refused(o, "--csv")
    assert link.is_symlink()


def test_profile_csv_writes_a_complete_file(data_dir, out_dir, capsys):
    o = run_main(["profile", data_dir / "odd.npz", "--bootstrap", "0", "--bins", "7", "--csv", "bins.csv"],
                 capsys, out_dir)
    assert o.status == 0, o.err
    assert_clean_outcome(o, expected_files=["bins.csv"])
    lines = (out_dir / "bins.csv").read_text().splitlines()
    assert len(lines) == 1 + 7 and lines[0].startswith("sample,r_lo")


@pytest.mark.parametrize("target", ["o.xyz", "o", "directory", "fifo", "/dev/full", "no/o.png"])
def test_fit_plot_target_refused_before_fitting(target, data_dir, out_dir, capsys):
    path = {"directory": out_dir, "fifo": None}.get(target, target)
    if target == "fifo":
        path = out_dir / "pipe.png"
        os.mkfifo(path)
    o = run_main(["fit", data_dir / "odd.npz", *QUICK_FIT, "--plot", path], capsys, out_dir, limit=30)
    assert_refused(o, "--plot")


def test_fit_plot_pdf_is_a_pdf(data_dir, out_dir, capsys):
    o = run_main(["fit", data_dir / "odd.npz", *QUICK_FIT, "--json", "--plot", "fit.pdf"], capsys, out_dir)
    assert o.status == 0, o.err
    assert_clean_outcome(o, expected_files=["fit.pdf"])
    assert (out_dir / "fit.pdf").read_bytes()[:4] == b"%PDF"
    assert json.loads(o.out)["model"] in ("elastic", "even", "odd")


@pytest.mark.parametrize("target", ["directory", "fifo", "/dev/full", "no/s.npz"])
def test_simulate_out_refused_before_simulating(target, out_dir, capsys, no_work):
    path = {"directory": out_dir, "fifo": None}.get(target, target)
    if target == "fifo":
        path = out_dir / "pipe.npz"
        os.mkfifo(path)
    # a refusal that is not up front starts the simulation, which fails the test (no_work)
    o = run_main(["simulate", "--N", "200000", "--pressure", "1", "--out", path, "--quiet"], capsys, out_dir,
                 limit=30, trace_memory=True)
    assert_refused(o, "--out")
    assert o.peak < REFUSAL_MEMORY


@pytest.mark.parametrize("verb", ["sweep", "reproduce"])
def test_sweep_and_reproduce_out_onto_a_file_or_device(verb, data_dir, out_dir, capsys):
    extra = ["--pressures", "1", "--seeds", "1"] if verb == "sweep" else []
    for target in (data_dir / "odd.npz", "/dev/full", out_dir / "no" / "deeper" / "x\0"):
        o = run_main([verb, "--out", target, *extra, "--quiet"], capsys, out_dir, limit=30)
        assert_refused(o, "--out")


# ----------------------------------------------------------------------------------------------
# bad arguments of the long verbs (never a real run)


@pytest.mark.parametrize("argv, word", [
    (["sweep", "--out", "sw", "--pressures", "x", "--seeds", "1"], "--pressures"),
    (["sweep", "--out", "sw", "--pressures", "1,nan", "--seeds", "1"], "--pressures"),
    (["sweep", "--out", "sw", "--pressures", "-1", "--seeds", "1"], "--pressures"),
    (["sweep", "--out", "sw", "--pressures", "1", "--seeds", "1.5"], "--seeds"),
    (["sweep", "--out", "sw", "--pressures", "1", "--seeds", ""], "--seeds"),
    (["sweep", "--out", "sw", "--pressures", "1", "--seeds", "1", "--R-ratios", "0.3"], "--R-ratios"),
    (["sweep", "--out", "sw", "--pressures", "1", "--seeds", "1", "--workers", "0"], "--workers"),
    (["sweep", "--out", "sw", "--pressures", "1", "--seeds", "1", "--engine", "gromacs"], "--engine"),
    (["sweep", "--pressures", "1", "--seeds", "1"], "--out"),
    (["reproduce", "--out", "rp", "--N", "0"], "--N"),
    (["reproduce", "--out", "rp", "--seeds", "a"], "--seeds"),
    (["reproduce", "--out", "rp", "--quick", "--full"], "--full"),
    (["reproduce", "--out", "rp", "--bins", "-2"], "--bins"),
    (["derive", "--bogus"], "--bogus"),
    (["derive", "--json", "extra"], "extra"),
    (["frobnicate"], "frobnicate"),
    ([], "VERB"),
])
def test_bad_arguments_of_the_long_verbs(argv, word, out_dir, capsys):
    o = run_main(argv, capsys, out_dir, limit=30)
    assert_refused(o)
    assert word in o.err or word == "VERB", o.err


@pytest.mark.parametrize("verb", ["solve", "profile", "fit", "simulate", "derive", "sweep", "reproduce", "moduli"])
def test_help_exits_0(verb, out_dir, capsys):
    o = run_main([verb, "--help"], capsys, out_dir)
    assert o.status == 0 and o.err == "" and o.out.startswith("usage: oddgrowth " + verb)
    assert o.new_files == []


# ----------------------------------------------------------------------------------------------
# garbage, empty and truncated input files


SEEDS = ["example.npz", "example_tracks.csv", "example_wide.csv", "example_before.dump"]


def _inputs_argv(name: str, path: Path, data: Path) -> list:
    argv: list[str | Path] = [path]
    if name.endswith(".dump"):
        argv += ["--after", data / "example_after.dump", "--R", "60", "--r-out", "10", "--center", "0,0"]
    if name == "example_wide.csv":
        argv += ["--R", "60", "--r-out", "10", "--center", "0,0"]
    return [*argv, "--bins", "2", "--bootstrap", "0"]


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("damage", ["empty", "half", "one-byte", "binary", "text-garbage"])
def test_damaged_input_files(seed, damage, data_dir, out_dir, capsys):
    raw = (data_dir / seed).read_bytes()
    damaged = {"empty": b"", "half": raw[: len(raw) // 2], "one-byte": raw[:1],
               "binary": bytes(range(256)) * 4, "text-garbage": b"hello,world\n1,2,3\nx\n"}[damage]
    path = data_dir / f"damaged-{damage}-{seed}"
    path.write_bytes(damaged)
    for verb in ("profile", "fit"):
        extra = ["--null-replicates", "0", "--refits", "0"] if verb == "fit" else []
        o = run_main([verb, *_inputs_argv(seed, path, data_dir), *extra], capsys, out_dir, limit=30)
        assert_refused(o, path.name)


@FEW
@given(seed=st.sampled_from(SEEDS), cut=st.floats(0, 1), flips=st.lists(st.tuples(st.floats(0, 1), st.integers(0, 255)),
                                                                          max_size=4))
def test_mutated_input_files(seed, cut, flips, data_dir, tmp_path, capsys):
    raw = bytearray((data_dir / seed).read_bytes())
    for where, byte in flips:
        raw[min(int(where * len(raw)), len(raw) - 1)] = byte
    raw = raw[: max(int(cut * len(raw)), 0)] if cut < 0.97 else raw
    folder = tmp_path / "mutated"
    folder.mkdir(exist_ok=True)
    path = folder / f"in-{seed}"
    path.write_bytes(bytes(raw))
    o = run_main(["profile", *_inputs_argv(seed, path, data_dir), "--json"], capsys, folder, limit=30)
    assert_clean_outcome(o)
    if o.status == 0:
        json.loads(o.out)


@pytest.mark.parametrize("argv_tail, word", [
    (["--json", "--csv", "a.csv"], "--csv"),
    (["--csv", "x" * 300 + ".csv"], "--csv"),
    (["--after", "one.dump", "--after", "two.dump"], "--after"),
    (["--frames", "0"], "--frames"),
    (["--frames", "0,1,2"], "--frames"),
    (["--center", "1,2,3"], "--center"),
    (["--r-min", "-1"], "--r-min"),
    (["--r-min", "5", "--r-max", "4"], "--r-min"),
    (["--bins", "3", "--bin-width", "2"], "--bin-width"),
])
def test_profile_bad_option_combinations(argv_tail, word, data_dir, out_dir, capsys):
    o = run_main(["profile", data_dir / "odd.npz", "--bootstrap", "0", *argv_tail], capsys, out_dir)
    assert_refused(o, word)


def test_fit_plot_name_too_long(data_dir, out_dir, capsys):
    o = run_main(["fit", data_dir / "odd.npz", *QUICK_FIT, "--plot", "x" * 300 + ".png"], capsys, out_dir)
    assert_refused(o, "--plot")


@pytest.mark.parametrize("frame", ["99", "-3", "-99999999999999999999", "99999999999999999999", "1.5", "x", ""])
def test_lammps_frame_out_of_range_or_not_an_integer(frame, data_dir, out_dir, capsys):
    argv = ["profile", *_inputs_argv("example_before.dump", data_dir / "example_before.dump", data_dir),
            f"--frame={frame}"]
    o = run_main(argv, capsys, out_dir)
    assert_refused(o, "frame")


def test_missing_and_unreadable_inputs(data_dir, out_dir, capsys):
    for path in (data_dir / "absent.npz", data_dir, Path("/dev/null"), Path("-")):
        o = run_main(["profile", path, "--bootstrap", "0"], capsys, out_dir)
        assert_refused(o, str(path) if path != data_dir else "")


def test_simulate_damaged_initial_and_checkpoint(data_dir, out_dir, capsys):
    garbage = data_dir / "garbage.npz"
    garbage.write_bytes(b"PK\x03\x04 not really a zip")
    truncated = data_dir / "truncated.npz"
    truncated.write_bytes((data_dir / "odd.npz").read_bytes()[:1000])
    for initial in (garbage, truncated, data_dir / "odd.npz", data_dir / "example_wide.csv"):
        o = run_main(["simulate", "--pressure", "1", "--out", "s.npz", "--quiet", "--initial", initial], capsys,
                     out_dir, limit=30)
        assert_refused(o, "--initial")
    for damage in (b"", b"garbage", (data_dir / "odd.npz").read_bytes()):
        (out_dir / "s.npz.checkpoint.npz").write_bytes(damage)
        o = run_main(["simulate", "--N", "30", "--pressure", "1", "--out", "s.npz", "--quiet", "--resume"], capsys,
                     out_dir, limit=30)
        assert_refused(o, "checkpoint")
        (out_dir / "s.npz.checkpoint.npz").unlink()


@pytest.mark.parametrize("flag, value", [
    ("--pressure", "nan"), ("--pressure", "-1"), ("--R-ratio", "0.4"), ("--R", "-5"),
    ("--f-tol", "0"), ("--dt", "inf"), ("--fire-dt-max", "0"), ("--fire-dt-max", "-0.1"), ("--Kn", "-1"),
    ("--initial-packing-fraction", "0.59"),
    ("--initial-packing-fraction", "0.95"), ("--growth-exponent", "nan"), ("--max-iterations", "-1"),
    ("--seed", "-1"), ("--relax", "magic"), ("--checkpoint-interval", "-1"),
])
def test_simulate_bad_parameters(flag, value, out_dir, capsys):
    argv = ["simulate", "--N", "30", "--pressure", "1", "--out", "s.npz", "--quiet"]
    if flag in argv:
        argv[argv.index(flag) + 1] = value
    else:
        argv += [f"{flag}={value}"]
    o = run_main(argv, capsys, out_dir, limit=60)
    if flag == "--initial-packing-fraction" and value == "0.59":
        assert_clean_outcome(o, allow_3=True, expected_files=["s.npz"])  # dense but legal: a result or a refusal
    else:
        assert_refused(o, flag)


SIMULATE_FLOATS = ["--pressure", "--R-ratio", "--R", "--f-tol", "--growth-exponent", "--Kn", "--gamma-n", "--dt",
                   "--fire-dt-max", "--drag", "--pressure-rtol", "--initial-packing-fraction", "--checkpoint-interval",
                   "--progress-interval"]


#: an interval of inf seconds is a legitimate "never"
SIMULATE_BAD_VALUES = [(flag, value) for flag in SIMULATE_FLOATS for value in ("nan", "inf", "x")
                       if not (flag.endswith("-interval") and value == "inf")
                       and not (flag == "--progress-interval" and value == "nan")]


@pytest.mark.parametrize("flag, value", SIMULATE_BAD_VALUES)
def test_simulate_non_finite_values_refused_before_simulating(flag, value, out_dir, capsys, no_work):
    # a value that is not refused up front starts the simulation, which fails the test (no_work)
    argv = ["simulate", "--N", "200000", "--pressure", "1", "--out", "s.npz", "--quiet"]
    if flag == "--R":
        argv += ["--R", "1"]  # --R and --R-ratio are exclusive: replace the default R-ratio route
    options = dict(zip(argv[1::2], argv[2::2]))
    options[flag] = value
    o = run_main(["simulate", "--quiet", *(f"{k}={v}" for k, v in options.items() if k != "--quiet")], capsys,
                 out_dir, limit=30, trace_memory=True)
    assert_refused(o, flag)
    assert o.peak < REFUSAL_MEMORY


def test_simulate_small_run_leaves_only_its_output(out_dir, capsys):
    o = run_main(["simulate", "--N", "30", "--pressure", "1", "--out", "s.npz", "--quiet", "--json"], capsys, out_dir)
    assert_clean_outcome(o, allow_3=True, expected_files=["s.npz"])
    assert (out_dir / "s.npz").exists()
    assert json.loads(o.out)["N"] == 30


# ----------------------------------------------------------------------------------------------
# inputs that claim too much: sizes in headers, negative counts, huge coordinates


def test_lammps_negative_atom_count_is_refused(data_dir, out_dir, capsys):
    text = (data_dir / "example_before.dump").read_text()
    assert "NUMBER OF ATOMS\n40\n" in text
    path = data_dir / "negative_atoms.dump"
    path.write_text(text.replace("NUMBER OF ATOMS\n40\n", "NUMBER OF ATOMS\n-9\n"))
    o = run_main(["profile", path, "--after", data_dir / "example_after.dump", "--bootstrap", "0"], capsys, out_dir,
                 limit=30)
    assert_refused(o, path.name, "-9")


def test_npz_header_claiming_1e11_rows_is_refused_before_allocation(data_dir, out_dir, capsys):
    import zipfile

    source = data_dir / "odd.npz"
    path = data_dir / "claims_1e11_rows.npz"
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(path, "w") as zout:
        for name in zin.namelist():
            raw = zin.read(name)
            if name == "positions_before.npy":
                header_len = int.from_bytes(raw[8:10], "little")
                header = raw[10:10 + header_len].replace(b"(3000, 2)", b"(100000000000, 2)").rstrip(b" \n")
                assert b"100000000000" in header
                raw = raw[:10] + header + b" " * (header_len - len(header) - 1) + b"\n" + raw[10 + header_len:]
            zout.writestr(name, raw)
    o = run_main(["profile", path, "--bootstrap", "0"], capsys, out_dir, trace_memory=True)
    assert_refused(o, path.name, "positions_before")
    assert o.peak < REFUSAL_MEMORY, o.peak


@pytest.mark.parametrize("verb", ["profile", "fit"])
def test_positions_times_1e300_is_one_line(verb, data_dir, out_dir, capsys):
    with np.load(data_dir / "odd.npz") as z:
        arrays = dict(z)
    path = data_dir / "times_1e300.npz"
    np.savez(path, **{**arrays, "positions_before": arrays["positions_before"] * 1e300,
                      "positions_after": arrays["positions_after"] * 1e300})
    o = run_main([verb, path, *QUICK_FIT[:2]], capsys, out_dir)
    assert_refused(o, path.name)
    assert o.err.count(path.name) == 1 and "RuntimeWarning" not in o.err, o.err


# ----------------------------------------------------------------------------------------------
# data with no signal


def test_pure_noise_is_never_chiral(data_dir, out_dir, capsys):
    o = run_main(["fit", data_dir / "scrambled.npz", *QUICK_FIT, "--json"], capsys, out_dir)
    assert_clean_outcome(o)
    if o.status == 0:
        doc = json.loads(o.out)
        assert not doc["chirality"]["chiral"] and doc["model"] != "odd", (doc["model"], doc["warnings"])


# ----------------------------------------------------------------------------------------------
# real processes: a closed output pipe, an interrupt


def _spawn(args, **kwargs):
    # SIGINT restored in the child: a shell without job control starts background jobs with it ignored
    return subprocess.Popen([sys.executable, "-m", "oddgrowth", *map(str, args)], cwd=HERE, stderr=subprocess.PIPE,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL), **kwargs)


def test_closed_stdout_pipe_is_quiet(data_dir, tmp_path):
    # `oddgrowth fit ... | head -1`, made deterministic: the reader is gone before the first byte
    # (with a real `head`, the table may fit in the pipe buffer before head exits, and nothing is tested)
    read_end, write_end = os.pipe()
    os.close(read_end)
    proc = _spawn(["fit", data_dir / "odd.npz", *QUICK_FIT], stdout=write_end)
    os.close(write_end)
    _, err = proc.communicate(timeout=120)
    text = err.decode()
    assert "Broken pipe" not in text and "Traceback" not in text, text
    assert proc.returncode in (0, 141, -signal.SIGPIPE), (proc.returncode, text)


def test_interrupt_while_simulating_is_one_line(out_dir):
    """Ctrl-C in the middle of the compression: one line, exit 130, only the checkpoint left.

    The signal is sent at an event of the run, not after a time (the old version waited for the first checkpoint
    with a sleep loop, and a run fast enough to finish first would not have been interrupted at all): the driver
    (tests/_simulate_driver.py) sends SIGINT right after the checkpoint of the barostat's 20th step."""
    out = out_dir / "s.npz"
    checkpoint = out_dir / "s.npz.checkpoint.npz"
    spec = {"signal": "SIGINT", "at": "checkpoint", "phase": "compress", "kind": "barostat", "iteration": 20}
    proc = subprocess.run([sys.executable, str(HERE / "_simulate_driver.py"), json.dumps(spec), "simulate", "--N", "30",
                           "--pressure", "1", "--out", str(out), "--quiet", "--checkpoint-interval", "0"], cwd=HERE,
                          capture_output=True, timeout=300)
    text = proc.stderr.decode()
    assert "Traceback" not in text, text
    assert proc.returncode == 130, (proc.returncode, text)
    assert len(text.splitlines()) == 1 and "interrupted" in text and "--resume" in text, text
    assert proc.stdout == b""
    assert sorted(p.name for p in out_dir.iterdir()) == [checkpoint.name]
