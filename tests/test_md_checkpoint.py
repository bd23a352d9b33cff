"""Checkpoints: written during a run, refused when they belong to another run (numerics/md/checkpoint.py)."""

import pytest

from oddgrowth.numerics.md import protocol
from oddgrowth.numerics.md.result import RelaxationError

SMALL = dict(N=120, pressure=0.5, seed=4, relax="fire")


def test_resume_refuses_different_parameters(tmp_path):
    out = tmp_path / "x.npz"
    with pytest.raises(RelaxationError):
        protocol.simulate(protocol.SimulationParameters(**{**SMALL, "max_iterations": 10}), out,
                          checkpoint_interval=None)
    with pytest.raises(ValueError, match=r"different parameters \(pressure\)"):
        protocol.simulate(protocol.SimulationParameters(**{**SMALL, "pressure": 0.7}), out, resume=True)
