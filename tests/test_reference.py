"""The mpmath oracle: its two methods agree, and the stored table is what the oracle computes."""

from __future__ import annotations

import json
from pathlib import Path

import mpmath
import pytest

from oddgrowth.numerics.reference import reference_displacement

TABLE = json.loads((Path(__file__).parent / "data" / "solver_reference.json").read_text())


@pytest.mark.parametrize(
    "params",
    [
        dict(kappa=0.026, theta=0.5, nu=0.35, R=450.0, r_out=75.0),
        dict(kappa=0.05, theta=2.5, nu=-0.6, R=200.0, r_out=75.0),
        dict(kappa=3.0, theta=-1.0, nu=0.9, R=2.0, r_out=1.0),
    ],
)
def test_boundary_and_series_methods_agree(params):
    r = [0.0, 0.3 * params["r_out"], 0.77 * params["r_out"], params["r_out"]]
    a = reference_displacement(r, **params, method="boundary", digits=30)
    b = reference_displacement(r, **params, method="series", digits=30)
    with mpmath.workdps(40):
        norm = max(abs(x) for x in a[0] + a[1])
        diff = max(abs(x - y) for x, y in zip(a[0] + a[1], b[0] + b[1]))
    assert diff <= norm * mpmath.mpf(10) ** -28


def test_elastic_reference_is_the_elastic_formula():
    r = [0.0, 10.0, 50.0]
    d_r, d_t = reference_displacement(r, kappa=0.0, theta=0.0, nu=-0.1, R=450.0, r_out=75.0)
    with mpmath.workdps(40):
        for x, got in zip(r, d_r):
            x = mpmath.mpf(x)
            assert abs(got - (1 + mpmath.mpf(-0.1)) * x * (75**2 - x**2) / (16 * 450**2)) < 1e-35
    assert all(t == 0 for t in d_t)


@pytest.mark.parametrize("index", [0, 10, 40, 90])
def test_stored_table_is_reproducible(index):
    values = [c for c in TABLE["cases"] if c["expect"] == "value"]
    case = values[index]
    params = {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}
    d_r, d_t = reference_displacement(case["r"][::8], **params, method=case["method"], digits=TABLE["digits"])
    with mpmath.workdps(50):
        stored_r = [mpmath.mpf(x) for x in case["d_r"][::8]]
        stored_t = [mpmath.mpf(x) for x in case["d_theta"][::8]]
        norm = max(mpmath.sqrt(a * a + b * b) for a, b in zip(stored_r, stored_t))
        diff = max(mpmath.sqrt((a - c) ** 2 + (b - d) ** 2) for a, b, c, d in zip(d_r, d_t, stored_r, stored_t))
    assert diff <= norm * mpmath.mpf(10) ** -(TABLE["digits"] - 2)
