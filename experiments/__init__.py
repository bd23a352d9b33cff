"""Experiments built on the library: sweeps of the growth experiment, the paper's reproduction and the verdicts on
its claims.

- :func:`sweep`: every combination of pressure, seed, growth field and exponent simulated, fitted and tabulated
  (resumable, parallel; :mod:`.sweeps`).
- :func:`reproduce`: the paper's four sweeps, Figs. 1-7, 9 and 10 and a verdict on every claim (:mod:`.reproduction`).
- :mod:`.claims`: three-valued verdicts on the paper's claims from a sweep's rows (:mod:`.claims.rules`).

Both calls run from Python with no command line involved; ``oddgrowth sweep`` and ``oddgrowth reproduce`` parse
their flags into them and print.

Examples
--------
A sweep of 4 runs at N = 100 (2 seeds, 2 curvatures) from 2 shared packings, its fits with 3 null replicates::

    from oddgrowth.experiments import sweep
    from oddgrowth.experiments.sweeps import FitOptions, SweepSpec

    result = sweep(SweepSpec(pressures=(2,), seeds=(1, 2), R_ratios=(4, 6), N=100), "out",
                   fit_options=FitOptions(null_replicates=3), workers=2)
    print(result.summary())
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from .reproduction import Reproduction, reproduce
from .sweeps import DEFAULT_PROGRESS_INTERVAL, FitOptions, SweepResult, SweepSpec, run_sweep

__all__ = ["FitOptions", "Reproduction", "SweepResult", "SweepSpec", "reproduce", "sweep"]


def sweep(spec: SweepSpec | Sequence[SweepSpec], out: str, *, workers: int = 1, mpi_ranks: int = 1,
          share_packings: bool = True, chain_pressures: bool = False, bins: int | None = None,
          bootstrap: int | None = None, fit_options: FitOptions | None = None, refit: bool = False,
          log: Callable[[str], None] | None = None,
          progress_interval: float = DEFAULT_PROGRESS_INTERVAL) -> SweepResult:
    """Run (or resume) the sweep ``spec`` in folder ``out``: simulate every run, fit every run and ensemble, write
    ``sweep.csv`` and ``sweep.json``; return the rows.

    Each simulation and fit is a call of the library's functions in a worker process of its own, at most
    ``workers`` at a time (:mod:`.sweeps`: resume, shared packings, the folder's lock, failed rows).  The arguments
    are those of :func:`~oddgrowth.experiments.sweeps.run_sweep` (see there), which this is.

    Parameters
    ----------
    spec : SweepSpec or sequence of SweepSpec
        The runs: every combination of the spec's lists, each a
        :class:`~oddgrowth.numerics.md.parameters.SimulationParameters` with its growth field and relaxer.
    out : str
        Output folder (created if missing; its parent must exist); the same call again resumes it.
    workers, mpi_ranks : int
        Simulations at a time, and the MPI ranks of each (the LAMMPS engine); ``workers x mpi_ranks`` at most
        the cores.
    share_packings, chain_pressures : bool
        Start runs that differ only in the growth from one jammed packing; warm-start across pressures.
    bins, bootstrap : int, optional
        Radial bins and bootstrap replicates of every fit and profile.
    fit_options : FitOptions, optional
        The options of every fit (default the fitter's).
    refit : bool
        Redo every fit even when its cached record matches.
    log : callable, optional
        Receives the progress lines (with an ETA).
    progress_interval : float
        Seconds between progress lines.

    Returns
    -------
    SweepResult

    Raises
    ------
    ValueError, TypeError
        Before any work, naming the argument.
    """
    return run_sweep(spec, out, workers=workers, mpi_ranks=mpi_ranks, share_packings=share_packings,
                     chain_pressures=chain_pressures, bins=bins, bootstrap=bootstrap, fit_options=fit_options,
                     refit=refit, log=log, progress_interval=progress_interval)
