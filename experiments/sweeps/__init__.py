"""Sweeps of the growth experiment: every combination of pressure, seed, growth field (R/r_out, amplitude, ...)
and growth exponent.

A sweep simulates each combination (a *run*: the library's :func:`~oddgrowth.numerics.md.protocol.simulate` of its
:class:`~oddgrowth.numerics.md.parameters.SimulationParameters`), in parallel worker processes, then fits every
finished run (:func:`.fits.fit_document`, the document of ``oddgrowth fit --json``; and its binned profile, for
figures) and each *group* (the runs that differ only by seed: an ensemble), and writes one row per run to
``sweep.csv`` and ``sweep.json`` in the output folder.

Each simulation and fit runs in a process of its own (:mod:`.worker`, started by :mod:`.jobs`; never the command
line): it isolates a crash or a leak of one run from the others, and lets ``KeyboardInterrupt`` stop the workers
cleanly.  :func:`oddgrowth.experiments.sweep` is the documented call; ``oddgrowth sweep`` parses its flags into it.

Layout of the output folder ``DIR``::

    DIR/runs/<name>.npz           one simulate output per run (written atomically by simulate)
    DIR/runs/<name>.npz.checkpoint.npz   simulate's checkpoint of an unfinished run (kept for resume)
    DIR/fits/<name>.fit.json      the fit of the run (`oddgrowth fit --json`'s document), with the identity of its input
    DIR/fits/<name>.profile.json  the binned profile of the run, as `oddgrowth profile --json` has it
    DIR/fits/<group>.ensemble.json  the fit of the group's runs together
    DIR/logs/<name>.*.log         stderr of each worker process
    DIR/sweep.csv, DIR/sweep.json one row per run (written atomically)

**Checked up front.**  Before any folder is made: every run's simulation parameters (the library's
:class:`~oddgrowth.numerics.md.parameters.SimulationParameters`, so each limit of simulate applies,
naming the sweep's field), the resources, and the folder ``out`` (it must be able to hold ``runs/``,
``fits/``, ``logs/`` and the tables).  A folder holds one sweep: a finished sweep's ``sweep.json`` names
its runs, and a sweep of other runs there is refused (naming what differs), never merged into its table
nor written over it; the same runs again are a resume.

**Resume.**  A run counts as done only when ``runs/<name>.npz`` is an intact archive (every member's
CRC checked), holds both relaxed states (``converged_before`` and ``converged_after``) and the
parameters of its name; a damaged file is simulated again, saying so.  Simulate writes it atomically,
so a killed run leaves at most a checkpoint (continued with ``--resume``) and a stale temporary file
(removed).  A fit is redone only when its input file changed (size and mtime), its options did, or
its record is not one of a sweep (damaged: saying so).  A lock file keeps two sweeps from sharing one
folder; each worker's log is its lock, held by the child itself, so a resumed sweep never starts a
second writer of a run whose simulate (the orphan of a killed sweep) still runs (:mod:`.jobs`).

**Failures.**  A run whose simulate or fit failed is a ``failed`` row saying why (what the run file
holds stays in the row); an ensemble whose fit failed is in ``failed_groups``; both count in the
summary and in :attr:`SweepResult.ok`.

**Growth fields.**  ``SweepSpec.growths`` lists the fields (the paper's sphere by default), each over its own
parameters' lists (``R_ratios``, ``amplitudes``, ``widths``, ``r_ins``, ``deltas``: :mod:`.spec`); the run
names name the field, those of the paper's sphere are unchanged, so an earlier sweep's folder resumes as it is;
rows carry ``growth`` and ``growth_params``.  Each run is fitted with its own field; the inclusion is not fitted
yet: its row is ``failed`` ("fitting the inclusion field: not available yet"), its profile is made.

**Shared packings.**  Runs that differ only in ``R_ratio``, ``growth_exponent`` or the growth field start from the same
jammed packing (placement and compression depend only on ``N``, the pressure, the seed and the
engine).  The first of them is simulated in full; the others start from its pre-growth state
(``initial``, relaxed again under the same force law: zero iterations), which skips the compression,
the most expensive phase.  ``share_packings=False`` simulates every run from scratch.

**Pressure chain** (``chain_pressures=True``, off by default).  The jammed packing of each seed at
a pressure is made by re-compressing that seed's packing at the next lower pressure (``--initial``
with another ``--pressure``), so only the lowest pressure is compressed from a random placement.  It
needs a simulate that re-compresses a given packing to its ``--pressure``; a run whose pressure before
growth is far from its target (a simulate that grew its ``--initial`` packing as it was) is failed,
never reported as a run of that pressure.

**Model-free tangential amplitude.**  Each row carries ``tangential_amplitude`` ``A`` and its error.
When the fit reports ``samples[0].tangential`` (the fitter's model-free measure) that is used;
otherwise :func:`tangential_amplitude` computes one: the least-squares amplitude of the
per-particle ``d_theta`` on the fixed positive shape ``g(x) = 4 x (1 - x)``, ``x = r/r_out``
(``A`` is the peak of the fitted shape), with a delete-one-sector jackknife error over 8 angular
sectors (correlated swirls move whole sectors; the jackknife is deterministic and mirror-invariant,
so a mirror image flips ``A`` exactly and keeps its error).  ``tangential_source`` says which.

**Engine and MPI ranks.**  ``SweepSpec.engine`` chooses simulate's engine (part of every run's name);
``run_sweep(..., mpi_ranks=K)`` runs each LAMMPS simulation on ``K`` MPI ranks, with
``workers x K`` at most the machine's cores.  Each row records the ``engine`` and ``mpi_ranks`` its
run file was made with.

This module is the public entry; the pieces live in one module each: :mod:`.spec` (the grid, run names, the
simulation parameters, the resource check), :mod:`.fits` (the fits' options and documents), :mod:`.jobs` (worker
processes, progress), :mod:`.worker` (one job in its process), :mod:`.resume` (what is done, the caches, the folder
lock), :mod:`.tangential` (the model-free amplitude), :mod:`.rows` (rows, groups, CSV and JSON) and :mod:`.runner`
(:func:`run_sweep`).
"""


from __future__ import annotations

from .fits import FitOptions, fit_document, profile_document
from .resume import run_is_complete
from .rows import CSV_FIELDS, SweepResult, fit_summary, load_sweep
from .runner import DEFAULT_PROGRESS_INTERVAL, run_sweep
from .spec import ENGINES, MAX_N, MAX_RUNS, MAX_VALUES, MIN_N, RunSpec, SweepSpec, check_run_resources
from .tangential import TANGENTIAL_SECTORS, handedness_of_amplitude, tangential_amplitude

__all__ = [
    "CSV_FIELDS",
    "DEFAULT_PROGRESS_INTERVAL",
    "ENGINES",
    "MAX_N",
    "MAX_RUNS",
    "MAX_VALUES",
    "MIN_N",
    "TANGENTIAL_SECTORS",
    "FitOptions",
    "RunSpec",
    "SweepResult",
    "SweepSpec",
    "check_run_resources",
    "fit_document",
    "fit_summary",
    "handedness_of_amplitude",
    "load_sweep",
    "profile_document",
    "run_is_complete",
    "run_sweep",
    "tangential_amplitude",
]
