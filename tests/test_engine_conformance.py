"""What every MD engine must satisfy (numerics/md/engines): one suite, run on every engine of the registry.

Each case is parametrised over :data:`ENGINE_CASES`: every registered engine, and for an engine whose
relaxations run on our kernels (``capabilities.kernels``) each kernel.  A new engine is one file in
numerics/md/engines, its line in the registry, and nothing here unless it needs an entry in
:data:`RELAXED_TOLERANCE` (docs/contributing.md, "Adding an MD engine").  LAMMPS is tested like the others (the
README's test command installs the ``lammps`` extra): its cases are tiny (N = 60) since every LAMMPS call
starts ``mpiexec`` (about a second).

Cases: the forces are the documented Hertz law (an independent O(N^2) sum over all pairs and the wall, for
every wall convention the engine computes); the same packing relaxes to the same state (each relaxer the
engine runs, against the numpy engine's Newton minimum, within the tolerance of that relaxer); a relaxed
packing is returned after 0 iterations; an interrupted relaxation resumes (from the state in the checkpoint, or
from the engine's progress file); a run's NPZ has every key of the output, records its engine, and converged by
our own force check; options the engine does not support are refused in one line naming the option and the
values it allows, by the library and by ``oddgrowth simulate``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from oddgrowth.cli import main
from oddgrowth.numerics.md import packing, relax
from oddgrowth.numerics.md.engines import ENGINES, engine_class, engine_for
from oddgrowth.numerics.md.forces import Disks, elastic_energy, max_particle_force, total_force
from oddgrowth.numerics.md.kernel import KERNEL_NAMES
from oddgrowth.numerics.md.neighbors import build
from oddgrowth.numerics.md.output import OUTPUT_KEYS
from oddgrowth.numerics.md.parameters import SimulationParameters
from oddgrowth.numerics.md.protocol import simulate
from oddgrowth.numerics.md.wall import WALL_CONVENTIONS, wall_curvature_radius

#: Disks of every case: enough for wall contacts, rattlers and a few hundred contacts; small for mpiexec.
N = 60
F_TOL = 1e-8
#: Settings of the relaxations (damped dynamics: a little drag converges in a few thousand steps).
DT, DRAG, SKIN = 0.01, 0.3, 0.3
#: Displacement of the perturbed start from the minimum (a fraction of a per cent of a diameter: the same basin).
PERTURBATION = 1e-3
#: Largest distance (in radii units) of a relaxed disk with at least 3 contacts from the reference minimum, after
#: removing the packing's rotation (a zero mode of the circular container), per relaxer: every relaxer stops at
#: max|F| < F_TOL, FIRE and damped dynamics farther from the minimum than Newton, whose last step is quadratic.
#: Measured on this packing: newton 5e-14, fire 2e-10, damped 1.5e-9 (numpy) and 2e-14 (LAMMPS).  Disks with 0-2
#: contacts (rattlers, and disks held by two nearly collinear contacts, soft modes) may end anywhere nearby.
RELAXED_TOLERANCE = {"newton": 1e-11, "fire": 1e-8, "damped": 1e-7}
#: ... and the elastic energy equals the minimum's to this relative tolerance (measured: 2e-15 at most).
ENERGY_RTOL = 1e-12
#: Forces against the brute-force sum: the same operations in another order (numpy), and LAMMPS's own arithmetic
#: (rounding of its pair style and wall fix, the data file's 17 digits): absolute, in units of Kn = 2000 forces.
FORCE_ATOL = {"numpy": 1e-12, "lammps": 1e-11}
#: Steps of the trajectory comparison (damped dynamics from the perturbed start, every engine against the numpy
#: engine on the numpy kernel; FIRE runs in the numpy engine only, whose kernels are bitwise equal: jit.py).
TRAJECTORY_STEPS = 1000
#: Positions of two engines integrating the same velocity Verlet (damped.py) differ only by round-off: each step
#: rounds a position of size up to the container radius (~4 here) at the double precision eps = 2.2e-16, and the
#: forces, summed in another order, by eps times the largest force (~10) times dt^2 / m = 1e-4, far less.  Near a
#: minimum the dynamics is a damped oscillation that does not amplify a perturbation, so the differences add up
#: at most linearly: K eps r_c = 1000 x 2.2e-16 x 4 ~ 1e-12 after K steps (measured: 1e-14 for LAMMPS).  A
#: different damping law, effective mass or integrator differs by the size of that term (1e-4 and more, checked).
ROUND_OFF_PER_STEP = np.finfo(float).eps * 4.0
TRAJECTORY_ATOL = TRAJECTORY_STEPS * ROUND_OFF_PER_STEP


def _cases():
    cases = []
    for name, cls in ENGINES.items():
        kernels = KERNEL_NAMES if tuple(cls.capabilities.kernels) == KERNEL_NAMES else (None,)
        cases += [pytest.param(name, kernel, id=name if kernel is None else f"{name}-{kernel}") for kernel in kernels]
    return cases


ENGINE_CASES = _cases()


def _engine(name, kernel):
    cls = engine_class(name)
    assert cls.available(), f"engine {name!r} is not installed: {cls.missing_extra}"  # no skip: CI installs it
    return engine_for(name, kernel=kernel)


def _disks(engine, radii, container_radius, convention=None):
    return engine.disks(radii, container_radius, 2000.0, 100.0, 1.0,
                        convention or engine.capabilities.default_wall_convention)


@pytest.fixture(scope="module")
def minimum():
    """A jammed packing of N disks at its energy minimum (Newton to 1e-12) with the 'lammps' wall convention,
    the one every engine here computes: ``(positions, radii, container_radius)``."""
    radii = packing.radii_cycle(N)
    pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(11))
    start, disks = packing.rescale(pos, Disks(radii, rc, wall_convention="lammps"), 0.86)
    res = relax.run("newton", start, disks, 1e-12)
    assert res.converged
    return res.positions, radii, disks.container_radius


def _brute_force_hertz(positions, radii, container_radius, kn, convention):
    """The documented law (numerics/md/hertz.py, paper App. D) summed over every pair and the wall, O(N^2):
    ``F = Kn sqrt(R_eff delta) delta`` along the line of centres, ``R_eff = R_i R_j / (R_i + R_j)``; the wall a
    disk of signed radius ``rho_w`` (-Rc concave, -2 Rc lammps), ``R_eff,w = R_i rho_w / (R_i + rho_w)``."""
    forces = np.zeros_like(positions)
    for i in range(len(radii)):
        for j in range(i + 1, len(radii)):
            d = positions[i] - positions[j]
            dist = float(np.sqrt(d @ d))
            delta = radii[i] + radii[j] - dist
            if delta > 0:
                r_eff = radii[i] * radii[j] / (radii[i] + radii[j])
                f = kn * np.sqrt(r_eff * delta) * delta * d / dist
                forces[i] += f
                forces[j] -= f
        s = float(np.sqrt(positions[i] @ positions[i]))
        delta = s + radii[i] - container_radius
        if delta > 0:
            rho = wall_curvature_radius(container_radius, convention)
            r_eff = radii[i] * rho / (radii[i] + rho)
            forces[i] -= kn * np.sqrt(r_eff * delta) * delta * positions[i] / s
    return forces


def test_the_registry_lists_each_engine_once_with_consistent_capabilities():
    assert list(ENGINES) == ["numpy", "lammps"]
    for name, cls in ENGINES.items():
        caps = cls.capabilities
        assert cls.name == name and cls.title
        assert set(caps.relaxers) <= set(relax.METHODS) and caps.default_relax in caps.relaxers
        assert set(caps.wall_conventions) <= set(WALL_CONVENTIONS) and caps.max_mpi_ranks >= 1
        assert caps.kernels
        assert not (caps.state_in_checkpoint and caps.progress_file)  # one way to resume a relaxation
        # its defaults are a valid run
        SimulationParameters(N=N, pressure=0.5, engine=name, relax=caps.default_relax,
                             wall_convention=caps.default_wall_convention, drag=caps.default_drag)
    assert ENGINES["numpy"].capabilities.relaxers == relax.METHODS  # the numpy engine runs every relaxer


@pytest.mark.parametrize("name, kernel", ENGINE_CASES)
def test_forces_are_the_documented_hertz_law(name, kernel, minimum):
    engine = _engine(name, kernel)
    positions, radii, rc = minimum
    pos = positions + np.random.default_rng(5).normal(0.0, 0.02, positions.shape)  # overlaps of all sizes
    for convention in engine.capabilities.wall_conventions:
        disks = _disks(engine, radii, rc, convention)
        theirs = engine.forces(pos, disks)
        oracle = _brute_force_hertz(pos, radii, rc, disks.kn, convention)
        on_wall = np.hypot(pos[:, 0], pos[:, 1]) + radii > rc
        assert on_wall.sum() >= 5 and np.abs(oracle).max() > 10.0  # the wall and strong contacts are exercised
        np.testing.assert_allclose(theirs, oracle, rtol=0, atol=FORCE_ATOL[name])


@pytest.mark.parametrize("name, kernel", ENGINE_CASES)
def test_the_same_packing_relaxes_to_the_same_state(name, kernel, minimum):
    """From one perturbed start, every relaxer of the engine ends at the numpy Newton minimum (rattlers, which
    have no contact there and may end anywhere, excepted), converged by our own force check."""
    engine = _engine(name, kernel)
    positions, radii, rc = minimum
    disks = _disks(engine, radii, rc, "lammps")
    nlist = build(positions, radii)
    pair = nlist.radius_sum - np.hypot(*(positions[nlist.i] - positions[nlist.j]).T) > 0
    contacts = np.bincount(nlist.i[pair], minlength=N) + np.bincount(nlist.j[pair], minlength=N)
    contacts += np.hypot(*positions.T) + radii > rc
    held = contacts >= 3
    assert 0.6 * N < held.sum() < N  # a jammed backbone, and disks to except
    reference = elastic_energy(positions, disks, nlist)
    start = positions + np.random.default_rng(6).normal(0.0, PERTURBATION, positions.shape)
    for method in engine.capabilities.relaxers:
        res = engine.relax(method, start, disks, F_TOL, engine.default_max_iterations(method), dt=DT,
                           dt_max=10 * DT, drag=DRAG, skin=SKIN)
        assert res.converged and res.iterations > 0, method
        assert max_particle_force(total_force(res.positions, disks, build(res.positions, radii), damped=False)) < F_TOL
        assert res.energy == pytest.approx(reference, rel=ENERGY_RTOL), method
        moved = np.hypot(*(_unrotated(res.positions, positions, held) - positions)[held].T).max()
        assert moved < RELAXED_TOLERANCE[method], (method, moved)
        assert np.hypot(*(res.positions - positions)[held].T).max() > PERTURBATION / 100  # the rotation is there


@pytest.fixture(scope="module")
def damped_reference(minimum):
    """The numpy engine's (numpy kernel) damped trajectories from the perturbed start: for each drag (0.3 and the
    paper's 0), the positions after :data:`TRAJECTORY_STEPS` steps and the whole relaxation to ``F_TOL``."""
    positions, radii, rc = minimum
    engine = engine_for("numpy", kernel="numpy")
    disks = _disks(engine, radii, rc, "lammps")
    start = positions + np.random.default_rng(6).normal(0.0, PERTURBATION, positions.shape)
    out = {}
    for drag in (DRAG, 0.0):
        settings = dict(dt=DT, dt_max=None, drag=drag, skin=SKIN)
        out[drag] = (engine.relax("damped", start, disks, 1e-300, TRAJECTORY_STEPS, **settings),
                     engine.relax("damped", start, disks, F_TOL, 10**6, **settings))
    return start, out


