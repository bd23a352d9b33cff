"""Checkpoints: validated on load, refused when damaged or written by another run (numerics/md/checkpoint.py)."""

from pathlib import Path

import numpy as np
import pytest

from oddgrowth.cli import main
from oddgrowth.numerics.md import checkpoint, packing, protocol
from oddgrowth.numerics.md.result import RelaxationError

SMALL = dict(N=120, pressure=0.5, seed=4, relax="fire")


@pytest.fixture(scope="module")
def stopped_run(tmp_path_factory):
    """A run stopped by its iteration limit: its checkpoint (mid-compression) and the parameters."""
    out = tmp_path_factory.mktemp("ckpt") / "x.npz"
    params = protocol.SimulationParameters(**{**SMALL, "max_iterations": 10})
    with pytest.raises(RelaxationError):
        protocol.simulate(params, out, checkpoint_interval=None)
    path = checkpoint.default_checkpoint_path(out)
    with np.load(path) as f:
        arrays = {k: f[k] for k in f.files}
    return out, params, arrays


def test_a_valid_checkpoint_loads(stopped_run):
    out, params, _arrays = stopped_run
    state = checkpoint.load_checkpoint(checkpoint.default_checkpoint_path(out), params)
    assert state.phase == "compress" and state.positions.shape == (120, 2) and state.relax_state is not None


def test_resume_refuses_different_parameters(stopped_run, tmp_path):
    out, _params, _arrays = stopped_run
    target = tmp_path / "x.npz"
    with open(checkpoint.default_checkpoint_path(out), "rb") as fh:
        (tmp_path / "x.npz.checkpoint.npz").write_bytes(fh.read())
    with pytest.raises(ValueError, match=r"different parameters \(pressure\)"):
        protocol.simulate(protocol.SimulationParameters(**{**SMALL, "pressure": 0.7}), target, resume=True)


def _damaged(arrays, tmp_path):
    """name -> bytes of a damaged or foreign checkpoint."""
    good = tmp_path / "good.npz"
    np.savez(good, **arrays)
    data = good.read_bytes()
    variants = {"empty": b"", "truncated": data[: len(data) // 3], "garbage": b"\x00garbage" * 100}
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, positions=np.zeros((120, 2)))
    variants["foreign"] = foreign.read_bytes()
    for name, change in {
        "version": {"ckpt_format_version": np.int64(checkpoint.CHECKPOINT_VERSION + 1)},
        "phase": {"ckpt_phase": np.str_("explode")},
        "shape": {"ckpt_positions": np.zeros((119, 2))},
        "relax_shape": {"relax_positions": np.zeros((7, 2))},
        "nlist": {"nlist_j": np.full_like(arrays["nlist_j"], 500)},
        "initial": {"ckpt_initial_sha256": np.str_("0" * 64)},
        "parameters": {"ckpt_parameters_json": np.str_("{not json")},
    }.items():
        path = tmp_path / f"{name}.npz"
        np.savez(path, **{**arrays, **change})
        variants[name] = path.read_bytes()
    return variants


def test_damaged_or_foreign_checkpoints_are_refused_naming_the_file(stopped_run, tmp_path):
    _out, params, arrays = stopped_run
    expected = {"version": "format version", "phase": "unknown phase", "shape": "positions has shape",
                "relax_shape": "relaxer positions", "nlist": "damaged|neighbour list",
                "initial": "with an initial file",
                "foreign": "not an oddgrowth checkpoint"}
    for name, data in _damaged(arrays, tmp_path).items():
        path = tmp_path / f"run_{name}.npz.checkpoint.npz"
        path.write_bytes(data)
        with pytest.raises(checkpoint.CheckpointError, match=expected.get(name, "damaged")) as info:
            checkpoint.load_checkpoint(path, params)
        assert str(path) in str(info.value), name


def test_cli_refuses_a_damaged_checkpoint_in_one_line(stopped_run, tmp_path, capsys):
    _out, _params, arrays = stopped_run
    out = tmp_path / "cli.npz"
    (tmp_path / "cli.npz.checkpoint.npz").write_bytes(_damaged(arrays, tmp_path)["truncated"])
    code = main(["simulate", "--N", "120", "--pressure", "0.5", "--seed", "4", "--relax", "fire", "--out", str(out),
                 "--resume", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "cli.npz.checkpoint.npz" in err and "damaged" in err


def test_resume_with_a_different_initial_file_is_refused(tmp_path):
    # Two packings of the same size: a run from the first stopped mid-way cannot resume with the second.
    first, second = tmp_path / "a.npz", tmp_path / "b.npz"
    rng = np.random.default_rng(0)
    for path in (first, second):
        radii = packing.radii_cycle(40)
        pos, rc = packing.place_random(radii, 0.3, rng)
        np.savez(path, positions=pos * 0.75, radii=radii, container_radius=rc * 0.75)
    out = tmp_path / "grown.npz"
    params = protocol.SimulationParameters(N=40, pressure=None, relax="fire", max_iterations=3)
    with pytest.raises(RelaxationError):
        protocol.simulate(params, out, initial=first, checkpoint_interval=None)
    with pytest.raises(checkpoint.CheckpointError, match="another initial file"):
        protocol.simulate(params, out, initial=second, resume=True)
    with pytest.raises(checkpoint.CheckpointError, match="this run is without one"):
        checkpoint.load_checkpoint(checkpoint.default_checkpoint_path(out), params, initial_sha256="")
    # the same file again: accepted (the run goes on and stops at its iteration limit again: the parameters
    # derived from the file, FIRE's largest step without a target pressure, are the same)
    with pytest.raises(RelaxationError, match="did not converge"):
        protocol.simulate(params, out, initial=first, resume=True)


def test_checkpoint_names_and_checkpoints_are_reserved(stopped_run, tmp_path):
    out, _params, _arrays = stopped_run
    path = checkpoint.default_checkpoint_path(out)
    assert checkpoint.is_checkpoint(path) and not checkpoint.is_checkpoint(tmp_path / "missing.npz")
    for name in ("run.npz.checkpoint.npz", "run.npz.checkpoint.npz.lammps.npz"):
        with pytest.raises(ValueError, match=rf"out='{name}': names ending in '.*' are reserved for checkpoints"):
            checkpoint.check_not_reserved(name)
    renamed = tmp_path / "renamed.npz"
    renamed.write_bytes(Path(path).read_bytes())
    with pytest.raises(ValueError, match="is the checkpoint of a run"):
        checkpoint.check_not_reserved(renamed)
    with pytest.raises(ValueError, match="is the checkpoint of a run"):
        protocol.simulate(protocol.SimulationParameters(**SMALL), renamed, checkpoint_interval=None)
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not a zip")
    checkpoint.check_not_reserved(garbage)  # another file may be replaced (an earlier output, say)
