"""The pressure-controlled FIRE of numerics/md/barostat.py.

Oracles: central differences of the enthalpy (the generalised force on ln Rc), the wall pressure
of numerics/md/observables.py (computed independently from the wall overlaps), and an
uninterrupted run (resume from saved arrays).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oddgrowth.numerics.md import barostat, neighbors, packing, wall
from oddgrowth.numerics.md.fire import FireParameters
from oddgrowth.numerics.md.forces import Disks, max_particle_force
from oddgrowth.numerics.md.observables import pressures


def _squeezed(n=120, phi=0.86, seed=3, convention="concave"):
    """Random placement rescaled to a jammed packing fraction: many overlaps and wall contacts."""
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    return packing.rescale(pos, Disks(radii, rc, wall_convention=convention), phi)


@pytest.mark.parametrize("convention", ["concave", "lammps"])
def test_radius_force_is_minus_the_enthalpy_derivative(convention):
    """G = -dH/dL at fixed scaled centres, by central differences (relative 1e-7)."""
    pos, disks = _squeezed(convention=convention)
    pressure = 0.3
    nlist = neighbors.build(pos, disks.radii, skin=1.0)
    _f, g, _h = barostat.enthalpy_force(pos, disks, nlist, pressure)
    step = 1e-6

    def enthalpy(dl):
        moved = disks.with_container_radius(disks.container_radius * np.exp(dl))
        return barostat.enthalpy_force(pos * np.exp(dl), moved, nlist, pressure)[2]

    numeric = -(enthalpy(step) - enthalpy(-step)) / (2 * step)
    assert abs(g) > 1.0  # far from balance: a real test of the derivative
    assert g == pytest.approx(numeric, rel=1e-7)


def test_converged_state_balances_the_wall_pressure():
    pos, disks = _squeezed(n=80, phi=0.5)
    res = barostat.run(pos, disks, pressure=0.05, f_tol=1e-6, pressure_tol=1e-6)
    assert res.converged
    state = res.state
    here = disks.with_container_radius(state.container_radius)
    assert max_particle_force(state.forces) < 1e-6
    _p, p_wall = pressures(state.positions, here, neighbors.build(state.positions, disks.radii, 0.0))
    assert p_wall == pytest.approx(0.05, abs=1e-6)  # independent of G: from the wall overlaps alone
    assert 0.8 < here.packing_fraction() < 0.9  # jammed


def test_wall_and_virial_pressures_obey_the_force_balance_identity():
    """At force balance P = P_w - sum_wall f_w (R_i - delta_i) / (2 pi Rc^2) (module docstring); the
    estimate wall_pressure_for(P) removes most of the gap (9 % for these 100 disks)."""
    pos, disks = _squeezed(n=100, phi=0.9)
    target = 0.01
    res = barostat.run(pos, disks, barostat.wall_pressure_for(target, disks.radii), f_tol=1e-9, pressure_tol=1e-9)
    assert res.converged
    here = disks.with_container_radius(res.state.container_radius)
    x, radii = res.state.positions, disks.radii
    p_virial, p_wall = pressures(x, here, neighbors.build(x, radii, 0.0))
    _s, delta, r_eff = wall.wall_geometry(x, here)
    touching = delta > 0
    f_wall = barostat.hertz_force(delta[touching], r_eff[touching], here.kn)
    correction = float(np.sum(f_wall * (radii[touching] - delta[touching]))) / (2 * np.pi * here.container_radius**2)
    assert touching.sum() > 20 and correction > 0.05 * p_wall  # a real correction, not round-off
    # residual forces bound the identity's error: |sum F_i . r_i| / (2 A) <= n f_tol / (2 pi Rc)
    assert p_virial == pytest.approx(p_wall - correction, abs=100 * 1e-9 / (2 * np.pi * here.container_radius))
    assert p_virial == pytest.approx(target, rel=1e-2)  # measured 2e-3; with P* = target it is 9 % low


def test_expands_an_overcompressed_packing():
    """From far above the target pressure the container grows until the wall pressure balances."""
    pos, disks = _squeezed(n=100, phi=0.9)
    res = barostat.run(pos, disks, pressure=0.01, f_tol=1e-6, pressure_tol=1e-5)
    assert res.converged
    assert res.state.container_radius > disks.container_radius


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**16), pressure=st.sampled_from([0.005, 0.1, 2.0]))
def test_enthalpy_never_rises_across_an_accepted_step(seed, pressure):
    pos, disks = _squeezed(n=60, phi=0.84, seed=seed)
    params = FireParameters()
    state = barostat.init(pos, disks, pressure, params)
    for _ in range(150):
        new = barostat.step(state, disks, params)
        if new.rejected == state.rejected:
            assert new.enthalpy <= state.enthalpy + params.energy_rtol * abs(state.enthalpy)
        else:  # rejected: nothing moved, the state is at rest
            assert np.array_equal(new.positions, state.positions) and not new.velocities.any()
        state = new


def test_resume_from_arrays_is_bitwise_identical():
    pos, disks = _squeezed(n=80, phi=0.6)
    params = FireParameters()
    a = barostat.init(pos, disks, 0.02, params)
    for _ in range(40):
        a = barostat.step(a, disks, params)
    b = barostat.State.from_arrays(a.to_arrays())
    for _ in range(60):
        a = barostat.step(a, disks, params)
        b = barostat.step(b, disks, params)
    assert np.array_equal(a.positions, b.positions) and a.log_radius == b.log_radius


def test_retarget_changes_the_balance_pressure():
    pos, disks = _squeezed(n=100, phi=0.5, seed=5)
    first = barostat.run(pos, disks, 0.02, 1e-7, 1e-6).state
    second = barostat.run(None, disks, 0.04, 1e-7, 1e-6, state=barostat.retarget(first, disks, 0.04))
    assert second.converged and second.state.pressure == 0.04
    assert second.state.container_radius < first.container_radius


def test_errors_name_the_argument():
    pos, disks = _squeezed(n=30, phi=0.5)
    with pytest.raises(ValueError, match=r"pressure=-1"):
        barostat.run(pos, disks, -1.0, 1e-6, 1e-6)
    with pytest.raises(ValueError, match=r"pressure_tol=0"):
        barostat.run(pos, disks, 0.1, 1e-6, 0.0)


def test_too_few_disks_for_the_wall_correction_start_at_the_target():
    """N = 2, 3 of the paper's radii: the correction would be a factor of 2 or more (it raised, so simulate --N 2
    failed); P* starts at the target, and the protocol's retargets reach it (tests/test_md_protocol.py)."""
    from oddgrowth.numerics.md import packing

    for n in (2, 3):
        assert barostat.wall_pressure_for(0.5, packing.radii_cycle(n)) == 0.5
    assert barostat.wall_pressure_for(0.5, packing.radii_cycle(4)) > 0.5