@pytest.mark.parametrize("name, kernel", ENGINE_CASES)
def test_damped_dynamics_follows_the_same_trajectory_and_stops_at_the_same_step(name, kernel, minimum,
                                                                               damped_reference):
    """Issue 29: every engine integrates the same damped dynamics (damped.py: velocity Verlet, the viscoelastic
    Hertz damping at the half-step velocity, the drag) and stops by the same rule (damped.STOPPING_RULE).  From
    one start, with drag 0.3 and with drag 0: the positions after TRAJECTORY_STEPS steps agree with the numpy
    engine's within TRAJECTORY_ATOL, and the whole relaxation to F_TOL stops at the same step at the same
    positions (within the same round-off bound for its steps).  (The old LAMMPS stop test, which bounded every
    speed, ran the drag-0 relaxation to its limit.)"""
    engine = _engine(name, kernel)
    if "damped" not in engine.capabilities.relaxers:
        return  # an engine without damped dynamics has no trajectory of it to compare
    _positions, radii, rc = minimum
    disks = _disks(engine, radii, rc, "lammps")
    start, reference = damped_reference
    ends = {}
    for drag, (steps, whole) in reference.items():
        settings = dict(dt=DT, dt_max=None, drag=drag, skin=SKIN)
        ours = engine.relax("damped", start, disks, 1e-300, TRAJECTORY_STEPS, **settings)
        assert ours.iterations == TRAJECTORY_STEPS
        np.testing.assert_allclose(ours.positions, steps.positions, rtol=0, atol=TRAJECTORY_ATOL)
        relaxed = engine.relax("damped", start, disks, F_TOL, 10 * whole.iterations, **settings)
        assert whole.converged and relaxed.converged and relaxed.iterations == whole.iterations, drag
        # the same bound over the whole relaxation (measured with drag 0: 1.3e-11 after 25,492 steps, a rattler)
        np.testing.assert_allclose(relaxed.positions, whole.positions, rtol=0,
                                   atol=whole.iterations * ROUND_OFF_PER_STEP)
        ends[drag] = steps.positions
    # the comparison can tell the dynamics apart: the drag alone moves the disks 1e6 times the tolerance
    assert np.abs(ends[DRAG] - ends[0.0]).max() > 1e6 * TRAJECTORY_ATOL
    assert reference[0.0][1].iterations > 5 * reference[DRAG][1].iterations  # drag 0: the slow relaxation


