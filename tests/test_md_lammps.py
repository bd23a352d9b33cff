"""The LAMMPS engine (numerics/md/lammps_engine.py, lammps_worker.py) against the numpy engine.

Oracle: the numpy engine with the same relaxation (damped dynamics, same dt, drag and force law)
relaxing and growing the same packing.  (The numpy Newton relaxer ends in a different nearby minimum:
its d_r profile differs by ~6 % here, so it is not the oracle for a damped-dynamics engine.)
Criterion (issue 11): the angle-averaged radial displacement profiles agree within 10 %
of the numpy profile's amplitude in every bin, and both runs converge under our own force check.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from oddgrowth.analysis.data.profiles import radial_components, radial_profile
from oddgrowth.cli import main
from oddgrowth.numerics.md import lammps_engine, packing, relax
from oddgrowth.numerics.md.forces import Disks, max_particle_force, total_force
from oddgrowth.numerics.md.neighbors import build
from oddgrowth.numerics.md.parameters import LAMMPS_DRAG
from oddgrowth.numerics.md.protocol import SimulationParameters, simulate

N = 200
F_TOL = 1e-6
#: Settings shared by both engines; a little drag makes damped dynamics converge in ~5e4 steps.
R_RATIO = 3.0
COMMON = dict(N=N, pressure=None, R_ratio=R_RATIO, f_tol=F_TOL, wall_convention="lammps", drag=0.3, relax="damped")


def _require_lammps():
    """The LAMMPS extra is part of the README's test command: a missing one is a failure, not a skip."""
    import importlib.util

    assert importlib.util.find_spec("lammps") is not None, "install the test extras: pip install '.[test,lammps,fast]'"


@pytest.fixture(scope="module")
def initial(tmp_path_factory):
    """A jammed packing of N disks (P ~ 1.5): random placement squeezed to phi = 0.85 and relaxed."""
    radii = packing.radii_cycle(N, packing.PAPER_RADII)
    pos, _rc = packing.place_random(radii, 0.35, np.random.default_rng(1))
    start, disks = packing.rescale(pos, Disks(radii, _rc, wall_convention="lammps"), 0.85)
    res = relax.run("newton", start, disks, 0.1 * F_TOL)
    assert res.converged
    path = tmp_path_factory.mktemp("lammps") / "initial.npz"
    np.savez(path, positions=res.positions, radii=radii, container_radius=disks.container_radius)
    return path


@pytest.fixture(scope="module")
def numpy_run(initial, tmp_path_factory):
    out = tmp_path_factory.mktemp("numpy") / "out.npz"
    simulate(SimulationParameters(**COMMON), out, initial=initial, checkpoint_interval=None)
    return dict(np.load(out))


def _lammps_run(initial, out, ranks):
    # without --drag: the LAMMPS engine's default drag, parameters.LAMMPS_DRAG = 0.3 (COMMON's, the numpy run's)
    _require_lammps()
    code = main(["simulate", "--initial", str(initial), "--engine", "lammps", "--np", str(ranks),
                 "--R-ratio", str(R_RATIO), "--f-tol", str(F_TOL), "--out", str(out), "--quiet", "--json"])
    assert code == 0
    run = dict(np.load(out))
    assert float(run["drag"]) == COMMON["drag"] == LAMMPS_DRAG
    return run


@pytest.fixture(scope="module")
def lammps_run(initial, tmp_path_factory):
    return _lammps_run(initial, tmp_path_factory.mktemp("lammps1") / "out.npz", 1)


