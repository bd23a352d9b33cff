"""The general evaluator of smooth growth fields: against the 30-digit field table, the closed forms, its limits."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import oddgrowth
from oddgrowth.numerics import _generated as gen
from oddgrowth.numerics import blocks
from oddgrowth.numerics.chebyshev import N_MAX, SpectralResolutionError
from oddgrowth.numerics.smooth_field import MIN_TOL, solve_smooth_field
from oddgrowth.theory.errors import ResonanceError
from oddgrowth.theory.growth import GaussianBump, Sphere, field_from_dict
from oddgrowth.theory.material import Material

EPS = float(np.finfo(float).eps)
TABLE = json.loads((Path(__file__).parent / "data" / "field_reference.json").read_text())
RADII = np.array(TABLE["r"])
RO = TABLE["r_out"]
VALUES = [c for c in TABLE["cases"] if c["expect"] == "value"]
RESONANT = [c for c in TABLE["cases"] if c["expect"] == "resonance"]
#: the accuracy standard of the solvers (the issue's target), wherever the problem itself allows it: a condition
#: number below 1e4 leaves at least 1e-12 of headroom
TARGET, WELL_CONDITIONED = 1e-10, 1e4


def _field(case):
    return field_from_dict(TABLE["fields"][case["field"]], RO)


def _material(case):
    return Material(nu=case["nu"], kappa=case["kappa"], theta=case["theta"])


def _err(sol, case):
    ref_r = np.array([float(x) for x in case["d_r"]])
    ref_t = np.array([float(x) for x in case["d_theta"]])
    return float(np.max(np.hypot(sol.d_r - ref_r, sol.d_theta - ref_t)) / np.max(np.hypot(ref_r, ref_t)))


def _ids(cases):
    return [f"{c['field']} {c['wall']} {c['group']}: {c['name']}" for c in cases]


@pytest.mark.parametrize("case", VALUES, ids=_ids(VALUES))
def test_general_evaluator_matches_the_30_digit_table_within_its_bound(case):
    """Every field of the table (Gaussian bumps of width r_out/10 to 3 r_out, scaled spheres), both walls, by the
    general evaluator itself; tolerance: the reported error_bound (it is meant to bound the error), and the 1e-10
    target where the condition number allows it."""
    sol = solve_smooth_field(RADII, _material(case), _field(case), wall=case["wall"], source=None, tol=None)
    err = _err(sol, case)
    assert err <= sol.error_bound, f"{sol.evaluator}: error {err:.3g} > bound {sol.error_bound:.3g}"
    if sol.condition < WELL_CONDITIONED:
        assert err <= TARGET
    assert sol.source == "exact" and sol.wall == case["wall"] and sol.evaluator.startswith("spectral (N=")


@pytest.mark.parametrize("case", VALUES, ids=_ids(VALUES))
def test_solve_matches_the_30_digit_table_within_its_bound(case):
    """``oddgrowth.solve(growth=...)``: the bump's evaluator (closed form at kappa = 0), the sphere's (amplitude x the
    closed form + spectral remainder); tolerance: the reported error_bound."""
    sol = oddgrowth.solve(RADII, kappa=case["kappa"], theta=case["theta"], nu=case["nu"], r_out=RO,
                          growth=_field(case), wall=case["wall"], source="exact")
    err = _err(sol, case)
    assert err <= sol.error_bound, f"{sol.evaluator}: error {err:.3g} > bound {sol.error_bound:.3g}"
    if sol.condition < WELL_CONDITIONED:
        assert err <= TARGET


@pytest.mark.parametrize("case", RESONANT, ids=_ids(RESONANT))
def test_resonances_of_the_wall_raise(case):
    """At the nearest double to a resonance of the scene's own wall system no solution is returned."""
    with pytest.raises(ResonanceError, match="resonance"):
        solve_smooth_field(RADII, _material(case), _field(case), wall=case["wall"], source=None, tol=None)
    with pytest.raises(ResonanceError, match="resonance"):
        oddgrowth.solve(RADII, kappa=case["kappa"], theta=case["theta"], nu=case["nu"], r_out=RO, growth=_field(case),
                        wall=case["wall"])


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
@pytest.mark.parametrize("X, theta", [(1e4, 0.0), (1e5, 0.3), (1e6, 0.0), (1e4, 1.2), (1e6, 1.2), (1e6, 2.5)])
def test_large_kappa_against_the_sphere_closed_form(X, theta, wall):
    """``kappa r_out^2`` to 1e6 (``omega r_out = 1000`` at ``theta = 0``, complex frequencies at 1.2 and 2.5), where the
    series oracle costs minutes a case: the general evaluator on the paper's sphere (leading source, from
    ``leading_source()`` alone) against its closed form.  Tolerance: the sum of both reported bounds, and 1e-10."""
    r = np.linspace(0.0, RO, 301)
    field = Sphere(450.0, r_out=RO)
    material = Material(nu=0.35, kappa=X / RO**2, theta=theta)
    closed = oddgrowth.solve(r, kappa=X / RO**2, theta=theta, nu=0.35, R=450.0, r_out=RO, wall=wall)
    sol = solve_smooth_field(r, material, field, wall=wall, source="leading", tol=None)
    err = np.max(np.hypot(sol.d_r - closed.d_r, sol.d_theta - closed.d_theta)) / np.max(np.hypot(closed.d_r,
                                                                                                 closed.d_theta))
    assert err <= sol.error_bound + closed.error_bound
    assert err <= TARGET
    assert sol.source == "leading"


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
def test_exact_sphere_source_against_the_closed_form_plus_remainder(wall):
    """The two exact-source evaluators of the sphere (general spectral; closed form + spectral remainder) agree to
    their bounds at kappa r_out^2 = 1e5 (complex) and 3e5 (real frequencies)."""
    r = np.linspace(0.0, RO, 101)
    field = Sphere(150.0, r_out=RO)
    for X, theta in ((1e5, 1.2), (3e5, 0.0)):
        material = Material(nu=0.3, kappa=X / RO**2, theta=theta)
        general = solve_smooth_field(r, material, field, wall=wall, source=None, tol=None)
        remainder = oddgrowth.solve(r, kappa=X / RO**2, theta=theta, nu=0.3, R=150.0, r_out=RO, wall=wall,
                                    source="exact")
        scale = np.max(np.hypot(remainder.d_r, remainder.d_theta))
        diff = np.max(np.hypot(general.d_r - remainder.d_r, general.d_theta - remainder.d_theta)) / scale
        assert diff <= general.error_bound + remainder.error_bound