def test_fire_follows_the_same_trajectory_on_every_kernel(minimum):
    """FIRE runs in the numpy engine only (LAMMPS's minimisers see no force of fix wall/gran/region): its
    trajectory is bitwise the same on every kernel of that engine, step for step."""
    positions, radii, rc = minimum
    start = positions + np.random.default_rng(6).normal(0.0, PERTURBATION, positions.shape)
    runs = []
    for kernel in KERNEL_NAMES:
        engine = engine_for("numpy", kernel=kernel)
        disks = _disks(engine, radii, rc, "lammps")
        runs.append([engine.relax("fire", start, disks, F_TOL, steps, dt=DT, dt_max=10 * DT, drag=0.0, skin=SKIN)
                     for steps in (TRAJECTORY_STEPS // 10, 10**6)])
    for other in runs[1:]:
        for a, b in zip(runs[0], other):
            assert a.iterations == b.iterations
            np.testing.assert_array_equal(a.positions, b.positions)
    assert runs[0][1].converged and runs[0][1].iterations > runs[0][0].iterations


def _unrotated(x, reference, mask):
    """``x`` turned about the container's centre by the angle that best maps ``x[mask]`` on ``reference[mask]``."""
    a, b = x[mask], reference[mask]
    angle = np.arctan2(np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]), np.sum(a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]))
    c, s = np.cos(angle), np.sin(angle)
    return x @ np.array([[c, s], [-s, c]])


