r"""The LAMMPS engine: the relaxations at fixed container run by LAMMPS on K MPI ranks (:mod:`..lammps_engine`).

Damped dynamics only, with ``pair_style granular`` Hertz contacts and the ``lammps`` wall convention
(``fix wall/gran/region``).  It jams a packing itself (:meth:`LammpsEngine.compress`, the paper's App. D: the
container radius set step by step by the root search of :mod:`..packing`, a damped relaxation after each, in one
LAMMPS process, :func:`..lammps_engine.compress`), grows it and relaxes it.  A relaxation or compression in
progress is kept in a progress file beside the checkpoint and resumed from it.
"""

from __future__ import annotations

import math

from ..forces import Disks
from ..result import RelaxResult
from .base import Capabilities, Engine

__all__ = ["MAX_MPI_RANKS", "MISSING_EXTRA", "LammpsEngine"]

#: The most MPI ranks of one LAMMPS relaxation: far more than this machine's cores; ``mpiexec`` of the ``mpich``
#: wheel oversubscribes beyond the cores (ranks spinning against each other), see :func:`..lammps_engine.run`.
MAX_MPI_RANKS = 64
MISSING_EXTRA = 'the LAMMPS engine needs the optional extra: pip install "oddgrowth[lammps]"'
#: ``drag`` of ``oddgrowth simulate --engine lammps`` when ``--drag`` is not given (the numpy engine's default
#: is 0).  Until issue 29 LAMMPS's stop test bounded every disk's speed and a run without drag could end at the
#: step limit; both engines now stop by one rule (:data:`..damped.STOPPING_RULE`), so 0.3 only shortens the
#: relaxation (N = 60: 3,841 steps against 25,492 with drag 0).  The drag changes the way to mechanical
#: equilibrium and with it the packing a relaxation ends in (BENCHMARKS.md, bench_relax_dynamics: the growth
#: response and its fit with drag 0 and 0.3).
DEFAULT_DRAG = 0.3


class LammpsEngine(Engine):
    """LAMMPS in a subprocess per relaxation (``mpiexec -n K``), converged by oddgrowth's own force check.

    Examples
    --------
    >>> LammpsEngine.capabilities.relaxers, LammpsEngine.capabilities.wall_conventions
    (('damped',), ('lammps',))
    """

    name = "lammps"
    title = "LAMMPS"
    missing_extra = MISSING_EXTRA
    capabilities = Capabilities(
        relaxers=("damped",),
        default_relax="damped",
        wall_conventions=("lammps",),  # the effective wall radius 2 Rc R/(2 Rc - R) of wall/gran/region
        default_drag=DEFAULT_DRAG,
        max_mpi_ranks=MAX_MPI_RANKS,
        compresses=True,  # the paper's stepwise compression in LAMMPS (compress)
        loose_relaxations=False,
        state_in_checkpoint=False,
        progress_file=True,
        stops_on_speed=False,  # damped.STOPPING_RULE: forces only, as the numpy engine
        fire_step=False,
        kernels=("lammps",),  # pair_style granular; our kernel computes the checks (forces, pressures)
    )

    @classmethod
    def available(cls) -> bool:
        from .. import lammps_engine

        return lammps_engine.available()

    @classmethod
    def default_max_iterations(cls, method: str) -> int:
        from .. import lammps_engine

        return lammps_engine.DEFAULT_MAX_ITERATIONS

    def forces(self, positions, disks: Disks):
        from .. import lammps_engine

        return lammps_engine.forces(positions, disks, mpi_ranks=self.mpi_ranks)

    def compress(self, positions, disks: Disks, compression, anchors: dict, current_phi: float, f_tol: float,
                 max_iterations: int, *, dt: float, drag: float, skin: float, max_steps: int,
                 progress: str | None = None, save_interval: float = math.inf, report=None, evaluation=None):
        from .. import lammps_engine

        c = compression
        return lammps_engine.compress(positions, disks, c.target, f_tol, max_iterations, current_phi=current_phi,
                                      phis=c.phis, pressures=c.pressures, iterations=c.iterations, anchors=anchors,
                                      pressure_rtol=c.pressure_rtol, bracket_step=c.bracket_step,
                                      first_packing_fraction=c.first, max_compression_steps=max_steps, dt=dt,
                                      drag=drag, skin=skin, mpi_ranks=self.mpi_ranks, progress=progress,
                                      save_interval=save_interval, report=report, evaluation=evaluation)

    def relax(self, method: str, positions, disks: Disks, f_tol: float, max_iterations: int, *, state=None,
              callback=None, dt: float, dt_max: float | None, drag: float, skin: float,
              progress: str | None = None, save_interval: float = math.inf, report=None) -> RelaxResult:
        from .. import lammps_engine

        self.check_options(relax=method)
        del dt_max  # damped dynamics runs at dt
        return lammps_engine.run(positions, disks, f_tol, max_iterations, state=state, callback=callback, dt=dt,
                                 drag=drag, skin=skin, mpi_ranks=self.mpi_ranks, progress=progress,
                                 save_interval=save_interval, report=report)
