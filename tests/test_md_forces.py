"""Force law, energy, Hessian and pressure of the Hertzian disk model (numerics/md/forces.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oddgrowth.numerics.md import forces, neighbors

KN = forces.KN_PAPER


def overlapping_cluster(n=12, seed=0, rc=3.2):
    """Disks squeezed into a small container: many pair and wall overlaps."""
    rng = np.random.default_rng(seed)
    radii = rng.choice([0.4, 0.5, 0.6, 0.7], size=n)
    rho = (rc - 0.3) * np.sqrt(rng.random(n))
    ang = 2 * np.pi * rng.random(n)
    pos = np.column_stack((rho * np.cos(ang), rho * np.sin(ang)))
    return pos, forces.Disks(radii, rc)


def energy_of(pos, disks):
    return forces.elastic_energy(pos, disks, neighbors.build(pos, disks.radii, skin=1.0))


def test_hertz_force_values_and_no_contact():
    assert forces.hertz_force(0.01, 0.25, 2000.0) == pytest.approx(1.0, rel=1e-15)
    assert forces.hertz_force(-0.1, 0.25, 2000.0) == 0.0
    # Separating (v_n > 0) lowers the repulsion by sqrt(R delta) gamma m v_n (LAMMPS sign).
    f = forces.hertz_force(0.01, 0.25, 2000.0, gamma_n=100.0, m_eff=0.5, v_n=0.2)
    assert f == pytest.approx(np.sqrt(0.0025) * (20.0 - 10.0), rel=1e-14)


@settings(max_examples=50, deadline=None)
@given(delta=st.floats(1e-5, 0.2), r_eff=st.floats(0.1, 1.0))
def test_force_is_minus_energy_derivative(delta, r_eff):
    # U(delta) with r = Rsum - delta: F = dU/d(delta) = -dU/dr.  Central difference, relative
    # step 1e-5: truncation ~ (h/delta)^2 U''' ~ 1e-10, round-off ~ eps/1e-5 ~ 1e-11; tolerance 1e-7.
    h = 1e-5 * delta
    numeric = (forces.hertz_energy(delta + h, r_eff, KN) - forces.hertz_energy(delta - h, r_eff, KN)) / (2 * h)
    assert forces.hertz_force(delta, r_eff, KN) == pytest.approx(numeric, rel=1e-7)
    numeric_k = (forces.hertz_force(delta + h, r_eff, KN) - forces.hertz_force(delta - h, r_eff, KN)) / (2 * h)
    assert forces.hertz_stiffness(delta, r_eff, KN) == pytest.approx(numeric_k, rel=1e-7)


def test_effective_radius_and_wall_conventions():
    rc, r = 75.0, 0.7
    concave = forces.effective_radius(r, forces.wall_curvature_radius(rc, "concave"))
    lammps = forces.effective_radius(r, forces.wall_curvature_radius(rc, "lammps"))
    assert concave == pytest.approx(rc * r / (rc - r), rel=1e-15)
    assert lammps == pytest.approx(2 * rc * r / (2 * rc - r), rel=1e-15)
    with pytest.raises(ValueError, match="wall_convention='flat'"):
        forces.wall_curvature_radius(rc, "flat")


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("convention", ["concave", "lammps"])
def test_forces_are_minus_gradient_of_energy(seed, convention):
    pos, disks = overlapping_cluster(seed=seed)
    disks = forces.Disks(disks.radii, disks.container_radius, wall_convention=convention)
    nl = neighbors.build(pos, disks.radii, skin=1.0)
    f = forces.total_force(pos, disks, nl, damped=False)
    assert np.any(forces.wall_force(pos, disks) != 0), "the cluster must touch the wall"
    h = 1e-6
    numeric = np.zeros_like(pos)
    for k in range(pos.shape[0]):
        for d in range(2):
            p1, p2 = pos.copy(), pos.copy()
            p1[k, d] += h
            p2[k, d] -= h
            numeric[k, d] = -(energy_of(p1, disks) - energy_of(p2, disks)) / (2 * h)
    # Energies ~10, round-off 1e-15 * 10 / 1e-6 ~ 1e-8; truncation h^2 U''' ~ 1e-9: atol 1e-6.
    np.testing.assert_allclose(f, numeric, atol=1e-6 * max(1.0, np.abs(f).max()))


def test_neighbor_list_version_equals_all_pairs_sum():
    pos, disks = overlapping_cluster(seed=3)
    vel = np.random.default_rng(3).normal(size=pos.shape)
    nl = neighbors.build(pos, disks.radii, skin=0.2)
    f_nl, e_nl = forces.hertz_neighbor_list(pos, disks, nl, vel, energy=True)
    f_all, e_all = forces.hertz_pair(pos, disks.radii, KN, disks.gamma_n, disks.mass, vel)
    # Same terms, different summation order: a few ulps of the largest force.
    np.testing.assert_allclose(f_nl, f_all, rtol=0, atol=1e-12 * np.abs(f_all).max())
    assert e_nl == pytest.approx(e_all, rel=1e-13)


def test_newtons_third_law_with_damping():
    pos, disks = overlapping_cluster(seed=4)
    vel = np.random.default_rng(4).normal(size=pos.shape)
    nl = neighbors.build(pos, disks.radii)
    f = forces.hertz_neighbor_list(pos, disks, nl, vel)
    scale = np.abs(f).max()
    assert scale > 1.0
    # Pair forces cancel in pairs and are central: zero net force and torque up to round-off.
    np.testing.assert_allclose(f.sum(axis=0), 0.0, atol=1e-12 * scale * len(f))
    torque = np.sum(pos[:, 0] * f[:, 1] - pos[:, 1] * f[:, 0])
    assert abs(torque) < 1e-11 * scale * len(f)


def test_wall_force_is_radial_and_damped_like_pairs():
    disks = forces.Disks([0.5, 0.5], container_radius=2.0)
    pos = np.array([[1.52, 0.0], [-1.0, 0.0]])
    f = forces.wall_force(pos, disks)
    r_eff = forces.effective_radius(0.5, -2.0)
    assert f[0, 0] == pytest.approx(-forces.hertz_force(0.02, r_eff, KN), rel=1e-12)
    assert f[0, 1] == 0.0 and np.all(f[1] == 0.0)
    vel = np.array([[0.1, 0.0], [0.0, 0.0]])  # moving into the wall: v_n = v . (-x) < 0, more repulsion
    fd = forces.wall_force(pos, disks, vel)
    assert fd[0, 0] == pytest.approx(-forces.hertz_force(0.02, r_eff, KN, 100.0, 1.0, -0.1), rel=1e-12)
    assert abs(fd[0, 0]) > abs(f[0, 0])


def test_hessian_matches_finite_difference_of_forces():
    pos, disks = overlapping_cluster(seed=5)
    nl = neighbors.build(pos, disks.radii, skin=1.0)
    n = disks.n
    hess = forces.hessian(pos, disks, nl).toarray()
    np.testing.assert_allclose(hess, hess.T, atol=1e-10 * np.abs(hess).max())
    h = 1e-7
    numeric = np.zeros((2 * n, 2 * n))
    for col in range(2 * n):
        k, d = col % n, col // n
        p1, p2 = pos.copy(), pos.copy()
        p1[k, d] += h
        p2[k, d] -= h
        f1 = forces.total_force(p1, disks, nl, damped=False)
        f2 = forces.total_force(p2, disks, nl, damped=False)
        numeric[:, col] = -np.concatenate(((f1 - f2)[:, 0], (f1 - f2)[:, 1])) / (2 * h)
    # Forces ~100, round-off 1e-14/1e-7 ~ 1e-7 relative to stiffness ~1e3; atol 1e-5 x max.
    np.testing.assert_allclose(hess, numeric, atol=1e-5 * np.abs(hess).max())


def test_pressure_of_two_disks_by_hand():
    disks = forces.Disks([0.5, 0.5], container_radius=5.0)
    pos = np.array([[-0.49, 0.0], [0.49, 0.0]])
    nl = neighbors.build(pos, disks.radii)
    p, p_wall = forces.pressures(pos, disks, nl)
    f = forces.hertz_force(0.02, 0.25, KN)
    assert p == pytest.approx(f * 0.98 / (2 * np.pi * 25.0), rel=1e-13)
    assert p_wall == 0.0
    assert forces.contact_numbers(pos, disks, nl).tolist() == [1, 1]
    assert forces.mean_contact_force(pos, disks, nl) == pytest.approx(f, rel=1e-14)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(radii=[0.5, -0.1], container_radius=3.0), "radii min=-0.1"),
        (dict(radii=[0.5, 0.5], container_radius=0.4), "container_radius=0.4"),
        (dict(radii=[0.5, 0.5], container_radius=3.0, kn=0.0), "Kn=0.0 must be > 0"),
        (dict(radii=[0.5], container_radius=3.0), "n >= 2"),
    ],
)
def test_disks_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        forces.Disks(**kwargs)
