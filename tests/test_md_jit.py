"""The compiled pair-force kernel (numerics/md/jit.py): bitwise the numpy kernel's forces, on packings and runs."""

import dataclasses
import importlib.util

import numpy as np
import pytest
from _md_systems import overlapping_cluster

from oddgrowth.numerics.md import barostat, forces, jit, neighbors, packing, relax, wall
from oddgrowth.numerics.md.kernel import NUMBA, NUMPY


def _needs_numba():
    assert importlib.util.find_spec("numba"), "the test extras include numba: pip install '.[test,lammps,fast]'"


def _both(evaluate):
    """``evaluate(kernel)`` with the numpy kernel, then with the compiled one (each an object passed in)."""
    return [evaluate(kernel) for kernel in (NUMPY, NUMBA)]


def _on(disks, kernel):
    """The same disks computed with ``kernel``."""
    return dataclasses.replace(disks, kernel=kernel)


def _bits(a):
    return np.asarray(a, dtype=np.float64).view(np.int64)


def _jammed(n, seed, phi=0.86):
    radii = packing.radii_cycle(n)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(seed))
    return packing.rescale(pos, forces.Disks(radii, rc), phi)


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
@pytest.mark.parametrize("with_damping", [False, True])
def test_compiled_forces_and_energy_are_bitwise_the_numpy_ones(seed, with_damping):
    _needs_numba()
    pos, disks = _jammed(400, seed)  # overlaps everywhere (phi 0.86 by affine rescaling), ~1000 pairs
    nl = neighbors.build(pos, disks.radii)
    vel = np.random.default_rng(seed).normal(size=pos.shape) if with_damping else None
    (f_np, e_np), (f_nb, e_nb) = _both(
        lambda k: forces.hertz_neighbor_list(pos, _on(disks, k), nl, vel, damped=with_damping, energy=True))
    assert np.abs(f_np).max() > 1.0 and nl.i.size > 500
    np.testing.assert_array_equal(_bits(f_nb), _bits(f_np))
    assert e_nb == e_np


def test_compiled_kernel_agrees_on_a_cluster_with_every_overlap_and_no_pairs():
    _needs_numba()
    pos, disks = overlapping_cluster(seed=7)
    nl = neighbors.build(pos, disks.radii, skin=1.0)  # includes pairs out of contact (delta = 0)
    f_np, f_nb = _both(lambda k: forces.total_force(pos, _on(disks, k), nl, damped=False))
    np.testing.assert_array_equal(_bits(f_nb), _bits(f_np))
    apart = np.array([[-2.0, 0.0], [2.0, 0.0]])
    two = forces.Disks([0.5, 0.5], container_radius=5.0)
    (f_np, e_np), (f_nb, e_nb) = _both(lambda k: forces.hertz_neighbor_list(
        apart, _on(two, k), neighbors.build(apart, two.radii), damped=False, energy=True))
    assert f_nb.dtype == np.float64 and not f_nb.any() and e_nb == e_np == 0.0


def test_a_barostat_run_is_bitwise_the_same_with_either_kernel():
    # 1500 steps of the compression from a dilute placement to phi ~ 0.75 (about 30 rebuilds of the neighbour
    # list, FIRE restarts, contacts forming): any difference in one force would grow along the trajectory.
    _needs_numba()
    radii = packing.radii_cycle(300)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(4))
    disks = forces.Disks(radii, rc)

    def run(kernel):
        on = _on(disks, kernel)
        state = barostat.init(pos, on, 0.01)
        for _ in range(1500):
            state = barostat.step(state, on)
        return state

    a, b = _both(run)
    assert a.nlist.builds > 10 and a.iteration == 1500 and np.abs(a.forces).max() > 0.01
    np.testing.assert_array_equal(_bits(b.positions), _bits(a.positions))
    np.testing.assert_array_equal(_bits(b.velocities), _bits(a.velocities))
    assert (b.log_radius, b.enthalpy, b.dt, b.rejected) == (a.log_radius, a.enthalpy, a.dt, a.rejected)


# FIRE and damped dynamics stopped part way; Newton to convergence (about 1800 iterations: FIRE, then Newton steps)
@pytest.mark.parametrize("method, steps", [("fire", 1500), ("damped", 200), ("newton", 20000)])
def test_a_relaxation_is_bitwise_the_same_with_either_kernel(method, steps):
    _needs_numba()
    pos, disks = _jammed(300, 3, phi=0.86)
    a, b = _both(lambda k: relax.run(method, pos, _on(disks, k), 1e-7, steps))
    assert a.iterations == b.iterations and a.max_force == b.max_force
    assert a.converged == (method == "newton")
    np.testing.assert_array_equal(_bits(b.positions), _bits(a.positions))


