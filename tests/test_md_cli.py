"""``oddgrowth simulate`` (cli/simulate.py)."""

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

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
        assert float(f["drag"]) == 0.0  # the numpy engine's default (the LAMMPS engine's: tests/test_md_lammps.py)
        assert summary["pressure_before"] == float(f["pressure_before"])
    assert captured.err == ""


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--N", "1", "--pressure", "1"], "--N=1 must be an integer in [2, 2000000]"),
        (["--N", "10", "--pressure", "-1"], "--pressure=-1.0 must be > 0"),
        (["--N", "10", "--pressure", "1", "--f-tol", "0"], "--f-tol=0.0 must be > 0"),
        (["--N", "100", "--pressure", "1", "--R", "1"], "--R=1.0 must be > r_out/2"),
        (["--N", "10"], "--pressure is required"),
        (["--N", "10", "--pressure", "1", "--relax", "bfgs"], "invalid choice"),
        (["--N", "10", "--pressure", "1e300"], "--pressure=1e+300 must be <= 0.03 Kn = 60"),
        (["--N", "10", "--pressure", "1", "--progress-interval", "nan"], "--progress-interval=nan must be a finite"),
        (["--N", "10", "--pressure", "1", "--checkpoint-interval", "-1"], "--checkpoint-interval=-1.0 must be"),
        (["--N", "10", "--pressure", "1", "--drag", "-0.1"], "--drag=-0.1 must be >= 0"),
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
    code = main(["simulate", "--N", "60", "--pressure", "0.5", "--seed", "1", "--relax", "fire",
                 "--out", str(tmp_path / "p.npz")])
    err = capsys.readouterr().err.splitlines()
    assert code == 0
    assert err and all(line.startswith("oddgrowth simulate: ") for line in err)
    assert err[0].startswith("oddgrowth simulate: placed 60 disks")
    assert any(line.startswith("oddgrowth simulate: compress (barostat): converged after") for line in err)
    assert any(line.startswith("oddgrowth simulate: grow: R") for line in err)


def _one_line_error(capsys, argv):
    code = main(["simulate", *argv])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("oddgrowth: error:") and "Traceback" not in err
    return err


def test_damaged_initial_file_is_one_line_naming_it(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"\x93NUMPY garbage" * 20)
    err = _one_line_error(capsys, ["--initial", str(bad), "--out", str(tmp_path / "x.npz")])
    assert f"--initial='{bad}'" in err and "allow_pickle" not in err


def test_unplaceable_initial_packing_fraction(tmp_path, capsys):
    err = _one_line_error(capsys, ["--N", "60", "--pressure", "0.5", "--initial-packing-fraction", "0.59",
                                   "--out", str(tmp_path / "x.npz"), "--quiet"])
    assert "--initial-packing-fraction=0.59" in err and "random placement placed only" in err
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("target", ["directory", "/dev/null", "missing/x.npz", "empty", "/proc/x.npz", "/sys/x.npz"])
def test_out_target_refused_before_the_simulation(tmp_path, capsys, no_work, target):
    """Every unusable --out is one line naming --out before any work; a folder that os.access calls writable
    but where no file can be made (/proc, the read-only /sys, even for root) is found by creating a file there."""
    out = {"directory": str(tmp_path), "/dev/null": "/dev/null", "missing/x.npz": str(tmp_path / "missing" / "x.npz"),
           "empty": "", "/proc/x.npz": "/proc/x.npz", "/sys/x.npz": "/sys/x.npz"}[target]
    err = _one_line_error(capsys, ["--N", "200000", "--pressure", "0.5", "--out", out, "--quiet"])
    assert err.startswith("oddgrowth: error: --out") and "Errno" not in err, err
    assert any(word in err for word in ("directory", "not a regular file", "does not exist", "is empty",
                                        "is not writable")), err
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def packing_file(tmp_path_factory):
    """A relaxed packing (an output of simulate) to start from."""
    from oddgrowth.numerics.md import protocol
    from oddgrowth.numerics.md.parameters import SimulationParameters

    path = tmp_path_factory.mktemp("packing") / "pack.npz"
    protocol.simulate(SimulationParameters(N=40, pressure=0.5, seed=1, relax="fire"), path, checkpoint_interval=None)
    return path


def _files(folder):
    return sorted(p.name for p in folder.iterdir())


