"""Material: validation, lam, the screening tensor and the eigen-frequencies."""

from __future__ import annotations

import math

import numpy as np
import pytest

from oddgrowth.theory.material import Material, double_root_theta, rotation


def test_lam_and_screening_tensor():
    m = Material(nu=0.35, kappa=0.026, theta=math.pi / 6)
    assert m.lam == pytest.approx(1.35 / 0.65, rel=1e-15)
    G = m.screening_tensor
    # main-text convention: [[cos, -sin], [sin, cos]]
    assert G[0, 1] < 0 < G[1, 0]
    np.testing.assert_allclose(
        G, 0.026 * np.array([[math.cos(math.pi / 6), -0.5], [0.5, math.cos(math.pi / 6)]]), rtol=1e-15
    )
    np.testing.assert_allclose(rotation(0.3) @ rotation(-0.3), np.eye(2), atol=1e-16)


@pytest.mark.parametrize(
    "theta, wrapped",
    [(0.5, 0.5), (math.pi, math.pi), (-math.pi, math.pi), (0.5 + 2 * math.pi, 0.5), (-7.0, -7.0 + 2 * math.pi)],
)
def test_theta_is_wrapped_to_minus_pi_pi(theta, wrapped):
    assert Material(nu=0.0, kappa=1.0, theta=theta).theta == pytest.approx(wrapped, abs=4e-15)
    assert -math.pi < Material(nu=0.0, kappa=1.0, theta=theta).theta <= math.pi


def test_theta_inside_range_is_kept_bit_for_bit():
    theta = 0.5345268685837521
    assert Material(nu=0.35, theta=theta).theta == theta


def test_omegas_match_the_paper_expression_and_double_root():
    m = Material(nu=0.35, kappa=0.026, theta=math.pi / 6)
    lam = m.lam
    root = math.sqrt((lam + 2) ** 2 * math.cos(m.theta) ** 2 - 4 * (lam + 1))
    paper_m = m.kappa / (2 * (lam + 1)) * ((lam + 2) * math.cos(m.theta) - root)
    paper_p = m.kappa / (2 * (lam + 1)) * ((lam + 2) * math.cos(m.theta) + root)
    assert m.omega_sq[0].real == pytest.approx(paper_m, rel=1e-13)
    assert m.omega_sq[1].real == pytest.approx(paper_p, rel=1e-13)
    assert m.omega_m.real == pytest.approx(math.sqrt(paper_m), rel=1e-13)
    # discriminant in nu form equals (1-nu)^2 times the paper's
    assert m.double_root_discriminant == pytest.approx(
        (1 - m.nu) ** 2 * ((lam + 2) ** 2 * math.cos(m.theta) ** 2 - 4 * (lam + 1)), rel=1e-12
    )
    complex_pair = Material(nu=0.35, kappa=0.026, theta=1.2).omega_sq
    assert complex_pair[0] == complex_pair[1].conjugate() and complex_pair[0].imag < 0


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(nu=1.0), r"nu=1.0 is outside \(-1, 1\)"),
        (dict(nu=0.2, kappa=-1.0), r"kappa=-1.0 must be >= 0"),
        (dict(nu=0.2, theta=float("nan")), r"theta=nan is not finite"),
        (dict(nu=float("inf")), r"nu=inf is not finite"),
    ],
)
def test_validation_messages(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Material(**kwargs)


def test_rejects_non_numbers_and_booleans():
    with pytest.raises(TypeError, match="nu=True is not a real number"):
        Material(nu=True)
    with pytest.raises(TypeError, match="kappa=None is not a real number"):
        Material(nu=0.1, kappa=None)


def test_double_root_theta_zeroes_the_discriminant():
    for nu in (-0.9, 0.0, 0.35, 0.95):
        m = Material(nu=nu, kappa=1.0, theta=double_root_theta(nu))
        assert abs(m.double_root_discriminant) < 1e-14
        mu_m, mu_p = m.omega_sq
        assert abs(mu_m - mu_p) < 1e-6 * abs(mu_p)


def test_invariants_and_eigenvalues_agree_with_the_generated_code():
    from oddgrowth.numerics import _generated as gen
    from oddgrowth.theory.material import eigenvalues, screening_invariants

    rng = np.random.default_rng(3)
    for kappa, theta, nu in rng.uniform([0.0, -3.1, -0.95], [5.0, 3.1, 0.95], size=(50, 3)):
        # the same operations in the same order: bit-identical
        assert screening_invariants(kappa, theta, nu) == tuple(
            float(x) for x in gen.screening_invariants(kappa, theta, nu)
        )
        mu_m, mu_p = eigenvalues(kappa, theta, nu)
        ref_m, ref_p = gen.omega_sq(kappa, theta, nu)
        scale = max(abs(ref_m), abs(ref_p), 1e-300)
        assert abs(mu_m - ref_m) <= 1e-13 * scale and abs(mu_p - ref_p) <= 1e-13 * scale
