"""System and total force over a neighbour list (numerics/md/forces.py)."""

import importlib.util

import numpy as np
import pytest
from _md_systems import energy_of, overlapping_cluster

from oddgrowth.numerics.md import forces, hertz, neighbors, wall

KN = hertz.KN_PAPER


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("convention", ["concave", "lammps"])
def test_forces_are_minus_gradient_of_energy(seed, convention):
    pos, disks = overlapping_cluster(seed=seed)
    disks = forces.Disks(disks.radii, disks.container_radius, wall_convention=convention)
    nl = neighbors.build(pos, disks.radii, skin=1.0)
    f = forces.total_force(pos, disks, nl, damped=False)
    assert np.any(wall.wall_force(pos, disks) != 0), "the cluster must touch the wall"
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
    f_all, e_all = hertz.hertz_pair(pos, disks.radii, KN, disks.gamma_n, disks.mass, vel)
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


def test_layout_of_the_position_array_does_not_matter():
    # the kernel views C-contiguous [n, 2] float64 memory as complex numbers and copies anything else
    pos, disks = overlapping_cluster(seed=5)
    nl = neighbors.build(pos, disks.radii)
    reference = forces.hertz_neighbor_list(pos, disks, nl, damped=False)
    assert np.abs(reference).max() > 1.0
    strided = np.zeros((pos.shape[0], 4))
    strided[:, ::2] = pos
    for layout in (np.asfortranarray(pos), strided[:, ::2], pos.tolist()):
        np.testing.assert_array_equal(forces.hertz_neighbor_list(layout, disks, nl, damped=False), reference)


def test_no_candidate_pair_gives_float_zeros():
    disks = forces.Disks([0.5, 0.5], container_radius=5.0)
    pos = np.array([[-2.0, 0.0], [2.0, 0.0]])
    f, e = forces.hertz_neighbor_list(pos, disks, neighbors.build(pos, disks.radii), damped=False, energy=True)
    assert f.dtype == np.float64 and f.shape == (2, 2) and not f.any() and e == 0.0


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
@pytest.mark.parametrize("damped", [False, True])
def test_coincident_centres_are_an_error_naming_them_in_both_kernels(kernel, damped):
    """The contact direction of two coincident centres is 0/0: the compiled kernel raised ZeroDivisionError from
    inside its loop, the numpy kernel returned NaN forces (with a RuntimeWarning) that a relaxation iterated on."""
    import dataclasses
    import warnings

    from oddgrowth.numerics.md.kernel import Kernel

    if kernel == "numba":
        assert importlib.util.find_spec("numba"), "the test extras include numba: pip install '.[test,lammps,fast]'"
    pos, disks = overlapping_cluster(seed=2)
    disks = dataclasses.replace(disks, kernel=Kernel(kernel))
    pos[4] = pos[9]
    nl = neighbors.build(pos, disks.radii, skin=0.2)
    velocities = np.ones_like(pos) if damped else None
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no RuntimeWarning on the way
        with pytest.raises(forces.NonFiniteForceError,
                           match=r"1 pairs of disks have coincident centres \(first: disks 4 and 9 at"):
            forces.total_force(pos, disks, nl, velocities, damped=damped)
    pos[4, 0] = np.inf
    with pytest.raises(forces.NonFiniteForceError, match="the centres of 1 disks are not finite"):
        forces.hertz_neighbor_list(pos, disks, nl)


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
@pytest.mark.parametrize("method", ["fire", "damped", "newton"])
def test_a_relaxation_stops_on_a_non_finite_force(kernel, method):
    """Instead of iterating on NaN (the numpy kernel's newton ran for minutes), every relaxer stops at once."""
    import dataclasses

    from oddgrowth.numerics.md import relax
    from oddgrowth.numerics.md.kernel import Kernel

    if kernel == "numba":
        assert importlib.util.find_spec("numba"), "the test extras include numba: pip install '.[test,lammps,fast]'"
    pos, disks = overlapping_cluster(seed=2)
    disks = dataclasses.replace(disks, kernel=Kernel(kernel))
    pos[4] = pos[9]
    with pytest.raises(forces.NonFiniteForceError, match="coincident centres"):
        relax.run(method, pos, disks, f_tol=1e-6, max_iterations=200)
