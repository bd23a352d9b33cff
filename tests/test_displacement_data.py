"""DisplacementData validates itself once."""

from __future__ import annotations

import numpy as np
import pytest

from oddgrowth.analysis.data.displacement import MAX_COORDINATE, DisplacementData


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
    (dict(positions_after=np.full((3, 2), 1e300)),
     r"x: positions_after has a coordinate of magnitude 1e\+300, beyond the limit 1e\+100"),
    (dict(center=[2e100, 0.0]), r"x: center=.* is beyond the limit 1e\+100"),
    (dict(R=1e101), r"x: R=1e\+101 is beyond the limit 1e\+100"),
    (dict(ids=[1.0, 2.0, 3.0]), r"x: ids has dtype float64, expected integers"),
    (dict(ids=np.array([1, 2, 2**63], dtype=np.uint64)), r"x: ids beyond the 64-bit signed integer range"),
    (dict(n_unmatched=-1), r"x: n_unmatched=-1 must be an integer >= 0"),
    (dict(n_unmatched=2.0), r"x: n_unmatched=2.0 must be an integer >= 0"),
    (dict(warnings=[3]), r"x: warnings=\[3\] must be strings"),
])
def test_invalid_data(kwargs, message):
    args = dict(source="x", positions_before=np.zeros((3, 2)), positions_after=np.ones((3, 2)))
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        DisplacementData(**args)


def test_counts_and_warnings_default_to_nothing_lost():
    d = DisplacementData("x", np.zeros((2, 2)), np.ones((2, 2)))
    assert d.n_unmatched == 0 and d.warnings == ()


def test_counts_and_warnings_are_kept():
    d = DisplacementData("x", np.zeros((2, 2)), np.ones((2, 2)), n_unmatched=np.int64(5), warnings=["x: 5 lost"])
    assert d.n_unmatched == 5 and type(d.n_unmatched) is int
    assert d.warnings == ("x: 5 lost",)
    assert DisplacementData("x", np.zeros((1, 2)), np.ones((1, 2)), warnings="x: one line").warnings == ("x: one line",)


def test_ids_stay_exact_and_the_coordinate_limit_is_inclusive():
    big = 2**53
    d = DisplacementData("x", np.full((2, 2), MAX_COORDINATE), -np.full((2, 2), MAX_COORDINATE), ids=[big, big + 1])
    assert d.ids.tolist() == [big, big + 1] and d.ids.dtype == np.int64


# --- the growth field (issue 28) --------------------------------------------------------------------------------

def test_growth_and_R_agree():
    from oddgrowth.theory.growth import GaussianBump, Sphere, SphereGrowth

    zeros = np.zeros((1, 2))
    assert DisplacementData("a", zeros, zeros).growth is None
    assert DisplacementData("a", zeros, zeros, R=450.0).growth == Sphere(450.0)  # R alone: the paper's sphere
    for given in (Sphere(450.0, amplitude=0.3, r_out=75.0), SphereGrowth(450.0, 75.0)):
        data = DisplacementData("a", zeros, zeros, growth=given)
        assert data.R == 450.0 and data.growth.r_out is None and type(data.growth) is Sphere
    gauss = DisplacementData("a", zeros, zeros, growth=GaussianBump(0.1, 3.0))
    assert gauss.R is None and gauss.growth == GaussianBump(0.1, 3.0)
    with pytest.raises(ValueError, match=r"a: R=400.0 differs from the R=450.0 of growth="):
        DisplacementData("a", zeros, zeros, R=400.0, growth=Sphere(450.0))
    with pytest.raises(ValueError, match=r"a: R=400.0 is given but growth=.* has no sphere radius"):
        DisplacementData("a", zeros, zeros, R=400.0, growth=GaussianBump(0.1, 3.0))
    with pytest.raises(ValueError, match=r"a: R=-450.0 must be a finite number > 0"):
        DisplacementData("a", zeros, zeros, growth=Sphere(-450.0))
    with pytest.raises(TypeError, match=r"a: growth='sphere' is not a GrowthField"):
        DisplacementData("a", zeros, zeros, growth="sphere")
