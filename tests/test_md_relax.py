"""Relaxation dispatcher and cross-method agreement (numerics/md/relax.py)."""

import numpy as np
import pytest

from oddgrowth.numerics.md import forces, observables, packing, relax


def squeezed(n=60, phi=0.86, seed=0):
    """Random placement at phi = 0.35 rescaled affinely to ``phi``: overlapping, far from balance."""
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    return packing.rescale(pos, forces.Disks(radii, rc), phi)


def test_every_method_reaches_f_tol_on_the_same_system():
    pos, disks = squeezed(n=40, phi=0.88, seed=5)
    pressures = {}
    for method in relax.METHODS:
        res = relax.run(method, pos, disks, f_tol=1e-6)
        assert res.converged and res.method == method and res.max_force < 1e-6
        assert res.iterations > 0 and res.force_evaluations >= res.iterations // 2
        pressures[method] = observables.pressures(res.positions, disks, res.state.nlist)[0]
    # Different methods may end in different nearby minima; at fixed packing fraction far above
    # jamming the pressure differs only by the minimum-to-minimum scatter (a few % for n = 40).
    values = np.array(list(pressures.values()))
    assert values.max() - values.min() < 0.05 * values.mean(), pressures


def test_state_from_arrays_dispatches_on_the_stored_kind():
    pos, disks = squeezed(n=30, seed=6)
    for method in relax.METHODS:
        res = relax.run(method, pos, disks, 1e-6, max_iterations=20)
        state = relax.state_from_arrays(res.state.to_arrays())
        assert type(state) is type(res.state)
        assert np.array_equal(state.positions, res.state.positions)


def test_unknown_method_and_bad_limits():
    pos, disks = squeezed(n=30, seed=6)
    with pytest.raises(ValueError, match="relax method='bfgs' is not one of"):
        relax.run("bfgs", pos, disks)
    with pytest.raises(ValueError, match=r"f_tol=-1.0 must be > 0"):
        relax.run("fire", pos, disks, f_tol=-1.0)


def test_relaxation_error_carries_the_result():
    pos, disks = squeezed(n=30, seed=6)
    res = relax.run("damped", pos, disks, 1e-6, max_iterations=5)
    err = relax.RelaxationError("not converged", res)
    assert err.result is res and not res.converged


@pytest.mark.parametrize("method", relax.METHODS)
def test_misspelt_option_raises_type_error(method):
    pos, disks = squeezed(n=30, seed=6)
    with pytest.raises(TypeError, match="max_displacment"):
        relax.run(method, pos, disks, 1e-6, max_iterations=1, max_displacment=0.1)


def test_method_options_pass_only_what_each_relaxer_takes():
    settings = dict(dt=0.02, drag=0.5, skin=0.2, max_displacement=0.05)
    assert relax.method_options("damped", **settings) == dict(dt=0.02, drag=0.5, skin=0.2)
    assert relax.method_options("fire", **settings) == dict(dt=0.02, skin=0.2)
    assert relax.method_options("newton", **settings) == dict(dt=0.02, skin=0.2, max_displacement=0.05)
    pos, disks = squeezed(n=30, seed=6)
    for method in relax.METHODS:  # every selection is accepted by its relaxer
        relax.run(method, pos, disks, 1e-6, max_iterations=1, **relax.method_options(method, **settings))
