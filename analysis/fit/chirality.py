r"""Is the response chiral?  The odd model against the even one, with a test that respects correlated swirls.

Statistic: the likelihood ratio ``Lambda = chi2_even - chi2_odd >= 0`` (both global fits; odd has one
parameter more, ``kappa_o``).  Its null distribution is *not* chi2(1): the bin errors come from a
sector bootstrap that captures only part of the correlated (swirl) scatter, and the models are only
approximately right.  So ``Lambda`` is calibrated by a bootstrap *under the null*: each replicate is
the even fit plus the deviation of one sector-bootstrap replicate of the profile from the profile,
``y* = m_even + (y_b - y)``.  The replicates keep the sector-to-sector (swirl) correlations of the data
and have no mean tangential displacement, i.e. are achiral; both models are refitted globally on each
(the same grid scans and, by default, the same odd search as for the data: :data:`NULL_SEARCH`) and
``p = (1 + #{Lambda* >= Lambda}) / (1 + B)``.

Without replicates (a bare :class:`~oddgrowth.analysis.fit.problem.Sample`) the null replicates are
parametric (independent Gaussian errors of the given sigma), and with ``null_replicates = 0`` the
reference is chi2(1) after dividing ``Lambda`` by ``max(1, chi2_odd/dof)``; the ``test`` field says
which was used.  Chirality is claimed for ``p <`` :data:`ALPHA`.
"""

from __future__ import annotations

import multiprocessing
import os
import signal

import numpy as np
from scipy import stats

from ..._signals import interrupts_deferred
from ..defaults import N_NULL
from .models import MAX_NFEV, N_POLISH, polish_starts, search_even, search_odd
from .problem import Problem
from .search import EvenScan, OddScan, local_fit

__all__ = ["ALPHA", "LOCAL_NULL_NFEV", "NULL_SEARCH", "N_NULL", "check_local_nfev", "check_null_search",
           "check_workers", "chirality_test", "chirality_test_local"]

#: Significance level of every chirality claim.
ALPHA = 0.05
#: Per null replicate: the even model's best grid point (step 0.05 in ``Z``, not polished: a slightly high
#: ``chi2_even`` makes ``Lambda*`` larger, so the test errs on the conservative side), and the odd search
#: ``(n_polish, max_nfev)``: local fits from the best ``n_polish`` odd grid branches and the even point, at
#: most ``max_nfev`` evaluations each.  The default is the data's own odd search
#: (:data:`~.models.N_POLISH`, :data:`~.models.MAX_NFEV`), so the data and its replicates get the same
#: statistic.  A cheaper search under-finds some replicates' odd optima, which makes ``Lambda*`` too small and
#: the test anti-conservative (bench_null_refits on 12 MD and LAMMPS packings: with 1 branch and 30
#: evaluations, 10-41 of the 99 replicates lost more than 1 in ``Lambda*`` on 8 of them and one verdict
#: changed, p = 0.08 -> 0.03; with 3 branches and 60 evaluations still up to 32 and the same verdict change;
#: the branches matter, not the evaluations: 12 branches and 30 evaluations lost at most 1).
NULL_SEARCH = (N_POLISH, MAX_NFEV)
#: Evaluations of each local refit of a null replicate for scene models without grids
#: (:func:`chirality_test_local`; an exact-source evaluation costs several model evaluations, its Jacobian being
#: by central differences).  bench_null_refits_local, sliding wall, 8 MD packings: against 300 evaluations no
#: verdict changed and no p-value moved by more than 0.01 (at most 6 of 99 replicates more than 1 low).
LOCAL_NULL_NFEV = 30


def check_null_search(null_search) -> tuple[int, int]:
    """``null_search`` as ``(n_polish, max_nfev)``, both integers >= 1, or ``ValueError`` naming the range.

    >>> check_null_search((1, 30))
    (1, 30)
    >>> check_null_search((0, 30))
    Traceback (most recent call last):
    ...
    ValueError: null_search=(0, 30) must be (n_polish, max_nfev), two integers >= 1
    """
    values = tuple(null_search) if isinstance(null_search, (tuple, list)) else ()
    if len(values) != 2 or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= 1
                                   for v in values):
        raise ValueError(f"null_search={null_search!r} must be (n_polish, max_nfev), two integers >= 1")
    return int(values[0]), int(values[1])