@pytest.mark.parametrize("how", ["same path", "hard link", "symbolic link"])
def test_out_that_is_the_initial_file_is_refused(tmp_path, capsys, no_work, packing_file, how):
    pack = tmp_path / "pack.npz"
    pack.write_bytes(packing_file.read_bytes())
    before = pack.read_bytes()
    out = {"same path": pack, "hard link": tmp_path / "hard.npz", "symbolic link": tmp_path / "soft.npz"}[how]
    if how == "hard link":
        os.link(pack, out)
    elif how == "symbolic link":
        out.symlink_to(pack)
    err = _one_line_error(capsys, ["--initial", str(pack), "--out", str(out), "--quiet"])
    assert f"--out='{out}': is the initial file '{pack}'; it would be overwritten" in err
    assert pack.read_bytes() == before and _files(tmp_path) == sorted({"pack.npz", out.name})


def test_out_that_is_a_checkpoint_is_refused(tmp_path, capsys, no_work, packing_file):
    """--out naming another run's checkpoint (by its reserved name, or a checkpoint under another name), and an
    --out whose own checkpoint would be the --initial file: one line, nothing written."""
    from oddgrowth.numerics.md import checkpoint, parameters

    other = tmp_path / "other.npz.checkpoint.npz"
    state = checkpoint.RunState(parameters.SimulationParameters(N=40, pressure=0.5))
    checkpoint.save_checkpoint(other, state)
    renamed = tmp_path / "renamed.npz"
    renamed.write_bytes(other.read_bytes())
    lammps = tmp_path / "a.npz.checkpoint.npz.lammps.npz"
    contents = {p.name: p.read_bytes() for p in (other, renamed)}
    cases = [
        (["--N", "40", "--pressure", "0.5", "--out", str(other)], "names ending in '.checkpoint.npz' are reserved"),
        (["--N", "40", "--pressure", "0.5", "--out", str(lammps)],
         "names ending in '.checkpoint.npz.lammps.npz' are reserved"),
        (["--N", "40", "--pressure", "0.5", "--out", str(renamed)], "is the checkpoint of a run"),
    ]
    initial = tmp_path / "b.npz.checkpoint.npz"  # a packing someone named like a checkpoint
    initial.write_bytes(packing_file.read_bytes())
    contents[initial.name] = initial.read_bytes()
    cases.append((["--initial", str(initial), "--out", str(tmp_path / "b.npz")],
                  f"its checkpoint '{initial}' is the initial file"))
    for argv, match in cases:
        err = _one_line_error(capsys, [*argv, "--quiet"])
        assert "--out=" in err and match in err, err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == contents


def test_initial_packing_outside_its_container_is_refused(tmp_path, capsys, no_work, packing_file):
    """Every disk 100 units outside the container: was dragged inside (P 3.33 for a target of 2), exit 0."""
    with np.load(packing_file) as f:
        positions, radii, rc = f["positions_before"], f["radii_before"], float(f["r_out"])
    unit = positions / np.hypot(positions[:, 0], positions[:, 1])[:, None]
    outside = tmp_path / "outside.npz"
    np.savez(outside, positions=unit * (rc + 100.0), radii=radii, container_radius=rc)
    one = tmp_path / "one.npz"  # a single disk just beyond the wall
    moved = positions.copy()
    moved[7] = unit[7] * rc * (1.0 + 1e-6)
    np.savez(one, positions=moved, radii=radii, container_radius=rc)
    for path, count in ((outside, len(radii)), (one, 1)):
        err = _one_line_error(capsys, ["--initial", str(path), "--pressure", "2", "--out", str(tmp_path / "x.npz"),
                                       "--quiet"])
        assert f"--initial='{path}': {count} of {len(radii)} disk centres lie outside the container" in err, err
        assert "beyond the wall" in err and "relative tolerance 1e-09" in err
    assert _files(tmp_path) == ["one.npz", "outside.npz"]


def test_coincident_disk_centres_are_refused(tmp_path, capsys, no_work, packing_file):
    """Two coincident centres: ZeroDivisionError in the compiled kernel (checkpoint left), NaN forces spinning for
    minutes in the numpy kernel; now refused when the file is read (the kernels: tests/test_md_forces.py)."""
    with np.load(packing_file) as f:
        positions, radii, rc = f["positions_before"], f["radii_before"], float(f["r_out"])
    for name, offset in (("same.npz", 0.0), ("nearly.npz", 1e-9)):
        moved = positions.copy()
        moved[5] = moved[3] + offset
        path = tmp_path / name
        np.savez(path, positions=moved, radii=radii, container_radius=rc)
        err = _one_line_error(capsys, ["--initial", str(path), "--out", str(tmp_path / "x.npz"), "--quiet"])
        assert f"--initial='{path}': 1 pairs of disks have coincident centres (first: disks 3 and 5" in err, err
    assert _files(tmp_path) == ["nearly.npz", "same.npz"]