@pytest.mark.parametrize("name, kernel", ENGINE_CASES)
def test_a_relaxed_packing_is_returned_after_zero_iterations(name, kernel, minimum):
    engine = _engine(name, kernel)
    positions, radii, rc = minimum
    disks = _disks(engine, radii, rc, "lammps")
    for method in engine.capabilities.relaxers:
        res = engine.relax(method, positions, disks, 1e-9, 1000, dt=DT, dt_max=10 * DT, drag=DRAG, skin=SKIN)
        assert res.converged and res.iterations == 0, method
        np.testing.assert_array_equal(res.positions, positions)


@pytest.mark.parametrize("name, kernel", ENGINE_CASES)
def test_an_interrupted_relaxation_resumes_where_it_stopped(name, kernel, minimum, tmp_path):
    """A relaxation stopped at its step limit continues, in a second call, from where it stopped (the state the
    checkpoint holds, or the engine's progress file), not from the start: the two calls together take the steps
    of one uninterrupted relaxation (exactly for a state in the checkpoint, within 2 % from a progress file)."""
    engine = _engine(name, kernel)
    caps = engine.capabilities
    assert caps.state_in_checkpoint or caps.progress_file, "every engine must be able to resume a relaxation"
    positions, radii, rc = minimum
    disks = _disks(engine, 1.01 * radii, rc, "lammps")  # radii 1 % larger: a relaxation of some thousand steps
    method = "damped" if "damped" in caps.relaxers else caps.default_relax
    settings = dict(dt=DT, dt_max=10 * DT, drag=DRAG, skin=SKIN)
    whole = engine.relax(method, positions, disks, F_TOL, 10**6, **settings)
    assert whole.converged and whole.iterations > 1000
    limit = 500
    progress = str(tmp_path / "progress.npz") if caps.progress_file else None
    stopped = engine.relax(method, positions, disks, F_TOL, limit, progress=progress, **settings)
    assert not stopped.converged and stopped.iterations == limit
    state = stopped.state if caps.state_in_checkpoint else None
    resumed = engine.relax(method, positions, disks, F_TOL, 10**6, state=state, progress=progress, **settings)
    assert resumed.converged
    if caps.state_in_checkpoint:
        assert resumed.iterations == whole.iterations
        np.testing.assert_array_equal(resumed.positions, whole.positions)
    else:
        assert abs(resumed.iterations - whole.iterations) <= 0.02 * whole.iterations
        np.testing.assert_allclose(resumed.positions, whole.positions, rtol=0, atol=1e-4)