@pytest.mark.parametrize("convention", ["concave", "lammps"])
def test_compiled_wall_contacts_and_wall_force_are_bitwise_the_numpy_ones(convention):
    _needs_numba()
    pos, disks = _jammed(400, 6)
    disks = forces.Disks(disks.radii, disks.container_radius, wall_convention=convention)
    vel = np.random.default_rng(6).normal(size=pos.shape)
    (c_np, f_np), (c_nb, f_nb) = _both(lambda k: (
        wall.wall_contacts(pos, _on(disks, k)), wall.wall_force(pos, _on(disks, k), vel, energy=True)))
    assert c_np[0].size > 20  # wall contacts
    np.testing.assert_array_equal(c_nb[0], c_np[0])
    for a, b in zip(c_nb[1:], c_np[1:]):
        np.testing.assert_array_equal(_bits(a), _bits(b))
    np.testing.assert_array_equal(_bits(f_nb[0]), _bits(f_np[0]))
    assert f_nb[1] == f_np[1]
    _s, overlap, _r = wall.wall_geometry(pos, disks)  # the full-length geometry at the contacts
    np.testing.assert_array_equal(c_nb[0], np.flatnonzero(overlap > 0))
    np.testing.assert_array_equal(_bits(c_nb[2]), _bits(overlap[overlap > 0]))


def test_compiled_largest_force_and_rebuild_check_are_the_numpy_ones():
    _needs_numba()
    rng = np.random.default_rng(8)
    f = rng.normal(size=(500, 2))
    a, b = _both(lambda k: forces.max_particle_force(f, k))
    assert a == b and a > 0
    f[123, 1] = np.nan  # a blown-up run: NaN, never a finite maximum that could pass a tolerance
    a, b = _both(lambda k: forces.max_particle_force(f, k))
    assert np.isnan(a) and np.isnan(b)
    empty = np.zeros((0, 2))
    assert _both(lambda k: forces.max_particle_force(empty, k)) == [0.0, 0.0]
    pos, disks = _jammed(300, 9)
    nl = neighbors.build(pos, disks.radii, skin=0.2, scale=disks.container_radius)
    for shift, scale in ((0.099, None), (0.101, None), (0.0, 0.999 * disks.container_radius),
                         (0.09, 0.9999 * disks.container_radius), (0.05, 1.001 * disks.container_radius)):
        moved = pos.copy()
        moved[17] += (shift, 0.0)
        if scale is not None:
            moved *= scale / disks.container_radius
        a, b = _both(lambda k, m=moved, s=scale: neighbors.needs_rebuild(nl, m, scale=s, kernel=k))
        assert a == b, (shift, scale)
    assert _both(lambda k: neighbors.needs_rebuild(nl, pos + np.array([0.101, 0.0]), kernel=k)) == [True, True]
    assert _both(lambda k: neighbors.needs_rebuild(nl, pos + np.array([0.099, 0.0]), kernel=k)) == [False, False]


def test_kernel_choice_reads_the_environment_variable():
    assert jit.kernel_choice({}) == ("numba" if jit.AVAILABLE else "numpy")
    assert jit.kernel_choice({"ODDGROWTH_KERNEL": "numpy"}) == "numpy"
    with pytest.raises(ValueError, match=r"ODDGROWTH_KERNEL='C' is not one of 'auto', 'numpy', 'numba'"):
        jit.kernel_choice({"ODDGROWTH_KERNEL": "C"})


def test_a_numba_that_cannot_be_imported_falls_back_to_numpy_with_a_warning(monkeypatch):
    monkeypatch.setattr(jit, "AVAILABLE", True)
    monkeypatch.setattr(jit, "import_problem", lambda: "ImportError: Numba needs NumPy 2.4 or less")
    with pytest.warns(RuntimeWarning, match=r"numba is installed but cannot be imported .*the numpy kernel runs"):
        assert jit.kernel_choice({}) == "numpy"
    with pytest.raises(ValueError, match=r"ODDGROWTH_KERNEL='numba' but numba cannot be imported \(ImportError"):
        jit.kernel_choice({"ODDGROWTH_KERNEL": "numba"})
    assert jit.kernel_choice({"ODDGROWTH_KERNEL": "numpy"}) == "numpy"


def test_without_numba_the_numpy_kernel_runs_and_asking_for_numba_is_an_error(monkeypatch):
    monkeypatch.setattr(jit, "AVAILABLE", False)
    assert jit.kernel_choice({}) == "numpy"
    with pytest.raises(ValueError, match=r"ODDGROWTH_KERNEL='numba' but numba is not installed"):
        jit.kernel_choice({"ODDGROWTH_KERNEL": "numba"})
    pos, disks = overlapping_cluster(seed=1)
    with pytest.raises(RuntimeError, match="numba is not installed"):
        jit.hertz_pairs(pos.view(np.complex128).ravel(), neighbors.build(pos, disks.radii), disks.kn)


