"""FIRE minimiser (numerics/md/fire.py)."""

import numpy as np
import pytest

from oddgrowth.numerics.md import fire, forces, packing


def squeezed(n=60, phi=0.86, seed=0):
    """Random placement at phi = 0.35 rescaled affinely to ``phi``: overlapping, far from balance."""
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    return packing.rescale(pos, forces.Disks(radii, rc), phi)


@pytest.mark.parametrize("seed", [0, 1])
def test_fire_reaches_f_tol(seed):
    pos, disks = squeezed(seed=seed)
    res = fire.run(pos, disks, f_tol=1e-6, max_iterations=100_000)
    assert res.converged and res.method == "fire"
    assert res.max_force < 1e-6
    check = forces.total_force(res.positions, disks, res.state.nlist, damped=False)
    assert forces.max_particle_force(check) == res.max_force


def test_energy_never_rises_across_an_accepted_step():
    pos, disks = squeezed(seed=2)
    params = fire.FireParameters(dt_start=0.02, dt_max_factor=20.0)  # aggressive: forces rejections
    state = fire.init(pos, disks, params)
    accepted = rejected = 0
    for _ in range(3000):
        new = fire.step(state, disks, params)
        if new.accepted_last:
            accepted += 1
            assert new.energy <= state.energy + params.energy_rtol * abs(state.energy)
        else:
            rejected += 1
            assert np.array_equal(new.positions, state.positions)
            assert new.dt == state.dt * params.f_dec and not np.any(new.velocities)
        state = new
    assert accepted > 100 and rejected > 0, "both branches must be exercised"


def test_power_test_uses_force_dot_velocity():
    # One disk pushed by the wall, velocity opposing the force: P = F.V < 0 must zero V and halve dt.
    disks = forces.Disks([0.5, 0.5], container_radius=2.0)
    state = fire.init([[1.45, 0.0], [-1.0, 0.0]], disks)
    state = fire.State(state.positions, np.array([[1e-3, 0.0], [0.0, 0.0]]), state.forces, state.energy,
                       state.nlist, 1e-4, 0.1)
    params = fire.FireParameters()
    new = fire.step(state, disks, params)
    # After the tiny step the force still points inwards (-x) while v is still +x: P < 0.
    assert new.accepted_last and not np.any(new.velocities)
    assert new.dt == pytest.approx(0.5e-4)


def test_state_round_trip_and_resume_is_bitwise():
    pos, disks = squeezed(seed=3)
    full = fire.run(pos, disks, 1e-6, 50_000)
    part = fire.run(pos, disks, 1e-6, 700)
    assert not part.converged and part.iterations == 700
    restored = fire.State.from_arrays(dict(part.state.to_arrays()))
    resumed = fire.run(None, disks, 1e-6, 50_000, state=restored)
    assert resumed.iterations == full.iterations
    assert np.array_equal(resumed.positions, full.positions)


def test_parameter_validation():
    with pytest.raises(ValueError, match="dt_start=0"):
        fire.FireParameters(dt_start=0)
    with pytest.raises(ValueError, match=r"f_tol=0.0 must be > 0"):
        fire.run([[0.0, 0.0], [1.0, 0.0]], forces.Disks([0.5, 0.5], 3.0), f_tol=0.0)
