"""Scene: the object form agrees with the functional form."""

from __future__ import annotations

import math

import numpy as np
import pytest

import oddgrowth
from oddgrowth.theory import Material, Scene, SphereGrowth


def test_scene_and_functional_api_agree():
    params = dict(kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0)
    scene = Scene.from_params(**params)
    r = scene.grid(21)
    assert r[0] == 0.0 and r[-1] == 75.0 and len(r) == 21
    d_r, d_t = scene.displacement(r)
    f_r, f_t = oddgrowth.displacement(r, **params)
    np.testing.assert_array_equal(d_r, f_r)
    np.testing.assert_array_equal(d_t, f_t)
    assert scene.solve().r.shape == (50,)
    p_r, _ = scene.paper_formula(r)
    np.testing.assert_allclose(p_r, d_r, rtol=1e-9, atol=1e-12)


def test_scene_validates_and_is_frozen():
    with pytest.raises(TypeError, match="material=1 is not a Material"):
        Scene(1, SphereGrowth(R=2.0, r_out=1.0))
    scene = Scene(Material(nu=0.1), SphereGrowth(R=2.0, r_out=1.0))
    with pytest.raises(AttributeError):
        scene.material = Material(nu=0.2)
    with pytest.raises(ValueError, match="n=1 must be an integer >= 2"):
        scene.grid(1)
