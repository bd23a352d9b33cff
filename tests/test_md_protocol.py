"""The whole App. D pipeline (numerics/md/protocol.py): output, resume, physics."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from oddgrowth.numerics.md import forces, neighbors, protocol
from oddgrowth.numerics.md.relax import RelaxationError

SMALL = dict(N=120, pressure=0.5, seed=4, relax="fire")


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "small.npz"
    summary = protocol.simulate(protocol.SimulationParameters(**SMALL), out, checkpoint_interval=None)
    with np.load(out, allow_pickle=False) as f:
        data = {k: f[k] for k in f.files}
    return out, summary, data


def test_output_keys_and_physics_record(small_run):
    out, summary, data = small_run
    assert set(data) == set(protocol.OUTPUT_KEYS)
    assert data["positions_before"].shape == data["positions_after"].shape == (120, 2)
    assert bool(data["converged_before"]) and bool(data["converged_after"])
    assert data["max_force_before"] < 1e-6 and data["max_force_after"] < 1e-6
    assert abs(data["pressure_before"] - 0.5) <= 1e-2 * 0.5
    assert data["R"] == pytest.approx(6.0 * data["r_out"], rel=1e-15)
    assert str(data["wall_convention"]) == "concave" and str(data["relax_method"]) == "fire"
    assert data["Kn"] == 2000.0 and data["gamma_n"] == 100.0 and data["growth_exponent"] == 0.5
    np.testing.assert_array_equal(data["center"], [0.0, 0.0])
    # Growth exactly as specified, and the area ratio recorded.
    np.testing.assert_array_equal(data["radii_after"], data["radii_before"] * data["growth_factors"])
    assert data["area_ratio"] == pytest.approx(np.sum(data["radii_after"] ** 2) / np.sum(data["radii_before"] ** 2))
    assert not os.path.exists(protocol.default_checkpoint_path(out))
    assert not [p for p in os.listdir(os.path.dirname(out)) if p.endswith(".tmp")]
    assert summary["pressure_after"] == pytest.approx(float(data["pressure_after"]))


def test_initial_packing_round_trip(small_run, tmp_path):
    # Our own output as --initial: the packing is already relaxed (0 iterations), and the grown
    # state is the same as in the original run (same radii, same start, same deterministic relax).
    _out, _summary, data = small_run
    out2 = tmp_path / "again.npz"
    params = protocol.SimulationParameters(N=120, pressure=None, relax="fire")
    protocol.simulate(params, out2, initial=_out, checkpoint_interval=None)
    with np.load(out2) as g:
        assert int(g["iterations_before"]) == 0
        np.testing.assert_array_equal(g["radii_after"], data["radii_after"])
        np.testing.assert_array_equal(g["positions_after"], data["positions_after"])
        assert str(g["initial_file"]) == os.fspath(_out)
    # The plain key set with a shifted centre: positions come back in the caller's frame.
    plain = tmp_path / "plain.npz"
    shift = np.array([3.0, -1.0])
    np.savez(plain, positions=data["positions_before"] + shift, radii=data["radii_before"],
             container_radius=data["r_out"], center=shift)
    out3 = tmp_path / "plain_out.npz"
    protocol.simulate(params, out3, initial=plain, checkpoint_interval=None)
    with np.load(out3) as g:
        np.testing.assert_allclose(g["positions_after"] - shift, data["positions_after"], atol=1e-9)


def test_iteration_limit_is_an_error_and_nothing_is_saved(tmp_path):
    out = tmp_path / "never.npz"
    params = protocol.SimulationParameters(**{**SMALL, "max_iterations": 30})
    with pytest.raises(RelaxationError, match="did not converge in 30 iterations"):
        protocol.simulate(params, out, checkpoint_interval=None)
    assert not out.exists()
    assert os.path.exists(protocol.default_checkpoint_path(out))  # resumable with a larger limit


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(N=1, pressure=1.0), "N=1 must be an integer >= 2"),
        (dict(N=10, pressure=0.0), "pressure=0.0 must be > 0"),
        (dict(N=10, pressure=1.0, f_tol=0.0), "f_tol=0.0 must be > 0"),
        (dict(N=10, pressure=1.0, R_ratio=0.5), "R_ratio=0.5 must be > 0.5"),
        (dict(N=100, pressure=1.0, R=2.0), r"R=2.0 must be > r_out/2"),
        (dict(N=10, pressure=1.0, radius_values=(0.5, 0.0)), "radius_values"),
        (dict(N=10, pressure=1.0, relax="lbfgs"), "relax='lbfgs'"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        protocol.SimulationParameters(**kwargs)


def test_elastic_shape_of_the_radial_displacement(tmp_path):
    # High pressure (P = 2, quasi-elastic regime), paper R/r_out = 6.  Linear elasticity with the
    # leading-order source dphi/dr = -r/R^2 and d_r(r_out) = 0 gives d_r = A r (r_out^2 - r^2).
    out = tmp_path / "shape.npz"
    protocol.simulate(protocol.SimulationParameters(N=300, pressure=2.0, seed=2, relax="newton"), out,
                      checkpoint_interval=None)
    with np.load(out) as f:
        pb, pa, r_out = f["positions_before"], f["positions_after"], float(f["r_out"])
        disks = forces.Disks(f["radii_before"], r_out)
    r = np.hypot(pb[:, 0], pb[:, 1])
    d_r = np.sum((pa - pb) * pb, axis=1) / r
    z = forces.contact_numbers(pb, disks, neighbors.build(pb, disks.radii))
    keep = z >= 3  # rattlers move arbitrarily
    edges = np.linspace(0.0, r_out, 9)
    which = np.digitize(r[keep], edges) - 1
    r_bin = np.array([r[keep][which == b].mean() for b in range(8)])
    mean = np.array([d_r[keep][which == b].mean() for b in range(8)])
    sem = np.array([d_r[keep][which == b].std(ddof=1) / np.sqrt(np.sum(which == b)) for b in range(8)])
    w = 1.0 / sem**2

    def fit(shape):
        amp = np.sum(w * shape * mean) / np.sum(w * shape**2)
        return amp, np.sqrt(1.0 / np.sum(w * shape**2)), np.sum(w * (mean - amp * shape) ** 2) / 7

    amp, amp_err, chi2 = fit(r_bin * (r_out**2 - r_bin**2))
    assert amp > 10 * amp_err  # outward, clearly resolved
    # Within its noise: chi^2/dof < 3 (p ~ 0.004 for 7 dof; seeds 1, 2 give 1.9, 1.1).
    assert chi2 < 3.0
    # A uniform dilation d_r ~ r (wrong shape) is rejected by the same data.
    assert fit(r_bin)[2] > 10.0


def _cli(out, *extra):
    return [sys.executable, "-m", "oddgrowth", "simulate", "--N", "120", "--pressure", "0.05", "--seed", "3",
            "--relax", "fire", "--out", os.fspath(out), "--checkpoint-interval", "0.2", "--quiet", *extra]


def test_kill_and_resume_ends_bitwise_identical(tmp_path):
    reference = tmp_path / "reference.npz"
    # subprocesses run in tmp_path, so that the installed package (not the source folder) is imported
    subprocess.run(_cli(reference), check=True, timeout=120, cwd=tmp_path)
    out = tmp_path / "killed.npz"
    ckpt = protocol.default_checkpoint_path(out)
    proc = subprocess.Popen(_cli(out), cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        while not os.path.exists(ckpt) and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
        time.sleep(1.0)  # let it get into the compression (several checkpoints)
        assert proc.poll() is None, "the run finished before it could be killed"
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert os.path.exists(ckpt) and not out.exists()
    with np.load(ckpt) as c:
        phase = str(c["ckpt_phase"])
    assert phase in ("compress", "grow", "relax")
    subprocess.run(_cli(out, "--resume"), check=True, timeout=120, cwd=tmp_path)
    with np.load(reference) as a, np.load(out) as b:
        for key in ("positions_before", "positions_after", "radii_before", "radii_after", "r_out", "R",
                    "pressure_after", "iterations_compress", "iterations_after"):
            assert np.array_equal(a[key], b[key]), key
    assert not os.path.exists(ckpt)


def test_resume_refuses_different_parameters(tmp_path):
    out = tmp_path / "x.npz"
    with pytest.raises(RelaxationError):
        protocol.simulate(protocol.SimulationParameters(**{**SMALL, "max_iterations": 10}), out,
                          checkpoint_interval=None)
    with pytest.raises(ValueError, match=r"different parameters \(pressure\)"):
        protocol.simulate(protocol.SimulationParameters(**{**SMALL, "pressure": 0.7}), out, resume=True)


def test_atomic_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "a.npz"
    protocol.write_npz_atomic(target, {"x": np.arange(3)})

    class Boom:
        def __array__(self, *args, **kwargs):
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        protocol.write_npz_atomic(target, {"x": Boom()})
    with np.load(target) as f:
        assert f["x"].tolist() == [0, 1, 2]  # the old file is intact
    assert sorted(os.listdir(tmp_path)) == ["a.npz"]
