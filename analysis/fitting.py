r"""Fit the odd-screening theory to angle-averaged displacement profiles.

Two models are fitted to the binned ``d_r`` and ``d_theta`` of one or more
samples of the same scene (shared parameters, ``R`` and ``r_out`` given):

``odd``
    ``(kappa, theta, nu)``, the stable solution of paper App. C, fitted in the
    Cartesian screening ``(kappa_e, kappa_o) = kappa (cos theta, sin theta)``
    (paper Eq. 5) and ``nu``: the model is analytic there (trace, determinant
    and column of ``A`` are polynomials), so ``kappa = 0`` is an ordinary,
    exactly reachable point; ``kappa = hypot(kappa_e, kappa_o)`` and
    ``theta = atan2(kappa_o, kappa_e)`` in ``(-pi, pi]`` are reported with errors
    by the polar transform.
``elastic``
    ``nu`` alone: ``d_r = (1 + nu) r (r_out^2 - r^2)/(16 R^2)``, ``d_theta = 0``;
    linear in ``1 + nu``, solved in closed form.

Objective: ``chi2 = sum_bins [(model - data)/sigma]^2`` over both components,
with the errors the caller gives (:mod:`oddgrowth.analysis.pipeline` uses the
sector bootstrap, which accounts for spatially correlated displacements).

Where the parts live: the forward model and its Jacobian in
:mod:`~oddgrowth.analysis.fit_model`, the global search in
:mod:`~oddgrowth.analysis.fit_search`, the result types, covariance and
information criteria in :mod:`~oddgrowth.analysis.fit_results`.

Uncertainties: ``cov = (J^T J)^+`` with ``J`` the weighted residual Jacobian at
the optimum (analytic), multiplied by ``max(1, chi2/dof)``
(``covariance_scaling`` in the result says so).  Model choice: lower BIC
(``chi2 + k ln n``); AIC is reported too.
"""

from __future__ import annotations

from .fit_model import Problem, Sample
from .fit_results import COVARIANCE_SCALING, FitResult, ModelFit
from .fit_search import KAPPA_HAT_MAX, fit_elastic, fit_odd

__all__ = ["KAPPA_HAT_MAX", "MIN_BINS", "FitResult", "ModelFit", "Sample", "fit_samples"]

#: Fewest bins accepted: more bins than odd-model parameters, so each component alone over-determines it.
MIN_BINS = 4


def fit_samples(samples, *, R: float, r_out: float) -> FitResult:
    """Fit both models jointly to ``samples`` (shared parameters).

    Parameters
    ----------
    samples : sequence of Sample
    R, r_out : float
        Scene: sphere and disk radius.

    Raises
    ------
    ValueError
        Fewer data points than odd-model parameters, or bad samples.
    """
    samples = list(samples)
    if not samples:
        raise ValueError("no samples to fit")
    problem = Problem(samples, R, r_out)
    n_bins = sum(problem.sizes)
    if n_bins < MIN_BINS:
        raise ValueError(f"{n_bins} bins; need at least {MIN_BINS} (more bins than the 3 parameters of the odd model)")
    elastic = fit_elastic(problem)
    odd = fit_odd(problem, elastic)
    model = "odd" if odd.bic < elastic.bic else "elastic"
    return FitResult(odd, elastic, model, problem.n, n_bins, COVARIANCE_SCALING, odd.warnings + elastic.warnings,
                     R=float(R), r_out=float(r_out))
