r"""Fit the odd-screening theory to angle-averaged displacement profiles: three nested models.

``elastic`` (``nu``) ⊂ ``even`` (``kappa_e, nu``: ``theta`` = 0 or pi, dipole screening without
chirality) ⊂ ``odd`` (``kappa_e, kappa_o, nu``: ``kappa = hypot``, ``theta = atan2(kappa_o, kappa_e)``),
the stable solution of paper App. C in the Cartesian screening (paper Eq. 5), fitted jointly to the
binned ``d_r`` and ``d_theta`` of one or more samples.  Each sample keeps its own scene (``R``,
``r_out``); ``nu`` and the screening in grain units are shared (:mod:`~oddgrowth.analysis.fit_model`).

Objective: ``chi2 = sum_bins [(model - data)/sigma]^2`` over both components, with the caller's errors
(:mod:`oddgrowth.analysis.pipeline` uses the sector bootstrap, which accounts for spatially correlated
displacements).  Search: every branch between resonances up to ``kappa r_out^2 = 2000``
(:mod:`~oddgrowth.analysis.fit_search`); errors and warnings per model
(:mod:`~oddgrowth.analysis.fit_models`).

Model choice (``model``, :func:`preferred_model`, one rule for every fit: single, pair, ensemble and each
sample of an ensemble): ``"odd"`` only when chirality is established, i.e. the likelihood-ratio test of odd
against even, *calibrated* by null bootstrap replicates (:mod:`~oddgrowth.analysis.chirality`), gives
``p < 0.05`` -- and, for an ensemble, the model-free sign-flip test on the samples' tangential amplitudes
(:mod:`~oddgrowth.analysis.handedness`) agrees -- and the odd optimum carries no flag (:data:`FLAGS`: next
to a resonance, ``nu`` at a bound, ``kappa r_out^2`` at the end of or beyond the searched range, not
converged); otherwise the lower BIC of ``elastic`` and ``even`` among those without a flag (of both when
both are flagged, with a warning).  BIC alone would reward ``kappa_e`` (even screening) and call it "odd".
``chirality["chiral"]`` follows the calibrated test only, and only where the odd optimum carries no flag:
with ``null_replicates = 0`` the chi2(1) p-value is reported but claims nothing, and next to a resonance a
tiny ``kappa_o`` splits the resonant eigenvalue pair and buys a large likelihood ratio without any
chirality (tests/data/fits/md_N500_P2_R6_s1.npz: theta = -8e-5 +- 1e-4, calibrated p = 0.01, which called
it chiral; ``likelihood_ratio_chiral`` keeps the test's own verdict).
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
from .fit_fields import FieldProblem, problems
from .fit_inclusion import fit_inclusion, is_inclusion
from .fit_model import Sample
from .fit_models import N_REFITS, fit_elastic, fit_even, fit_odd, fit_scene
from .fit_results import COVARIANCE_SCALING, FLAGS, MODELS, PAPER_SCENE, FitResult, ModelFit, unique
from .fit_search import KAPPA_HAT_MAX, EvenScan, OddScan

__all__ = ["FLAGS", "KAPPA_HAT_MAX", "MIN_BINS", "MODELS", "FitResult", "ModelFit", "Sample", "fit_samples",
           "preferred_model", "verdict"]

#: Fewest bins accepted: more bins than odd-model parameters, so each component alone over-determines it.
MIN_BINS = 4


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
        (:data:`~oddgrowth.analysis.chirality.NULL_SEARCH`: the data's own) for the paper's scene model; other
        scene models refit them locally (:func:`~oddgrowth.analysis.chirality.chirality_test_local`), with
        ``local_null_nfev`` evaluations per local fit.
    workers : int
        Processes refitting the null replicates (1 ... the cores; the result does not depend on it).
    ensemble : dict, optional
        The ensemble handedness test (:func:`~oddgrowth.analysis.handedness.ensemble_test`); when given,
        ``model = "odd"`` also needs ``ensemble["chiral"]``.
    seed : int
        Seed of the parametric replicates (used only when samples carry no bootstrap replicates).
    wall, source : str
        The scene model (:data:`~oddgrowth.analysis.fit_model.WALLS`, :data:`~oddgrowth.analysis.fit_model.SOURCES`).
        The paper's (``"clamped"``, ``"leading"``) is searched globally branch by branch; any other is fitted
        by local fits from that search (:func:`~oddgrowth.analysis.fit_models.fit_scene`), and its chirality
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


def verdict(elastic: ModelFit, even: ModelFit, odd: ModelFit, chirality: dict, *, ensemble, n_samples: int,
            grain_units: bool) -> tuple[dict, str, list, str]:
    """``(chirality, model, notes, units)`` of one fit: the calibrated chirality claim (odd unflagged, null
    replicates, the ensemble's sign test when given), the preferred model (:func:`preferred_model`) with the notes
    saying why a favoured model was passed over, and the line naming kappa's unit.  One rule for every scene."""
    n_null = int(chirality.get("n_null", 0))
    calibrated = n_null > 0
    test_chiral = bool(chirality["chiral"]) and (ensemble is None or bool(ensemble.get("chiral")))
    chiral = calibrated and test_chiral and not odd.flags
    chirality = {**chirality, "chiral": bool(chiral), "likelihood_ratio_chiral": chirality["chiral"],
                 "calibrated": calibrated, "min_possible_p": 1 / (1 + n_null) if calibrated else None,
                 "ensemble_required": ensemble is not None}
    model, notes = preferred_model(elastic, even, odd, chiral=chiral)
    if test_chiral and not calibrated:
        notes.insert(0, f"chirality test uncalibrated (no null replicates): its p = {chirality['p_value']:.2g} claims "
                        "nothing; not chiral, and the odd model is not preferred")
    elif test_chiral and odd.flags:
        notes.insert(0, f"chirality not claimed although the likelihood ratio gives p = {chirality['p_value']:.2g}: "
                        "the odd optimum is " + "; ".join(FLAGS[f] for f in odd.flags)
                        + ", so the odd model is not preferred")
    if n_samples == 1:
        units = ("kappa in grain units (kappa d^2, d = the mean grain diameter)" if grain_units
                 else "kappa in the input's length unit")
    else:
        units = ("kappa shared in grain units (kappa d^2, d = each sample's mean grain diameter)"
                 if grain_units else "kappa shared in the samples' common length unit")
    return chirality, model, notes, units


def preferred_model(elastic: ModelFit, even: ModelFit, odd: ModelFit, *, chiral: bool) -> tuple[str, list]:
    """``(model, notes)``: the rule of the module docstring, and why a model the numbers favour was passed over.

    ``chiral``: the calibrated chirality verdict (with the ensemble's, for several samples).

    Examples
    --------
    >>> from oddgrowth.analysis.fit_results import ModelFit
    >>> def m(name, bic, flags=()):
    ...     return ModelFit(name, {}, {}, None, 0.0, 1, 0.0, bic, True, flags=list(flags))
    >>> preferred_model(m("elastic", 10.0), m("even", 9.0), m("odd", 5.0), chiral=True)
    ('odd', [])
    >>> preferred_model(m("elastic", 10.0), m("even", 9.0), m("odd", 5.0, ["resonance"]), chiral=True)[0]
    'even'
    >>> preferred_model(m("elastic", 10.0), m("even", 9.0, ["range_end"]), m("odd", 5.0), chiral=False)[0]
    'elastic'
    """
    notes: list[str] = []
    if chiral and not odd.flags:
        return "odd", notes
    clean = [m for m in (elastic, even) if not m.flags]
    if not clean:
        clean = [elastic, even]
        notes.append("every model's optimum is flagged (" + "; ".join(
            f"{m.model}: {', '.join(FLAGS[f] for f in m.flags)}" for m in (elastic, even, odd) if m.flags)
            + "): the preferred model is the lower BIC of elastic and even, and no fit here is a clean result")
    elif len(clean) == 1 and (elastic.flags or even.flags):
        other = even if clean[0] is elastic else elastic
        if other.bic < clean[0].bic:
            notes.append(f"{other.model} model not preferred despite its lower BIC: its optimum is "
                         + "; ".join(FLAGS[f] for f in other.flags))
    return min(clean, key=lambda m: m.bic).model, notes