def check_local_nfev(max_nfev) -> int:
    """``max_nfev`` of :func:`chirality_test_local` as an integer >= 1, or ``ValueError`` naming the range.

    >>> check_local_nfev(0)
    Traceback (most recent call last):
    ...
    ValueError: local_null_nfev=0 must be an integer >= 1
    """
    if isinstance(max_nfev, bool) or not isinstance(max_nfev, (int, np.integer)) or max_nfev < 1:
        raise ValueError(f"local_null_nfev={max_nfev!r} must be an integer >= 1")
    return int(max_nfev)


def check_workers(workers) -> int:
    """``workers`` as an integer in ``[1, os.cpu_count()]``, or ``ValueError`` naming the range."""
    cores = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or not 1 <= workers <= cores:
        raise ValueError(f"workers={workers!r} must be an integer in [1, {cores}] (the cores of this machine)")
    return int(workers)


def chirality_test(problem: Problem, even_scan: EvenScan, odd_scan: OddScan, *, even_x, even_chi2: float,
                   odd_chi2: float, odd_dof: int, null_replicates: int = N_NULL, rng=None,
                   null_search=NULL_SEARCH, workers: int = 1) -> dict:
    """The test of the module docstring: ``{"statistic", "p_value", "test", "n_null", "chiral", "null_statistics"}``
    (``null_statistics``: ``Lambda*`` of each null replicate, in order; absent when uncalibrated).

    ``null_search``: the odd search ``(n_polish, max_nfev)`` of each null replicate (:data:`NULL_SEARCH`).
    ``workers``: processes refitting the replicates (:func:`_refit_all`; the result does not depend on it).
    """
    n_polish, max_nfev = check_null_search(null_search)

    def refit(y):
        x_e, c_e, _ = search_even(problem, even_scan, y, polish_branches=False, local=False)
        _, c_o, _, _ = search_odd(problem, odd_scan, y, starts=[x_e], n_polish=n_polish, max_nfev=max_nfev)
        return c_e, c_o

    return _likelihood_ratio_test(problem, refit, even_x, even_chi2, odd_chi2, odd_dof, null_replicates, rng, "",
                                  workers)


def chirality_test_local(problem: Problem, *, even_x, odd_x, even_chi2: float, odd_chi2: float, odd_dof: int,
                         null_replicates: int = N_NULL, rng=None, workers: int = 1,
                         max_nfev: int = LOCAL_NULL_NFEV) -> dict:
    """:func:`chirality_test` for a scene model without search grids (sliding wall, exact source).

    Same statistic and null replicates; each replicate is refitted by local fits from the data's optima
    (even: from ``even_x``; odd: from ``odd_x`` and ``even_x``, ``max_nfev`` evaluations each, default
    :data:`LOCAL_NULL_NFEV`), not by the grid scans, which exist for the paper's model only.
    """
    max_nfev = check_local_nfev(max_nfev)

    def refit(y):
        target = problem.with_data(y)
        _, c_e, _ = local_fit(target, even_x, free=(0,), max_nfev=max_nfev)
        _, (c_o, _, _) = polish_starts(target, [odd_x, even_x], max_nfev=max_nfev)
        return c_e, c_o

    return _likelihood_ratio_test(problem, refit, even_x, even_chi2, odd_chi2, odd_dof, null_replicates, rng,
                                  ", refitted locally from the data's optima", workers)


def _likelihood_ratio_test(problem: Problem, refit, even_x, even_chi2: float, odd_chi2: float, odd_dof: int,
                           null_replicates: int, rng, how: str, workers: int = 1) -> dict:
    """``Lambda = chi2_even - chi2_odd``, calibrated by ``refit(y) -> (chi2_even, chi2_odd)`` on null replicates."""
    workers = check_workers(workers)
    statistic = max(even_chi2 - odd_chi2, 0.0)
    if null_replicates <= 0:
        return _uncalibrated(statistic, odd_chi2, odd_dof)
    null, kind = _null_data(problem, even_x, null_replicates, rng)
    found = [max(c_e - min(c_o, c_e), 0.0) for c_e, c_o in _refit_all(refit, null, workers)]
    return _calibrated(statistic, np.array(found), kind + how)


#: In a worker process of :func:`_refit_all`: its refit function and replicates (set by :func:`_start_worker`;
#: never set in the calling process, so concurrent fits do not share it).
_WORKER_JOB: tuple = ()


def _start_worker(refit, null) -> None:
    """A worker's set-up: its job, and interrupts left to the calling process.

    Ctrl-C reaches every process of the terminal's group: a worker ignores it, and the caller's clean-up ends
    the workers.  SIGTERM ends a worker at once and silently, whatever handler it inherited (``oddgrowth``'s
    command line raises an exception on SIGTERM, which a worker would print as a traceback, one per worker).
    """
    global _WORKER_JOB
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _WORKER_JOB = (refit, null)


