"""Trust-region Newton minimiser with the sparse Hessian (numerics/md/newton.py)."""

import numpy as np
import pytest

from oddgrowth.numerics.md import fire, forces, hessian, newton, packing


def squeezed(n=60, phi=0.86, seed=0):
    """Random placement at phi = 0.35 rescaled affinely to ``phi``: overlapping, far from balance."""
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    return packing.rescale(pos, forces.Disks(radii, rc), phi)


@pytest.mark.parametrize("seed", [0, 1])
def test_newton_reaches_f_tol(seed):
    pos, disks = squeezed(seed=seed)
    res = newton.run(pos, disks, f_tol=1e-9, max_iterations=100_000)
    assert res.converged and res.method == "newton" and res.max_force < 1e-9
    assert res.state.prerelax_iterations > 0 and res.iterations > res.state.prerelax_iterations


def test_newton_steps_never_raise_the_energy_beyond_round_off():
    pos, disks = squeezed(seed=2)
    pre = fire.run(pos, disks, 1e-2, 100_000)  # close enough for the quadratic model
    state = newton.State(pre.positions, pre.state.forces, pre.state.energy, pre.state.nlist, -1.0)
    fmax = [forces.max_particle_force(state.forces)]
    for _ in range(40):
        new = newton.step(state, disks)
        if new.accepted_last:
            assert new.energy <= state.energy * (1 + 1e-11)
        state = new
        fmax.append(forces.max_particle_force(state.forces))
        if fmax[-1] < 1e-10:
            break
    assert fmax[-1] < 1e-10, f"Newton should converge fast near the minimum: {fmax}"


def test_newton_minimum_is_stable():
    # At the converged minimum the Hessian has no negative eigenvalue beyond round-off
    # (zero modes: rattlers and the rigid rotation in the circular container).
    pos, disks = squeezed(n=40, seed=3)
    res = newton.run(pos, disks, f_tol=1e-10)
    h = hessian.hessian(res.positions, disks, res.state.nlist).toarray()
    eig = np.linalg.eigvalsh(h)
    assert eig.min() > -1e-8 * eig.max()


def test_resume_from_prerelax_and_newton_phase_is_bitwise():
    pos, disks = squeezed(seed=4)
    full = newton.run(pos, disks, 1e-8)
    for cut in (30, full.state.prerelax_iterations + 2):
        part = newton.run(pos, disks, 1e-8, cut)
        assert not part.converged
        kind = type(part.state).__name__
        arrays = part.state.to_arrays()
        restored = (fire.State if str(arrays["relax_kind"]) == "fire" else newton.State).from_arrays(arrays)
        res = newton.run(None, disks, 1e-8, state=restored)
        assert np.array_equal(res.positions, full.positions), kind


def test_a_stalled_newton_phase_returns_to_fire_and_resumes_bitwise(monkeypatch):
    """With a patience of one trial and an improvement of 1e12 asked, every Newton phase stalls at once and
    goes back to FIRE with a 10x tighter switch threshold; the run still converges, and a resume from
    each kind of state (FIRE after a stall, Newton) ends at the same positions."""
    monkeypatch.setattr(newton, "STALL_IMPROVEMENT", 1e-12)
    pos, disks = squeezed(seed=4)
    full = newton.run(pos, disks, 1e-8, patience=1)
    assert full.converged and full.state.switch_scale < 1.0  # at least one stall happened
    cuts = []
    part = newton.run(pos, disks, 1e-8, 1, patience=1)
    while len({type(s).__name__ for s, _ in cuts}) < 2 or not any(
            isinstance(s, fire.State) and s.switch_scale < 1.0 for s, _ in cuts):
        part = newton.run(None, disks, 1e-8, part.iterations + 7, state=part.state, patience=1)
        if part.converged:
            break
        cuts.append((part.state, part.iterations))
    assert any(isinstance(s, fire.State) and s.switch_scale < 1.0 for s, _ in cuts)  # FIRE after a stall
    for state, _ in cuts[-4:]:
        arrays = state.to_arrays()
        restored = (fire.State if str(arrays["relax_kind"]) == "fire" else newton.State).from_arrays(arrays)
        res = newton.run(None, disks, 1e-8, state=restored, patience=1)
        assert np.array_equal(res.positions, full.positions)


@pytest.mark.parametrize("patience", [0, -3, 2.5, True])
def test_patience_must_be_a_positive_integer(patience):
    pos, disks = squeezed(seed=4)
    with pytest.raises(ValueError, match=r"patience=.* must be an integer >= 1"):
        newton.run(pos, disks, 1e-8, patience=patience)
