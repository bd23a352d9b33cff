"""From particle data to fitted screening parameters: centre, profile, errors, joint and per-sample fits.

``profile_data`` turns one :class:`~oddgrowth.analysis.displacement_data.DisplacementData` into a binned
:class:`~oddgrowth.analysis.profiles.Profile` with the errors the fit uses; ``fit_datasets`` fits one
sample or an ensemble of samples of the same scene (shared parameters) and, for an ensemble, each
sample alone, to report the sample-to-sample spread and the handedness of each sample.

Errors: with ``bootstrap > 0`` (default :data:`~oddgrowth.analysis.profiles.DEFAULT_BOOTSTRAP` = 200
replicates over 8 angular sectors) each bin's error is the
standard deviation of its sector-bootstrap replicates, never smaller than the naive standard error (so
that a sector draw that happens to be tight cannot over-weight a bin); with ``bootstrap = 0`` the naive
errors are used and a warning says so.  Model selection uses these errors.

Handedness: by mirror symmetry an ensemble of independent packings has no preferred sign of
``theta``.  Each sample's tangential response is classified by its own fit: ``+1``/``-1`` when
``|kappa_o| > 2 stderr``, else ``0``.  ``supports_nonzero_theta`` is true when the significant signs
agree and a two-sided sign test gives p < 0.05; otherwise a joint ``theta`` averages opposite
handedness and says little.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .displacement_data import DisplacementData
from .fitting import FitResult, Sample, fit_samples
from .profiles import (
    DEFAULT_BINS,
    DEFAULT_BOOTSTRAP,
    DEFAULT_SECTORS,
    MIN_BIN_COUNT,
    Profile,
    radial_components,
    radial_profile,
    sector_bootstrap,
)

__all__ = ["DataFit", "MissingSceneError", "ProfiledSample", "fit_datasets", "profile_data", "scene_of"]

#: A sample's tangential response counts as signed when |kappa_o| exceeds this many standard errors.
SIGN_SIGMAS = 2.0
#: Significance of the sign test for a preferred handedness.
SIGN_TEST_ALPHA = 0.05


class MissingSceneError(ValueError):
    """A scene field (``R``, ``r_out``, ``center``) is neither given nor in the file; ``missing`` names them."""

    def __init__(self, source: str, missing: list[str]):
        self.source, self.missing = source, list(missing)
        super().__init__(f"{source}: the file does not give {', '.join(missing)}; pass {', '.join(missing)}")


@dataclass(frozen=True)
class ProfiledSample:
    """A profile with the errors chosen for fitting."""

    source: str
    profile: Profile
    sigma_r: np.ndarray
    sigma_theta: np.ndarray
    sigma_method: str

    def as_sample(self) -> Sample:
        p = self.profile
        return Sample(p.r, p.d_r, p.d_theta, self.sigma_r, self.sigma_theta, name=self.source,
                      n_particles=p.n_particles)

    def to_dict(self) -> dict:
        p = self.profile
        return {
            "source": self.source, "sigma_method": self.sigma_method, "n_particles": p.n_particles,
            "n_outside": p.n_outside, "n_bins": p.n_bins, "n_dropped_bins": p.n_dropped_bins,
            "r": p.r.tolist(), "d_r": p.d_r.tolist(), "d_theta": p.d_theta.tolist(),
            "se_r": p.se_r.tolist(), "se_theta": p.se_theta.tolist(), "count": p.count.tolist(),
            "sigma_r": self.sigma_r.tolist(), "sigma_theta": self.sigma_theta.tolist(),
            "edges": p.edges.tolist(),
        }


def scene_of(data: DisplacementData, *, R=None, r_out=None, center=None, need_R: bool = True):
    """``(R, r_out, center)``: the options if given, else what the file says, else a clear error.

    With ``need_R=False`` (a profile needs no growth field) ``R`` may be missing and is returned as None.
    """
    R = R if R is not None else data.R
    r_out = r_out if r_out is not None else data.r_out
    center = np.asarray(center, dtype=float) if center is not None else data.center
    needed = (("R", R), ("r_out", r_out), ("center", center)) if need_R else (("r_out", r_out), ("center", center))
    missing = [name for name, v in needed if v is None]
    if missing:
        raise MissingSceneError(data.source, missing)
    if R is None:
        if not (np.isfinite(r_out) and r_out > 0):
            raise ValueError(f"{data.source}: r_out={r_out!r} must be finite and > 0")
        return None, float(r_out), center
    if not (np.isfinite(R) and np.isfinite(r_out) and R > 0 and r_out > 0):
        raise ValueError(f"{data.source}: R={R!r} and r_out={r_out!r} must be finite and > 0")
    if not r_out / 2 < R:
        raise ValueError(f"{data.source}: R={R!r} must be > r_out/2 = {r_out / 2!r}")
    return float(R), float(r_out), center


def profile_data(data: DisplacementData, *, r_out: float, center, bins=DEFAULT_BINS, bootstrap: int = DEFAULT_BOOTSTRAP,
                 n_sectors: int = DEFAULT_SECTORS, min_count: int = MIN_BIN_COUNT, seed: int = 0) -> ProfiledSample:
    """Binned angle averages of ``data`` with bootstrap (or naive) errors; see the module docstring."""
    if isinstance(bootstrap, bool) or int(bootstrap) != bootstrap or bootstrap < 0 or bootstrap == 1:
        raise ValueError(f"bootstrap={bootstrap!r} must be 0 (naive errors) or an integer >= 2")
    particles = radial_components(data.positions_before, data.positions_after, center, r_out)
    if hasattr(bins, "edges"):  # a bin width, resolved now that r_out is known
        bins = bins.edges(r_out)
    try:
        profile = radial_profile(particles, r_out, bins=bins, min_count=min_count)
    except ValueError as exc:
        raise ValueError(f"{data.source}: {exc}") from None
    if bootstrap:
        reps = sector_bootstrap(particles, profile, n_boot=int(bootstrap), n_sectors=n_sectors,
                                rng=np.random.default_rng(seed))
        sd = reps.std(axis=0, ddof=1)
        sigma_r, sigma_t = np.maximum(sd[0], profile.se_r), np.maximum(sd[1], profile.se_theta)
        method = f"sector bootstrap ({int(bootstrap)} replicates, {n_sectors} sectors), floored at naive"
    else:
        sigma_r, sigma_t = profile.se_r.copy(), profile.se_theta.copy()
        method = "naive (grains treated as independent)"
    floor = np.finfo(float).tiny
    if np.any(sigma_r <= floor) or np.any(sigma_t <= floor):
        raise ValueError(f"{data.source}: a bin has zero spread of displacements; errors cannot be estimated")
    return ProfiledSample(data.source, profile, sigma_r, sigma_t, method)


@dataclass(frozen=True)
class DataFit:
    """Joint fit of one or more samples, with per-sample fits for an ensemble."""

    joint: FitResult
    samples: list
    per_sample: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    ensemble: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = self.joint.to_dict()
        out["n_particles"] = int(sum(s.profile.n_particles for s in self.samples))
        out["n_bins"] = int(sum(s.profile.n_bins for s in self.samples))
        out["n_samples"] = len(self.samples)
        out["sigma_method"] = self.samples[0].sigma_method
        out["warnings"] = list(self.warnings)
        out["samples"] = [
            {"source": s.source, "n_particles": s.profile.n_particles, "n_outside": s.profile.n_outside,
             "n_bins": s.profile.n_bins, **(info or {})}
            for s, info in zip(self.samples, self.per_sample or [None] * len(self.samples))
        ]
        if self.ensemble:
            out["ensemble"] = self.ensemble
        return out


def _sign_test_p(n_plus: int, n_minus: int) -> float:
    """Two-sided exact sign test p-value."""
    n, k = n_plus + n_minus, min(n_plus, n_minus)
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0**n
    return min(1.0, 2 * tail)


def fit_datasets(datasets, *, R=None, r_out=None, center=None, bins=DEFAULT_BINS, bootstrap: int = DEFAULT_BOOTSTRAP,
                 n_sectors: int = DEFAULT_SECTORS, min_count: int = MIN_BIN_COUNT, seed: int = 0) -> DataFit:
    """Fit the odd and elastic models to one or several datasets of the same scene.

    Parameters
    ----------
    datasets : sequence of DisplacementData
    R, r_out, center : optional
        Override what the files give (each file must otherwise give them).
    bins, bootstrap, n_sectors, min_count, seed
        See :func:`profile_data`; replicate ``k`` of sample ``i`` uses seed ``seed + i``.
    """
    datasets = list(datasets)
    if not datasets:
        raise ValueError("no input data")
    scenes = [scene_of(d, R=R, r_out=r_out, center=center) for d in datasets]
    R0, r0 = scenes[0][0], scenes[0][1]
    for d, (Ri, ri, _) in zip(datasets, scenes):
        if not (math.isclose(Ri, R0, rel_tol=1e-9) and math.isclose(ri, r0, rel_tol=1e-9)):
            raise ValueError(f"{d.source}: R={Ri!r}, r_out={ri!r} differ from the first input's R={R0!r}, "
                             f"r_out={r0!r}; an ensemble must share one scene (override R, r_out)")
    profiled = [profile_data(d, r_out=r0, center=c, bins=bins, bootstrap=bootstrap, n_sectors=n_sectors,
                             min_count=min_count, seed=seed + i)
                for i, (d, (_, _, c)) in enumerate(zip(datasets, scenes))]
    warnings = []
    for p in profiled:
        if p.profile.n_outside:
            warnings.append(f"{p.source}: {p.profile.n_outside} particles beyond r_out={r0:g} dropped")
        if p.profile.n_dropped_bins:
            warnings.append(f"{p.source}: {p.profile.n_dropped_bins} bins with fewer than {min_count} particles "
                            "dropped")
    if not bootstrap:
        warnings.append("errors are naive (grains independent): too small for correlated displacements; "
                        "use bootstrap > 0 for model selection")
    try:
        joint = fit_samples([p.as_sample() for p in profiled], R=R0, r_out=r0)
    except ValueError as exc:  # e.g. too few bins: name the input(s)
        raise ValueError(f"{' + '.join(p.source for p in profiled)}: {exc}") from None
    warnings += joint.warnings
    if not joint.odd.converged:
        warnings.append("the odd-model fit did not converge: its parameters are not a clean result")
    per_sample, ensemble = [], {}
    if len(profiled) > 1:
        signs, thetas = [], []
        for p in profiled:
            fit = fit_samples([p.as_sample()], R=R0, r_out=r0)
            o = fit.odd
            sign = 0
            if o.stderr["kappa_o"] > 0 and abs(o.params["kappa_o"]) > SIGN_SIGMAS * o.stderr["kappa_o"]:
                sign = 1 if o.params["kappa_o"] > 0 else -1
            signs.append(sign)
            thetas.append(o.params["theta"])
            per_sample.append({"kappa": o.params["kappa"], "theta": o.params["theta"], "nu": o.params["nu"],
                               "kappa_o": o.params["kappa_o"], "stderr": dict(o.stderr), "model": fit.model,
                               "tangential_sign": sign, "chi2_dof": o.chi2_dof, "converged": o.converged})
        n_plus, n_minus = signs.count(1), signs.count(-1)
        p_value = _sign_test_p(n_plus, n_minus)
        spread = {k: float(np.std([s[k] for s in per_sample], ddof=1)) for k in ("kappa", "nu", "kappa_o")}
        ensemble = {
            "n_positive": n_plus, "n_negative": n_minus, "n_unsigned": signs.count(0),
            "sign_test_p": p_value,
            "supports_nonzero_theta": bool(p_value < SIGN_TEST_ALPHA),
            "spread": spread,
            "abs_theta_mean": float(np.mean(np.abs(thetas))),
        }
        if n_plus and n_minus:
            warnings.append(f"ensemble: samples disagree on handedness ({n_plus} positive, {n_minus} negative); "
                            "the joint theta averages them")
    return DataFit(joint, profiled, per_sample, warnings, ensemble)


def model_curves(fit: DataFit, n: int = 300) -> dict:
    """Both fitted models on ``n`` radii over ``[0, r_out]`` (for plots).

    Returns ``{"r": [n], "odd": (d_r, d_theta), "elastic": (d_r, d_theta)}``.
    """
    from ..numerics.bessel_solution import displacement

    R, r_out = fit.joint.R, fit.joint.r_out
    r = np.linspace(0.0, r_out, n)
    o = fit.joint.odd.params
    e = fit.joint.elastic.params
    return {
        "r": r,
        "odd": displacement(r, kappa=o["kappa"], theta=o["theta"], nu=o["nu"], R=R, r_out=r_out),
        "elastic": displacement(r, kappa=0.0, theta=0.0, nu=e["nu"], R=R, r_out=r_out),
    }