def _refit_one(k: int):
    refit, null = _WORKER_JOB
    return refit(null[k])


def _work(refit, null, indices, connection) -> None:
    """A worker process: ``_refit_one(k)`` for each of ``indices``; sends ``("ok", results)`` or
    ``("error", exception)`` and exits."""
    _start_worker(refit, null)
    try:
        message: tuple = ("ok", [_refit_one(k) for k in indices])
    except Exception as exc:  # handed to the caller, which raises it
        message = ("error", exc)
    connection.send(message)
    connection.close()


def _refit_all(refit, null, workers: int) -> list:
    """``[refit(y) for y in null]``, in order; with ``workers > 1`` in that many forked processes.

    Each replicate's refit is deterministic, so the result is the same for any ``workers``.  Worker ``j`` of ``n``
    refits the replicates ``j, j + n, j + 2n, ...`` (a fixed split: no task queue) and sends its results back
    through a pipe of its own; the workers are forked and inherit the refit function and the replicates (nothing
    is pickled but the results).  On any exception here (an interrupt included) every worker still running is
    killed and reaped before it propagates: no queue lock can be left held by a killed worker, which is how
    ``multiprocessing.Pool.terminate()`` can hang (its clean-up takes the task queue's lock, which an idle worker
    holds while it waits for a task).  Interrupts are held while the workers are forked: Python drops an
    exception raised in a fork's hooks (:func:`oddgrowth._signals.interrupts_deferred`).  Where the platform
    cannot fork, the refits run in this process.
    """
    if workers == 1 or len(null) < 2 or "fork" not in multiprocessing.get_all_start_methods():
        return [refit(y) for y in null]
    context = multiprocessing.get_context("fork")
    n = min(workers, len(null))
    shares = [range(j, len(null), n) for j in range(n)]
    processes, receivers = [], []
    try:
        with interrupts_deferred():  # an interrupt during a fork (its at-fork hooks) would be dropped
            for share in shares:
                receive, send = context.Pipe(duplex=False)
                process = context.Process(target=_work, args=(refit, null, share, send), daemon=True)
                process.start()
                send.close()  # the worker's end: a worker that dies makes recv() raise EOFError
                processes.append(process)
                receivers.append(receive)
        results: list = [None] * len(null)
        for share, receive in zip(shares, receivers):
            try:
                status, payload = receive.recv()
            except EOFError:
                raise RuntimeError("a refit worker process ended without its results") from None
            if status == "error":
                raise payload
            for k, value in zip(share, payload):
                results[k] = value
        return results
    finally:
        for process in processes:
            if process.is_alive():
                process.kill()
        for process in processes:
            process.join()
        for receive in receivers:
            receive.close()


def _uncalibrated(statistic: float, odd_chi2: float, odd_dof: int) -> dict:
    scale = max(1.0, odd_chi2 / odd_dof) if odd_dof > 0 else 1.0
    p = float(stats.chi2.sf(statistic / scale, 1))
    return {"statistic": statistic, "p_value": p, "n_null": 0, "chiral": bool(p < ALPHA),
            "test": "likelihood ratio odd vs even, chi2(1) reference after scaling by max(1, chi2/dof) "
                    "(uncalibrated: no null replicates)"}


def _null_data(problem: Problem, even_x, null_replicates: int, rng):
    """``(null, kind)``: ``[B, n]`` replicates under the null (even fit + replicate - data, or parametric)."""
    if rng is None:
        rng = np.random.default_rng(0)
    m_even = problem.model(*even_x)
    reps = problem.replicate_data()
    if reps is not None:
        null = m_even[None, :] + (reps[:null_replicates] - problem.y[None, :])
        return null, "sector-bootstrap replicates under the null (even fit + replicate - data)"
    null = m_even[None, :] + rng.normal(size=(null_replicates, problem.n)) / problem.w[None, :]
    return null, "parametric replicates under the null (even fit + independent Gaussian errors)"


def _calibrated(statistic: float, values: np.ndarray, kind: str) -> dict:
    p = float((1 + np.count_nonzero(values >= statistic * (1 - 1e-12))) / (1 + values.size))
    return {"statistic": statistic, "p_value": p, "n_null": int(values.size), "chiral": bool(p < ALPHA),
            "test": f"likelihood ratio odd vs even, calibrated by {values.size} {kind}",
            "null_statistics": [float(v) for v in values]}