def test_lammps_forces_are_our_force_law(initial, tmp_path):
    """LAMMPS ``run 0`` forces (pair granular + wall/gran/region) equal ours with the 'lammps' wall convention."""
    _require_lammps()
    a = np.load(initial)
    disks = Disks(a["radii"], float(a["container_radius"]), wall_convention="lammps")
    pos = a["positions"] + np.random.default_rng(0).normal(0.0, 1e-3, a["positions"].shape)
    lammps_engine._write_data(str(tmp_path / "d.data"), pos, disks)
    np.savez(tmp_path / "in.npz", data_file=str(tmp_path / "d.data"), container_radius=disks.container_radius,
             kn=disks.kn, gamma_n=disks.gamma_n, mass=disks.mass, dt=0.01, drag=0.0, skin=0.3, f_tol=1e-6,
             v_tol=1e-9, max_iterations=0, check_every=100)
    cmd = [lammps_engine.mpiexec_path(), "-n", "1", sys.executable, "-m", "oddgrowth.numerics.md.lammps_worker",
           str(tmp_path / "in.npz"), str(tmp_path / "out.npz")]
    subprocess.run(cmd, check=True, capture_output=True, cwd=tmp_path)
    theirs = np.load(tmp_path / "out.npz")["forces"]
    ours = total_force(pos, disks, build(pos, disks.radii), damped=False)
    on_wall = np.hypot(pos[:, 0], pos[:, 1]) + disks.radii > disks.container_radius
    assert on_wall.sum() > 10 and np.abs(ours).max() > 1.0
    np.testing.assert_allclose(theirs, ours, rtol=0, atol=1e-11)
    concave = total_force(pos, Disks(a["radii"], disks.container_radius), build(pos, disks.radii), damped=False)
    assert np.abs(theirs - concave)[on_wall].max() > 1e-3  # the test can tell the wall conventions apart


def _profile(run):
    r_out = float(run["r_out"])
    parts = radial_components(run["positions_before"], run["positions_after"], run["center"], r_out)
    return radial_profile(parts, r_out, bins=6)


def _our_max_force(run):
    disks = Disks(run["radii_after"], float(run["r_out"]), float(run["Kn"]), float(run["gamma_n"]),
                  float(run["mass"]), str(run["wall_convention"]))
    pos = run["positions_after"] - run["center"]
    return max_particle_force(total_force(pos, disks, build(pos, disks.radii), damped=False))


def _check_against_numpy(lmp, ref):
    assert str(lmp["engine"]) == "lammps" and str(ref["engine"]) == "numpy"
    assert bool(lmp["converged_after"]) and bool(ref["converged_after"])
    assert _our_max_force(lmp) < F_TOL and _our_max_force(ref) < F_TOL  # our force law, recomputed here
    np.testing.assert_array_equal(lmp["positions_before"], ref["positions_before"])  # initial: already relaxed
    np.testing.assert_array_equal(lmp["radii_after"], ref["radii_after"])
    p_l, p_n = _profile(lmp), _profile(ref)
    np.testing.assert_array_equal(p_l.count, p_n.count)
    amplitude = float(np.max(np.abs(p_n.d_r)))
    assert amplitude > 1e-3  # the growth moves the disks measurably
    assert np.max(np.abs(p_l.d_r - p_n.d_r)) <= 0.1 * amplitude
    assert float(lmp["pressure_after"]) == pytest.approx(float(ref["pressure_after"]), rel=0.02)


def test_lammps_matches_numpy_engine(lammps_run, numpy_run):
    _check_against_numpy(lammps_run, numpy_run)
    assert int(lammps_run["mpi_ranks"]) == 1 and int(numpy_run["mpi_ranks"]) == 1
    assert int(lammps_run["iterations_before"]) == 0 and int(lammps_run["iterations_after"]) > 0
    assert str(lammps_run["relax_method"]) == "damped"


def test_lammps_two_mpi_ranks(initial, numpy_run, tmp_path):
    run = _lammps_run(initial, tmp_path / "out2.npz", 2)
    assert int(run["mpi_ranks"]) == 2
    _check_against_numpy(run, numpy_run)


@pytest.mark.parametrize("argv, message", [
    (["--engine", "lammps", "--np", "0"], "--np=0 must be an integer in [1, 64]"),
    (["--engine", "lammps", "--np", "65"], "--np=65 must be an integer in [1, 64]"),
    (["--engine", "numpy", "--np", "2"], "--np=2: only engine='lammps'"),
    (["--engine", "lammps", "--relax", "newton"], "the LAMMPS engine relaxes by damped dynamics"),
    (["--engine", "lammps", "--wall-convention", "concave"], "the LAMMPS engine computes the wall"),
])
def test_engine_argument_errors(argv, message, tmp_path, capsys):
    _require_lammps()
    code = main(["simulate", "--N", "20", "--pressure", "0.1", "--out", str(tmp_path / "o.npz"), *argv])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o.npz").exists()


