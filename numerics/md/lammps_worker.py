r"""One LAMMPS relaxation, or a whole compression, in its own process:
``python -m oddgrowth.numerics.md.lammps_worker IN.npz OUT.npz``.

With ``mode = "compress"`` in ``IN.npz`` the worker runs :func:`compress` (the paper's stepwise compression,
each evaluation relaxed by :func:`relax`); otherwise one relaxation, as follows.

Launched by :mod:`.lammps_engine` as ``mpiexec -n K python -m ...`` (every rank
runs this module; LAMMPS decomposes the domain over ``MPI_COMM_WORLD``), so a
LAMMPS crash cannot take the driver down.

``IN.npz`` holds ``data_file`` (a LAMMPS data file written by the driver),
``container_radius``, ``radii``, ``kn``, ``gamma_n``, ``mass``, ``dt``, ``drag``,
``skin``, ``f_tol``, ``max_iterations`` and ``check_every``.  The relaxation is the paper's:
damped Newtonian dynamics (``fix nve/sphere``) with the viscoelastic Hertz
contacts of ``pair_style granular`` (``hertz Kn gamma_n damping viscoelastic``,
no tangential force) and the same law on the wall, ``fix wall/gran/region``
with a ``cylinder`` region ``side in`` (its effective radius is the ``lammps``
wall convention of :mod:`.wall`), optional ``fix viscous`` (``drag * mass``):
step for step the equations of :mod:`.damped` (velocity Verlet, the damping at the half-step velocity;
tests/test_engine_conformance.py compares the trajectories).  It stops by the stopping rule of
:mod:`.damped` (:data:`.damped.STOPPING_RULE`): ``fix halt`` ends the run at the first checked step (every
``check_every``) where the largest per-disk total force (elastic, damping and drag: what LAMMPS integrates) is
below ``f_tol``; the worker then computes the elastic forces at that step with oddgrowth's own force law
(:class:`ElasticForce`) and stops if their largest norm is below ``f_tol`` too, else the run continues
(the same trajectory); or after ``max_iterations`` steps.
(``minimize`` is not used: ``fix wall/gran/region`` exerts no force during
minimisation.)

The run goes in chunks of ``chunk`` steps (a multiple of ``check_every``; after the first, ``run N pre no
post no``: one trajectory, as one ``run``).  When ``progress_file`` is set, rank 0 writes there after each
chunk, at most every ``save_interval`` seconds (and always after the last chunk when the step limit ended
the run), the state to resume from: ``positions``, ``velocities`` ``[n, 2]``, ``steps`` (this run's, plus
``steps_before``) and ``key`` (copied from ``IN.npz``: which relaxation it belongs to), atomically (a
temporary file, then ``os.replace``).  The data file may carry a ``Velocities`` section (a resumed run).
When ``report`` is set, rank 0 prints after each chunk one line ``PROGRESS_PREFIX STEPS MAX_FORCE MAX_SPEED
ELASTIC`` (:data:`PROGRESS_PREFIX`; steps counted as in the progress file, the largest total force and speed, and
the largest elastic force where the total one is below ``f_tol``, ``nan`` elsewhere: disks creeping against the
damping and the drag have a total force below ``f_tol`` and an elastic one above it, and the rule waits) on its
standard output and flushes it: the driver's progress lines during the relaxation.  The chunks do not change
the trajectory (``pre no``: no new set-up between them), so the result is bitwise that of one ``run``.

``OUT.npz`` (written by rank 0): ``positions`` and ``forces`` (LAMMPS total) ``[n, 2]``, ``steps``,
``lammps_max_force`` (total force, elastic plus damping), ``halted`` (stopped by the stopping rule, not by the
step limit), ``mpi_ranks``.
"""

from __future__ import annotations

import ctypes
import math
import os
import sys
import time

import numpy as np

__all__ = ["COMPRESSION_STATUSES", "EVALUATION_PREFIX", "PROGRESS_PREFIX", "ElasticForce", "commands", "compress",
           "main", "preload_mpi", "relax"]