@pytest.mark.parametrize("width", [0.75, 7.5, 75.0, 750.0])
@pytest.mark.parametrize("theta", [0.0, 0.5, -2.0])
def test_kappa_zero_matches_the_generated_closed_forms(width, theta):
    """At kappa = 0 the general evaluator equals the derived elastic d_r of the bump (both walls) and the sliding
    wall's rotation B0 r (numerics/_generated.py); tolerance: its own error bound."""
    r = np.linspace(0.0, RO, 41)
    bump = GaussianBump(0.02, width, r_out=RO)
    material = Material(nu=0.3, kappa=0.0, theta=theta)
    d_r = gen.gaussian_elastic_displacement(r, 0.3, 0.02, width, RO)
    b0 = gen.gaussian_sliding_rotation_limit(theta, 0.3, 0.02, width, RO)
    for wall, d_t in (("clamped", 0.0 * r), ("sliding", b0 * r)):
        sol = solve_smooth_field(r, material, bump, wall=wall, source=None, tol=None)
        err = np.max(np.hypot(sol.d_r - d_r, sol.d_theta - d_t)) / np.max(np.hypot(d_r, d_t))
        assert err <= sol.error_bound
        assert sol.regime == "elastic"
    sphere = Sphere(200.0, amplitude=-0.4, r_out=RO)
    sol = solve_smooth_field(r, material, sphere, wall="clamped", source=None, tol=None)
    exact = -0.4 * gen.sphere_exact_elastic_displacement(r, 0.3, 200.0, RO)
    assert np.max(np.abs(sol.d_r - exact)) <= sol.error_bound * np.max(np.abs(exact))


