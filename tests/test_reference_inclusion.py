"""The inclusion scene's mpmath oracle (Taylor-series shooting): exact where the answer is known, agrees with the
closed form of the derivation, and the stored table is what it computes."""

from __future__ import annotations

import json
import math
from pathlib import Path

import mpmath
import pytest

from oddgrowth.derivations import inclusion as derivation
from oddgrowth.numerics.reference_inclusion import boundary_matrix, reference_inclusion

TABLE = json.loads((Path(__file__).parent / "data" / "inclusion_reference.json").read_text())


def _radii(case):
    rs = [case["r_in"] + (case["r_out"] - case["r_in"]) * t for t in TABLE["fractions"]]
    rs[0], rs[-1] = case["r_in"], case["r_out"]
    return rs


@pytest.mark.parametrize("inner, wall", [("clamped", "clamped"), ("sliding", "sliding")])
def test_kappa_zero_is_elastic(inner, wall):
    rs = [0.5, 0.7, 1.0]
    d_r, d_t = reference_inclusion(rs, kappa=0.0, theta=0.4, nu=0.1, r_in=0.5, delta=0.1, r_out=1.0, inner=inner,
                                   wall=wall, digits=25)
    with mpmath.workdps(40):
        for x, a, b in zip(rs, d_r, d_t):
            x = mpmath.mpf(x)
            assert abs(a - mpmath.mpf(0.1) * mpmath.mpf(0.5) * (1 / x - x) / (1 - mpmath.mpf(0.25))) < 1e-26
            slope = -mpmath.mpf(0.1) * mpmath.mpf(0.5) * mpmath.tan(mpmath.mpf(0.4)) / (1 + mpmath.mpf(0.25))
            assert abs(b - (slope * x if inner == wall == "sliding" else 0)) < 1e-26


@pytest.mark.parametrize("theta", [0.3, 1.4, -2.6])
@pytest.mark.parametrize("inner, wall", derivation.COMBINATIONS)
def test_shooting_agrees_with_the_closed_form(theta, inner, wall):
    rs = [2.0, 10.0, 40.0, 75.0]
    p = dict(kappa=0.05, theta=theta, nu=0.2, r_in=2.0, delta=0.3, r_out=75.0)
    d_r, d_t = reference_inclusion(rs, **p, inner=inner, wall=wall, digits=25)
    with mpmath.workdps(50):
        f = derivation.closed_form_solution(*(mpmath.mpf(v) for v in p.values()), inner, wall)
        scale = max(abs(x) for x in d_r + d_t)
        for x, a, b in zip(rs, d_r, d_t):
            c_r, c_t = f(mpmath.mpf(x))
            assert abs(a - c_r) <= scale * mpmath.mpf(10) ** -24
            assert abs(b - c_t) <= scale * mpmath.mpf(10) ** -24


def test_stored_table_is_what_the_oracle_computes():
    sample = [c for c in TABLE["cases"] if c["expect"] == "value" and c["kappa"] * c["r_out"] ** 2 <= 3000][::25]
    assert len(sample) >= 4
    for case in sample:
        params = {k: case[k] for k in ("kappa", "theta", "nu", "r_in", "delta", "r_out", "inner", "wall")}
        d_r, d_t = reference_inclusion(_radii(case)[::3], **params, digits=20)
        with mpmath.workdps(40):
            scale = max(abs(x) for x in d_r + d_t)
            for got, stored in zip(d_r + d_t, case["d_r"][::3] + case["d_theta"][::3]):
                assert abs(got - mpmath.mpf(stored)) <= mpmath.mpf(10) ** -18 * scale


def test_the_resonances_are_zeros_of_the_boundary_determinant():
    (case,) = [c for c in TABLE["cases"] if c["expect"] == "resonance" and c["name"].startswith("CS weak pinning")]
    dets = []
    for f in (1 - 1e-9, 1 + 1e-9):
        M = boundary_matrix(kappa=case["kappa"] * f, theta=case["theta"], nu=case["nu"], r_in=case["r_in"],
                            r_out=case["r_out"], inner="clamped", wall="sliding")
        with mpmath.workdps(50):
            dets.append(mpmath.det(M))
    assert mpmath.sign(dets[0]) != mpmath.sign(dets[1])
    # the leading-order location of the derivation: kappa_res cos(theta) = 8 (r_in/r_out)^2
    assert case["kappa"] * case["r_out"] ** 2 * math.cos(case["theta"]) == pytest.approx(
        8 * (case["r_in"] / case["r_out"]) ** 2, rel=1e-3)


def test_errors_name_the_argument():
    with pytest.raises(ValueError, match="wall='free' is not one of clamped, sliding"):
        reference_inclusion([1.0], kappa=0, theta=0, nu=0, r_in=0.5, delta=0.1, r_out=1, wall="free")
    with pytest.raises(ValueError, match="inner='glued' is not one of clamped, sliding"):
        reference_inclusion([1.0], kappa=0, theta=0, nu=0, r_in=0.5, delta=0.1, r_out=1, inner="glued")
    with pytest.raises(ValueError, match="every r in"):
        reference_inclusion([0.1], kappa=0, theta=0, nu=0, r_in=0.5, delta=0.1, r_out=1)