#: The first word of a progress line on the worker's standard output (what the driver parses; any other line is
#: LAMMPS's or MPI's own output, kept for the error message).
PROGRESS_PREFIX = "oddgrowth-lammps-progress"
#: The first word of a compression's line at the start (``EVALUATION_PREFIX start INDEX PHI``) and the end
#: (``EVALUATION_PREFIX done INDEX PHI PRESSURE STEPS``) of each evaluation (:func:`compress`).
EVALUATION_PREFIX = "oddgrowth-lammps-evaluation"
#: How a compression ended (``status`` of ``OUT.npz``): on target; an evaluation at its step limit (resumable from
#: the progress file); ``max_compression_steps`` evaluations without reaching the target; the search's bracket
#: collapsed; it asked for a packing fraction outside (0, 1).
COMPRESSION_STATUSES = ("converged", "step_limit", "max_steps", "collapsed", "outside")


def preload_mpi() -> None:
    """Load the ``mpich`` wheel's ``libmpi.so.12`` globally so ``import lammps`` finds it (no-op if absent)."""
    path = os.path.join(sys.prefix, "lib", "libmpi.so.12")
    if os.path.exists(path):
        ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)


def commands(cfg) -> list[str]:
    """The LAMMPS set-up for the configuration ``cfg`` (a mapping of the ``IN.npz`` entries); no ``run``.

    Examples
    --------
    >>> cfg = dict(data_file="a.data", container_radius=5.0, kn=2000.0, gamma_n=100.0, mass=1.0, dt=0.01,
    ...            drag=0.0, skin=0.3, f_tol=1e-6, max_iterations=1000, check_every=1)
    >>> [c for c in commands(cfg) if c.startswith("pair_coeff")]
    ['pair_coeff * * hertz 2000.0 100.0 damping viscoelastic tangential linear_nohistory 0 0']
    """
    rc = float(cfg["container_radius"])
    law = f"hertz {float(cfg['kn'])!r} {float(cfg['gamma_n'])!r} damping viscoelastic tangential linear_nohistory 0 0"
    out = [
        "units lj", "dimension 2", "atom_style sphere", "atom_modify map array", "boundary f f p",
        "comm_modify vel yes", "processors * * 1",
        f"read_data {cfg['data_file']}",
        f"set atom * mass {float(cfg['mass'])!r}",
        "pair_style granular",
        f"pair_coeff * * {law}",
        f"region container cylinder z 0 0 {rc!r} INF INF side in units box",
        f"fix wall all wall/gran/region granular {law} region container",
        "fix integrate all nve/sphere disc",
        "fix plane all enforce2d",
        f"neighbor {float(cfg['skin'])!r} bin", "neigh_modify every 1 delay 0 check yes",
        f"timestep {float(cfg['dt'])!r}",
        "variable fnorm atom sqrt(fx*fx+fy*fy)",
        "compute fmax all reduce max v_fnorm",
        # the total force's pre-test (relax() sharpens it to the norm, then tests the elastic force)
        f"variable stop equal {_pre_test(float(cfg['f_tol']))}",
        "thermo 0", "thermo_modify lost error",
    ]
    if float(cfg["drag"]) > 0:
        out.append(f"fix drag all viscous {float(cfg['drag']) * float(cfg['mass'])!r}")
    out.append(f"fix halt all halt {int(cfg['check_every'])} v_stop > 0.5 error continue")
    return out


def _pre_test(f_tol: float) -> str:
    """The first stop test of ``fix halt``: every component of every total force below ``f_tol`` (the thermo
    keyword ``fmax``, ``max |f_x|, |f_y|``, computed without an atom-style variable), which the norm test
    ``max_i |F_i| < f_tol`` implies.  Testing the norm every step (an atom-style variable, :func:`_norm_test`)
    cost about 15 per cent of a step at N = 2000 (this pre-test: within the noise, about 3 per cent), so it
    replaces this test only once the pre-test has held (:func:`relax`)."""
    return f"fmax<{f_tol!r}"


