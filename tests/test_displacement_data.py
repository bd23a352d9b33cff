"""DisplacementData validates itself once."""

from __future__ import annotations

import numpy as np
import pytest

from oddgrowth.analysis.displacement_data import DisplacementData


def test_valid_data():
    d = DisplacementData("x", np.zeros((3, 2)), np.ones((3, 2)), ids=[1, 2, 3], center=[0, 0], r_out=2, R=5)
    assert d.n == 3 and d.r_out == 2.0 and d.center.shape == (2,)


@pytest.mark.parametrize("kwargs, message", [
    (dict(positions_before=np.zeros((3, 3))), r"x: positions_before has shape \(3, 3\), expected \[n, 2\]"),
    (dict(positions_after=np.zeros((4, 2))), "x: 3 particles before but 4 after"),
    (dict(positions_after=np.full((3, 2), np.nan)), "x: positions_after contains NaN or inf"),
    (dict(ids=[1, 1, 2]), "x: duplicate particle ids"),
    (dict(center=[0.0]), "x: center=.* is not two finite numbers"),
    (dict(r_out=-1.0), r"x: r_out=-1.0 must be a finite number > 0"),
])
def test_invalid_data(kwargs, message):
    args = dict(source="x", positions_before=np.zeros((3, 2)), positions_after=np.ones((3, 2)))
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        DisplacementData(**args)
