"""Output NPZ keys and the atomic writer (numerics/md/output.py)."""

import os

import numpy as np
import pytest

from oddgrowth.numerics.md import output


def test_atomic_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "a.npz"
    output.write_npz_atomic(target, {"x": np.arange(3)})

    class Boom:
        def __array__(self, *args, **kwargs):
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        output.write_npz_atomic(target, {"x": Boom()})
    with np.load(target) as f:
        assert f["x"].tolist() == [0, 1, 2]  # the old file is intact
    assert sorted(os.listdir(tmp_path)) == ["a.npz"]
