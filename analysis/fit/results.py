"""What a fit returns: one model's best fit (:class:`ModelFit`) and the nested models together (:class:`FitResult`).

Also the two statistics every model uses: the scaled covariance ``(J^T J)^-1 max(1, chi2/dof)`` from the
weighted residual Jacobian ``J`` (:func:`covariance`) and the information criteria (:func:`information`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["COVARIANCE_SCALING", "FLAGS", "MODELS", "FitResult", "ModelFit", "covariance", "information", "unique"]

#: How :func:`covariance` scales ``(J^T J)^-1`` (reported with every result).
COVARIANCE_SCALING = "covariance multiplied by max(1, chi2/dof)"
#: The nested models, simplest first.
MODELS = ("elastic", "even", "odd")
#: The flags of an optimum (:attr:`ModelFit.flags`) and what each means, in the words the tables print.
FLAGS = {
    "resonance": "next to a resonance (errors unreliable)",
    "nu_bound": "nu at its bound -1 or +1",
    "range_end": "kappa r_out^2 at the end of the searched range",
    "beyond_range": "kappa r_out^2 beyond the searched range",
    "not_converged": "the optimiser did not converge",
}


def covariance(J: np.ndarray, chi2: float, dof: int, fixed=None):
    """``(cov, stderr, correlation)`` from the weighted residual Jacobian ``J`` ``[n, k]``.

    ``cov = (J^T J)^{-1} max(1, chi2/dof)``: with errors that are too small (``chi2/dof > 1``) the
    covariance is inflated, never deflated.  The inverse is taken on the column-equilibrated ``J``
    (each column scaled to unit norm, so that parameters of different units do not set each
    other's cut-off).  A parameter the data do not determine -- a zero column (a model that could not
    be evaluated returns a zero Jacobian) or a component of a null direction of ``J`` (singular
    value below ``max(n, k) eps`` of the largest) -- gets ``stderr = inf``, its covariance row and
    column NaN (inf on the diagonal): a pseudo-inverse would report 0 there, an infinitely precise
    value for a parameter that is not measured at all.  ``fixed`` (bool ``[k]``): parameters at an active
    bound, treated the same way (the curvature there is no interval: the optimum lies beyond the bound);
    the others' errors are then those at the fixed values (those columns dropped).

    Examples
    --------
    >>> cov, sd, corr = covariance(np.array([[2.0], [0.0]]), chi2=1.0, dof=1)
    >>> float(cov[0, 0]), float(sd[0]), float(corr[0, 0])
    (0.25, 0.5, 1.0)
    >>> covariance(np.array([[2.0, 0.0], [0.0, 0.0]]), chi2=1.0, dof=1)[1].tolist()  # the second is not measured
    [0.5, inf]
    >>> covariance(np.array([[2.0, 1.0], [0.0, 1.0]]), chi2=1.0, dof=1, fixed=[False, True])[1].tolist()
    [0.5, inf]
    """
    J = np.asarray(J, dtype=float)
    k = J.shape[1]
    scale = max(1.0, chi2 / dof) if dof > 0 else 1.0
    norms = np.sqrt(np.sum(J * J, axis=0))
    determined = np.isfinite(norms) & (norms > 0)
    if fixed is not None:
        determined &= ~np.asarray(fixed, dtype=bool)
    cov = np.full((k, k), np.nan)
    if determined.any():
        _u, sv, vt = np.linalg.svd(J[:, determined] / norms[determined], full_matrices=False)
        good = sv > sv[0] * max(J.shape) * np.finfo(float).eps
        inverse = (vt[good].T / sv[good] ** 2) @ vt[good]
        sub = inverse / np.outer(norms[determined], norms[determined]) * scale
        # parameters with a component along a null direction are not determined
        null_part = np.any(np.abs(vt[~good]) > 1e-8, axis=0) if (~good).any() else np.zeros(good.size, bool)
        index = np.flatnonzero(determined)
        cov[np.ix_(index, index)] = sub
        determined[index[null_part]] = False
    cov[~determined, :] = np.nan
    cov[:, ~determined] = np.nan
    cov[~determined, ~determined] = np.inf
    sd = np.where(determined, np.sqrt(np.clip(np.diag(cov), 0, None)), np.inf)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(sd, sd)
    corr[~determined, :] = np.nan
    corr[:, ~determined] = np.nan
    return cov, sd, corr


def information(chi2: float, k: int, n: int) -> tuple[float, float]:
    """``(AIC, BIC) = (chi2 + 2k, chi2 + k ln n)`` for ``k`` parameters and ``n`` data points.

    Examples
    --------
    >>> information(10.0, 1, 100)[0]
    12.0
    """
    return chi2 + 2 * k, chi2 + k * math.log(n)


def unique(messages) -> list:
    """``messages`` without repeats, in first-seen order.

    Examples
    --------
    >>> unique(["a", "b", "a"])
    ['a', 'b']
    """
    return list(dict.fromkeys(messages))


def _plain(value):
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        return value.item()
    return value


@dataclass(frozen=True)
class ModelFit:
    """One model's best fit.

    ``params`` / ``stderr``: the fitted and derived parameters (screening in absolute units, as
    ``kappa_r_out2`` and as a screening length; see :mod:`oddgrowth.analysis.fit.models`).
    ``branches``: the best point of every searched branch (even, odd), best first.
    ``error_method``: ``"curvature: ..."`` or ``"bootstrap refits (B, percentiles)"`` (then ``intervals``
    holds the 2.5-97.5 % range of each parameter).
    """

    model: str
    params: dict
    stderr: dict
    correlation: np.ndarray
    chi2: float
    dof: int
    aic: float
    bic: float
    converged: bool
    n_starts: int = 1
    n_agree: int = 1
    message: str = ""
    warnings: list = field(default_factory=list)
    #: covariance of the fitted parameters in ``covariance_names`` order (odd: the Cartesian
    #: ``kappa_e, kappa_o, nu``, in which the model is smooth; even: ``kappa_e, nu``; elastic: ``nu``)
    covariance: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    covariance_names: tuple = ()
    branches: list = field(default_factory=list)
    error_method: str = "curvature: (J^T J)^-1 max(1, chi2/dof)"
    intervals: dict = field(default_factory=dict)
    condition: float = 1.0
    #: what makes the optimum unreliable, as codes (:data:`FLAGS`); a flagged model is not preferred
    #: (:func:`~oddgrowth.analysis.fit.fit_profiles.preferred_model`)
    flags: list = field(default_factory=list)

    @property
    def chi2_dof(self) -> float:
        return self.chi2 / self.dof if self.dof > 0 else math.nan

    def to_dict(self) -> dict:
        return _plain({
            **{k: float(v) for k, v in self.params.items()},
            "params": {k: float(v) for k, v in self.params.items()},
            "stderr": {k: float(v) for k, v in self.stderr.items()},
            "correlation": np.asarray(self.correlation, dtype=float).tolist(),
            "chi2": float(self.chi2), "dof": int(self.dof), "chi2_dof": float(self.chi2_dof),
            "aic": float(self.aic), "bic": float(self.bic), "converged": bool(self.converged),
            "n_starts": int(self.n_starts), "n_agree": int(self.n_agree), "message": self.message,
            "warnings": list(self.warnings), "error_method": self.error_method, "intervals": self.intervals,
            "condition": float(self.condition), "flags": list(self.flags),
            "covariance": np.asarray(self.covariance, dtype=float).tolist(),
            "covariance_names": list(self.covariance_names),
            "branches": self.branches,
        })


#: The scene model of paper App. C and how its fit searches (:mod:`oddgrowth.analysis.fit.search`).
PAPER_SCENE = {"wall": "clamped", "source": "leading",
               "search": "every branch up to kappa r_out^2 = 2000 (grid scan), then Levenberg-Marquardt"}


@dataclass(frozen=True)
class FitResult:
    """The nested models, the preferred one, the chirality test and what the fit was based on.

    ``model`` is the rule of :func:`~oddgrowth.analysis.fit.fit_profiles.preferred_model`: ``"odd"`` only when the
    calibrated chirality test (``chirality``) rejects the even model at p < 0.05 and the odd optimum carries no
    flag; otherwise the lower BIC of the unflagged ``elastic`` and ``even``.
    """

    elastic: ModelFit
    even: ModelFit
    odd: ModelFit
    model: str
    chirality: dict
    n_points: int
    n_bins: int
    covariance_scaling: str
    warnings: list
    R: float = math.nan
    r_out: float = math.nan
    units: str = ""
    #: the model of the scene: ``{"wall", "source", "search"}`` (the paper's: clamped wall, leading source)
    scene: dict = field(default_factory=lambda: dict(PAPER_SCENE))

    def to_dict(self) -> dict:
        return _plain({"model": self.model, "scene_model": dict(self.scene), "elastic": self.elastic.to_dict(),
                       "even": self.even.to_dict(), "odd": self.odd.to_dict(), "chirality": self.chirality,
                       "n_points": self.n_points, "n_bins": self.n_bins, "R": self.R, "r_out": self.r_out,
                       "units": self.units, "covariance_scaling": self.covariance_scaling,
                       "warnings": unique(self.warnings)})