def test_initial_that_is_not_a_regular_file_is_refused(tmp_path, capsys, no_work):
    from _md_systems import call_unless_blocked_on

    fifo = tmp_path / "pack.npz"
    os.mkfifo(fifo)  # reading it would block until a writer comes, i.e. forever
    err = call_unless_blocked_on(fifo, lambda: _one_line_error(capsys, ["--initial", str(fifo), "--out",
                                                                        str(tmp_path / "x.npz"), "--quiet"]))
    assert f"--initial='{fifo}': is not a regular file" in err


@pytest.mark.parametrize("pressure", ["1e-12", "1e-300", "9e-5"])
def test_pressure_below_what_f_tol_resolves_is_refused(tmp_path, capsys, no_work, pressure):
    """--pressure 1e-12 sat at P = 0 for 2e6 iterations; the bound (mean contact force >= 100 f_tol, P >= 9.34e-5
    at the default f_tol) is checked before any work, and the error says how to go lower."""
    err = _one_line_error(capsys, ["--N", "40", "--pressure", pressure, "--out", str(tmp_path / "x.npz")])
    assert f"--pressure={float(pressure)!r} is below what --f-tol=1e-06 can resolve" in err
    assert "pressure >= 9.34e-05" in err and "lower f_tol: --f-tol=" in err
    assert list(tmp_path.iterdir()) == []


def test_every_pressure_of_the_paper_is_valid_at_the_default_f_tol():
    from oddgrowth.numerics.md.parameters import MAX_PRESSURE_OVER_KN, SimulationParameters, lowest_pressure

    for pressure in (0.005, 0.02, 0.2, 2.0, MAX_PRESSURE_OVER_KN * 2000.0):
        SimulationParameters(N=100, pressure=pressure)
    assert lowest_pressure(1e-6) < 0.005 / 50  # the paper's lowest pressure is far inside the range
    SimulationParameters(N=100, pressure=1e-6, f_tol=1e-8)  # lower f_tol, lower pressures
    assert "9.34e-5" in build_parser_help().replace("\n", " ").replace("  ", " ")


@pytest.mark.parametrize("seed", [str(2**63), str(10**30)])
def test_seed_beyond_int64_is_refused_before_the_run(tmp_path, capsys, no_work, seed):
    """--seed 2**63 ran the whole simulation, then failed writing the NPZ and left a checkpoint."""
    err = _one_line_error(capsys, ["--N", "40", "--pressure", "0.5", "--seed", seed, "--out", str(tmp_path / "x.npz")])
    assert f"--seed={seed} must be an integer in [0, 2**63 - 1 = 9223372036854775807]" in err
    assert list(tmp_path.iterdir()) == []


def test_largest_seed_is_written(tmp_path, capsys):
    out = tmp_path / "x.npz"
    assert main(["simulate", "--N", "12", "--pressure", "0.5", "--seed", str(2**63 - 1), "--out", str(out),
                 "--quiet"]) == 0
    with np.load(out) as f:
        assert int(f["seed"]) == 2**63 - 1
    assert _files(tmp_path) == ["x.npz"]


def test_summary_names_the_engine_of_each_phase(tmp_path, capsys):
    """The summary table gives the engine that jammed the packing and the one that relaxed it after growth."""
    assert main(["simulate", "--N", "12", "--pressure", "0.5", "--out", str(tmp_path / "x.npz"), "--quiet"]) == 0
    rows = [line for line in capsys.readouterr().out.splitlines() if line.startswith("engine compress / relax")]
    assert [row.split("  ")[-1] for row in rows] == ["numpy / numpy"]