def _norm_test(f_tol: float) -> str:
    """The total-force test of the stopping rule, ``max_i |F_i| < f_tol`` (per-disk norm)."""
    return f"c_fmax<{f_tol!r}"


def _gather(lmp, name: str, n: int) -> np.ndarray:
    """Per-atom vector ``name`` (``x``, ``v``, ``f``) as ``[n, 2]`` in atom-ID order (collective: every rank)."""
    return np.array(lmp.gather_atoms(name, 1, 3), dtype=float).reshape(n, 3)[:, :2]


def _save_progress(path: str, cfg, x, v, steps: int) -> None:
    tmp = path + ".part.npz"
    np.savez(tmp, positions=x, velocities=v, steps=np.int64(int(cfg.get("steps_before", 0)) + steps),
             key=np.str_(str(cfg["key"])), **dict(cfg.get("progress_arrays", {})))
    os.replace(tmp, path)


class ElasticForce:
    """The stopping rule's second test in one relaxation (:data:`.damped.STOPPING_RULE`): ``max_i |F_i|`` of the
    elastic forces (no damping, no drag) at positions ``x`` ``[n, 2]`` by oddgrowth's force law
    (:func:`..forces.total_force`, numpy kernel, the ``lammps`` wall convention of ``cfg``'s container), the one
    the driver recomputes at the end.

    The disks are set up once and the neighbour list is kept while the exact criterion of :mod:`.neighbors` holds
    (:func:`..neighbors.update`), as in the numpy engine's relaxers.  The test runs at every step where the total
    force is below ``f_tol``; in a creeping relaxation (disks moving against the damping and the drag, their total
    force below ``f_tol`` and their elastic one above it) that is every step for hundreds of thousands of steps,
    where a fresh list each time (16 ms at N = 15000, against 0.7 ms for the force) slowed LAMMPS from about 400 to
    about 50 steps per second on 2 ranks.
    """

    def __init__(self, cfg):
        self.cfg = cfg  # read at the first test (a run that never tests needs no radii in it)
        self.disks = self.nlist = None

    def __call__(self, x) -> float:
        from . import neighbors
        from .forces import Disks, max_particle_force, total_force

        if self.disks is None:
            cfg = self.cfg
            self.disks = Disks(np.asarray(cfg["radii"], dtype=float), float(cfg["container_radius"]),
                               float(cfg["kn"]), float(cfg["gamma_n"]), float(cfg["mass"]), "lammps")
            self.nlist = neighbors.build(x, self.disks.radii, float(cfg["skin"]))
        else:
            self.nlist = neighbors.update(self.nlist, x)
        return max_particle_force(total_force(x, self.disks, self.nlist, damped=False))