def test_engine_bogus_is_a_usage_error(tmp_path, capsys):
    code = main(["simulate", "--N", "20", "--pressure", "0.1", "--out", str(tmp_path / "o.npz"), "--engine", "bogus"])
    err = capsys.readouterr().err
    assert code == 2 and "--engine: invalid choice: 'bogus'" in err and len(err.strip().splitlines()) == 1


def test_missing_extra_is_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setattr(lammps_engine, "available", lambda: False)
    code = main(["simulate", "--N", "20", "--pressure", "0.1", "--out", str(tmp_path / "o.npz"), "--engine", "lammps"])
    err = capsys.readouterr().err
    assert code == 2
    assert err == 'oddgrowth: error: the LAMMPS engine needs the optional extra: pip install "oddgrowth[lammps]"\n'


def test_numpy_output_has_engine_keys(numpy_run):
    params = json.loads(str(numpy_run["parameters_json"]))
    assert params["engine"] == "numpy" and params["mpi_ranks"] == 1


def test_lammps_failure_is_one_line(initial, monkeypatch, tmp_path, capsys):
    _require_lammps()
    monkeypatch.setattr(lammps_engine, "CHECK_EVERY", 0)  # an input LAMMPS refuses (fix halt every 0 steps)
    code = main(["simulate", "--initial", str(initial), "--engine", "lammps", "--R-ratio", str(R_RATIO),
                 "--out", str(tmp_path / "o.npz"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("oddgrowth: error: LAMMPS worker failed (exit ")
    assert "halt" in err and len(err.strip().splitlines()) == 1 and not (tmp_path / "o.npz").exists()


def test_lammps_a_gas_stops_as_the_numpy_engine_and_a_step_limit_is_not_converged():
    """Two overlapping disks fly apart (no drag) in a large container: both engines stop at the same step, the
    first without contact (max|F| = 0 < f_tol: the stopping rule, damped.STOPPING_RULE, bounds no speed), and a
    step limit reached while they still overlap is not converged, in both."""
    _require_lammps()
    from oddgrowth.numerics.md import damped

    disks = Disks([0.5, 0.5], container_radius=20.0, wall_convention="lammps")
    start = [[-0.45, 0.0], [0.45, 0.0]]
    theirs, ours = lammps_engine.run(start, disks, F_TOL, 300), damped.run(start, disks, F_TOL, 300)
    assert theirs.converged and ours.converged and theirs.max_force == 0.0
    assert theirs.iterations == ours.iterations < 20
    np.testing.assert_allclose(theirs.positions, ours.positions, rtol=0, atol=1e-14)
    for res in (lammps_engine.run(start, disks, F_TOL, 5), damped.run(start, disks, F_TOL, 5)):
        assert res.iterations == 5 and not res.converged and res.max_force > 1.0


def test_lammps_engine_from_a_random_placement(tmp_path):
    """The whole protocol with --engine lammps: LAMMPS jams the placement itself (the paper's stepwise compression,
    tests/test_md_lammps_compression.py) and relaxes the grown packing; the pressure before growth is on target
    within pressure_rtol."""
    _require_lammps()
    out = tmp_path / "scratch.npz"
    code = main(["simulate", "--N", "100", "--pressure", "0.5", "--seed", "2", "--engine", "lammps",
                 "--out", str(out), "--quiet"])
    assert code == 0
    with np.load(out) as run:
        assert str(run["engine"]) == "lammps" and bool(run["converged_after"])
        assert str(run["engine_compress"]) == str(run["engine_relax"]) == "lammps"
        assert abs(float(run["pressure_before"]) - 0.5) <= float(run["pressure_rtol"]) * 0.5
        assert int(run["iterations_after"]) > 0 and float(run["max_force_after"]) < F_TOL


def _squeezed(initial):
    """The jammed packing with radii 1 % larger: a relaxation of some thousand damped steps."""
    a = np.load(initial)
    return a["positions"], Disks(1.01 * a["radii"], float(a["container_radius"]), wall_convention="lammps")


def test_lammps_relaxation_resumes_from_its_progress_file(initial, tmp_path):
    """A relaxation stopped by its step limit leaves its state (positions, velocities, steps, key) in the
    progress file; a call with a larger limit continues from there (its total steps are the uninterrupted
    run's within 2 %, not limit + those) and removes the file on convergence.  A file of another relaxation
    (other key) is ignored: that run is the uninterrupted one, step for step."""
    _require_lammps()
    pos, disks = _squeezed(initial)
    whole = lammps_engine.run(pos, disks, F_TOL, drag=0.3)
    assert whole.converged and whole.iterations > 3000
    progress = tmp_path / "progress.npz"
    limit = 1000
    stopped = lammps_engine.run(pos, disks, F_TOL, limit, drag=0.3, progress=str(progress))
    assert not stopped.converged and stopped.iterations == limit
    with np.load(progress) as saved:
        assert int(saved["steps"]) == limit and str(saved["key"]) == lammps_engine.relaxation_key(
            np.asarray(pos, dtype=float), disks, F_TOL, 0.01, 0.3)
        assert np.abs(saved["velocities"]).max() > 0
        np.testing.assert_array_equal(saved["positions"], stopped.positions)
    resumed = lammps_engine.run(pos, disks, F_TOL, drag=0.3, progress=str(progress))
    assert resumed.converged and not progress.exists()
    assert abs(resumed.iterations - whole.iterations) <= 0.02 * whole.iterations
    np.testing.assert_allclose(resumed.positions, whole.positions, rtol=0, atol=1e-4)
    other = lammps_engine.run(pos, Disks(disks.radii, disks.container_radius, wall_convention="lammps", kn=disks.kn),
                              F_TOL, limit, drag=0.2, progress=str(progress))
    assert not other.converged and progress.exists()  # the file now belongs to the drag = 0.2 relaxation
    fresh = lammps_engine.run(pos, disks, F_TOL, drag=0.3, progress=str(progress))
    assert fresh.iterations == whole.iterations
    np.testing.assert_array_equal(fresh.positions, whole.positions)


def test_lammps_simulate_resumes_mid_relaxation(initial, tmp_path):
    """The protocol with --engine lammps: a step limit inside the relaxation after growth raises, keeping the
    checkpoint and the LAMMPS progress file; --resume with a larger limit continues that relaxation (the
    output counts the steps of both calls) and removes both files."""
    _require_lammps()
    from oddgrowth.numerics.md import checkpoint
    from oddgrowth.numerics.md.result import RelaxationError

    out = tmp_path / "run.npz"
    ckpt = checkpoint.default_checkpoint_path(out)
    progress = checkpoint.lammps_progress_path(ckpt)
    params = dict(COMMON, engine="lammps")
    with pytest.raises(RelaxationError, match="relax after growth"):
        simulate(SimulationParameters(**params, max_iterations=1000), out, initial=initial, checkpoint_interval=None)
    with np.load(progress) as saved:
        assert int(saved["steps"]) == 1000
    simulate(SimulationParameters(**params), out, initial=initial, resume=True, checkpoint_interval=None)
    whole = simulate(SimulationParameters(**params), tmp_path / "whole.npz", initial=initial,
                     checkpoint_interval=None)
    with np.load(out) as run:
        assert bool(run["converged_after"])
        assert abs(int(run["iterations_after"]) - whole["iterations_after"]) <= 0.02 * whole["iterations_after"]
    assert not os.path.exists(ckpt) and not os.path.exists(progress)


def test_lammps_without_drag_stops_where_the_numpy_engine_does(initial, tmp_path):
    """Issue 29: with drag 0 the LAMMPS engine ran to its step limit (a speed bound of ~1e-10 in its stop test:
    vibrations and rattlers kept moving after the forces were below f_tol) where the numpy engine stopped.  Now
    both integrate the same trajectory and stop by the same rule: the jammed packing displaced by 1e-6 (max|F| ~
    1e-4) converges in LAMMPS in the numpy engine's steps (the old code: not converged after 4,000), and so does
    the relaxation after growth (in about as many steps: see below)."""
    _require_lammps()
    a = dict(np.load(initial))
    a["positions"] = a["positions"] + np.random.default_rng(0).normal(0.0, 1e-6, a["positions"].shape)
    disks = Disks(a["radii"], float(a["container_radius"]), wall_convention="lammps")
    nlist = build(a["positions"], disks.radii)
    assert max_particle_force(total_force(a["positions"], disks, nlist, damped=False)) > 10 * F_TOL  # LAMMPS runs
    np.savez(tmp_path / "displaced.npz", **a)
    runs = {}
    for engine in ("numpy", "lammps"):
        params = SimulationParameters(**{**COMMON, "drag": 0.0, "engine": engine, "max_iterations": 200_000})
        runs[engine] = simulate(params, tmp_path / f"{engine}.npz", initial=tmp_path / "displaced.npz",
                                checkpoint_interval=None)
    assert 0 < runs["lammps"]["iterations_before"] == runs["numpy"]["iterations_before"] < 4000
    assert runs["lammps"]["converged_after"] and runs["numpy"]["converged_after"]
    # after growth: ~5e4 steps with rearrangements, over which the round-off of the two force sums grows (chaotic
    # contact changes) and the two runs end some per cent of the steps apart (measured 54,469 and 50,944)
    assert runs["lammps"]["iterations_after"] == pytest.approx(runs["numpy"]["iterations_after"], rel=0.2)


def test_lammps_progress_file_damaged_or_foreign_is_ignored(tmp_path):
    """A progress file that is not a readable NPZ of this relaxation (garbage, a truncated zip, another key, other
    shapes) gives no saved state: the relaxation starts afresh (needs no LAMMPS)."""
    n, key = 3, "k" * 64
    path = tmp_path / "progress.npz"
    good = dict(positions=np.zeros((n, 2)), velocities=np.zeros((n, 2)), steps=np.int64(5), key=np.str_(key))
    np.savez(path, **good)
    assert lammps_engine._load_progress(str(path), key, n)[2] == 5
    for damage in (b"not a zip", path.read_bytes()[:100]):
        path.write_bytes(damage)
        assert lammps_engine._load_progress(str(path), key, n) is None
    np.savez(path, **{**good, "key": np.str_("other")})
    assert lammps_engine._load_progress(str(path), key, n) is None
    np.savez(path, **{**good, "positions": np.zeros((n + 1, 2))})
    assert lammps_engine._load_progress(str(path), key, n) is None
    assert lammps_engine._load_progress(str(tmp_path / "absent.npz"), key, n) is None


def test_lammps_grows_by_any_field_as_the_numpy_engine(initial, tmp_path):
    """The growth step is the protocol's (numpy, before the LAMMPS relaxation): with a Gaussian bump both engines
    grow the same disks by the same factors, the field's on the container, and relax to the same profile."""
    _require_lammps()
    from oddgrowth.theory.growth import GaussianBump

    bump = ["--growth", "gaussian", "--amplitude", "0.05", "--width", "3"]
    out = tmp_path / "lammps.npz"
    assert main(["simulate", "--initial", str(initial), "--engine", "lammps", "--np", "1", "--f-tol", str(F_TOL),
                 "--out", str(out), "--quiet", *bump]) == 0
    lmp = dict(np.load(out))
    params = {k: v for k, v in COMMON.items() if k != "R_ratio"}
    simulate(SimulationParameters(**params, growth=GaussianBump(0.05, 3.0)), tmp_path / "numpy.npz", initial=initial,
             checkpoint_interval=None)
    ref = dict(np.load(tmp_path / "numpy.npz"))
    _check_against_numpy(lmp, ref)
    assert str(lmp["growth_json"]) == str(ref["growth_json"]) == GaussianBump(0.05, 3.0).to_json()
    field = GaussianBump(0.05, 3.0, r_out=float(lmp["r_out"]))
    r = np.hypot(*(lmp["positions_before"] - lmp["center"]).T)
    np.testing.assert_allclose(lmp["growth_factors"], field.phi(r) ** 0.5, rtol=1e-14)


#: A small system for the engine's own behaviour (progress, chunks, step cap): with SMALL_SEED its relaxations
#: take ~7,000 damped steps (~0.7 s with the mpiexec start-up) after a squeeze of its radii by 1 % or the growth at
#: R_RATIO.
N_SMALL = 60
SMALL_SEED = 2


def _small_packing(folder, seed):
    """A jammed packing of N_SMALL disks (Newton to 0.1 f_tol, LAMMPS wall convention) in ``folder/initial.npz``."""
    radii = packing.radii_cycle(N_SMALL, packing.PAPER_RADII)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    start, disks = packing.rescale(pos, Disks(radii, rc, wall_convention="lammps"), 0.85)
    res = relax.run("newton", start, disks, 0.1 * F_TOL)
    assert res.converged
    path = folder / "initial.npz"
    np.savez(path, positions=res.positions, radii=radii, container_radius=disks.container_radius)
    return path


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    return _small_packing(tmp_path_factory.mktemp("small"), SMALL_SEED)


def test_lammps_reports_progress_and_chunks_do_not_change_the_relaxation(small, monkeypatch):
    """While LAMMPS runs, ``report`` gets (iteration, total max|F|, its stop bound f_tol, max speed, no bound on it,
    and ``elastic_force``: NaN while the total force is above f_tol, the elastic force once it is below) after every
    chunk; the chunk length (here 100 against the default) and the reporting leave the trajectory bitwise the
    same: same positions, same steps, as one LAMMPS ``run``."""
    _require_lammps()
    pos, disks = _squeezed(small)
    chunk = lammps_engine.CHUNK
    plain = lammps_engine.run(pos, disks, F_TOL, drag=0.3)
    assert plain.converged and plain.iterations > 10 * lammps_engine.CHECK_EVERY
    lines = []
    reported = lammps_engine.run(pos, disks, F_TOL, drag=0.3,
                                 report=lambda *line, elastic_force: lines.append((*line, elastic_force)))
    monkeypatch.setattr(lammps_engine, "CHUNK", lammps_engine.CHECK_EVERY)
    short = lammps_engine.run(pos, disks, F_TOL, drag=0.3)
    for other in (reported, short):
        assert other.iterations == plain.iterations
        np.testing.assert_array_equal(other.positions, plain.positions)
    iterations = [line[0] for line in lines]
    assert iterations[:2] == [chunk, 2 * chunk] and iterations[-1] == plain.iterations
    assert all(line[2] == F_TOL and line[4] == lammps_engine.NO_SPEED_BOUND for line in lines)  # the stop test's bounds
    assert lines[0][1] > lines[-1][1] and lines[-1][1] < F_TOL
    assert lines[0][3] > lines[-1][3]  # the speeds fall too
    # the elastic force is known where the total force is below f_tol (the rule's second test), and not elsewhere
    assert all(np.isnan(line[5]) == (line[1] >= F_TOL) for line in lines), lines
    assert lines[-1][5] < F_TOL  # the stop: both tests hold


def test_lammps_simulate_prints_progress_lines_with_its_ranks(small, tmp_path, capsys):
    """``simulate --engine lammps`` shows progress lines during a LAMMPS relaxation (at --progress-interval, here
    0: every chunk) with the iteration, the force, an ETA and the MPI ranks, and its summary says "1 MPI rank"."""
    _require_lammps()
    out = tmp_path / "run.npz"
    code = main(["simulate", "--initial", str(small), "--engine", "lammps", "--R-ratio", str(R_RATIO),
                 "--f-tol", str(F_TOL), "--out", str(out), "--progress-interval", "0"])
    captured = capsys.readouterr()
    assert code == 0
    lines = [line for line in captured.err.splitlines() if "LAMMPS total force" in line]
    assert len(lines) >= 2, captured.err
    assert all(line.startswith("oddgrowth simulate: relax after growth: iteration ") for line in lines)
    assert all(line.endswith(", 1 MPI rank") and "ETA" in line for line in lines), lines
    # LAMMPS's stop test bounds no speed: the line says so (it printed "target 1.8e+308")
    assert all("max speed " in line and "(no bound)" in line for line in lines), lines
    # the packing was relaxed before growth in LAMMPS too (an initial file: relaxed by the engine itself)
    assert [line.split("  ")[-1] for line in captured.out.splitlines()
            if line.startswith("engine compress / relax")] == ["lammps / lammps (1 MPI rank)"], captured.out
    assert "MPI ranks" not in captured.out


def test_lammps_step_cap_is_not_converged_at_the_command_line(small, tmp_path, capsys):
    """--max-iterations far below what the relaxation after growth needs: LAMMPS stops at its step cap, the run
    is not converged by our own force check (exit 3, one line, no output NPZ), never a converged NPZ."""
    _require_lammps()
    out = tmp_path / "run.npz"
    code = main(["simulate", "--initial", str(small), "--engine", "lammps", "--R-ratio", str(R_RATIO),
                 "--f-tol", str(F_TOL), "--max-iterations", "200", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 3, err
    assert len(err.strip().splitlines()) == 1 and "relax after growth" in err and "200" in err
    assert "--drag 0.3" not in err  # it runs with drag 0.3 already: the advice is a larger --max-iterations
    assert not out.exists()


def test_lammps_a_slowly_damped_disk_no_longer_delays_the_stop(tmp_path):
    """Issue 29: the N_SMALL packing of seed 1 grown at R_RATIO ran to 1.3e6 LAMMPS steps (a slowly damped disk
    above the old speed bound) although its forces were below f_tol after ~7,000; the old code ended at a step
    cap of 60,000 with exit 3.  Now LAMMPS stops by the numpy engine's rule, at the numpy engine's step."""
    _require_lammps()
    initial = _small_packing(tmp_path, 1)
    steps = {}
    for engine in ("numpy", "lammps"):
        out = tmp_path / f"{engine}.npz"
        code = main(["simulate", "--initial", str(initial), "--engine", engine, "--relax", "damped", "--drag", "0.3",
                     "--wall-convention", "lammps", "--R-ratio", str(R_RATIO), "--f-tol", str(F_TOL),
                     "--max-iterations", "60000", "--out", str(out), "--quiet"])
        assert code == 0
        with np.load(out) as run:
            assert bool(run["converged_after"])
            steps[engine] = int(run["iterations_after"])
    assert steps["lammps"] == steps["numpy"] < 60000


def test_the_workers_elastic_test_keeps_its_list_and_gives_a_fresh_lists_force(initial):
    """The worker's elastic test (:class:`lammps_worker.ElasticForce`, the stopping rule's second test, run at
    every step of a creeping relaxation) keeps its neighbour list while it is valid and rebuilds it when a disk moved
    beyond half the skin: along a path of small and large displacements its force is a fresh list's (within
    round-off of the pair order: 1e-12 relative), and the list is rebuilt only at the large ones."""
    from oddgrowth.numerics.md import lammps_worker

    a = np.load(initial)
    radii = a["radii"]
    cfg = dict(radii=radii, container_radius=float(a["container_radius"]), kn=2000.0, gamma_n=100.0, mass=1.0,
               skin=0.3)
    test = lammps_worker.ElasticForce(cfg)
    rng = np.random.default_rng(3)
    x = a["positions"] + rng.normal(0.0, 1e-3, a["positions"].shape)
    builds = []
    for scale in (0.0, 1e-3, 1e-3, 0.2, 1e-3):  # 0.2: beyond skin / 2 = 0.15 for some disk
        x = x + rng.normal(0.0, scale, x.shape) if scale else x
        ours = test(x)
        builds.append(test.nlist.builds)
        fresh = max_particle_force(total_force(x, Disks(radii, cfg["container_radius"], wall_convention="lammps"),
                                               build(x, radii, 0.3), damped=False))
        assert ours == pytest.approx(fresh, rel=1e-12) and fresh > 1e-3
    assert builds == [1, 1, 1, 2, 2], builds