def test_a_run_from_an_initial_file_says_it_read_the_disks(tmp_path, capsys):
    first, second = tmp_path / "a.npz", tmp_path / "b.npz"
    assert main(["simulate", "--N", "12", "--pressure", "0.5", "--out", str(first), "--quiet"]) == 0
    capsys.readouterr()
    assert main(["simulate", "--initial", str(first), "--out", str(second)]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("oddgrowth simulate: read 12 disks in a container"), err[0]


@pytest.mark.parametrize("n", ["2", "3"])
def test_two_and_three_disks_are_simulated(tmp_path, capsys, n):
    """--N 2 and 3 are in the documented range; they failed in the barostat and left the checkpoint."""
    out = tmp_path / "x.npz"
    code = main(["simulate", "--N", n, "--pressure", "0.5", "--out", str(out), "--json", "--quiet"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    assert json.loads(captured.out)["N"] == int(n) and _files(tmp_path) == ["x.npz"]


@pytest.mark.parametrize("argv, match", [
    (["--N", "20", "--R", "1.38"], "--R=1.38 must be > r_out/2 = 1.775 for the largest container"),
    (["--N", "20", "--growth-exponent", "300"], "--growth-exponent=300.0 with --R-ratio=6.0: the growth factors"),
    (["--N", "20", "--growth-exponent", "-1e6"], "must lie within [1/2, 2]"),
    (["--N", "20", "--R-ratio", "0.51"], "--growth-exponent=0.5 with --R-ratio=0.51"),
    (["--N", "15000", "--R", "40"], "--R=40.0 must be > r_out/2 = 48.61"),
    (["--N", "20", "--relax", "damped", "--dt", "0.2"], "--dt=0.2 is above the stable step of damped dynamics"),
])
def test_growth_that_cannot_be_done_is_refused_before_the_run(tmp_path, capsys, no_work, argv, match):
    """An --R just above the nominal r_out/2 (N = 20: 1.37) passed the check and failed at the growth, after the
    compression (the compressed container was 2.85), leaving the checkpoint; so did growth exponents whose factors
    make zero, infinite or container-sized radii, and a damped-dynamics step above the stability limit (a cryptic
    cKDTree overflow once the centres had diverged)."""
    err = _one_line_error(capsys, [*argv, "--pressure", "0.5", "--out", str(tmp_path / "x.npz")])
    assert match in err, err
    assert list(tmp_path.iterdir()) == []


def test_r_is_checked_against_the_initial_container_when_it_is_grown_as_is(tmp_path, capsys, no_work, packing_file):
    with np.load(packing_file) as f:
        rc = float(f["r_out"])
    err = _one_line_error(capsys, ["--initial", str(packing_file), "--R", repr(0.5 * rc * (1.0 - 1e-6)),
                                   "--out", str(tmp_path / "x.npz")])
    assert f"r_out/2 = {rc / 2:.4g} for the container (r_out = {rc:.4g})" in err, err
    assert list(tmp_path.iterdir()) == []


def test_n_is_bounded_before_any_allocation(tmp_path, capsys):
    err = _one_line_error(capsys, ["--N", "1000000000", "--pressure", "0.5", "--out", str(tmp_path / "x.npz")])
    assert "--N=1000000000 must be an integer in [2, 2000000]" in err
    help_text = build_parser_help()
    assert "2000000" in help_text


def build_parser_help():
    from oddgrowth.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return sub.choices["simulate"].format_help()


#: the driver that sends a run a signal at an event of its own, not after a time (tests/_simulate_driver.py)
DRIVER = Path(__file__).resolve().parent / "_simulate_driver.py"
#: the run the signal tests interrupt (small: every phase is reached in a fraction of a second)
SIGNAL_RUN = dict(N=30, pressure=0.5, seed=3, relax="fire")
SIGNAL_ARGV = ["simulate", "--N", "30", "--pressure", "0.5", "--seed", "3", "--relax", "fire", "--quiet"]
MD = "oddgrowth.numerics.md"
#: phase -> (the event the signal is sent at, the checkpoint's phase then: None = no checkpoint yet)
SIGNAL_EVENTS = {
    "place": ({"at": "call", "target": f"{MD}.packing:place_random"}, None),
    "compile": ({"at": "call", "target": f"{MD}.jit:_warm_up"}, "compress"),  # numba compiles (or loads) its loops
    "compress": ({"at": "checkpoint", "phase": "compress", "kind": "barostat", "iteration": 20}, "compress"),
    "grow": ({"at": "call", "target": f"{MD}.growth:grow"}, "grow"),
    "relax": ({"at": "checkpoint", "phase": "relax", "kind": "fire", "iteration": 20}, "relax"),
    "save": ({"at": "call", "target": f"{MD}.protocol:write_npz_atomic"}, "relax"),
    "initial_relax": ({"at": "call", "target": f"{MD}.protocol:relax_phase"}, "initial_relax"),
}
#: SIGTERM in every phase with both kernels (numpy compiles nothing); SIGINT, the same path, in three of them
SIGNAL_CASES = [("SIGTERM", kernel, phase) for kernel in ("numpy", "numba") for phase in SIGNAL_EVENTS
                if not (phase == "compile" and kernel == "numpy")] + \
               [("SIGINT", "numba", phase) for phase in ("place", "compile", "compress")]


@pytest.fixture(scope="module")
def signal_references(tmp_path_factory):
    """The uninterrupted runs the interrupted ones must end as: from a placement, and from an initial file."""
    from oddgrowth.numerics.md import protocol
    from oddgrowth.numerics.md.parameters import SimulationParameters

    folder = tmp_path_factory.mktemp("references")
    plain = folder / "plain.npz"
    protocol.simulate(SimulationParameters(**SIGNAL_RUN), plain, checkpoint_interval=None)
    initial = folder / "initial.npz"
    with np.load(plain) as f:  # an unrelaxed packing (the grown radii), so that the initial relaxation has work
        np.savez(initial, positions=f["positions_before"], radii=f["radii_after"], container_radius=f["r_out"])
    from_initial = folder / "from_initial.npz"
    protocol.simulate(SimulationParameters(**{**SIGNAL_RUN, "pressure": None}), from_initial, initial=initial,
                      checkpoint_interval=None)
    return {"plain": plain, "initial": initial, "from_initial": from_initial}


@pytest.mark.parametrize("sig, kernel, phase", SIGNAL_CASES, ids=["-".join(c) for c in SIGNAL_CASES])
def test_sigterm_and_sigint_in_every_phase_keep_the_checkpoint(tmp_path, signal_references, sig, kernel, phase):
    """SIGTERM is handled as SIGINT in every phase, with either kernel: the checkpoint of the last consistent state
    is kept, one line ``terminated; checkpoint ... kept: rerun with --resume`` (``interrupted`` for SIGINT), exit
    143 (130), no output or temporary file; resumed, the run ends bitwise as an uninterrupted one.  The signal is
    sent at an event of the run (tests/_simulate_driver.py), so the test does not depend on the machine's speed.
    While numba compiles, both signals are held until it is done (jit.interrupts_deferred): the compilation
    returns, then the run stops."""
    from oddgrowth.numerics.md import checkpoint, protocol
    from oddgrowth.numerics.md.parameters import SimulationParameters

    if kernel == "numba":
        assert importlib.util.find_spec("numba"), "the test extras include numba: pip install '.[test,lammps,fast]'"
    event, saved_phase = SIGNAL_EVENTS[phase]
    out = tmp_path / "run.npz"
    events = tmp_path.parent / f"{tmp_path.name}.events"  # outside the run's folder, whose files are checked
    argv = [*SIGNAL_ARGV, "--out", str(out)]
    if phase == "initial_relax":
        argv = [a for a in argv if a not in ("--pressure", "0.5")] + ["--initial", str(signal_references["initial"])]
    if event["at"] == "checkpoint":
        argv += ["--checkpoint-interval", "0"]
    spec = {**event, "signal": sig, "events": str(events)}
    proc = subprocess.run([sys.executable, str(DRIVER), json.dumps(spec), *argv], cwd=tmp_path, timeout=300,
                          capture_output=True, text=True, env={**os.environ, "ODDGROWTH_KERNEL": kernel})
    word, status = ("terminated", 143) if sig == "SIGTERM" else ("interrupted", 130)
    ckpt = checkpoint.default_checkpoint_path(out)
    kept = (f"; checkpoint {ckpt} kept: rerun with --resume" if saved_phase is not None else
            "; no checkpoint was written yet, so there is nothing to resume: rerun the same command to start again")
    assert (proc.returncode, proc.stderr, proc.stdout) == (status, f"oddgrowth: {word}{kept}\n", "")
    assert sorted(os.listdir(tmp_path)) == ([os.path.basename(ckpt)] if saved_phase else [])
    expected_events = ["signal", "returned"] if phase == "compile" else ["signal"]  # held until compiled
    assert events.read_text().split() == expected_events
    if saved_phase is None:
        return
    initial = signal_references["initial"] if phase == "initial_relax" else None
    params = SimulationParameters(**{**SIGNAL_RUN, "pressure": None if initial else 0.5})
    if initial is not None:
        params = protocol._with_initial_step(params, initial, *protocol.load_initial(initial))
    from oddgrowth.numerics.md.initial import file_sha256

    state = checkpoint.load_checkpoint(ckpt, params, file_sha256(initial) if initial else "")
    assert state.phase == saved_phase
    protocol.simulate(params, out, resume=True, initial=initial, checkpoint_interval=None)
    reference = signal_references["from_initial" if initial else "plain"]
    with np.load(reference) as a, np.load(out) as b:
        for key in ("positions_before", "positions_after", "radii_after", "r_out", "pressure_after"):
            assert np.array_equal(a[key], b[key]), key
    assert sorted(os.listdir(tmp_path)) == ["run.npz"]


@pytest.mark.parametrize("checkpointed", [False, True])
def test_an_interrupt_before_the_run_says_whether_there_is_a_checkpoint(tmp_path, monkeypatch, capsys, checkpointed):
    """Issue 32: simulate named ``--resume`` only for an interrupt inside the run with a checkpoint written; one
    before the run (its arguments checked, the MD imported) said just ``oddgrowth: interrupted``, and one before
    the first checkpoint said nothing of what to do.  Now the line says which: resume, or nothing to resume."""
    import oddgrowth.cli.simulate as cli_simulate

    out = tmp_path / "run.npz"
    checkpoint = tmp_path / "run.npz.checkpoint.npz"
    if checkpointed:
        checkpoint.write_bytes(b"")  # an earlier interrupted run's

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_simulate, "growth_options", interrupted)
    assert main(["simulate", "--N", "30", "--pressure", "0.5", "--out", str(out), "--quiet"]) == 130
    assert capsys.readouterr().err == ("oddgrowth: interrupted" + (
        f"; checkpoint {checkpoint} kept: rerun with --resume\n" if checkpointed else
        "; no checkpoint was written yet, so there is nothing to resume: rerun the same command to start again\n"))
    assert sorted(p.name for p in tmp_path.iterdir()) == ([checkpoint.name] if checkpointed else [])


def test_out_must_be_an_npz(tmp_path, capsys):
    for name in ("run.txt", "run"):
        err = _one_line_error(capsys, ["--N", "10", "--pressure", "1", "--out", str(tmp_path / name)])
        assert "the file type must be one of .npz" in err
    assert list(tmp_path.iterdir()) == []


def test_initial_at_another_pressure_is_compressed(tmp_path, capsys):
    first = tmp_path / "p05.npz"
    assert main(["simulate", "--N", "60", "--pressure", "0.5", "--seed", "2", "--relax", "fire", "--out", str(first),
                 "--quiet"]) == 0
    capsys.readouterr()
    out = tmp_path / "p02.npz"
    code = main(["simulate", "--initial", str(first), "--pressure", "0.2", "--relax", "fire", "--out", str(out),
                 "--json", "--progress-interval", "0"])
    captured = capsys.readouterr()
    assert code == 0
    summary = json.loads(captured.out)
    assert summary["initial_compressed"] is True and abs(summary["pressure_before"] - 0.2) <= 1e-2 * 0.2
    assert "compressing it to the target" in captured.err


def test_first_packing_fraction_is_checked(tmp_path, capsys):
    code = main(["simulate", "--N", "10", "--pressure", "1", "--first-packing-fraction", "1.5",
                 "--out", str(tmp_path / "x.npz")])
    err = capsys.readouterr().err
    assert code == 2 and "--first-packing-fraction=1.5 is outside (0, 1)" in err


@pytest.mark.parametrize("preset, expected", [(None, "1"), ("3", "3")])
def test_md_verbs_run_with_one_blas_thread_unless_the_user_says(preset, expected, tmp_path, monkeypatch):
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        monkeypatch.setenv(name, "0")  # recorded, so that teardown restores the original environment
        monkeypatch.delenv(name)
    if preset is not None:
        monkeypatch.setenv("OPENBLAS_NUM_THREADS", preset)
    code = main(["simulate", "--N", "12", "--pressure", "1", "--out", str(tmp_path / "t.npz"), "--quiet"])
    assert code == 0
    assert os.environ["OPENBLAS_NUM_THREADS"] == expected and os.environ["OMP_NUM_THREADS"] == "1"


# --- the growth fields of simulate (issue 28) -----------------------------------------------------------------

#: the tiny packing of the field runs (N = 60 is compressed and relaxed in about a second)
TINY = ["--N", "60", "--pressure", "0.5", "--seed", "1", "--quiet"]
#: flags of every field at N = 60 (r_out ~ 4.8: a bump of width 1.5, an inclusion of radius 1.2 holding a few disks)
FIELD_ARGV = {
    "sphere": [],
    "scaled": ["--amplitude", "0.25"],
    "gaussian": ["--growth", "gaussian", "--amplitude", "0.01", "--width", "1.5"],
    "inclusion": ["--growth", "inclusion", "--r-in", "1.2", "--delta", "0.012"],
}


@pytest.fixture(scope="module")
def field_runs(tmp_path_factory):
    """One N = 60 run per field from the same placement (seed 1), and the paper's field with --growth sphere."""
    folder = tmp_path_factory.mktemp("fields")
    runs = {}
    for name, argv in {**FIELD_ARGV, "explicit": ["--growth", "sphere"]}.items():
        out = folder / f"{name}.npz"
        assert main(["simulate", *TINY, "--out", str(out), *argv]) == 0
        runs[name] = out
    return runs


def test_growth_sphere_is_bitwise_the_default_run(field_runs):
    """``--growth sphere`` without --amplitude is the paper's field: the file of the run without it, to the bit
    (wall times aside), its parameters_json included."""
    with np.load(field_runs["sphere"]) as a, np.load(field_runs["explicit"]) as b:
        assert a.files == b.files
        for key in a.files:
            if not key.startswith("wall_time"):
                assert np.array_equal(a[key], b[key]), key
        assert "growth" not in json.loads(str(a["parameters_json"]))


@pytest.mark.parametrize("name", list(FIELD_ARGV))
def test_every_field_runs_end_to_end_and_the_file_records_it(field_runs, name):
    from oddgrowth.theory.growth import field_from_json

    with np.load(field_runs[name]) as f:
        assert bool(f["converged_before"]) and bool(f["converged_after"])
        field = field_from_json(str(f["growth_json"]), float(f["r_out"]))
        assert str(f["growth"]) == field.name == {"scaled": "sphere"}.get(name, name)
        r = np.hypot(*(f["positions_before"] - f["center"]).T)
        # the factors are the field's, placed on the container radius at growth, of the centres before growth
        np.testing.assert_allclose(f["growth_factors"], field.phi(r) ** float(f["growth_exponent"]), rtol=1e-14)
        np.testing.assert_array_equal(f["radii_after"], f["radii_before"] * f["growth_factors"])
        has_radius = name in ("sphere", "scaled")
        assert np.isfinite(f["R"]) == np.isfinite(f["c"]) == np.isfinite(f["R_ratio"]) == has_radius
        if has_radius:
            assert float(f["R"]) == field.R == 6.0 * float(f["r_out"]) and float(f["c"]) == field.c
        if name == "inclusion":
            inside = r <= 1.2
            assert 1 <= inside.sum() < 10 and np.all(f["growth_factors"][~inside] == 1.0)
            np.testing.assert_allclose(f["growth_factors"][inside], 1.01, rtol=1e-15)


@pytest.mark.parametrize("argv, match", [
    (["--growth", "gaussian"], "--amplitude, --width are required with --growth gaussian"),
    (["--growth", "gaussian", "--amplitude", "0.1"], "--width is required with --growth gaussian"),
    (["--growth", "bump"], "--growth='bump' is not one of gaussian, inclusion, sphere"),
    (["--width", "3"], "--width: the sphere field has no width (its flags: --amplitude)"),
    (["--growth", "inclusion", "--r-in", "1", "--delta", "0.1", "--amplitude", "2"],
     "--amplitude: the inclusion field has no amplitude"),
    (["--growth", "inclusion", "--r-in", "2", "--delta", "0"], "--delta=0.0 must be non-zero and > -r_in = -2.0"),
    (["--growth", "inclusion", "--r-in", "2", "--delta", "0.02", "--inner", "sliding"],
     "--inner: the tangential condition at the inclusion's edge is a choice of the model that fit and profile take"),
    (["--growth", "inclusion", "--r-in", "2", "--delta", "0.02", "--R-ratio", "4"],
     "--R-ratio=4.0: the inclusion field has no sphere radius"),
    (["--growth", "gaussian", "--amplitude", "0.1", "--width", "2", "--R", "90"],
     "--R=90.0: the gaussian field has no sphere radius"),
    (["--amplitude", "0"], "--amplitude=0.0 must be non-zero"),
    (["--amplitude", "nan"], "--amplitude='nan' is not finite"),
    (["--amplitude", "x"], "--amplitude='x' is not a number"),
    (["--growth", "gaussian", "--amplitude", "30", "--width", "3"],
     "--amplitude=30.0 is outside (-2.62541, 3.71514), where phi > 0"),
    (["--growth", "gaussian", "--amplitude", "3", "--width", "2.5"],
     "--growth=gaussian (amplitude 3, width 2.5) with --growth-exponent=0.5: the growth factors phi^a span"),
    (["--growth", "inclusion", "--r-in", "40", "--delta", "0.3"],
     "--r-in=40.0 must be < r_out=4.347"),
    (["--amplitude", "-300"], "--amplitude=-300.0 is outside (-143, 144), where phi > 0"),
])
def test_growth_flags_are_checked_before_the_run(tmp_path, capsys, no_work, argv, match):
    err = _one_line_error(capsys, ["--N", "60", "--pressure", "0.5", *argv, "--out", str(tmp_path / "x.npz")])
    assert match in err, err
    assert list(tmp_path.iterdir()) == []


def test_an_inclusion_without_a_disk_is_refused_at_the_growth_leaving_nothing(tmp_path, capsys):
    """r_in smaller than any centre's distance: no disk grows; refused at the grow step (the centres are known
    only then), the checkpoint removed (it cannot be resumed with other growth parameters)."""
    err = _one_line_error(capsys, [*TINY, "--growth", "inclusion", "--r-in", "0.01", "--delta", "0.0001",
                                   "--out", str(tmp_path / "x.npz")])
    assert "--growth=inclusion (r_in 0.01, delta 0.0001, inner clamped) grows no disk" in err, err
    assert "no disk centre lies within its inner radius 0.01" in err and "the checkpoint is removed" in err
    assert list(tmp_path.iterdir()) == []


def test_initial_packings_grow_by_the_given_field(tmp_path, capsys, packing_file):
    """``--initial`` with another field: the given packing, relaxed again (zero iterations), grown by the field
    placed on its own container."""
    from oddgrowth.theory.growth import GaussianBump

    out = tmp_path / "g.npz"
    code = main(["simulate", "--initial", str(packing_file), "--growth", "gaussian", "--amplitude", "-0.01",
                 "--width", "1.0", "--relax", "fire", "--out", str(out), "--quiet", "--json"])
    summary = json.loads(capsys.readouterr().out)
    assert code == 0 and summary["growth"] == "gaussian"
    with np.load(packing_file) as p, np.load(out) as g:
        np.testing.assert_array_equal(g["positions_before"], p["positions_before"])
        np.testing.assert_array_equal(g["radii_before"], p["radii_before"])
        field = GaussianBump(-0.01, 1.0, r_out=float(p["r_out"]))
        r = np.hypot(*(p["positions_before"] - p["center"]).T)
        np.testing.assert_allclose(g["growth_factors"], field.phi(r) ** 0.5, rtol=1e-14)
        assert int(g["iterations_before"]) == 0 and np.isnan(g["R"]) and np.isnan(g["R_ratio"])


def _simulate_parser():
    import argparse

    from oddgrowth.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return parser, sub.choices["simulate"]


@pytest.mark.parametrize("engine", ["numpy", "lammps"])
def test_every_simulate_flag_default_is_the_librarys(engine):
    """Issue 29: simulate retyped the defaults of SimulationParameters.  Every flag that sets a field of it (or a
    keyword of protocol.simulate) now takes its default from there, or from the engine's declared capabilities."""
    import dataclasses
    import inspect

    from oddgrowth.cli.simulate import LibraryDefault, library_defaults
    from oddgrowth.numerics.md import protocol
    from oddgrowth.numerics.md.engines import engine_class
    from oddgrowth.numerics.md.parameters import SimulationParameters

    library = {f.name: f.default for f in dataclasses.fields(SimulationParameters)}
    keywords = {k: v.default for k, v in inspect.signature(protocol.simulate).parameters.items()}
    caps = engine_class(engine).capabilities
    by_engine = {"relax": caps.default_relax, "wall_convention": caps.default_wall_convention,
                 "drag": caps.default_drag}
    parser, simulate = _simulate_parser()
    args = library_defaults(parser.parse_args(["simulate", "--out", "x.npz", "--engine", engine]))
    checked = []
    for action in simulate._actions:
        dest = action.dest
        if (dest in library or (dest in keywords and dest != "out")) and action.nargs != 0:  # not a switch
            if action.default is None:  # None here: None there ("from the run": fire_dt_max, ...) or required
                assert library.get(dest, keywords.get(dest)) in (None, dataclasses.MISSING), dest
                continue
            assert isinstance(action.default, LibraryDefault), dest  # never a number typed in the parser
            want = engine if dest == "engine" else by_engine.get(dest, library.get(dest, keywords.get(dest)))
            got = getattr(args, dest)
            assert (got is None and dest == "R_ratio") or got == want, (dest, got, want)
            assert "%(default)s" in action.help, dest  # the help states the library's value (LibraryDefault's text)
            checked.append(dest)
    assert {"seed", "f_tol", "relax", "growth_exponent", "wall_convention", "Kn", "gamma_n", "dt", "drag",
            "pressure_rtol", "initial_packing_fraction", "compression", "first_packing_fraction", "mpi_ranks",
            "engine", "R_ratio", "checkpoint_interval", "progress_interval"} <= set(checked)


def test_a_library_default_changed_changes_the_cli(monkeypatch, capsys):
    import dataclasses

    from oddgrowth.cli.simulate import library_defaults
    from oddgrowth.numerics.md.parameters import SimulationParameters

    field = next(f for f in dataclasses.fields(SimulationParameters) if f.name == "dt")
    monkeypatch.setattr(field, "default", 0.0125)
    parser, simulate = _simulate_parser()
    assert library_defaults(parser.parse_args(["simulate", "--out", "x.npz"])).dt == 0.0125
    assert "(default 0.0125)" in " ".join(simulate.format_help().split())
