"""The LAMMPS engine's own compression (numerics/md/lammps_engine.compress, lammps_worker.compress) and the
protocol's handling of an engine that compresses itself (numerics/md/compression.engine_compress).

Issue 29, "LAMMPS engine, whole protocol": ``--engine lammps`` jams the placement in LAMMPS (the container radius
set step by step, a damped relaxation after each, to the target pressure within ``pressure_rtol``), grows and
relaxes it; the NPZ names the engine of each phase; ``converged`` only by our own force law; progress lines
during the compression with the MPI ranks and an ETA; a compression stopped mid-evaluation resumes from the
progress file (positions and velocities), not from the start.

Oracle of the relaxation check: the packings the run saves, before and after growth, are at force balance by our
own force law (recomputed here from the NPZ) and a numpy relaxation from them takes zero iterations; the
pressure before growth is within ``pressure_rtol`` of the target, as the numpy engine's.
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

from oddgrowth.cli import main
from oddgrowth.numerics.md import barostat, checkpoint, lammps_engine, packing, relax
from oddgrowth.numerics.md.engines import NumpyEngine
from oddgrowth.numerics.md.forces import Disks, max_particle_force, total_force
from oddgrowth.numerics.md.neighbors import build
from oddgrowth.numerics.md.parameters import SimulationParameters
from oddgrowth.numerics.md.protocol import simulate
from oddgrowth.numerics.md.result import RelaxationError

#: Disks of the runs here: a few seconds of LAMMPS from a random placement to P = 0.5 (three evaluations, ~30,000
#: damped steps with drag 0.3 at N = 100: the quench to phi 0.845 takes ~9,700 of them).
N = 100
PRESSURE = 0.5
SEED = 2
F_TOL = 1e-6
#: A step limit inside the quench evaluation (phi 0.845, ~9,700 steps): the compression stops mid-evaluation.
CAP = 3000


def _require_lammps():
    import importlib.util

    assert importlib.util.find_spec("lammps") is not None, "install the test extras: pip install '.[test,lammps,fast]'"


def _params(**changes):
    return SimulationParameters(N=N, pressure=PRESSURE, seed=SEED, engine="lammps", relax="damped",
                                wall_convention="lammps", drag=0.3, **changes)


def _no_numpy_compression(monkeypatch):
    """The numpy barostat and relaxers fail if called: what runs is LAMMPS alone."""
    def refuse(*args, **kwargs):
        raise AssertionError("the numpy compression ran")

    monkeypatch.setattr(barostat, "run", refuse)
    monkeypatch.setattr(relax, "run", refuse)


def _our_max_force(positions, radii, container_radius):
    disks = Disks(radii, container_radius, wall_convention="lammps")
    return max_particle_force(total_force(positions, disks, build(positions, disks.radii), damped=False))


@pytest.fixture(scope="module")
def lammps_run(tmp_path_factory):
    _require_lammps()
    out = tmp_path_factory.mktemp("lammps") / "run.npz"
    with pytest.MonkeyPatch.context() as mp:
        _no_numpy_compression(mp)
        simulate(_params(), out, checkpoint_interval=None)
    return dict(np.load(out))


def test_lammps_jams_grows_and_relaxes_alone_and_passes_the_relaxation_check(lammps_run):
    """jam-grow-relax in LAMMPS alone (numpy's compression and relaxers refuse to run); the NPZ names LAMMPS for
    both phases; the saved packings pass the independent relaxation check (our force law, recomputed; a numpy
    relaxation from them takes 0 iterations); the pressure before growth is within pressure_rtol of the target."""
    run = lammps_run
    assert str(run["engine_compress"]) == str(run["engine_relax"]) == "lammps"
    assert str(run["compression_method"]) == "lammps search"  # whatever parameters_json's compression (barostat) says
    assert bool(run["converged_before"]) and bool(run["converged_after"])
    assert abs(float(run["pressure_before"]) - PRESSURE) <= float(run["pressure_rtol"]) * PRESSURE
    assert run["compress_phis"].size >= 2 and bool(np.all(run["compress_tight"]))
    assert int(run["iterations_compress"]) == int(np.sum(run["compress_iterations"])) > 0
    center, r_out = run["center"], float(run["r_out"])
    before, after = run["positions_before"] - center, run["positions_after"] - center
    assert _our_max_force(before, run["radii_before"], r_out) < F_TOL
    assert _our_max_force(after, run["radii_after"], r_out) < F_TOL
    for positions, radii in ((before, run["radii_before"]), (after, run["radii_after"])):
        res = relax.run("damped", positions, Disks(radii, r_out, wall_convention="lammps"), F_TOL, drag=0.3)
        assert res.converged and res.iterations == 0
    np.testing.assert_allclose(np.sum(run["radii_before"] ** 2) / r_out**2, run["packing_fraction_before"],
                               rtol=1e-12)


def test_the_numpy_engine_records_itself_for_both_phases(tmp_path):
    out = tmp_path / "run.npz"
    simulate(SimulationParameters(N=30, pressure=0.5, seed=1), out, checkpoint_interval=None)
    with np.load(out) as run:
        assert str(run["engine_compress"]) == str(run["engine_relax"]) == "numpy"
        # the barostat jammed it in one evaluation, or fell short and the root search went on from its packing
        assert str(run["compression_method"]) == ("barostat" if run["compress_phis"].size == 1
                                                  else "barostat, then search")


def test_lammps_compression_prints_progress_lines_with_its_ranks_and_an_eta(tmp_path, capsys):
    """``--progress-interval 0``: a line after every LAMMPS chunk of every evaluation (its packing fraction, the
    iteration, the force, an ETA, the MPI ranks) and one at the end of each evaluation (the pressure found)."""
    _require_lammps()
    code = main(["simulate", "--N", str(N), "--pressure", str(PRESSURE), "--seed", str(SEED), "--engine", "lammps",
                 "--out", str(tmp_path / "run.npz"), "--progress-interval", "0"])
    err = capsys.readouterr().err
    assert code == 0, err
    chunks = [line for line in err.splitlines() if line.startswith("oddgrowth simulate: compress (LAMMPS): evaluation")
              and "iteration" in line]
    done = [line for line in err.splitlines() if "compress (LAMMPS): evaluation" in line and "-> P" in line]
    assert len(chunks) >= 10 and len(done) >= 2, err
    assert all(line.endswith(", 1 MPI rank") and "ETA" in line and "at phi 0." in line for line in chunks), chunks
    assert all("(target 0.5)" in line for line in done)


def test_lammps_compression_resumes_mid_evaluation_from_its_progress_file(lammps_run, tmp_path):
    """A step limit inside an evaluation stops the compression (not converged: RelaxationError, no output), keeping
    the checkpoint and the progress file with that evaluation's positions, velocities and steps; --resume with the
    default limit continues that evaluation (its steps are the uninterrupted run's within 2 %, not CAP more) and
    ends as the uninterrupted run (same evaluations, pressure before growth within 1e-3)."""
    _require_lammps()
    out = tmp_path / "run.npz"
    ckpt = checkpoint.default_checkpoint_path(out)
    progress = checkpoint.lammps_progress_path(ckpt)
    with pytest.raises(RelaxationError, match=rf"compress \(LAMMPS\): not converged: evaluation 1 at phi=0\.845000 "
                                              rf"reached its step limit \({CAP} steps\).*resume"):
        simulate(_params(max_iterations=CAP), out, checkpoint_interval=None)
    assert not out.exists() and os.path.exists(ckpt)
    with np.load(progress) as saved:
        assert bool(saved["in_evaluation"]) and int(saved["steps"]) == CAP
        assert np.abs(saved["velocities"]).max() > 0 and saved["compress_phis"].tolist() == [0.35]
    simulate(_params(), out, resume=True, checkpoint_interval=None)
    assert not os.path.exists(ckpt) and not os.path.exists(progress)
    whole = lammps_run
    with np.load(out) as run:
        assert bool(run["converged_before"]) and str(run["engine_compress"]) == "lammps"
        assert run["compress_phis"].size == whole["compress_phis"].size
        steps, reference = run["compress_iterations"], whole["compress_iterations"]
        assert steps[0] == reference[0] and abs(int(steps[1]) - int(reference[1])) <= 0.02 * int(reference[1])
        assert float(run["pressure_before"]) == pytest.approx(float(whole["pressure_before"]), rel=1e-3)


def test_an_interrupted_lammps_compression_resumes_mid_evaluation(lammps_run, tmp_path, monkeypatch):
    """Ctrl-C during an evaluation (raised in the driver at the progress line of the second chunk of evaluation 1:
    an event, not a time) stops the worker and keeps the checkpoint and the progress file (saved after every
    chunk with checkpoint_interval 0) with that evaluation's positions, velocities and steps (of the second chunk
    or a later one: the worker runs on until the driver's SIGTERM reaches it); a resume continues
    it: its steps are the uninterrupted run's within 2 %, not more."""
    _require_lammps()
    real = lammps_engine._read_worker
    at = {"evaluation": -1}

    def interrupting(stdout, tail, report, steps_offset, evaluation):
        def on_evaluation(words):
            if words[0] == "start":
                at["evaluation"] = int(words[1])
            evaluation(words)

        def on_report(iteration, *rest):
            report(iteration, *rest)
            if at["evaluation"] == 1 and iteration >= 2 * lammps_engine.CHUNK:
                raise KeyboardInterrupt

        real(stdout, tail, on_report, steps_offset, on_evaluation)

    out = tmp_path / "run.npz"
    ckpt = checkpoint.default_checkpoint_path(out)
    progress = checkpoint.lammps_progress_path(ckpt)
    monkeypatch.setattr(lammps_engine, "_read_worker", interrupting)
    with pytest.raises(KeyboardInterrupt):
        simulate(_params(), out, checkpoint_interval=0)
    monkeypatch.setattr(lammps_engine, "_read_worker", real)
    assert os.path.exists(ckpt) and not out.exists()
    with np.load(progress) as saved:
        # saved after a chunk, before the evaluation's end: at the second chunk, or a chunk or more later when the
        # worker ran on before the driver's SIGTERM reached it (a loaded machine)
        saved_steps = int(saved["steps"])
        assert bool(saved["in_evaluation"]) and saved_steps % lammps_engine.CHUNK == 0
        assert lammps_engine.CHUNK <= saved_steps < int(lammps_run["compress_iterations"][1]), saved_steps
        assert saved["compress_phis"].tolist() == [0.35]
    simulate(_params(), out, resume=True, checkpoint_interval=None)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.npz"]
    with np.load(out) as run:
        steps, reference = run["compress_iterations"], lammps_run["compress_iterations"]
        assert run["compress_phis"].size == reference.size and bool(run["converged_before"])
        assert abs(int(steps[1]) - int(reference[1])) <= 0.02 * int(reference[1])


def test_lammps_compression_step_cap_is_not_converged_at_the_command_line(tmp_path, capsys):
    """--max-iterations below what an evaluation needs: exit 3, one line naming the compression and the step limit,
    no output NPZ."""
    _require_lammps()
    out = tmp_path / "run.npz"
    code = main(["simulate", "--N", str(N), "--pressure", str(PRESSURE), "--seed", str(SEED), "--engine", "lammps",
                 "--max-iterations", str(CAP), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 3, err
    assert len(err.strip().splitlines()) == 1 and "compress (LAMMPS): not converged" in err and str(CAP) in err
    assert not out.exists()


def test_lammps_compression_converged_only_by_our_force_law(monkeypatch):
    """A compression LAMMPS stops on target is converged only if our own force law agrees at its positions: with
    our max|F| made to exceed f_tol the outcome is not converged (and its progress file is kept)."""
    _require_lammps()
    radii = packing.radii_cycle(N)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(SEED))
    disks = Disks(radii, rc, wall_convention="lammps")
    settings = dict(current_phi=packing.DEFAULT_FIRST_PACKING_FRACTION, drag=0.3,
                    first_packing_fraction=packing.DEFAULT_FIRST_PACKING_FRACTION)
    good = lammps_engine.compress(pos, disks, PRESSURE, F_TOL, **settings)
    assert good.status == "converged" and good.converged and good.max_force < F_TOL
    assert abs(good.pressures[-1] - PRESSURE) <= 1e-2 * PRESSURE
    monkeypatch.setattr(lammps_engine, "max_particle_force", lambda forces: 10 * F_TOL)
    bad = lammps_engine.compress(pos, disks, PRESSURE, F_TOL, **settings)
    assert bad.status == "converged" and not bad.converged and not bad.result.converged


class _OnTargetButNotBalanced(NumpyEngine):
    """An engine whose own compression reports the target reached while our force law says max|F| >= f_tol."""

    name = "fake-compressing"

    def compress(self, positions, disks, compression, anchors, current_phi, f_tol, max_iterations, **options):
        res = relax.run("fire", positions, disks, 1e-3)  # far from f_tol
        return lammps_engine.CompressionOutcome(res.positions, disks.container_radius, "converged", "", False,
                                                res.max_force, [current_phi], [compression.target], [1], res)


def test_the_protocol_refuses_an_engine_compression_not_at_force_balance(monkeypatch, tmp_path):
    """``compress`` of an engine that compresses itself: on target but not converged by our force law is a
    RelaxationError naming max|F| and f_tol, never a packing grown as jammed."""
    from oddgrowth.numerics.md import protocol

    monkeypatch.setattr(protocol, "engine_for", lambda name, kernel=None, mpi_ranks=1: _OnTargetButNotBalanced())
    assert dataclasses.replace(_OnTargetButNotBalanced.capabilities).compresses
    with pytest.raises(RelaxationError, match=r"compress \(numpy\): not converged: the pressure is on target but "
                                              r"max\|F\| = .* >= f_tol = 1\.0e-06 by oddgrowth's force law"):
        simulate(SimulationParameters(N=30, pressure=0.5, seed=1), tmp_path / "run.npz", checkpoint_interval=None)
    assert not (tmp_path / "run.npz").exists()


def test_lammps_compresses_an_initial_packing_at_another_pressure_to_the_target(tmp_path):
    """--initial at P ~ 3.7 with a target of 0.5: LAMMPS relaxes it, then decompresses it to the target itself (the
    search continues from the relaxed packing: its first evaluation is the initial one, 0 iterations)."""
    _require_lammps()
    radii = packing.radii_cycle(60)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(SEED))
    start, disks = packing.rescale(pos, Disks(radii, rc, wall_convention="lammps"), 0.85)
    res = relax.run("newton", start, disks, 0.1 * F_TOL)
    initial = tmp_path / "initial.npz"
    np.savez(initial, positions=res.positions, radii=radii, container_radius=disks.container_radius)
    out = tmp_path / "run.npz"
    simulate(dataclasses.replace(_params(), N=60), out, initial=initial, checkpoint_interval=None)
    with np.load(out) as run:
        assert str(run["engine_compress"]) == "lammps" and bool(run["initial_compressed"])
        assert run["compress_pressures"][0] > 2 * PRESSURE and run["compress_iterations"][0] == 0
        assert abs(float(run["pressure_before"]) - PRESSURE) <= 1e-2 * PRESSURE and bool(run["converged_before"])
        assert int(run["iterations_compress"]) == int(np.sum(run["compress_iterations"]))
