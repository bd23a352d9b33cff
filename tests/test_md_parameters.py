"""Run parameters and their validation (numerics/md/parameters.py)."""

import pytest

from oddgrowth.numerics.md.parameters import SimulationParameters


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(N=1, pressure=1.0), r"N=1 must be an integer in \[2, 2000000\]"),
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
        SimulationParameters(**kwargs)


def test_json_round_trip_and_resume_key():
    p = SimulationParameters(N=50, pressure=0.3, seed=2, R=40.0, max_iterations=7)
    assert SimulationParameters.from_json(p.to_json()) == p
    assert "max_iterations" not in p.resume_key() and p.resume_key()["R"] == 40.0
