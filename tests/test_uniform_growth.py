"""Uniform growth (theory/growth/uniform.py): the null probe whose continuum response is zero for every material.

The solver returns exactly 0 with a zero error bound; the MD grows every radius by (1 + A)^a; the fit refuses
data grown this way with one line that says why and what to use instead (the profile and its tangential magnitude
test, which need no model); and the magnitude test runs on such a packing.
"""

from __future__ import annotations

import numpy as np
import pytest

import oddgrowth
from oddgrowth.numerics.fields import solver_for
from oddgrowth.numerics.smooth_field import solve_smooth_field
from oddgrowth.theory.growth import FIELDS, Uniform, field_from_json


def test_uniform_is_registered_constant_and_checked():
    assert FIELDS["uniform"] is Uniform
    u = Uniform(0.01, r_out=20.0)
    r = np.linspace(0.0, 20.0, 7)
    assert np.array_equal(u.phi(r), np.full(7, 1.01)) and np.array_equal(u.dphi_dr(r), np.zeros(7))
    assert field_from_json(u.to_json(), r_out=20.0) == u
    with pytest.raises(ValueError, match=r"amplitude=0.0 must be non-zero"):
        Uniform(0.0)
    with pytest.raises(ValueError, match=r"amplitude=-1.0 must be > -1"):
        Uniform(-1.0)


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
@pytest.mark.parametrize("material", [dict(kappa=0.026, theta=0.5235987755982988, nu=0.35),
                                      dict(kappa=0.0, theta=0.0, nu=-0.1), dict(kappa=0.3, theta=1.2, nu=0.9)])
def test_no_material_responds_to_uniform_growth(wall, material):
    """``d = 0`` exactly (derived in derivations/fields_checks.py), with a zero bound, not an infinite one."""
    r = np.linspace(0.0, 75.0, 31)
    field = Uniform(0.01)
    assert solver_for(field.on_disk(75.0)) is solve_smooth_field
    sol = oddgrowth.solve(r, **material, r_out=75.0, growth=field, wall=wall)
    assert not np.any(sol.d_r) and not np.any(sol.d_theta) and sol.error_bound == 0.0


def test_grains_grow_uniformly_fit_refuses_and_the_magnitude_test_runs(tmp_path, capsys):
    from oddgrowth.analysis.data.readers import read_displacements
    from oddgrowth.analysis.fit.datasets import profile_data
    from oddgrowth.cli import main
    from oddgrowth.numerics.md.parameters import SimulationParameters
    from oddgrowth.numerics.md.protocol import simulate

    out = tmp_path / "u.npz"
    simulate(SimulationParameters(N=120, pressure=2.0, seed=3, growth={"name": "uniform", "amplitude": 0.005}),
             str(out), checkpoint_interval=None)
    with np.load(out) as a:
        np.testing.assert_allclose(a["radii_after"], a["radii_before"] * 1.005**0.5, rtol=1e-15)
        assert a["pressure_after"] > a["pressure_before"]  # more grain area in the same wall
        r_out, center = float(a["r_out"]), a["center"]
    p = profile_data(read_displacements(str(out)), r_out=r_out, center=center, bootstrap=0)
    m = p.tangential_magnitude
    assert m["dof"] == 3 and 1 / 128 <= m["p_value"] <= 1.0
    capsys.readouterr()
    assert main(["fit", str(out), "--null-replicates", "0"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "such as uniform growth" in err and "oddgrowth profile" in err
