"""The sweep driver: simulate every run, fit every run and ensemble, write the rows (see :mod:`.sweep`).

:func:`run_sweep` checks everything it can before any work (the arguments, each run's simulation
parameters, the folder ``out`` and the files it will write, and that ``out`` holds no finished sweep of
another spec), holds the folder's lock, removes the temporaries of dead writers, skips the runs that
are complete (:mod:`.resume`; a damaged run file is redone, saying so), starts the others in
worker subprocesses (:mod:`.jobs`), sharing jammed packings between runs that differ only in
``R_ratio``, ``growth_exponent``, the growth field or its parameters, then fits each finished run and each group
of seeds (reusing cached fits whose inputs and options are unchanged; a damaged cache is refitted, saying so)
and writes the rows
(:mod:`.rows`).  A run whose simulate or fit failed is a ``failed`` row, and an ensemble whose fit
failed is listed in :attr:`~.rows.SweepResult.failed_groups`.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import logging
import os
import sys
from collections.abc import Callable, Sequence
from typing import Any

from ..._files import atomic_write
from ..._json import dump as strict_dump
from ..._signals import interrupts_deferred
from .fits import FitOptions, profile_document
from .jobs import Job, run_jobs
from .resume import (
    RAW_FIT_SUFFIX,
    file_identity,
    folder_lock,
    read_cache,
    read_document,
    remove_stale_temporaries,
    run_is_complete,
    run_status,
    spec_conflict,
)
from .rows import SweepResult, fit_summary, make_row, run_values, run_values_scalars, write_outputs
from .spec import MAX_RUNS, RunSpec, SweepSpec, check_run_resources, check_simulation

__all__ = ["DEFAULT_PROGRESS_INTERVAL", "PRESSURE_GUARD", "run_sweep"]

logger = logging.getLogger(__name__)

#: Seconds between progress lines of a running sweep.
DEFAULT_PROGRESS_INTERVAL = 15.0
#: The folders of a sweep's output (run files, fit and profile records, subprocess logs).
SUBFOLDERS = ("runs", "fits", "logs")
#: The files a sweep writes at the top of its folder (``.sweep.lock``: the folder lock).
TOP_FILES = (".sweep.lock", "sweep.csv", "sweep.json")


#: A run started from another run's packing (``--initial``) is failed when its pressure before growth is
#: off its target by more than this fraction: far beyond simulate's ``pressure_rtol`` (1 %), far below the
#: factors between the pressures of a sweep, so it catches a packing grown at its source's pressure.
PRESSURE_GUARD = 0.5


def run_sweep(spec: SweepSpec | Sequence[SweepSpec], out: str, *, workers: int = 1, mpi_ranks: int = 1,
              share_packings: bool = True, chain_pressures: bool = False,
              bins: int | None = None, bootstrap: int | None = None, fit_options: FitOptions | None = None,
              log: Callable[[str], None] | None = None, progress_interval: float = DEFAULT_PROGRESS_INTERVAL,
              python: str | None = None, env: dict | None = None, refit: bool = False,
              extend: bool = False, ensembles: bool = True) -> SweepResult:
    """Run (or resume) the sweep ``spec`` in folder ``out``; return and write its rows.

    Parameters
    ----------
    spec : SweepSpec or sequence of SweepSpec
        The runs (of several specs: their union, each run once, in order).
    out : str
        Output folder (created if missing; its parent must exist).
    workers : int
        Subprocesses at a time, ``1 <= workers <= os.cpu_count()``.
    mpi_ranks : int
        MPI ranks of each simulation (``--np`` of the LAMMPS engine; only 1 for the other engines),
        with ``workers x mpi_ranks <= os.cpu_count()`` (:func:`~.spec.check_run_resources`).  Not
        part of a run's name: a finished run is not redone on another number of ranks; its row says
        the ranks it was made with.
    share_packings : bool
        Start runs that differ only in ``R_ratio``/``growth_exponent``/growth field from one jammed packing
        (``--initial``); see the module docstring.
    chain_pressures : bool
        Also warm-start across pressure: the jammed packing of a seed at each pressure is made by
        re-compressing that seed's packing at the next lower pressure (``--initial`` with another
        ``--pressure``; needs a simulate that re-compresses a given packing to its ``--pressure``),
        and from scratch only at the lowest pressure (or when the lower one failed).  Seeds stay
        independent.  A run whose pressure before growth misses its target by more than
        :data:`PRESSURE_GUARD` (a simulate that grew its ``--initial`` packing as it was) is failed.
    bins, bootstrap : int, optional
        Radial bins and bootstrap replicates of every fit and profile (default: the fitter's); the fit options'
        own, when they set them, win for the fits.
    refit : bool
        Redo every fit even when its cached result matches the input file and options (after the
        fitter itself changed: the cache knows the inputs, not the fitter's version).
    fit_options : FitOptions, optional
        The options of every fit (:class:`~.fits.FitOptions`, e.g. ``FitOptions(null_replicates=0)``; default the
        fitter's); those that differ from the defaults are a fit record's cache identity.
    log : callable, optional
        Receives progress lines (default: this module's logger at INFO).
    python : str, optional
        Interpreter of the worker processes (default ``sys.executable``; they run :mod:`.worker`).
    extend : bool
        Accept a folder holding a finished sweep of other runs (an experiment run in stages into one folder):
        its complete runs are resumed by name (each checked against its run) and the table written holds this
        call's runs.  False (default): such a folder is refused (:func:`~.resume.spec_conflict`).
    ensembles : bool
        Fit every group of runs that differ only in the seed jointly (default).  False: no ensemble fits (an
        experiment that reads only the per-run fits; each ensemble fit also refits its members one by one).

    Returns
    -------
    SweepResult
        ``rows`` has one dict per run (``status`` ``"ok"`` or ``"failed"`` with ``error``: its simulate or
        its fit failed); ``failed`` names the failed rows, ``failed_groups`` the ensembles whose fit failed.

    Raises
    ------
    ValueError
        Before any work, naming the argument: bad resources, a run simulate would refuse, an ``out`` that
        cannot hold a sweep (a file in place of one of its folders, not writable, empty) or that holds a
        finished sweep of another spec (:func:`~.resume.spec_conflict`: refused rather than merged).
    """
    specs = (spec,) if isinstance(spec, SweepSpec) else tuple(spec)
    if not specs or not all(isinstance(s, SweepSpec) for s in specs):
        raise TypeError("spec: expected a SweepSpec or a non-empty sequence of them")
    runs = list({r.name: r for s in specs for r in s.runs()}.values())
    if len(runs) > MAX_RUNS:
        raise ValueError(f"spec: {len(runs)} runs in all; at most {MAX_RUNS}")
    workers, mpi_ranks = check_run_resources({r.engine for r in runs}, workers=workers, mpi_ranks=mpi_ranks)
    if mpi_ranks != 1:  # the specs checked every run on one rank
        for r in runs:
            check_simulation(r, mpi_ranks=mpi_ranks)
    for name, value, lowest in (("bins", bins, 4), ("bootstrap", bootstrap, 0)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < lowest):
            raise ValueError(f"{name}={value!r} must be an integer >= {lowest}")
    if bootstrap == 1:
        raise ValueError("bootstrap=1 must be 0 (naive errors) or >= 2")
    if fit_options is None:
        fit_options = FitOptions()
    if not isinstance(fit_options, FitOptions):
        raise TypeError(f"fit_options={fit_options!r} must be a FitOptions")
    fit_options = _with_binning(fit_options, bins, bootstrap)
    out = os.fspath(out)
    _check_folder(out)
    conflict = spec_conflict(out, specs, extend=extend)
    if conflict:
        raise ValueError(f"out={out!r}: {conflict}")
    log = log or logger.info
    python = python or sys.executable
    runs_dir, fits_dir, logs_dir = (os.path.join(out, d) for d in SUBFOLDERS)
    for d in (out, runs_dir, fits_dir, logs_dir):
        try:
            os.makedirs(d, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"out={out!r}: cannot create the folder {d!r} ({exc.strerror or exc})") from None
    with folder_lock(os.path.join(out, ".sweep.lock")):
        for d in (runs_dir, fits_dir):
            stale = remove_stale_temporaries(d)
            if stale:
                log(f"sweep: removed {len(stale)} stale temporary file(s) in {d}")
        return _sweep_locked(specs, runs, out, runs_dir, fits_dir, logs_dir, workers=workers, mpi_ranks=mpi_ranks,
                             share_packings=share_packings, chain_pressures=chain_pressures,
                             fit_options=fit_options, bins=bins, bootstrap=bootstrap, log=log,
                             progress_interval=progress_interval, python=python, env=env, refit=refit,
                             ensembles=ensembles)


def _check_folder(out: str) -> None:
    """Refuse an ``out`` that cannot hold a sweep, before anything is made: ``ValueError`` naming ``out``."""
    if not out:
        raise ValueError("out='': the path is empty; give a folder")
    parent = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(parent):
        raise ValueError(f"out={out!r}: folder {parent!r} does not exist")
    if os.path.lexists(out) and not os.path.isdir(out):
        raise ValueError(f"out={out!r} exists and is not a folder")
    if not os.path.isdir(out):
        if not os.access(parent, os.W_OK | os.X_OK):
            raise ValueError(f"out={out!r}: folder {parent!r} is not writable")
        return
    if not os.access(out, os.W_OK | os.X_OK):
        raise ValueError(f"out={out!r}: the folder is not writable")
    for name in SUBFOLDERS:
        sub = os.path.join(out, name)
        if os.path.lexists(sub) and not os.path.isdir(sub):
            raise ValueError(f"out={out!r}: {sub!r} is not a folder (a file is in its place); move it away")
        if os.path.isdir(sub) and not os.access(sub, os.W_OK | os.X_OK):
            raise ValueError(f"out={out!r}: the folder {sub!r} is not writable")
    for name in TOP_FILES:
        path = os.path.join(out, name)
        if os.path.lexists(path) and not os.path.isfile(path):
            raise ValueError(f"out={out!r}: {path!r} is not a regular file (a folder, device or broken link is in "
                             "its place); move it away")


def _sweep_locked(specs, runs, out, runs_dir, fits_dir, logs_dir, *, workers, mpi_ranks, share_packings,
                  chain_pressures, fit_options, bins, bootstrap, log, progress_interval, python,
                  env, refit, ensembles=True) -> SweepResult:
    path = {r.name: os.path.join(runs_dir, r.name + ".npz") for r in runs}
    done = set()
    for r in runs:
        finished, reason = run_status(path[r.name], r)
        if finished:
            done.add(r.name)
        elif reason:
            log(f"sweep: {os.path.relpath(path[r.name], out)} is {reason}: simulating it again")
    skipped = [r.name for r in runs if r.name in done]
    if skipped:
        log(f"sweep: {len(skipped)} of {len(runs)} runs already complete (resumed)")

    # packing sharing: a complete run of each packing key is its source, else the first in order
    source: dict[tuple, RunSpec] = {}
    for r in sorted(runs, key=lambda r: r.name not in done):
        source.setdefault(r.packing_key, r)
    # pressure chain: each seed's source at a pressure is re-compressed from its source at the next lower one
    lower: dict[str, RunSpec] = {}
    if share_packings and chain_pressures:
        by_seed: dict[tuple, list[RunSpec]] = {}
        for src in source.values():
            by_seed.setdefault((src.N, src.seed, src.engine, src.relaxer), []).append(src)
        for members in by_seed.values():
            members.sort(key=lambda r: r.pressure)
            lower.update((high.name, low) for low, high in itertools.pairwise(members))
    initial_from: dict[str, str] = {}
    jobs = []
    for r in runs:
        if r.name in done:
            continue
        src = source[r.packing_key]
        full = simulate_document(r, path[r.name], mpi_ranks=mpi_ranks)
        log_path = os.path.join(logs_dir, r.name + ".simulate.log")
        if src is r and r.name in lower:
            low = lower[r.name]
            initial_from[r.name] = low.name
            document = simulate_document(r, path[r.name], initial=path[low.name], mpi_ranks=mpi_ranks)
            jobs.append(Job(r.name, document, log_path, after=low.name if low.name not in done else None,
                            document_if_after_failed=full, done=_complete(path[r.name], r)))
        elif share_packings and src is not r:
            initial_from[r.name] = src.name
            document = simulate_document(r, path[r.name], initial=path[src.name], mpi_ranks=mpi_ranks)
            jobs.append(Job(r.name, document, log_path, after=src.name if src.name not in done else None,
                            document_if_after_failed=full, done=_complete(path[r.name], r)))
        else:
            jobs.append(Job(r.name, full, log_path, done=_complete(path[r.name], r)))
    run_jobs(jobs, workers=workers, python=python, log=log, label="sweep simulate",
              progress_interval=progress_interval, env=env)
    errors = {j.name: j.error for j in jobs if j.returncode != 0}
    for j in jobs:
        if j.returncode == 0 and not run_is_complete(path[j.name], next(r for r in runs if r.name == j.name)):
            errors[j.name] = "simulate exited 0 but wrote no complete output"
    for r in runs:
        if r.name not in errors:
            try:
                mismatch = _pressure_mismatch(path[r.name], r)
            except Exception as exc:  # changed or damaged since it was checked: a failed row, never a traceback
                mismatch = f"run file unreadable: {_one_line(exc)}"
            if mismatch:
                errors[r.name] = mismatch
    simulated = [j.name for j in jobs if j.name not in errors]
    complete = [r for r in runs if r.name not in errors]

    # fits and profiles of every complete run
    identity_options = fit_options.changed()
    fit_document = fit_options.to_dict()

    def stale(target: str, ident: dict, redo: str) -> bool:
        """True when the record ``target`` is to be made again; a damaged one says so."""
        if refit:
            return True
        doc, problem = read_cache(target, ident)
        if problem:
            log(f"sweep: {os.path.relpath(target, out)} is not a record of this sweep ({problem}): {redo}")
        return doc is None

    fit_jobs, pending = [], []
    for r in complete:
        ident = {"input": file_identity(path[r.name]), "options": identity_options}
        target = os.path.join(fits_dir, f"{r.name}.fit.json")
        if stale(target, ident, "fitting again"):
            raw = target + RAW_FIT_SUFFIX
            fit_jobs.append(Job(f"{r.name}.fit", {"kind": "fit", "inputs": [path[r.name]], "options": fit_document},
                                os.path.join(logs_dir, f"{r.name}.fit.log"), stdout_path=raw))
            pending.append((fit_jobs[-1], raw, target, ident))
        target = os.path.join(fits_dir, f"{r.name}.profile.json")
        if stale(target, ident, "computing the profile again"):
            with atomic_write(target, "w") as fh:
                strict_dump({"identity": ident, **profile_document(path[r.name], bins, bootstrap)}, fh)
    groups: dict[str, list[RunSpec]] = {}
    for r in complete:
        groups.setdefault(r.group, []).append(r)
    for gname, members in groups.items():
        if len(members) < 2 or not ensembles:
            continue
        ident = {"inputs": [file_identity(path[r.name]) for r in members], "options": identity_options}
        target = os.path.join(fits_dir, f"{gname}.ensemble.json")
        if stale(target, ident, "fitting the ensemble again"):
            raw = target + RAW_FIT_SUFFIX
            fit_jobs.append(Job(f"{gname}.ensemble", {"kind": "fit", "inputs": [path[r.name] for r in members],
                                                      "options": fit_document},
                                os.path.join(logs_dir, f"{gname}.ensemble.log"), stdout_path=raw))
            pending.append((fit_jobs[-1], raw, target, ident))
    # a fit is one process: it may use every core the simulations had (workers x mpi_ranks)
    try:
        run_jobs(fit_jobs, workers=workers * mpi_ranks, python=python, log=log, label="sweep fit",
                  progress_interval=progress_interval, env=env)
    except BaseException:
        # interrupted (run_jobs stopped the running fits): the fits that finished are kept as records, so that the
        # resumed sweep does not redo them; the raw outputs of the stopped ones (partial) are removed.  Signals are
        # held meanwhile (a few small files), so a second Ctrl-C cannot leave a raw output behind.
        with interrupts_deferred():
            for job, raw, target, ident in pending:
                try:
                    if job.returncode == 0:
                        with contextlib.suppress(Exception):  # a record that cannot be written: the fit is redone
                            _record_fit(job, raw, target, ident)
                finally:
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(raw)
        raise
    for job, raw, target, ident in pending:
        _record_fit(job, raw, target, ident)
        with contextlib.suppress(FileNotFoundError):
            os.unlink(raw)

    rows = []
    fit_failed = []
    for r in runs:
        values = None
        if r.name not in errors:
            try:
                values = run_values(path[r.name])
            except Exception as exc:  # changed or damaged since it was checked: a failed row, never a traceback
                errors[r.name] = f"run file unreadable: {_one_line(exc)}"
        if r.name in errors:
            rows.append(make_row(r, "failed", errors[r.name], initial_from.get(r.name, ""), None, None,
                                 mpi_ranks=mpi_ranks))
            continue
        fit_doc = read_document(os.path.join(fits_dir, f"{r.name}.fit.json"))
        fit, error = _summary(fit_doc)
        if fit is None:
            fit_failed.append(r.name)
        row = make_row(r, "ok" if fit else "failed", "" if fit else f"fit failed: {error}", "", values, fit,
                       mpi_ranks=mpi_ranks)
        row["fit_file"] = os.path.relpath(os.path.join(fits_dir, f"{r.name}.fit.json"), out)
        row["profile_file"] = os.path.relpath(os.path.join(fits_dir, f"{r.name}.profile.json"), out)
        row["run_file"] = os.path.relpath(path[r.name], out)
        row["fit_seconds"] = fit_doc.get("seconds")  # None for a fit cached by an older sweep
        rows.append(row)
    group_rows = []
    for gname, members in groups.items():
        entry: dict[str, Any] = {"group": gname, "runs": [r.name for r in members], "pressure": members[0].pressure,
                                 "R_ratio": members[0].R_ratio, "growth_exponent": members[0].growth_exponent,
                                 "growth": members[0].growth_name,
                                 "growth_params": {k: v for k, v in (members[0].growth_document or {}).items()
                                                   if k != "name"},
                                 "N": members[0].N, "engine": members[0].engine or ""}
        if len(members) >= 2 and ensembles:
            doc = read_document(os.path.join(fits_dir, f"{gname}.ensemble.json"))
            entry["fit_seconds"] = doc.get("seconds")
            summary, error = _summary(doc)
            if summary is not None:
                entry.update(ok=True, model=summary["model"], ensemble=summary["ensemble"],
                             odd=summary["odd"], even=summary["even"], elastic=summary["elastic"])
            else:
                entry.update(ok=False, error=error)
        group_rows.append(entry)
    result = SweepResult(specs, out, rows, group_rows, simulated=simulated, skipped=skipped,
                         failed=[r.name for r in runs if r.name in errors or r.name in fit_failed],
                         failed_groups=[g["group"] for g in group_rows if g.get("ok") is False])
    write_outputs(result)
    log(f"sweep: {result.summary()}; wrote {os.path.join(out, 'sweep.csv')} and sweep.json")
    return result


def _record_fit(job: Job, raw: str, target: str, ident: dict) -> None:
    """Write the cached record ``target`` of the finished fit ``job`` from its raw output ``raw`` (``--json``)."""
    doc: dict[str, Any]
    if job.returncode == 0:
        try:
            with open(raw, encoding="utf-8") as fh:
                document = json.load(fh)
            if not isinstance(document, dict):
                raise ValueError(f"a JSON {type(document).__name__}, not an object")
            doc = {"identity": ident, "ok": True, "document": document}
        except (OSError, ValueError) as exc:
            doc = {"identity": ident, "ok": False, "error": f"unreadable fit output: {exc}"}
    else:
        doc = {"identity": ident, "ok": False, "error": job.error}
    doc["seconds"] = job.seconds  # wall time of the fit process: where a sweep's time goes
    with atomic_write(target, "w") as fh:
        strict_dump(doc, fh)


def _complete(path: str, run: RunSpec) -> Callable[[], bool]:
    """Whether another process finished ``run`` meanwhile (checked once its job lock is held)."""
    return lambda: run_is_complete(path, run)


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text.splitlines()[0]}" if text else type(exc).__name__


def _summary(doc: dict) -> tuple[dict | None, str]:
    """``(fit_summary, "")`` of a fit record, or ``(None, why)`` when the fit failed or is not understood."""
    if not doc.get("ok"):
        return None, str(doc.get("error", "")) or "no result"
    try:
        return fit_summary(doc["document"]), ""
    except (KeyError, TypeError, AttributeError, ValueError) as exc:
        return None, f"fit output not understood ({_one_line(exc)})"


def _pressure_mismatch(path: str, run: RunSpec) -> str:
    """Why the finished run file ``path`` is not at ``run.pressure`` before growth (``""`` when it is)."""
    values = run_values_scalars(path, ("pressure_before", "initial_file"))
    before = values.get("pressure_before")
    if before is None or abs(before - run.pressure) <= PRESSURE_GUARD * run.pressure:
        return ""
    started = f" (started from {values['initial_file']})" if values.get("initial_file") else ""
    return (f"pressure before growth {before:.4g} is not the target {run.pressure:g}{started}: this simulate did not "
            "bring its --initial packing to its --pressure")


def _with_binning(options: FitOptions, bins: int | None, bootstrap: int | None) -> FitOptions:
    """``options`` with the sweep's ``bins``/``bootstrap`` where the options keep the fitter's default (the fit
    options' own win, as ``--fit-args`` after ``--bins`` did)."""
    defaults = FitOptions()
    return options.with_binning(bins=bins if options.bins == defaults.bins and options.bin_width is None else None,
                                bootstrap=bootstrap if options.bootstrap == defaults.bootstrap else None)


#: Seconds between the progress lines of a sweep's simulation (in its log).
SIMULATE_PROGRESS_INTERVAL = 30.0


def simulate_document(run: RunSpec, out: str, *, initial: str | None = None, mpi_ranks: int = 1) -> dict:
    """The worker's document of ``run``'s simulation into ``out`` (:mod:`.worker`): its
    :class:`~oddgrowth.numerics.md.parameters.SimulationParameters` (:meth:`~.spec.RunSpec.simulation_parameters`),
    resumed from its checkpoint, from the packing ``initial`` when given."""
    return {"kind": "simulate", "parameters": run.simulation_parameters(mpi_ranks=mpi_ranks).to_json(), "out": out,
            "initial": initial, "progress_interval": SIMULATE_PROGRESS_INTERVAL}
