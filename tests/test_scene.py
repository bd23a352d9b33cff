"""Scene: validated data only; the solvers take it as ``scene=`` and agree with the keyword form."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import oddgrowth
from oddgrowth.theory import Material, Scene, SphereGrowth

PARAMS = dict(kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0)


def test_scene_and_functional_api_agree():
    scene = Scene.from_params(**PARAMS)
    r = scene.grid(21)
    assert r[0] == 0.0 and r[-1] == 75.0 and len(r) == 21
    d_r, d_t = oddgrowth.displacement(r, scene=scene)
    f_r, f_t = oddgrowth.displacement(r, **PARAMS)
    np.testing.assert_array_equal(d_r, f_r)
    np.testing.assert_array_equal(d_t, f_t)
    assert oddgrowth.solve(scene.grid(), scene=scene).r.shape == (50,)
    assert scene.params() == PARAMS


def test_scene_and_parameters_are_exclusive():
    scene = Scene.from_params(**PARAMS)
    with pytest.raises(ValueError, match="scene= and kappa given together"):
        oddgrowth.displacement([1.0], scene=scene, kappa=0.1)
    with pytest.raises(TypeError, match="missing parameter"):
        oddgrowth.displacement([1.0], kappa=0.1)
    with pytest.raises(TypeError, match="scene=1 is not a Scene"):
        oddgrowth.displacement([1.0], scene=1)


def test_scene_validates_and_is_frozen():
    with pytest.raises(TypeError, match="material=1 is not a Material"):
        Scene(1, SphereGrowth(R=2.0, r_out=1.0))
    scene = Scene(Material(nu=0.1), SphereGrowth(R=2.0, r_out=1.0))
    with pytest.raises(AttributeError):
        scene.material = Material(nu=0.2)
    with pytest.raises(ValueError, match="n=1 must be an integer >= 2"):
        scene.grid(1)


def test_theory_imports_no_solver():
    code = "import sys, oddgrowth.theory; print(sorted(m for m in sys.modules if m.startswith('oddgrowth.numerics')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
