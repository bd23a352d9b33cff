"""Verlet neighbour list (numerics/md/neighbors.py) against brute force."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oddgrowth.numerics.md import forces, neighbors, packing


def pair_set(i, j):
    return set(zip(np.asarray(i).tolist(), np.asarray(j).tolist()))


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), skin=st.floats(0.0, 0.5))
def test_build_equals_brute_force(seed, skin):
    rng = np.random.default_rng(seed)
    n = 150
    radii = rng.choice(packing.PAPER_RADII, size=n)
    pos = rng.uniform(-6, 6, size=(n, 2))
    nl = neighbors.build(pos, radii, skin)
    bi, bj = neighbors.brute_force_pairs(pos, radii, skin)
    assert pair_set(nl.i, nl.j) == pair_set(bi, bj)
    # Sorted, i < j: the canonical order that fixes the force-summation order.
    assert np.all(nl.i < nl.j)
    assert np.all(np.diff(nl.i * n + nl.j) > 0)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_contacts_never_missed_over_many_steps(seed):
    rng = np.random.default_rng(seed)
    n = 120
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, 0.4, rng)
    pos, _ = packing.rescale(pos, forces.Disks(radii, rc), 0.75)
    nl = neighbors.build(pos, radii, skin=0.2)
    rebuilds = 0
    for _step in range(400):
        pos = pos + rng.normal(scale=0.01, size=pos.shape)
        new = neighbors.update(nl, pos)
        rebuilds += new is not nl
        nl = new
        ci, cj = neighbors.brute_force_pairs(pos, radii, 0.0)  # actual contacts
        assert pair_set(ci, cj) <= pair_set(nl.i, nl.j)
    assert rebuilds >= 3, "the walk must trigger rebuilds for the test to mean anything"
    assert rebuilds < 400, "the skin must let the list be reused"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_affine_criterion_never_misses_a_contact_under_compression_and_expansion(seed):
    """The barostat's moves: an affine rescaling by s (here down to 0.75 and back up) plus noise.

    The affine criterion must keep every actual contact in the list at every step (brute force),
    and rebuild less often than the plain criterion, which counts (1 - s)|r| as displacement.
    """
    rng = np.random.default_rng(seed)
    n = 150
    radii = packing.radii_cycle(n)
    pos0, rc0 = packing.place_random(radii, 0.4, rng)
    scales = np.concatenate((np.linspace(1.0, 0.75, 150), np.linspace(0.75, 0.8, 50)))
    walk = np.cumsum(rng.normal(scale=0.003, size=(scales.size, n, 2)), axis=0)
    affine = neighbors.build(pos0, radii, skin=0.2, scale=rc0)
    plain = neighbors.build(pos0, radii, skin=0.2)
    for s, w in zip(scales, walk):
        pos = s * (pos0 + w)
        affine = neighbors.update(affine, pos, scale=s * rc0)
        plain = neighbors.update(plain, pos)
        ci, cj = neighbors.brute_force_pairs(pos, radii, 0.0)
        assert pair_set(ci, cj) <= pair_set(affine.i, affine.j)
        assert pair_set(ci, cj) <= pair_set(plain.i, plain.j)
    assert ci.size > 50, "the squeeze must create contacts for the test to mean anything"
    assert affine.builds >= 3, "the walk and squeeze must trigger rebuilds"
    assert affine.builds * 3 < plain.builds


def test_affine_criterion_bound_is_sharp_for_the_largest_disks():
    # Two disks of radius 0.5 whose gap is just over the skin: squeezing by s closes the gap by
    # (1 - s) * (d_0) while the criterion allows (1 - s) 2 R_max + 2 max|r - s r_0| <= s skin.
    skin = 0.2
    pos = np.array([[0.0, 0.0], [1.0 + skin + 1e-9, 0.0]])
    nl = neighbors.build(pos, [0.5, 0.5], skin=skin, scale=1.0)
    assert nl.n_pairs == 0
    s_touch = 1.0 / (1.0 + skin + 1e-9)  # the affine squeeze at which the pair first touches
    assert neighbors.needs_rebuild(nl, s_touch * pos, scale=s_touch)
    s_near = (1.0 + 1e-6) / (1.0 + skin)  # not yet touching: the criterion lets the list stand up to here
    assert not neighbors.needs_rebuild(nl, s_near * pos, scale=s_near)
    # A list saved before reference_scale existed has an unknown scale: the affine check rebuilds.
    arrays = {k: v for k, v in nl.to_arrays().items() if k != "nlist_reference_scale"}
    assert neighbors.needs_rebuild(neighbors.NeighborList.from_arrays(arrays), pos, scale=1.0)
    assert not neighbors.needs_rebuild(neighbors.NeighborList.from_arrays(arrays), pos)


def test_rebuild_criterion_is_half_skin_including_growth():
    pos = np.array([[0.0, 0.0], [3.0, 0.0]])
    nl = neighbors.build(pos, [0.5, 0.5], skin=0.2)
    assert not neighbors.needs_rebuild(nl, pos + np.array([[0.099, 0.0], [0.0, 0.0]]))
    assert neighbors.needs_rebuild(nl, pos + np.array([[0.101, 0.0], [0.0, 0.0]]))
    assert neighbors.needs_rebuild(nl, pos + np.array([[0.05, 0.0], [0.0, 0.0]]), radii=np.array([0.56, 0.5]))
    grown = neighbors.update(nl, pos, radii=np.array([0.56, 0.5]))
    assert grown.builds == 2 and np.array_equal(grown.reference_radii, [0.56, 0.5])


def test_round_trip_through_arrays_is_exact():
    rng = np.random.default_rng(7)
    pos = rng.uniform(-4, 4, size=(60, 2))
    radii = rng.choice(packing.PAPER_RADII, size=60)
    nl = neighbors.build(pos, radii, 0.15)
    back = neighbors.NeighborList.from_arrays(nl.to_arrays())
    for name in ("i", "j", "radius_sum", "r_eff", "sqrt_r_eff", "scatter_i", "scatter_j", "reference_positions",
                 "reference_radii"):
        assert np.array_equal(getattr(nl, name), getattr(back, name))
    assert back.skin == nl.skin and back.reference_scale == nl.reference_scale


def test_negative_skin_rejected():
    with pytest.raises(ValueError, match=r"skin=-0.1 must be >= 0"):
        neighbors.build([[0.0, 0.0], [1.0, 0.0]], [0.5, 0.5], skin=-0.1)


def test_diverged_centres_are_an_error_not_an_overflow():
    """A diverged integration (damped dynamics above its stability limit) made cKDTree fail with "Encountering
    floating point overflow"; the list refuses such centres, naming the cause."""
    from oddgrowth.numerics.md.result import NonFiniteForceError

    radii = np.full(3, 0.5)
    for bad in (1e200, np.inf, np.nan):
        positions = np.array([[0.0, 0.0], [1.0, 0.0], [bad, 0.0]])
        with pytest.raises(NonFiniteForceError, match=r"the centres of 1 disks are not finite or beyond 1e\+150 "
                                                      r"\(the relaxation diverged"):
            neighbors.build(positions, radii)