def test_tiny_kappa_is_continuous_with_kappa_zero():
    """kappa -> 0+: no division by kappa anywhere (the sliding wall's rotation is the limit kappa -> 0+)."""
    r = np.linspace(0.0, RO, 17)
    bump = GaussianBump(0.01, 20.0, r_out=RO)
    for wall in ("clamped", "sliding"):
        zero = oddgrowth.solve(r, kappa=0.0, theta=0.7, nu=0.3, r_out=RO, growth=bump, wall=wall)
        for kappa in (1e-300, 1e-14 / RO**2):
            tiny = oddgrowth.solve(r, kappa=kappa, theta=0.7, nu=0.3, r_out=RO, growth=bump, wall=wall)
            scale = np.max(np.hypot(zero.d_r, zero.d_theta))
            assert np.max(np.hypot(tiny.d_r - zero.d_r, tiny.d_theta - zero.d_theta)) <= 1e-12 * scale


def test_kappa_zero_sliding_at_theta_pi_over_2_has_no_finite_rotation():
    bump = GaussianBump(0.01, 20.0, r_out=RO)
    for evaluate in (lambda m: solve_smooth_field(RADII, m, bump, wall="sliding", source=None, tol=None),
                     lambda m: oddgrowth.solve(RADII, kappa=0.0, theta=m.theta, nu=m.nu, r_out=RO, growth=bump,
                                               wall="sliding")):
        with pytest.raises(ResonanceError, match=r"rotation .*unbounded"):
            evaluate(Material(nu=0.3, kappa=0.0, theta=math.pi / 2))


def test_source_leading_without_a_closed_form_names_the_field():
    bump = GaussianBump(0.01, 20.0, r_out=RO)
    with pytest.raises(ValueError, match=r"source='leading': the growth field gaussian\(amplitude=0.01, width=20\) has "
                                         "no closed-form leading part"):
        oddgrowth.solve(RADII, kappa=0.01, theta=0.5, nu=0.3, r_out=RO, growth=bump, source="leading")
    with pytest.raises(ValueError, match="has no closed-form leading part"):
        oddgrowth.solve(RADII, kappa=0.0, theta=0.5, nu=0.3, r_out=RO, growth=bump, source="leading")


def test_a_bump_too_narrow_to_resolve_raises_naming_cause_and_limit():
    """w = r_out/300 needs about 1500 points in t: more than N_MAX; refused before any large system is solved."""
    bump = GaussianBump(0.01, RO / 300, r_out=RO)
    with pytest.raises(SpectralResolutionError,
                       match=rf"growth source of gaussian\(amplitude=0.01, width=0.25\) on r_out=75.0 is not resolved "
                             rf"by the spectral solver: {N_MAX} Chebyshev points .* about r_out/150"):
        oddgrowth.solve(RADII, kappa=0.01, theta=0.5, nu=0.3, r_out=RO, growth=bump)
    # the closed form at kappa = 0 needs no resolution
    assert np.all(np.isfinite(oddgrowth.solve(RADII, kappa=0.0, theta=0.5, nu=0.3, r_out=RO, growth=bump).d_r))


def test_beyond_the_oscillation_limit_it_raises_naming_the_field():
    bump = GaussianBump(0.01, 20.0, r_out=RO)
    with pytest.raises(SpectralResolutionError, match=r"Re\(omega\) r_out = 1140 > 1100 .* no evaluator resolves the "
                                                      r"growth field gaussian"):
        oddgrowth.solve(RADII, kappa=1.3e6 / RO**2, theta=0.0, nu=0.35, r_out=RO, growth=bump)