def test_a_bad_kernel_variable_is_one_line_and_exit_2_on_the_command_line(tmp_path):
    import os
    import subprocess
    import sys

    out = tmp_path / "run.npz"
    env = {**os.environ, "ODDGROWTH_KERNEL": "gpu"}
    proc = subprocess.run([sys.executable, "-m", "oddgrowth", "simulate", "--N", "20", "--pressure", "1",
                           "--out", str(out)], env=env, capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr == "oddgrowth: error: ODDGROWTH_KERNEL='gpu' is not one of 'auto', 'numpy', 'numba'\n"
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_the_warm_up_compiles_every_type_the_md_passes(monkeypatch, tmp_path):
    """After the warm-up nothing compiles in a run (a compilation would swallow Ctrl-C: jit.interrupts_deferred).

    Fresh dispatchers, warmed up by ``_warm_up`` alone: the process's cached kernels may already hold what earlier
    tests' runs compiled."""
    _needs_numba()
    import numba

    from oddgrowth.numerics.md import protocol
    from oddgrowth.numerics.md.parameters import SimulationParameters

    kernels = tuple(numba.njit(nogil=True)(fn) for fn in jit._LOOPS)
    jit._warm_up(kernels)
    monkeypatch.setattr(jit, "_compiled", lambda: kernels)
    before = [len(k.signatures) for k in kernels]
    for method in ("newton", "damped", "fire"):
        protocol.simulate(SimulationParameters(N=40, pressure=0.5, seed=2, relax=method), tmp_path / f"{method}.npz",
                          checkpoint_interval=None, kernel=NUMBA)
    assert [len(k.signatures) for k in kernels] == before


@pytest.mark.parametrize("signum", ["SIGINT", "SIGTERM"])
def test_interrupts_deferred_delivers_as_the_previous_handler_would(signum):
    """Ctrl-C and SIGTERM (the command line's Terminated, a KeyboardInterrupt) are held while numba compiles."""
    import signal
    import threading

    from oddgrowth.cli import Terminated, sigterm_as_interrupt

    signum = getattr(signal, signum)
    previous = signal.signal(signum, signal.SIG_IGN)  # a background job's SIGINT: the signal stays ignored
    try:
        with jit.interrupts_deferred():
            signal.raise_signal(signum)
        assert signal.getsignal(signum) == signal.SIG_IGN
    finally:
        signal.signal(signum, previous)
    ran = []
    expected = KeyboardInterrupt if signum == signal.SIGINT else Terminated
    # the handler's exception, once the block has ended
    with sigterm_as_interrupt(), pytest.raises(expected), jit.interrupts_deferred():
        signal.raise_signal(signum)
        ran.append("to the end")
    assert ran == ["to the end"]
    assert signal.getsignal(signum) is previous
    # the first of two is delivered
    with sigterm_as_interrupt(), pytest.raises(KeyboardInterrupt) as info, jit.interrupts_deferred():
        signal.raise_signal(signal.SIGINT)
        signal.raise_signal(signal.SIGTERM)
    assert type(info.value) is KeyboardInterrupt
    ran = []

    def in_a_thread():
        with jit.interrupts_deferred():
            ran.append(signal.getsignal(signum))

    worker = threading.Thread(target=in_a_thread)
    worker.start()
    worker.join()
    assert ran == [previous]  # outside the main thread the block runs as is (no handler can be set there)


def test_the_kernel_is_the_object_the_disks_carry_not_a_process_wide_switch(monkeypatch):
    """Each force is computed with the kernel its disks carry (``Disks.kernel``); the compiled loops run only for
    ``NUMBA`` and never for ``NUMPY``, in one process, whatever ``ODDGROWTH_KERNEL`` says (the command line reads
    the variable once and passes the kernel down)."""
    _needs_numba()
    monkeypatch.setenv("ODDGROWTH_KERNEL", "numba")
    assert not hasattr(jit, "KERNEL")
    pos, disks = overlapping_cluster(seed=3)
    nl = neighbors.build(pos, disks.radii, skin=0.2)
    calls = []
    compiled = jit.hertz_pairs
    monkeypatch.setattr(jit, "hertz_pairs", lambda *a, **k: calls.append(1) or compiled(*a, **k))
    f_np = forces.total_force(pos, _on(disks, NUMPY), nl, damped=False)
    assert calls == []
    f_nb = forces.total_force(pos, _on(disks, NUMBA), nl, damped=False)
    assert calls == [1]
    np.testing.assert_array_equal(_bits(f_nb), _bits(f_np))
    assert _on(disks, NUMPY).with_radii(disks.radii * 1.01).kernel is NUMPY  # a derived system keeps its kernel


def test_a_kernel_is_named_and_checked_once():
    from oddgrowth.numerics.md.kernel import Kernel, kernel_for

    assert kernel_for("numpy") is not None and kernel_for(NUMBA) is NUMBA and not kernel_for("numpy").compiled
    with pytest.raises(ValueError, match=r"kernel='fortran' is not one of 'auto', 'numpy', 'numba'"):
        kernel_for("fortran")
    with pytest.raises(ValueError, match=r"kernel='gpu' is not one of \['numpy', 'numba'\]"):
        Kernel("gpu")
    with pytest.raises(TypeError, match="kernel='numba' must be a Kernel"):
        forces.Disks([0.5, 0.5], 3.0, kernel="numba")
