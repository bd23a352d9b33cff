r"""Fit the odd-screening theory to angle-averaged displacement profiles: three nested models.

``elastic`` (``nu``) ⊂ ``even`` (``kappa_e, nu``: ``theta`` = 0 or pi, dipole screening without
chirality) ⊂ ``odd`` (``kappa_e, kappa_o, nu``: ``kappa = hypot``, ``theta = atan2(kappa_o, kappa_e)``),
the stable solution of paper App. C in the Cartesian screening (paper Eq. 5), fitted jointly to the
binned ``d_r`` and ``d_theta`` of one or more samples.  Each sample keeps its own scene (``R``,
``r_out``); ``nu`` and the screening in grain units are shared (:mod:`~oddgrowth.analysis.fit.problem`).

Objective: ``chi2 = sum_bins [(model - data)/sigma]^2`` over both components, with the caller's errors
(:mod:`oddgrowth.analysis.fit.datasets` uses the sector bootstrap, which accounts for spatially correlated
displacements).  Search: every branch between resonances up to ``kappa r_out^2 = 2000``
(:mod:`~oddgrowth.analysis.fit.search`); errors and warnings per model
(:mod:`~oddgrowth.analysis.fit.models`).

Model choice: one rule for every fit (:mod:`.verdict`).
"""

from __future__ import annotations

import numpy as np

from .chirality import (
    LOCAL_NULL_NFEV,
    N_NULL,
    NULL_SEARCH,
    check_local_nfev,
    check_null_search,
    check_workers,
    chirality_test,
    chirality_test_local,
)
from .fields import FieldProblem, problems
from .inclusion import fit_inclusion, is_inclusion
from .models import N_REFITS, fit_elastic, fit_even, fit_odd, fit_scene
from .problem import Sample
from .results import COVARIANCE_SCALING, FLAGS, MODELS, PAPER_SCENE, FitResult, ModelFit, unique
from .search import KAPPA_HAT_MAX, EvenScan, OddScan
from .verdict import MIN_BINS, preferred_model, verdict

__all__ = ["FLAGS", "KAPPA_HAT_MAX", "MIN_BINS", "MODELS", "FitResult", "ModelFit", "Sample", "fit_samples",
           "preferred_model", "verdict"]



def fit_samples(samples, *, R: float | None = None, r_out: float | None = None, refits: int = N_REFITS,
                null_replicates: int = N_NULL, ensemble: dict | None = None, seed: int = 0, wall: str = "clamped",
                source: str = "leading", null_search=NULL_SEARCH, workers: int = 1,
                local_null_nfev: int = LOCAL_NULL_NFEV) -> FitResult:
    """Fit the three nested models jointly to ``samples`` (shared material parameters).

    Parameters
    ----------
    samples : sequence of Sample
    R, r_out : float, optional
        Scene for the samples that do not carry their own.
    refits : int
        Bootstrap refits for the errors of a model next to a resonance (0: curvature errors anyway).
    null_replicates : int
        Null replicates calibrating the chirality test (0: uncalibrated chi2(1) reference).
    null_search : (int, int)
        The odd search ``(n_polish, max_nfev)`` refitting each null replicate
        (:data:`~oddgrowth.analysis.fit.chirality.NULL_SEARCH`: the data's own) for the paper's scene model; other
        scene models refit them locally (:func:`~oddgrowth.analysis.fit.chirality.chirality_test_local`), with
        ``local_null_nfev`` evaluations per local fit.
    workers : int
        Processes refitting the null replicates (1 ... the cores; the result does not depend on it).
    ensemble : dict, optional
        The ensemble handedness test (:func:`~oddgrowth.analysis.fit.handedness.ensemble_test`); when given,
        ``model = "odd"`` also needs ``ensemble["chiral"]``.
    seed : int
        Seed of the parametric replicates (used only when samples carry no bootstrap replicates).
    wall, source : str
        The scene model (:data:`~.problem.WALLS`, :data:`~.problem.SOURCES`).
        The paper's (``"clamped"``, ``"leading"``) is searched globally branch by branch; any other is fitted
        by local fits from that search (:func:`~oddgrowth.analysis.fit.models.fit_scene`), and its chirality
        test refits the null replicates locally; ``scene`` in the result says which.

    Raises
    ------
    ValueError
        Fewer bins than :data:`MIN_BINS`, bad samples, samples that cannot be one material.
    """
    samples = list(samples)
    if not samples:
        raise ValueError("no samples to fit")
    null_search = check_null_search(null_search)
    local_null_nfev = check_local_nfev(local_null_nfev)
    workers = check_workers(workers)
    if any(is_inclusion(s.growth) for s in samples):  # no body force: delta a free amplitude (fit_inclusion)
        if source != "leading":
            raise ValueError(f"source={source!r} has no meaning for the inclusion scene (no body force): give none")
        return fit_inclusion(samples, r_out=r_out, wall=wall, null_replicates=null_replicates, ensemble=ensemble,
                             seed=seed, workers=workers, local_null_nfev=local_null_nfev)
    search, problem = problems(samples, R, r_out, wall=wall, source=source)  # the paper's sphere: Problem, as ever
    n_bins = sum(problem.sizes)
    if n_bins < MIN_BINS:
        raise ValueError(f"{n_bins} bins; need at least {MIN_BINS} (more bins than the 3 parameters of the odd model)")
    rng = np.random.default_rng(seed)
    elastic = fit_elastic(problem)
    even_scan, odd_scan = EvenScan(search), OddScan(search)
    if problem.closed_form:
        even, x_even = fit_even(problem, even_scan, refits=refits, rng=rng)
        odd = fit_odd(problem, odd_scan, starts=[x_even], refits=refits, rng=rng)
        chirality = chirality_test(problem, even_scan, odd_scan, even_x=x_even, even_chi2=even.chi2,
                                   odd_chi2=odd.chi2, odd_dof=odd.dof, null_replicates=null_replicates, rng=rng,
                                   null_search=null_search, workers=workers)
        scene = dict(PAPER_SCENE)
        if isinstance(problem, FieldProblem):
            scene.update(search="every branch up to kappa r_out^2 = 2000 (grid scans, then local fits; analytic or "
                                "exact Jacobians)")
    else:
        even, x_even, odd, x_odd = fit_scene(problem, search, even_scan, odd_scan, refits=refits, rng=rng)
        chirality = chirality_test_local(problem, even_x=x_even, odd_x=x_odd, even_chi2=even.chi2,
                                         odd_chi2=odd.chi2, odd_dof=odd.dof, null_replicates=null_replicates,
                                         rng=rng, workers=workers, max_nfev=local_null_nfev)
        scene = {"wall": wall, "source": source,
                 "search": "local fits on this model from the paper model's global search (clamped wall, leading "
                           "source: every branch up to kappa r_out^2 = 2000); branch labels are the clamped "
                           "wall's; Jacobians by central differences"}
    if isinstance(problem, FieldProblem):
        scene.update(problem.scene())
    chirality, model, notes, units = verdict(elastic, even, odd, chirality, ensemble=ensemble,
                                             n_samples=len(samples), grain_units=problem.grain_units)
    return FitResult(elastic, even, odd, model, chirality, problem.n, n_bins, COVARIANCE_SCALING,
                     unique(odd.warnings + even.warnings + elastic.warnings + notes), R=float(problem.R),
                     r_out=float(problem.r_out), units=units, scene=scene)
