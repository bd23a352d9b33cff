r"""One LAMMPS relaxation in its own process: ``python -m oddgrowth.numerics.md.lammps_worker IN.npz OUT.npz``.

Launched by :mod:`.lammps_engine` as ``mpiexec -n K python -m ...`` (every rank
runs this module; LAMMPS decomposes the domain over ``MPI_COMM_WORLD``), so a
LAMMPS crash cannot take the driver down.

``IN.npz`` holds ``data_file`` (a LAMMPS data file written by the driver),
``container_radius``, ``kn``, ``gamma_n``, ``mass``, ``dt``, ``drag``,
``skin``, ``f_tol`` (LAMMPS stop threshold on ``max_i |F_i|``), ``v_tol``,
``max_iterations`` and ``check_every``.  The relaxation is the paper's:
damped Newtonian dynamics (``fix nve/sphere``) with the viscoelastic Hertz
contacts of ``pair_style granular`` (``hertz Kn gamma_n damping viscoelastic``,
no tangential force) and the same law on the wall, ``fix wall/gran/region``
with a ``cylinder`` region ``side in`` (its effective radius is the ``lammps``
wall convention of :mod:`.wall`), optional ``fix viscous`` (``drag * mass``),
stopped by ``fix halt`` when the largest per-disk (total) force is below
``f_tol`` and the largest speed below ``v_tol`` (so the damping forces are
small and the elastic force is small too; checked every ``check_every`` steps)
or after ``max_iterations`` steps.
(``minimize`` is not used: ``fix wall/gran/region`` exerts no force during
minimisation.)

``OUT.npz`` (written by rank 0): ``positions`` and ``forces`` (LAMMPS total) ``[n, 2]``, ``steps``,
``lammps_max_force`` (total force, elastic plus damping), ``mpi_ranks``.
"""

from __future__ import annotations

import ctypes
import os
import sys

import numpy as np

__all__ = ["commands", "main", "preload_mpi"]


def preload_mpi() -> None:
    """Load the ``mpich`` wheel's ``libmpi.so.12`` globally so ``import lammps`` finds it (no-op if absent)."""
    path = os.path.join(sys.prefix, "lib", "libmpi.so.12")
    if os.path.exists(path):
        ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)


def commands(cfg) -> list[str]:
    """The LAMMPS input for the configuration ``cfg`` (a mapping of the ``IN.npz`` entries).

    Examples
    --------
    >>> cfg = dict(data_file="a.data", container_radius=5.0, kn=2000.0, gamma_n=100.0, mass=1.0, dt=0.01,
    ...            drag=0.0, skin=0.3, f_tol=1e-6, v_tol=1e-9, max_iterations=1000, check_every=50)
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
        "variable vnorm atom sqrt(vx*vx+vy*vy)",
        "compute fmax all reduce max v_fnorm",
        "compute vmax all reduce max v_vnorm",
        "variable fmax equal c_fmax",
        f"variable stop equal (c_fmax<{float(cfg['f_tol'])!r})&&(c_vmax<{float(cfg['v_tol'])!r})",
        "thermo 0", "thermo_modify lost error",
    ]
    if float(cfg["drag"]) > 0:
        out.append(f"fix drag all viscous {float(cfg['drag']) * float(cfg['mass'])!r}")
    out += [
        f"fix halt all halt {int(cfg['check_every'])} v_stop > 0.5 error continue",
        f"run {int(cfg['max_iterations'])}",
    ]
    return out


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 2:
        print("usage: python -m oddgrowth.numerics.md.lammps_worker IN.npz OUT.npz", file=sys.stderr)
        return 2
    cfg = dict(np.load(argv[0]))
    preload_mpi()
    import lammps  # after preload_mpi: it needs libmpi loaded globally

    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        lmp.commands_list(commands({k: v.item() if v.ndim == 0 else v for k, v in cfg.items()}))
        n = int(lmp.get_natoms())
        x = np.array(lmp.gather_atoms("x", 1, 3), dtype=float).reshape(n, 3)
        f = np.array(lmp.gather_atoms("f", 1, 3), dtype=float).reshape(n, 3)
        steps = int(lmp.extract_global("ntimestep"))
        fmax = float(lmp.extract_variable("fmax"))
        rank = int(lmp.extract_setting("world_rank"))
        ranks = int(lmp.extract_setting("world_size"))
    finally:
        lmp.close()
    if rank == 0:
        tmp = argv[1] + ".part.npz"
        np.savez(tmp, positions=x[:, :2], forces=f[:, :2], steps=np.int64(steps), lammps_max_force=np.float64(fmax),
                 mpi_ranks=np.int64(ranks))
        os.replace(tmp, argv[1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