def relax(lmp, cfg) -> tuple[np.ndarray, np.ndarray, int, bool]:
    """Run the set-up ``lmp`` in chunks until the stopping rule holds or ``max_iterations`` steps (module docstring).

    Returns ``(positions, forces, steps, halted)`` on every rank (each rank tests the rule on the same gathered
    positions, so all agree)."""
    n = int(lmp.get_natoms())
    rank = int(lmp.extract_setting("world_rank"))
    total, check = int(cfg["max_iterations"]), int(cfg["check_every"])
    chunk = max(check, int(cfg.get("chunk", total)) // check * check)
    progress = str(cfg.get("progress_file", ""))
    interval = float(cfg.get("save_interval", 0.0))
    f_tol = float(cfg["f_tol"])
    report = bool(cfg.get("report", False))
    last_save = time.monotonic()
    elastic_force = ElasticForce(cfg)
    done, halted, sharp = 0, False, False
    while True:  # at least one run (``run 0`` computes the forces)
        # after fix halt stopped a run early, the next ends at the chunk's boundary again
        steps = min(chunk - done % chunk, total - done)
        lmp.command(f"run {steps} post no" if done == 0 else f"run {steps} pre no post no")
        now = int(lmp.extract_global("ntimestep"))
        x, f = _gather(lmp, "x", n), _gather(lmp, "f", n)
        fmax = float(np.max(np.hypot(f[:, 0], f[:, 1]), initial=0.0))
        # fix halt stopped the run early, or this chunk's last step is one it checks: the stopping rule's total-force
        # test (the norm), then its elastic one
        checked = now < done + steps or now % check == 0
        elastic = elastic_force(x) if checked and fmax < f_tol else math.nan
        halted = checked and fmax < f_tol and elastic < f_tol
        if now < done + steps and not sharp and not halted:  # the pre-test held, the rule not: test the norm from now
            lmp.command(f"variable stop equal {_norm_test(f_tol)}")  # the same variable, redefined: no new set-up
            sharp = True
        done = now
        # the velocities at a chunk's end, the stop and the step limit only (the same steps on every rank: a
        # collective gather), not at each step where a creeping relaxation stops fix halt and goes on
        last = done % chunk == 0 or halted or done >= total
        v = _gather(lmp, "v", n) if last else None
        due = time.monotonic() - last_save >= interval or done >= total
        if report and rank == 0 and v is not None:
            before = int(cfg.get("steps_before", 0))
            vmax = float(np.max(np.hypot(v[:, 0], v[:, 1]), initial=0.0))
            print(f"{PROGRESS_PREFIX} {before + done} {fmax!r} {vmax!r} {elastic!r}", flush=True)
        if progress and not halted and due and rank == 0 and v is not None:
            _save_progress(progress, cfg, x, v, done)
            last_save = time.monotonic()
        if halted or done >= total:
            return x, f, done, halted


def _set_container(lmp, cfg, container_radius: float) -> None:
    """Replace the cylinder region and its wall fix by those of ``container_radius`` (same law, same names)."""
    law = (f"hertz {float(cfg['kn'])!r} {float(cfg['gamma_n'])!r} damping viscoelastic tangential "
           "linear_nohistory 0 0")
    lmp.commands_list(["unfix wall", "region container delete",
                       f"region container cylinder z 0 0 {container_radius!r} INF INF side in units box",
                       f"fix wall all wall/gran/region granular {law} region container"])


def _scatter(lmp, name: str, values) -> None:
    """Set the per-atom vector ``name`` (``x``, ``v``) from ``[n, 2]`` in atom-ID order (collective)."""
    n = len(values)
    full = np.zeros((n, 3))
    full[:, :2] = values
    lmp.scatter_atoms(name, 1, 3, (ctypes.c_double * (3 * n))(*full.ravel().tolist()))


def _anchor_arrays(anchors: dict) -> dict:
    out = {}
    for side, a in anchors.items():
        out[f"anchor_{side}_positions"] = np.asarray(a["positions"], dtype=float)
        out[f"anchor_{side}_values"] = np.array([a["container_radius"], a["phi"], a["pressure"], float(a["tight"])])
    return out


def _anchors_from(cfg) -> dict:
    anchors = {}
    for side in ("below", "above"):
        if f"anchor_{side}_positions" in cfg:
            rc, phi, pressure, tight = (float(v) for v in np.asarray(cfg[f"anchor_{side}_values"]))
            anchors[side] = {"positions": np.array(cfg[f"anchor_{side}_positions"], dtype=float),
                             "container_radius": rc, "phi": phi, "pressure": pressure, "tight": bool(tight)}
    return anchors


def _load_compression(path: str, key: str):
    """The compression progress saved for ``key`` (a dict of its arrays), else None (absent, foreign, damaged)."""
    import zipfile

    try:
        with np.load(path) as f:
            if str(f["key"]) != key or "compress_phis" not in f.files:
                return None
            return {k: f[k] for k in f.files}
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile):
        return None


