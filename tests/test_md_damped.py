"""Damped Newtonian dynamics (numerics/md/damped.py)."""

import numpy as np
import pytest

from oddgrowth.numerics.md import damped, forces, packing


def squeezed(n=60, phi=0.86, seed=0):
    """Random placement at phi = 0.35 rescaled affinely to ``phi``: overlapping, far from balance."""
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    return packing.rescale(pos, forces.Disks(radii, rc), phi)


def test_damped_dynamics_reaches_f_tol():
    pos, disks = squeezed(n=40, phi=0.88, seed=0)
    res = damped.run(pos, disks, f_tol=1e-6, max_iterations=300_000)
    assert res.converged and res.method == "damped"
    check = forces.total_force(res.positions, disks, res.state.nlist, damped=False)
    assert forces.max_particle_force(check) < 1e-6


def test_mechanical_energy_decays_without_drag():
    # Contact damping only dissipates: kinetic + elastic energy never grows by more than the
    # O(dt^2) velocity-Verlet energy error (bounded here by 1e-3 of the initial energy).
    pos, disks = squeezed(n=40, phi=0.88, seed=1)
    state = damped.init(pos, disks)
    e0 = forces.elastic_energy(state.positions, disks, state.nlist)
    energies = []
    for _ in range(2000):
        state = damped.step(state, disks)
        kinetic = 0.5 * disks.mass * np.sum(state.velocities**2)
        energies.append(kinetic + forces.elastic_energy(state.positions, disks, state.nlist))
    energies = np.array(energies)
    assert energies[-1] < 0.5 * e0
    assert np.all(np.diff(energies) < 1e-3 * e0)


def test_undamped_verlet_conserves_energy():
    # gamma_n = 0, no drag: velocity Verlet conserves energy to O(dt^2); with dt = 0.002 the
    # relative drift over 2000 steps stays below 1e-3.
    pos, disks = squeezed(n=40, phi=0.88, seed=2)
    disks = forces.Disks(disks.radii, disks.container_radius, gamma_n=0.0)
    state = damped.init(pos, disks, dt=0.002)
    e0 = forces.elastic_energy(state.positions, disks, state.nlist)
    for _ in range(2000):
        state = damped.step(state, disks)
    e1 = 0.5 * np.sum(state.velocities**2) + forces.elastic_energy(state.positions, disks, state.nlist)
    assert e1 == pytest.approx(e0, rel=1e-3)
    assert np.sum(state.velocities**2) > 0.1 * e0  # energy really moved into motion


def test_global_drag_damps_a_free_disk():
    disks = forces.Disks([0.5, 0.5], container_radius=10.0)
    state = damped.init([[0.0, 0.0], [5.0, 0.0]], disks, velocities=[[1.0, 0.0], [0.0, 0.0]], drag=2.0)
    for _ in range(100):
        state = damped.step(state, disks)
    # LAMMPS-style Verlet evaluates the drag with the half-step velocity (first-order accurate
    # for velocity-dependent forces); the scalar recurrence of that scheme, to round-off ...
    eta, dt, v, f = 2.0, 0.01, 1.0, -2.0
    for _ in range(100):
        v_half = v + 0.5 * dt * f
        f = -eta * v_half
        v = v_half + 0.5 * dt * f
    assert state.velocities[0, 0] == pytest.approx(v, rel=1e-12)
    # ... which is exp(-eta t) = exp(-2) to O(eta^2 dt t) = 2 %.
    assert state.velocities[0, 0] == pytest.approx(np.exp(-2.0), rel=0.03)


def test_iteration_limit_reports_not_converged():
    pos, disks = squeezed(n=40, phi=0.88, seed=0)
    res = damped.run(pos, disks, f_tol=1e-6, max_iterations=50)
    assert not res.converged and res.iterations == 50 and res.max_force > 1e-6


def test_validation():
    disks = forces.Disks([0.5, 0.5], container_radius=3.0)
    with pytest.raises(ValueError, match="dt=0 must be > 0"):
        damped.init([[0.0, 0.0], [1.0, 0.0]], disks, dt=0)
    with pytest.raises(ValueError, match="max_iterations=-1"):
        damped.run([[0.0, 0.0], [1.0, 0.0]], disks, 1e-6, max_iterations=-1)
