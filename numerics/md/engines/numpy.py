r"""The numpy engine: every relaxer of :mod:`..relax`, on the pair-force kernel it is given (numpy or numba).

The kernel is an object passed in (:mod:`..kernel`), carried by the disks this engine builds; the two
kernels give bitwise the same runs (:mod:`..jit`), so it changes the speed only.
"""

from __future__ import annotations

import math

from ..forces import Disks
from ..kernel import KERNEL_NAMES
from ..result import RelaxResult
from ..wall import WALL_CONVENTIONS
from .base import Capabilities, Engine

__all__ = ["NumpyEngine"]


class NumpyEngine(Engine):
    """oddgrowth's own relaxers (:mod:`..relax`: damped dynamics, FIRE, FIRE then Newton), in this process.

    Examples
    --------
    >>> engine = NumpyEngine(kernel="numpy")
    >>> engine.capabilities.relaxers, engine.capabilities.max_mpi_ranks
    (('damped', 'fire', 'newton'), 1)
    """

    name = "numpy"
    title = "numpy"
    capabilities = Capabilities(
        relaxers=("damped", "fire", "newton"),  # relax.METHODS (tests/test_engine_conformance.py checks it)
        default_relax="newton",  # the fastest to a converged growth response in BENCHMARKS.md
        wall_conventions=tuple(WALL_CONVENTIONS),  # ("concave", "lammps"): concave, the geometric one, first
        default_drag=0.0,
        max_mpi_ranks=1,
        compresses=True,
        loose_relaxations=True,
        state_in_checkpoint=True,
        progress_file=False,
        stops_on_speed=False,
        fire_step=True,
        kernels=KERNEL_NAMES,
    )

    def describe(self) -> str:
        return f" (pair forces: {self.kernel.name} kernel)"

    def forces(self, positions, disks: Disks):
        from .. import neighbors
        from ..forces import total_force

        return total_force(positions, disks, neighbors.build(positions, disks.radii), damped=False)

    def relax(self, method: str, positions, disks: Disks, f_tol: float, max_iterations: int, *, state=None,
              callback=None, dt: float, dt_max: float | None, drag: float, skin: float,
              progress: str | None = None, save_interval: float = math.inf, report=None) -> RelaxResult:
        from .. import relax

        del progress, save_interval, report  # the state goes into the checkpoint; callback shows the progress
        options = relax.method_options(method, dt=dt, dt_max=dt_max, drag=drag, skin=skin)
        return relax.run(method, positions, disks, f_tol, max_iterations, state=state, callback=callback, **options)
