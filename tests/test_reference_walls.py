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


# --- growth fields other than the paper's sphere (growth=; tests/data/field_reference.json) -------------------------
FIELD_TABLE = json.loads((Path(__file__).parent / "data" / "field_reference.json").read_text())


def test_stored_field_table_is_what_the_oracle_computes():
    sample = [c for c in FIELD_TABLE["cases"] if c["expect"] == "value"][::25]
    assert len(sample) >= 4
    r = FIELD_TABLE["r"]
    for case in sample:
        params = {k: case[k] for k in ("kappa", "theta", "nu")}
        d_r, d_t = reference_displacement_walls(r, **params, r_out=FIELD_TABLE["r_out"], wall=case["wall"],
                                                source="exact", growth=FIELD_TABLE["fields"][case["field"]],
                                                digits=20)
        with mpmath.workdps(40):
            scale = max(abs(x) for x in d_r + d_t)
            for got, stored in zip(d_r + d_t, case["d_r"] + case["d_theta"]):
                assert abs(got - mpmath.mpf(stored)) <= mpmath.mpf(10) ** -18 * scale


def _elastic_closed_forms(field, nu, theta, r):
    """``(d_r, B0)`` at kappa = 0 from the sympy derivation (:mod:`oddgrowth.derivations.fields`), evaluated in
    mpmath: an independent check of the oracle's Taylor coefficients and its torque-balance limit."""
    import sympy as sp

    from oddgrowth.derivations import fields as derived
    from oddgrowth.derivations import symbols as sym

    A_amp, E_amp, R, nu_s, r_s, r_out, theta_s, width = (sym.A_amp, sym.E_amp, sym.R, sym.nu, sym.r, sym.r_out,
                                                         sym.theta, sym.width)

    exact = sp.Rational  # the binary doubles, exactly (a sympy Float would round the algebra to its 53 bits)
    if field["name"] == "gaussian":
        d_r, b0 = derived.gaussian_elastic_closed(), derived.gaussian_B0_closed()
        subs = {A_amp: exact(field["amplitude"]), width: exact(field["width"])}
    else:
        d_r = derived.sphere_exact_elastic_closed()
        b0 = derived.rotation_limit(d_r)
        subs = {E_amp: exact(field["amplitude"]), R: exact(field["R"])}
    subs.update({nu_s: exact(nu), r_out: 75})
    d_r_f = sp.lambdify(r_s, d_r.subs(subs), "mpmath")
    b0_f = sp.lambdify(theta_s, b0.subs(subs), "mpmath")
    return [d_r_f(mpmath.mpf(x)) for x in r], b0_f(mpmath.mpf(theta))


@pytest.mark.parametrize("field", [{"name": "gaussian", "amplitude": -0.02, "width": 7.5},
                                   {"name": "gaussian", "amplitude": 0.01, "width": 225.0},
                                   {"name": "sphere", "R": 150.0, "amplitude": -0.5}])
def test_field_oracle_at_kappa_zero_is_the_derived_closed_form(field):
    r = [1e-3, 5.0, 20.0, 60.0, 75.0]  # (the closed form of the bump is 0/0 at r = 0)
    with mpmath.workdps(40):
        ref_r, b0 = _elastic_closed_forms(field, 0.3, 0.7, r)
        for wall in ("clamped", "sliding"):
            d_r, d_t = reference_displacement_walls(r, kappa=0.0, theta=0.7, nu=0.3, r_out=75.0, wall=wall,
                                                    source="exact", growth=field, digits=25)
            scale = max(abs(x) for x in ref_r)
            assert max(abs(a - b) for a, b in zip(d_r, ref_r)) <= scale * mpmath.mpf(10) ** -23
            expected_t = [b0 * mpmath.mpf(x) if wall == "sliding" else 0 for x in r]
            assert max(abs(a - b) for a, b in zip(d_t, expected_t)) <= scale * mpmath.mpf(10) ** -23


def test_scaled_sphere_oracle_is_the_amplitude_times_the_papers():
    p = dict(kappa=0.03, theta=1.1, nu=0.2, r_out=75.0, wall="sliding", source="exact", digits=25)
    a = reference_displacement_walls([10.0, 50.0], **p, R=200.0)
    b = reference_displacement_walls([10.0, 50.0], **p, growth={"name": "sphere", "R": 200.0, "amplitude": -0.25})
    with mpmath.workdps(40):
        for x, y in zip(a[0] + a[1], b[0] + b[1]):
            assert abs(-0.25 * x - y) <= abs(x) * mpmath.mpf(10) ** -24


def test_field_errors_name_the_argument():
    bump = {"name": "gaussian", "amplitude": 0.01, "width": 10.0}
    with pytest.raises(ValueError, match="R= and growth= given together"):
        reference_displacement_walls([0.0], kappa=0, theta=0, nu=0, R=2, r_out=1, growth=bump)
    with pytest.raises(ValueError, match="a Gaussian bump has no leading-order part"):
        reference_displacement_walls([0.0], kappa=0.1, theta=0, nu=0, r_out=1, growth=bump, source="leading")
    with pytest.raises(ValueError, match=r"no Taylor coefficients for this field \(one of sphere, gaussian\)"):
        reference_displacement_walls([0.0], kappa=0.1, theta=0, nu=0, r_out=1, growth={"name": "inclusion"})
    with pytest.raises(ValueError, match="method='boundary' needs source='leading' and the paper's sphere"):
        reference_displacement_walls([0.0], kappa=0.1, theta=0, nu=0, r_out=1, growth=bump, method="boundary")
    with pytest.raises(TypeError, match="give R"):
        reference_displacement_walls([0.0], kappa=0.1, theta=0, nu=0, r_out=1)