def compress(lmp, cfg) -> dict:
    """The paper's compression (App. D) in this one LAMMPS process: the container radius set step by step to the
    packing fractions of the root search (:func:`..packing.next_packing_fraction`, every evaluation relaxed by
    :func:`relax`, the same damped dynamics and stopping test), until the contact-virial pressure
    (:func:`..observables.pressures`, our force law at LAMMPS's positions) is within ``pressure_rtol`` of
    ``target``.

    Each evaluation starts from the nearest relaxed packing in ``phi`` (:func:`..packing.nearest_anchor`),
    rescaled affinely to its container, at rest.  ``cfg`` holds, besides the entries of :func:`relax`: ``radii``,
    ``target``, ``pressure_rtol``, ``bracket_step``, ``first_packing_fraction`` (NaN: none),
    ``max_compression_steps``, ``current_phi`` (the next evaluation's), the history so far (``compress_phis``,
    ``compress_pressures``, ``compress_iterations``) and the anchors (``anchor_{below,above}_positions`` and
    ``_values``: container radius, phi, pressure, tight); ``max_iterations`` bounds each evaluation.  With
    ``progress_file`` the state is saved there (key ``key``) after every evaluation and, within one, as
    :func:`relax` saves (positions, velocities, steps) every ``save_interval`` seconds and at its step limit, with
    the history, the anchors and ``in_evaluation``; a saved state of the same key is resumed (mid-evaluation: from
    its positions and velocities).  Rank 0 prints :data:`EVALUATION_PREFIX` lines.

    Returns the arrays of ``OUT.npz`` (on every rank): ``positions``, ``forces`` (LAMMPS total),
    ``container_radius``, ``status`` (:data:`COMPRESSION_STATUSES`), ``message``, the history (``compress_*``),
    ``steps`` and ``halted`` of the last evaluation.
    """
    from . import neighbors, observables, packing
    from .forces import Disks

    rank = int(lmp.extract_setting("world_rank"))
    radii = np.asarray(cfg["radii"], dtype=float)
    kn, gamma_n, mass = float(cfg["kn"]), float(cfg["gamma_n"]), float(cfg["mass"])
    first = float(cfg["first_packing_fraction"])
    key, progress = str(cfg["key"]), str(cfg.get("progress_file", ""))
    limit = int(cfg["max_iterations"])
    comp = packing.CompressionState(float(cfg["target"]), float(cfg["pressure_rtol"]), float(cfg["bracket_step"]),
                                    [float(v) for v in cfg["compress_phis"]],
                                    [float(v) for v in cfg["compress_pressures"]],
                                    [int(v) for v in cfg["compress_iterations"]], kn=kn,
                                    first=None if math.isnan(first) else first)
    anchors = _anchors_from(cfg)
    positions = _gather(lmp, "x", radii.size)
    container_radius, phi = float(cfg["container_radius"]), float(cfg["current_phi"])
    resumed = None if not progress else _load_compression(progress, key)
    if resumed is not None:  # the history, anchors and packing saved by this compression; maybe mid-evaluation
        comp.phis, comp.pressures = [float(v) for v in resumed["compress_phis"]], \
            [float(v) for v in resumed["compress_pressures"]]
        comp.iterations = [int(v) for v in resumed["compress_iterations"]]
        comp.tight = [True] * len(comp.phis)
        anchors = _anchors_from(resumed)
        phi = float(resumed["current_phi"])
        positions, container_radius = np.array(resumed["last_positions"]), float(resumed["last_container_radius"])
    status, message = "converged", ""
    x, f, steps, halted = positions, np.zeros_like(positions), 0, True

    def saved_arrays(in_evaluation: bool) -> dict:
        out = dict(comp.to_arrays(), current_phi=np.float64(phi), in_evaluation=np.bool_(in_evaluation),
                   last_positions=np.asarray(positions, dtype=float),
                   last_container_radius=np.float64(container_radius))
        out.update(_anchor_arrays(anchors))
        return out

    while True:
        rc = packing.container_radius_for(radii, phi)
        _set_container(lmp, cfg, rc)
        steps_before = 0
        if resumed is not None and bool(resumed["in_evaluation"]):  # continue the evaluation saved mid-way
            start, velocities = np.array(resumed["positions"]), np.array(resumed["velocities"])
            steps_before = int(resumed["steps"])
        else:  # a new evaluation: the nearest relaxed packing, rescaled to this container, at rest
            near, near_rc = packing.nearest_anchor(anchors, phi, positions, container_radius)
            start, velocities = np.asarray(near, dtype=float) * (rc / near_rc), np.zeros_like(positions)
        resumed = None
        _scatter(lmp, "x", start)
        _scatter(lmp, "v", velocities)
        lmp.command("reset_timestep 0")
        if rank == 0:
            print(f"{EVALUATION_PREFIX} start {len(comp.phis)} {phi!r}", flush=True)
        x, f, steps, halted = relax(lmp, dict(cfg, container_radius=rc, max_iterations=max(limit - steps_before, 0),
                                              steps_before=steps_before, progress_arrays=saved_arrays(True)))
        steps += steps_before
        if not halted:
            status = "step_limit"
            message = (f"evaluation {len(comp.phis)} at phi={phi:.6f} reached its step limit ({steps} steps)")
            break
        disks = Disks(radii, rc, kn, gamma_n, mass, "lammps")
        pressure, _wall = observables.pressures(x, disks, neighbors.build(x, radii, float(cfg["skin"])))
        comp.record(phi, pressure, steps, True)
        packing.update_anchors(anchors, comp, phi, x, rc, pressure, True)
        positions, container_radius = x, rc
        if rank == 0:
            print(f"{EVALUATION_PREFIX} done {len(comp.phis) - 1} {phi!r} {pressure!r} {steps}", flush=True)
        if comp.converged():
            break
        if len(comp.phis) >= int(cfg["max_compression_steps"]):
            status, message = "max_steps", f"{len(comp.phis)} steps (last P={pressure:.5g})"
            break
        try:
            phi = packing.next_packing_fraction(comp)
        except ValueError as exc:  # the bracket collapsed
            status, message = "collapsed", str(exc)
            break
        if not 0 < phi < 1:
            status, message = "outside", f"packing fraction {phi:.4g} outside (0, 1)"
            break
        if progress and rank == 0:  # an evaluation boundary: the next one starts afresh from the anchors
            _save_progress(progress, dict(cfg, steps_before=0, progress_arrays=saved_arrays(False)), x,
                           np.zeros_like(x), 0)
    out = dict(comp.to_arrays(), positions=x, forces=f, container_radius=np.float64(container_radius if halted
                                                                                  else rc),
               status=np.str_(status), message=np.str_(message), steps=np.int64(steps), halted=np.bool_(halted))
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m oddgrowth.numerics.md.lammps_worker IN.npz OUT.npz", file=sys.stderr)
        return 2
    cfg = dict(np.load(argv[0]))
    preload_mpi()
    import lammps  # after preload_mpi: it needs libmpi loaded globally

    cfg = {k: v.item() if v.ndim == 0 else v for k, v in cfg.items()}
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        lmp.commands_list(commands(cfg))
        if str(cfg.get("mode", "relax")) == "compress":
            arrays = compress(lmp, cfg)
        else:
            x, f, steps, halted = relax(lmp, cfg)
            arrays = dict(positions=x, forces=f, steps=np.int64(steps), halted=np.bool_(halted))
        f = arrays["forces"]
        arrays["lammps_max_force"] = np.float64(np.max(np.hypot(f[:, 0], f[:, 1]), initial=0.0))
        rank = int(lmp.extract_setting("world_rank"))
        arrays["mpi_ranks"] = np.int64(lmp.extract_setting("world_size"))
    finally:
        lmp.close()
    if rank == 0:
        tmp = argv[1] + ".part.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