def test_narrow_bump_needs_more_points_and_stays_within_its_bound():
    """w = r_out/100: N = 512-1024; tol is met by the reported bound (relative to max |d|, which sits near the origin),
    and the bound holds against the tighter default solution."""
    r = np.linspace(0.0, RO, 2001)
    bump = GaussianBump(0.01, RO / 100, r_out=RO)
    material = Material(nu=0.3, kappa=146.25 / RO**2, theta=0.5)
    sol = solve_smooth_field(r, material, bump, wall="sliding", source=None, tol=1e-10)
    fine = solve_smooth_field(r, material, bump, wall="sliding", source=None, tol=None)
    assert int(sol.evaluator.split("N=")[1].rstrip(")")) >= 512
    diff = np.max(np.hypot(sol.d_r - fine.d_r, sol.d_theta - fine.d_theta)) / np.max(np.hypot(fine.d_r, fine.d_theta))
    assert diff <= sol.error_bound + fine.error_bound and sol.error_bound <= 1e-10


def test_tolerance_is_met_trades_points_for_accuracy_and_is_floored():
    r = np.linspace(0.0, RO, 33)
    bump = GaussianBump(0.01, 7.5, r_out=RO)
    material = Material(nu=0.3, kappa=146.25 / RO**2, theta=0.5)
    loose = solve_smooth_field(r, material, bump, wall="clamped", source=None, tol=1e-4)
    tight = solve_smooth_field(r, material, bump, wall="clamped", source=None, tol=None)
    below = solve_smooth_field(r, material, bump, wall="clamped", source=None, tol=1e-30)
    n = [int(s.evaluator.split("N=")[1].rstrip(")")) for s in (loose, tight, below)]
    assert n[0] < n[1] <= n[2] and tight.error_bound < loose.error_bound <= 1e-4
    diff = np.max(np.hypot(loose.d_r - tight.d_r, loose.d_theta - tight.d_theta)) / np.max(np.abs(tight.d_r))
    assert diff <= loose.error_bound
    floor = solve_smooth_field(r, material, bump, wall="clamped", source=None, tol=MIN_TOL)
    np.testing.assert_array_equal(below.d_r, floor.d_r)  # tol below MIN_TOL is MIN_TOL


def test_blocks_give_the_same_values():
    """More radii than one block: evaluated in blocks, the same numbers."""
    r = np.linspace(0.0, RO, blocks.BLOCK_SIZE + 7)
    bump = GaussianBump(0.01, 20.0, r_out=RO)
    whole = oddgrowth.solve(r, kappa=0.03, theta=0.5, nu=0.3, r_out=RO, growth=bump, wall="sliding")
    part = oddgrowth.solve(r[-7:], kappa=0.03, theta=0.5, nu=0.3, r_out=RO, growth=bump, wall="sliding")
    np.testing.assert_array_equal(whole.d_r[-7:], part.d_r)
    np.testing.assert_array_equal(whole.d_theta[-7:], part.d_theta)
    assert whole.d_r.shape == r.shape and whole.d_r[-1] == 0.0


def test_mirror_symmetry_and_linearity_in_the_amplitude():
    """theta -> -theta mirrors d_theta; the response is linear in the bump's amplitude (to the bound)."""
    r = np.linspace(0.0, RO, 17)
    for wall in ("clamped", "sliding"):
        a = oddgrowth.solve(r, kappa=0.03, theta=0.8, nu=0.3, r_out=RO, growth=GaussianBump(0.01, 20.0), wall=wall)
        m = oddgrowth.solve(r, kappa=0.03, theta=-0.8, nu=0.3, r_out=RO, growth=GaussianBump(0.01, 20.0), wall=wall)
        d = oddgrowth.solve(r, kappa=0.03, theta=0.8, nu=0.3, r_out=RO, growth=GaussianBump(-0.03, 20.0), wall=wall)
        scale = np.max(np.hypot(a.d_r, a.d_theta))
        assert np.max(np.abs(m.d_r - a.d_r)) <= a.error_bound * scale
        assert np.max(np.abs(m.d_theta + a.d_theta)) <= a.error_bound * scale
        assert np.max(np.hypot(d.d_r + 3 * a.d_r, d.d_theta + 3 * a.d_theta)) <= 4 * a.error_bound * 3 * scale
