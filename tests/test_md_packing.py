"""Placement and pressure-controlled compression (numerics/md/packing.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oddgrowth.numerics.md import forces, neighbors, packing, relax


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_placement_non_overlapping_inside_and_seeded(seed):
    radii = packing.radii_cycle(200)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    i, _j = neighbors.brute_force_pairs(pos, radii, 0.0)
    assert i.size == 0
    assert np.all(np.hypot(pos[:, 0], pos[:, 1]) + radii <= rc)
    assert np.sum(radii**2) / rc**2 == pytest.approx(0.35, rel=1e-12)
    again, _ = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    assert np.array_equal(pos, again)


def test_radii_equal_numbers_and_errors():
    r = packing.radii_cycle(400)
    assert sorted(np.unique(r, return_counts=True)[1].tolist()) == [100, 100, 100, 100]
    with pytest.raises(ValueError, match="N=1 must be an integer >= 2"):
        packing.radii_cycle(1)
    with pytest.raises(ValueError, match="radius_values"):
        packing.radii_cycle(4, [0.5, -0.4])
    with pytest.raises(ValueError, match="rng=None"):
        packing.place_random(r, 0.3, None)


def test_rescale_is_affine():
    radii = packing.radii_cycle(50)
    pos, rc = packing.place_random(radii, 0.3, np.random.default_rng(0))
    new, disks = packing.rescale(pos, forces.Disks(radii, rc), 0.6)
    assert disks.packing_fraction() == pytest.approx(0.6, rel=1e-14)
    np.testing.assert_allclose(new, pos * (disks.container_radius / rc), rtol=1e-15)


@settings(max_examples=20, deadline=None)
@given(phi_j=st.floats(0.80, 0.86), target=st.floats(1e-3, 3.0), amp=st.floats(50.0, 500.0))
def test_root_finder_on_hertz_like_pressure_curve(phi_j, target, amp):
    # Synthetic P(phi) = amp (phi - phi_J)^{3/2} above jamming: the search must reach 1e-2
    # relative accuracy from phi = 0.35 in a bounded number of evaluations.
    state = packing.CompressionState(target, pressure_rtol=1e-2, bracket_step=0.02)
    phi = 0.35
    for _ in range(80):
        state.record(phi, amp * max(phi - phi_j, 0.0) ** 1.5)
        if state.converged():
            break
        phi = packing.next_packing_fraction(state)
    assert state.converged()
    assert len(state.phis) <= 60  # ~25 bracketing steps of 0.02 plus the root search


def test_compression_hits_target_pressure():
    # The protocol's compression loop in miniature: n = 80, target P = 0.5, FIRE relaxations.
    n, target = 80, 0.5
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(3))
    disks = forces.Disks(radii, rc)
    state = packing.CompressionState(target, pressure_rtol=1e-2)
    phi = disks.packing_fraction()
    for _ in range(80):
        start, disks = packing.rescale(pos, disks, phi)
        res = relax.run("fire", start, disks, 1e-6, 200_000)
        assert res.converged
        pos = res.positions
        state.record(phi, packing.measure_pressure(pos, disks)[0])
        if state.converged():
            break
        phi = packing.next_packing_fraction(state)
    assert state.converged()
    p, p_wall = packing.measure_pressure(pos, disks)
    assert abs(p - target) <= 1e-2 * target
    # Virial and wall pressure agree to O(boundary/bulk) for a small packing (~10 %).
    assert p_wall == pytest.approx(p, rel=0.2)


def _law(phi, phi_j=0.836, k=400.0):
    return k * max(phi - phi_j, 0.0) ** 1.5


def test_jamming_law_recovers_a_hertz_curve():
    state = packing.CompressionState(0.005)
    state.record(0.80, 0.0)
    state.record(0.85, _law(0.85))
    phi_j, b = packing.jamming_law(state)  # one jammed point: the prior K = 0.2 Kn = 400 is exact here
    assert phi_j == pytest.approx(0.836, abs=1e-12) and b == pytest.approx(400.0 ** (-2 / 3), rel=1e-12)
    state.record(0.84, _law(0.84, k=400.0))
    state2 = packing.CompressionState(0.005, kn=20000.0)  # a wrong prior is replaced by the two-point fit
    for phi, p in zip(state.phis, state.pressures):
        state2.record(phi, p)
    phi_j2, b2 = packing.jamming_law(state2)
    assert phi_j2 == pytest.approx(0.836, abs=1e-12) and b2 == pytest.approx(400.0 ** (-2 / 3), rel=1e-9)


def test_far_above_the_target_the_search_unjams_then_jumps_to_the_target():
    # From one jammed point at P ~ 0.66 towards P = 0.005 on the exact law: the next evaluation is just
    # below phi_J (unjammed), then the law's root; no evaluation after the quench lies far above.
    state = packing.CompressionState(0.005, first=0.85)
    state.record(0.35, 0.0)
    phi = packing.next_packing_fraction(state)
    assert phi == 0.85  # the quench to `first`
    for _ in range(30):
        state.record(phi, _law(phi))
        if state.converged():
            break
        phi = packing.next_packing_fraction(state)
    assert state.converged() and len(state.phis) <= 5
    assert state.pressures[2] == 0.0 and 0.836 - state.phis[2] < 0.01  # unjammed, just below phi_J
    assert max(state.pressures[3:]) <= packing.MAX_PRESSURE_FACTOR * 0.005


def test_from_a_jammed_packing_below_the_target_the_law_converges_in_a_few_steps():
    state = packing.CompressionState(2.0, kn=20000.0)  # a prior 10 x too stiff: the fit takes over
    state.record(0.84331, _law(0.84331))  # P ~ 0.25 (jammed: > 0.1 target), below the target 2
    for _ in range(30):
        phi = packing.next_packing_fraction(state)
        state.record(phi, _law(phi))
        if state.converged():
            break
    assert state.converged() and len(state.phis) <= 5


def test_loose_evaluation_within_rtol_is_repeated_tightly_and_then_superseded():
    state = packing.CompressionState(0.005)
    state.record(0.83, 0.0)
    state.record(0.8400, 0.00502, tight=False)
    assert state.within_rtol() and not state.converged()
    assert packing.next_packing_fraction(state) == 0.8400  # the same packing fraction, relaxed tightly
    state.record(0.8400, 0.0046, tight=True)  # crept below the target
    assert not state.converged() and state.final_digits()
    nxt = packing.next_packing_fraction(state)
    assert nxt > 0.8400  # the loose record (above the target) no longer closes the bracket
    state.record(0.8401, 0.0048, tight=True)
    state.record(0.8399, 0.0044, tight=True)
    # Pressures that jump over the target band forever: the bracket collapses to float resolution and
    # the search stops with an error instead of looping.
    with pytest.raises(ValueError, match="collapsed"):
        state.record(0.83995, 0.0051, tight=True)
        for _ in range(200):
            state.record(packing.next_packing_fraction(state), 0.0051, tight=True)
