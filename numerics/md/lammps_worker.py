r"""One LAMMPS relaxation in its own process: ``python -m oddgrowth.numerics.md.lammps_worker IN.npz OUT.npz``.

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
(:func:`elastic_max_force`) and stops if their largest norm is below ``f_tol`` too, else the run continues
(the same trajectory); or after ``max_iterations`` steps.
(``minimize`` is not used: ``fix wall/gran/region`` exerts no force during
minimisation.)

The run goes in chunks of ``chunk`` steps (a multiple of ``check_every``; after the first, ``run N pre no
post no``: one trajectory, as one ``run``).  When ``progress_file`` is set, rank 0 writes there after each
chunk, at most every ``save_interval`` seconds (and always after the last chunk when the step limit ended
the run), the state to resume from: ``positions``, ``velocities`` ``[n, 2]``, ``steps`` (this run's, plus
``steps_before``) and ``key`` (copied from ``IN.npz``: which relaxation it belongs to), atomically (a
temporary file, then ``os.replace``).  The data file may carry a ``Velocities`` section (a resumed run).
When ``report`` is set, rank 0 prints after each chunk one line ``PROGRESS_PREFIX STEPS MAX_FORCE MAX_SPEED``
(:data:`PROGRESS_PREFIX`; steps counted as in the progress file, the largest total force and speed) on its
standard output and flushes it: the driver's progress lines during the relaxation.  The chunks do not change
the trajectory (``pre no``: no new set-up between them), so the result is bitwise that of one ``run``.

``OUT.npz`` (written by rank 0): ``positions`` and ``forces`` (LAMMPS total) ``[n, 2]``, ``steps``,
``lammps_max_force`` (total force, elastic plus damping), ``halted`` (stopped by the stopping rule, not by the
step limit), ``mpi_ranks``.
"""

from __future__ import annotations

import ctypes
import os
import sys
import time

import numpy as np

__all__ = ["PROGRESS_PREFIX", "commands", "elastic_max_force", "main", "preload_mpi", "relax"]

#: The first word of a progress line on the worker's standard output (what the driver parses; any other line is
#: LAMMPS's or MPI's own output, kept for the error message).
PROGRESS_PREFIX = "oddgrowth-lammps-progress"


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
             key=np.str_(str(cfg["key"])))
    os.replace(tmp, path)


def elastic_max_force(x, cfg) -> float:
    """``max_i |F_i|`` of the elastic forces (no damping, no drag) at positions ``x`` ``[n, 2]`` by oddgrowth's
    force law (:func:`..forces.total_force`, numpy kernel, the ``lammps`` wall convention): the stopping rule's
    force (:data:`.damped.STOPPING_RULE`), the one the driver recomputes at the end."""
    from . import neighbors
    from .forces import Disks, max_particle_force, total_force

    disks = Disks(np.asarray(cfg["radii"], dtype=float), float(cfg["container_radius"]), float(cfg["kn"]),
                  float(cfg["gamma_n"]), float(cfg["mass"]), "lammps")
    nlist = neighbors.build(x, disks.radii, float(cfg["skin"]))
    return max_particle_force(total_force(x, disks, nlist, damped=False))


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
    done, halted, sharp = 0, False, False
    while True:  # at least one run (``run 0`` computes the forces)
        # after fix halt stopped a run early, the next ends at the chunk's boundary again
        steps = min(chunk - done % chunk, total - done)
        lmp.command(f"run {steps} post no" if done == 0 else f"run {steps} pre no post no")
        now = int(lmp.extract_global("ntimestep"))
        x, v, f = (_gather(lmp, name, n) for name in ("x", "v", "f"))
        fmax = float(np.max(np.hypot(f[:, 0], f[:, 1]), initial=0.0))
        # fix halt stopped the run early, or this chunk's last step is one it checks: the stopping rule's total-force
        # test (the norm), then its elastic one
        halted = (now < done + steps or now % check == 0) and fmax < f_tol and elastic_max_force(x, cfg) < f_tol
        if now < done + steps and not sharp and not halted:  # the pre-test held, the rule not: test the norm from now
            lmp.command(f"variable stop equal {_norm_test(f_tol)}")  # the same variable, redefined: no new set-up
            sharp = True
        done = now
        due = time.monotonic() - last_save >= interval or done >= total
        if report and rank == 0 and (done % chunk == 0 or halted or done >= total):
            before = int(cfg.get("steps_before", 0))
            vmax = float(np.max(np.hypot(v[:, 0], v[:, 1]), initial=0.0))
            print(f"{PROGRESS_PREFIX} {before + done} {fmax!r} {vmax!r}", flush=True)
        if progress and not halted and due and rank == 0:
            _save_progress(progress, cfg, x, v, done)
            last_save = time.monotonic()
        if halted or done >= total:
            return x, f, done, halted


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
        x, f, steps, halted = relax(lmp, cfg)
        fmax = float(np.max(np.hypot(f[:, 0], f[:, 1]), initial=0.0))
        rank = int(lmp.extract_setting("world_rank"))
        ranks = int(lmp.extract_setting("world_size"))
    finally:
        lmp.close()
    if rank == 0:
        tmp = argv[1] + ".part.npz"
        np.savez(tmp, positions=x, forces=f, steps=np.int64(steps), lammps_max_force=np.float64(fmax),
                 halted=np.bool_(halted), mpi_ranks=np.int64(ranks))
        os.replace(tmp, argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
