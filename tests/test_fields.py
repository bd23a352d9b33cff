"""The evaluator registry (numerics/fields.py): which evaluator solves which field; the scaled sphere; a new field
is one class."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import oddgrowth
from oddgrowth.numerics.bessel_solution import solve_sphere
from oddgrowth.numerics.fields import solver_for
from oddgrowth.numerics.gaussian_bump import solve_gaussian_bump
from oddgrowth.numerics.inclusion import solve_inclusion
from oddgrowth.numerics.smooth_field import solve_smooth_field
from oddgrowth.theory.growth import FIELDS, GaussianBump, GrowthField, Inclusion, Sphere, SphereGrowth

RO = 75.0
SCENE = dict(kappa=0.026, theta=0.5235987755982988, nu=0.35, r_out=RO)
R = np.linspace(0.0, RO, 17)


def test_each_field_gets_its_evaluator():
    assert solver_for(Sphere(450.0, r_out=RO)) is solve_sphere
    assert solver_for(SphereGrowth(450.0, RO)) is solve_sphere
    assert solver_for(GaussianBump(0.01, 20.0, r_out=RO)) is solve_gaussian_bump
    assert solver_for(Inclusion(5.0, 0.1, r_out=RO)) is solve_inclusion


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
@pytest.mark.parametrize("source", ["leading", "exact"])
def test_scaled_sphere_is_the_amplitude_times_the_papers_field(wall, source):
    """``Sphere(R, E)``: ``phi = 1 + E (phi_s - 1)``, so the response is E times the paper's, bit for bit (the same
    multiplication); at E = 1 the same numbers as ``R=``."""
    paper = oddgrowth.solve(R, **SCENE, R=450.0, wall=wall, source=source)
    for E in (0.05, -0.5, 2.0):
        scaled = oddgrowth.solve(R, **SCENE, growth=Sphere(450.0, amplitude=E), wall=wall, source=source)
        np.testing.assert_array_equal(scaled.d_r, E * paper.d_r)
        np.testing.assert_array_equal(scaled.d_theta, E * paper.d_theta)
        assert (scaled.condition, scaled.error_bound, scaled.evaluator) == (paper.condition, paper.error_bound,
                                                                            paper.evaluator)
    one = oddgrowth.solve(R, **SCENE, growth=Sphere(450.0), wall=wall, source=source)
    np.testing.assert_array_equal(one.d_r, paper.d_r)
    np.testing.assert_array_equal(one.d_theta, paper.d_theta)
    field = Sphere(450.0, amplitude=0.3, r_out=RO)
    np.testing.assert_allclose(field.phi(R), 1.0 + 0.3 * (SphereGrowth(450.0, RO).phi(R) - 1.0), rtol=4e-16)


@pytest.fixture
def parabola_class():
    """A field added the way the README says: one class (the sphere's leading-order field, written anew)."""
    from oddgrowth.theory import validate
    from oddgrowth.theory.growth import register

    @register
    @dataclasses.dataclass(frozen=True, repr=False)
    class Parabola(GrowthField):
        name = "test-parabola"
        R: float

        def __post_init__(self):
            object.__setattr__(self, "R", validate.positive("R", self.R))
            super().__post_init__()

        def _check(self, r_out):
            pass

        def _phi(self, r, r_out):
            return 1.0 + (0.25 * r_out**2 - 0.5 * r * r) / self.R**2

        def _dphi_dr(self, r, r_out):
            return -r / self.R**2

    yield Parabola
    del FIELDS["test-parabola"]


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
def test_a_new_field_is_one_class_solved_by_the_general_evaluator(parabola_class, wall):
    """No numerics for it: the general evaluator solves it from ``dphi_dr``, and where a closed form exists (this is the
    sphere's leading source) it agrees within both bounds."""
    field = parabola_class(450.0)
    assert solver_for(field.on_disk(RO)) is solve_smooth_field
    sol = oddgrowth.solve(R, **SCENE, growth=field, wall=wall)
    closed = oddgrowth.solve(R, **SCENE, R=450.0, wall=wall)
    err = np.max(np.hypot(sol.d_r - closed.d_r, sol.d_theta - closed.d_theta)) / np.max(np.hypot(closed.d_r,
                                                                                                 closed.d_theta))
    assert err <= sol.error_bound + closed.error_bound
    assert sol.evaluator.startswith("spectral") and sol.source == "exact"