@pytest.mark.parametrize("name, kernel", ENGINE_CASES)
def test_a_run_writes_every_output_key_and_records_its_engine(name, kernel, minimum, tmp_path):
    engine = _engine(name, kernel)
    positions, radii, rc = minimum
    initial = tmp_path / "initial.npz"
    np.savez(initial, positions=positions, radii=radii, container_radius=rc)
    caps = engine.capabilities
    params = SimulationParameters(N=N, pressure=None, R_ratio=3.0, f_tol=1e-6, engine=name, relax=caps.default_relax,
                                  wall_convention="lammps", drag=DRAG)
    out = tmp_path / "run.npz"
    simulate(params, out, initial=initial, checkpoint_interval=None, kernel=kernel)
    with np.load(out) as run:
        assert set(run.files) == set(OUTPUT_KEYS)
        assert str(run["engine"]) == name and int(run["mpi_ranks"]) == 1
        assert str(run["engine_compress"]) == str(run["engine_relax"]) == name  # the initial packing: relaxed in it
        assert str(run["compression_method"]) == "none"
        assert bool(run["converged_after"]) and int(run["iterations_after"]) > 0
        assert np.isnan(run["fire_dt_max"]) != caps.fire_step
        disks = _disks(engine, run["radii_after"], float(run["r_out"]), "lammps")
        pos = run["positions_after"] - run["center"]
        assert max_particle_force(total_force(pos, disks, build(pos, disks.radii), damped=False)) < 1e-6
    assert sorted(p.name for p in tmp_path.iterdir()) == ["initial.npz", "run.npz"]  # no checkpoint, progress file


def _unsupported(name):
    """``(option, bad value, its flag, the allowed values)`` of every option value the engine refuses."""
    caps = ENGINES[name].capabilities
    bad = [("relax", m, "--relax", caps.relaxers) for m in relax.METHODS if m not in caps.relaxers]
    bad += [("wall_convention", w, "--wall-convention", caps.wall_conventions)
            for w in WALL_CONVENTIONS if w not in caps.wall_conventions]
    bad.append(("mpi_ranks", caps.max_mpi_ranks + 1, "--np", None) if caps.max_mpi_ranks < 64 else
               ("mpi_ranks", 65, "--np", None))
    return bad


@pytest.mark.parametrize("name", list(ENGINES))
def test_an_option_the_engine_does_not_support_is_refused_in_one_line(name, tmp_path, capsys):
    """``--engine lammps --relax fire`` and the like: the library names the field and the allowed values; the
    command line names the flag, exits 2 and leaves nothing behind."""
    caps = ENGINES[name].capabilities
    for option, value, flag, allowed in _unsupported(name):
        options = {"relax": caps.default_relax, "wall_convention": caps.default_wall_convention, "mpi_ranks": 1,
                   option: value}
        with pytest.raises(ValueError, match=rf"^{option}={value!r}") as info:
            SimulationParameters(N=N, pressure=0.5, engine=name, **options)
        message = str(info.value)
        assert "\n" not in message
        if allowed is not None:
            assert "allowed: " + " or ".join(repr(a) for a in allowed) in message or \
                all(repr(a) in message for a in allowed), message
        argv = ["simulate", "--N", str(N), "--pressure", "0.5", "--out", str(tmp_path / "o.npz"), "--engine", name,
                flag, str(value)]
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and (f"{flag}={value!r}" in err or f"{flag}={value}" in err), err
        assert list(tmp_path.iterdir()) == []


def test_the_numpy_engine_refuses_several_mpi_ranks_naming_the_engine_that_runs_them():
    with pytest.raises(ValueError, match=r"^mpi_ranks=2: only engine='lammps' runs on several MPI ranks$"):
        engine_for("numpy", mpi_ranks=2)


def test_the_library_refuses_an_unregistered_engine_naming_the_registered_ones():
    with pytest.raises(ValueError, match=r"^engine='hoomd' is not one of \['numpy', 'lammps'\]$"):
        SimulationParameters(N=N, pressure=0.5, engine="hoomd")


def test_a_kernel_is_an_object_of_the_engine():
    for name in KERNEL_NAMES:
        engine = engine_for("numpy", kernel=name)
        assert engine.kernel.name == name
        disks = _disks(engine, [0.5, 0.5], 3.0)
        assert disks.kernel is engine.kernel
        assert dataclasses.replace(disks, container_radius=4.0).kernel is engine.kernel
