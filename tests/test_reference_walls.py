"""The mpmath oracle for both walls and sources: its methods agree, it reproduces the clamped table, the stored
table is what it computes."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mpmath
import pytest

from oddgrowth.numerics.reference import reference_displacement
from oddgrowth.numerics.reference_walls import reference_displacement_walls

TABLE = json.loads((Path(__file__).parent / "data" / "wall_reference.json").read_text())


def test_clamped_leading_reproduces_the_clamped_oracle():
    rs = [0.0, 20.0, 60.0, 75.0]
    p = dict(kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0)
    a = reference_displacement_walls(rs, **p, digits=25)
    b = reference_displacement(rs, **p, digits=25)
    for x, y in zip(a[0] + a[1], b[0] + b[1]):
        assert abs(x - y) <= mpmath.mpf(10) ** -27


@pytest.mark.parametrize("theta", [0.4, 1.9, -2.7])
def test_series_and_boundary_methods_agree_for_the_sliding_wall(theta):
    rs = [0.0, 30.0, 75.0]
    p = dict(kappa=0.3, theta=theta, nu=-0.3, R=200.0, r_out=75.0, wall="sliding", digits=25)
    a = reference_displacement_walls(rs, **p)
    b = reference_displacement_walls(rs, **p, method="boundary")
    scale = max(abs(x) for x in a[0] + a[1])
    assert max(abs(x - y) for x, y in zip(a[0] + a[1], b[0] + b[1])) <= scale * mpmath.mpf(10) ** -23


def test_stored_table_is_what_the_oracle_computes():
    sample = [c for c in TABLE["cases"] if c["expect"] == "value"][::40]
    assert len(sample) >= 3
    for case in sample:
        params = {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}
        d_r, d_t = reference_displacement_walls(case["r"][::4], **params, wall=case["wall"], source=case["source"],
                                                digits=20)
        with mpmath.workdps(40):
            scale = max(abs(x) for x in d_r + d_t)
            for got, stored in zip(d_r + d_t, case["d_r"][::4] + case["d_theta"][::4]):
                assert abs(got - mpmath.mpf(stored)) <= mpmath.mpf(10) ** -18 * scale


def test_errors_name_the_argument():
    with pytest.raises(ValueError, match="wall='free' is not one of clamped, sliding"):
        reference_displacement_walls([0.0], kappa=0, theta=0, nu=0, R=2, r_out=1, wall="free")
    with pytest.raises(ValueError, match="diverges at r_out"):
        reference_displacement_walls([0.0], kappa=0.1, theta=0, nu=0, R=0.6, r_out=1, source="exact")
