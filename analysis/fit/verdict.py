r"""The verdict of a fit: the calibrated chirality claim, the preferred model and why, kappa's unit.

Model choice (``model``, :func:`preferred_model`, one rule for every fit: single, pair, ensemble and each
sample of an ensemble): ``"odd"`` only when chirality is established, i.e. the likelihood-ratio test of odd
against even, *calibrated* by null bootstrap replicates (:mod:`~oddgrowth.analysis.fit.chirality`), gives
``p < 0.05`` -- and, for an ensemble, the model-free sign-flip test on the samples' tangential amplitudes
(:mod:`~oddgrowth.analysis.fit.handedness`) agrees -- and the odd optimum carries no flag (:data:`FLAGS`: next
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

from .results import FLAGS, ModelFit

__all__ = ["MIN_BINS", "preferred_model", "verdict"]

#: Fewest bins accepted: more bins than odd-model parameters, so each component alone over-determines it.
MIN_BINS = 4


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
    >>> from oddgrowth.analysis.fit.results import ModelFit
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


