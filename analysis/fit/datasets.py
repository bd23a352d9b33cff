"""From particle data to fitted screening parameters: scene, radial range, profile, errors, fits, handedness.

``profile_data`` turns one :class:`~oddgrowth.analysis.data.displacement.DisplacementData` into a binned
:class:`~oddgrowth.analysis.data.profiles.Profile` with the errors the fit uses; ``fit_datasets`` fits one
sample or an ensemble (each sample with its own ``R``, ``r_out`` and centre; shared material
parameters, see :mod:`oddgrowth.analysis.fit.problem`) and, for an ensemble, each sample alone.

Radial range: bins are equal-width on ``[r_min, r_max]``.  Default ``r_min = 0`` and
``r_max = r_out - d``, ``d`` the mean grain diameter (``2 mean(radii_before)`` when the file has radii,
else the mean grain spacing ``r_out sqrt(pi/N)``): the grains touching the container (the *wall
layer*, centres within one radius of ``r_out``) are left out.  Their displacement is pinned by the wall,
so their scatter is tiny, their error ~25x smaller than the other bins' and their weight hundreds of
times larger: with them one bin decides ``nu``.

Errors: with ``bootstrap > 0`` (default :data:`~oddgrowth.analysis.data.profiles.DEFAULT_BOOTSTRAP` = 200
replicates over 8 angular sectors, on a sector grid anchored to the particle positions and averaged over
its rotations, so that no error depends on the orientation of the data: :mod:`oddgrowth.analysis.data.profiles`)
each bin's error is the standard deviation of its sector-bootstrap
replicates, never smaller than the naive standard error (so that a sector draw that happens to be tight
cannot over-weight a bin); with ``bootstrap = 0`` the naive errors are used and a warning says so.  The
replicates also go to the fit (bootstrap refits next to a resonance, null replicates of the chirality
test).

Growth field: each dataset's own (:attr:`~oddgrowth.analysis.data.displacement.DisplacementData.growth`: what
the file records, the paper's sphere of radius ``R`` for a file that gives only ``R``), or what the caller gives
(:func:`growth_of`: a field, or parameters overriding the file's, as ``R`` does).  The profile takes from it
only the inner edge of its domain: an inclusion's profile starts at ``r_min = r_in`` (the disks inside the
inclusion are the inflated inclusion itself, the source of the response, not data of the annulus
``r_in <= r <= r_out`` the continuum model describes; an explicit ``r_min`` wins).  The fit models the paper's
sphere as it always has (:class:`~oddgrowth.analysis.fit.problem.Problem`), every other field through
:mod:`oddgrowth.analysis.fit.fields` (the scaled sphere, the Gaussian bump, each sample its own field on its own
disk); a field not modelled yet (:data:`NOT_FITTED`) is refused with one line.

Handedness: each sample's model-free tangential amplitude (:mod:`oddgrowth.analysis.fit.handedness`);
for several samples the ensemble sign-flip test, which ``model = "odd"`` also needs.  Chirality by magnitude:
each sample's sector sign-flip test of its tangential profile, any shape and sign
(``samples[i].tangential_magnitude``, :mod:`oddgrowth.analysis.fit.tangential`), and for several samples their
Fisher combination (``ensemble.tangential_magnitude``): the test of spontaneous breaking, which mirror symmetry
allows, beside the test of a preferred handedness, which it forbids.

Independent samples only: ``fit_datasets`` refuses a list that holds one packing twice (the same file
under two names, a copy, a rotated, translated or reordered copy: :func:`refuse_repeated_packings`
compares the data, not the names).  Counted twice, a packing would weigh double in the joint fit and
pass for two agreeing samples in the sign-flip test; there is no use in giving it twice, so it is an
error rather than something to repair silently.  A mirror image is another packing and is accepted.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ...theory import validate
from ...theory.growth import FIELDS, GrowthField, Sphere, field_from_dict
from ..data.displacement import DisplacementData
from ..data.linearity import measured_growth_to_overlap
from ..data.linearity import rattlers as find_rattlers
from ..data.profiles import (
    DEFAULT_BINS,
    DEFAULT_BOOTSTRAP,
    DEFAULT_SECTORS,
    MIN_BIN_COUNT,
    SECTOR_ROTATIONS,
    Profile,
    radial_components,
    radial_profile,
    sector_bootstrap,
)
from .chirality import LOCAL_NULL_NFEV, N_NULL, NULL_SEARCH
from .fit_profiles import FitResult, Sample, fit_samples
from .handedness import ensemble_test, tangential_amplitude
from .models import N_REFITS
from .tangential import combine_magnitudes, tangential_magnitude

__all__ = [
    "NOT_FITTED",
    "SAME_PACKING_PHASE",
    "SAME_PACKING_RTOL",
    "WALL_LAYER_DIAMETERS",
    "DataFit",
    "MissingSceneError",
    "PackingFingerprint",
    "ProfiledSample",
    "check_fittable_override",
    "fit_datasets",
    "fittable",
    "grain_diameter",
    "growth_of",
    "packing_fingerprint",
    "profile_data",
    "radial_range",
    "refuse_repeated_packings",
    "scene_of",
]

#: Default ``r_max = r_out - WALL_LAYER_DIAMETERS d``: the layer of grains touching the wall is left out.
WALL_LAYER_DIAMETERS = 1.0
#: Largest ``R / r_out`` a fit takes: the growth displacement is of order ``r_out (r_out/R)^2``, which beyond
#: ``R = 1e8 r_out`` is below the float64 rounding of the positions (``1e-16 r_out``): nothing to fit.  (At
#: ``R = 1e100`` the model's squared weighted norm underflowed to 0 and the fit ended in a ZeroDivisionError.)
MAX_R_OVER_R_OUT = 1e8


class MissingSceneError(ValueError):
    """A scene field (``R``, ``r_out``, ``center``) is neither given nor in the file; ``missing`` names them."""

    def __init__(self, source: str, missing: list[str]):
        self.source, self.missing = source, list(missing)
        super().__init__(f"{source}: the file does not give {', '.join(missing)}; pass {', '.join(missing)}")


@dataclass(frozen=True)
class ProfiledSample:
    """A profile with the errors chosen for fitting, its scene and its tangential amplitude."""

    source: str
    profile: Profile
    sigma_r: np.ndarray
    sigma_theta: np.ndarray
    sigma_method: str
    replicates: np.ndarray | None = None
    R: float | None = None
    r_out: float = math.nan
    center: np.ndarray | None = None
    grain_diameter: float | None = None
    r_min: float = 0.0
    r_max: float = math.nan
    tangential: dict = field(default_factory=dict)
    n_unmatched: int = 0
    tangential_magnitude: dict = field(default_factory=dict)
    growth: GrowthField | None = None
    growth_to_overlap: dict | None = None

    def as_sample(self) -> Sample:
        p = self.profile
        return Sample(p.r, p.d_r, p.d_theta, self.sigma_r, self.sigma_theta, name=self.source,
                      n_particles=p.n_particles, R=self.R, r_out=self.r_out, grain_diameter=self.grain_diameter,
                      replicates=self.replicates, growth=self.growth)

    def to_dict(self) -> dict:
        p = self.profile
        return {
            "source": self.source, "sigma_method": self.sigma_method, "n_particles": p.n_particles,
            "n_outside": p.n_outside, "n_bins": p.n_bins, "n_dropped_bins": p.n_dropped_bins,
            "n_merged_bins": p.n_merged_bins, "n_in_range": p.n_in_range, "n_used": p.n_used,
            "dropped_fraction": p.dropped_fraction, "r_min": self.r_min, "r_max": self.r_max, "r_out": self.r_out,
            "grain_diameter": self.grain_diameter, "tangential": self.tangential,
            "tangential_magnitude": self.tangential_magnitude, "growth_to_overlap": self.growth_to_overlap,
            "r": p.r.tolist(), "d_r": p.d_r.tolist(), "d_theta": p.d_theta.tolist(),
            "se_r": p.se_r.tolist(), "se_theta": p.se_theta.tolist(), "count": p.count.tolist(),
            "sigma_r": self.sigma_r.tolist(), "sigma_theta": self.sigma_theta.tolist(),
            "edges": p.edges.tolist(),
            "growth": None if self.growth is None else self.growth.to_dict(),
        }


def growth_of(data: DisplacementData, *, growth=None, R=None) -> GrowthField | None:
    """The growth field of ``data`` after the caller's overrides, without its disk (None: neither gives one).

    Parameters
    ----------
    data : DisplacementData
    growth : GrowthField or mapping, optional
        A field (used as it is, for every dataset), or the parameters to override in the file's field
        (``{"amplitude": 0.5}``), optionally with ``"name"``: another field (its parameters not given are the
        file's when the file's field has that name, else the field's defaults).
    R : float, optional
        The sphere radius: the parameter ``R`` of the field (the sphere's; today's ``--R``).  Without a field
        (neither ``growth`` names one nor the file has one) it is the paper's sphere.

    Raises
    ------
    MissingSceneError
        A parameter without a default is neither given nor in the file (``missing`` names it).
    ValueError
        A parameter the field does not have (naming it: ``width=15.0: the sphere field has no parameter
        width ...``), or one the field refuses (its own message).

    Examples
    --------
    >>> import numpy as np
    >>> data = DisplacementData("run.npz", np.zeros((1, 2)), np.zeros((1, 2)), R=450.0)
    >>> growth_of(data, growth={"amplitude": 0.5})
    Sphere(R=450.0, amplitude=0.5)
    >>> growth_of(data, growth={"name": "gaussian", "amplitude": 0.01, "width": 15.0})
    GaussianBump(amplitude=0.01, width=15.0)
    """
    own = data.growth
    if growth is None and R is None:
        return own
    if isinstance(growth, GrowthField):
        if R is not None:
            raise ValueError(f"R={R!r}: give the sphere radius in the growth field {growth!r}, not beside it")
        return field_from_dict(growth.to_dict())  # without its disk
    if growth is not None and not isinstance(growth, Mapping):
        raise TypeError(f"growth={growth!r} must be a GrowthField, a mapping of parameters, or None")
    doc = dict(growth or {})
    if R is not None:
        validate.real_scalar("R", R, finite=False)  # a boolean or complex option is refused, not read as a number
        doc["R"] = R
    name = doc.pop("name", None) or (own.name if own is not None else Sphere.name)
    if name not in FIELDS:
        raise ValueError(f"growth={name!r} is not one of {', '.join(sorted(FIELDS))}")
    cls = FIELDS[name]
    names = [f.name for f in dataclasses.fields(cls) if f.name != "r_out"]
    for key, value in doc.items():
        if key not in names:
            raise ValueError(f"{key}={value!r}: the {name} field has no parameter {key} (its parameters: "
                             f"{', '.join(names)})")
    params = {**(own.params() if own is not None and own.name == name else {}), **doc}
    required = [f.name for f in dataclasses.fields(cls)
                if f.name in names and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    missing = [k for k in required if k not in params]
    if missing:
        raise MissingSceneError(data.source, missing)
    return field_from_dict({"name": name, **params})


#: Fields the fitter does not model yet, by name (empty once every registered field is fitted).
NOT_FITTED: tuple[str, ...] = ()


def _unfittable(field: GrowthField) -> str:
    """Why the fitter cannot fit ``field`` (``""``: it can)."""
    if field.name not in NOT_FITTED:
        return ""
    return (f"fitting the {field.name} field: not available yet (oddgrowth profile works for every field)")


def fittable(data: DisplacementData, field: GrowthField | None) -> None:
    """Refuse (``ValueError``, one line) a field the fitter does not model yet (:data:`NOT_FITTED`)."""
    why = "" if field is None else _unfittable(field)
    if why:
        raise ValueError(f"{data.source}: {why}")


def check_fittable_override(growth) -> None:
    """Refuse, before any file is read, an override (:func:`growth_of`'s mapping, or a field) the fitter cannot use:
    an unknown field, a parameter its field does not have, a field it does not model (``ValueError``, one line)."""
    if not growth or isinstance(growth, GrowthField):
        if isinstance(growth, GrowthField) and _unfittable(growth):
            raise ValueError(_unfittable(growth))
        return
    name = growth.get("name")
    if name is None:  # parameters of the file's field, whichever it is: checked against it by growth_of
        return
    if name not in FIELDS:
        raise ValueError(f"growth={name!r} is not one of {', '.join(sorted(FIELDS))}")
    names = {f.name for f in dataclasses.fields(FIELDS[name])}
    for key, value in growth.items():
        if key != "name" and key not in names:
            raise ValueError(f"{key}={value!r}: the {name} field has no parameter {key}")
    if name in NOT_FITTED:
        raise ValueError(f"fitting the {name} field: not available yet (oddgrowth profile works for every field)")


def scene_of(data: DisplacementData, *, R=None, r_out=None, center=None, need_R: bool = True):
    """``(R, r_out, center)``: the options if given, else what the file says, else a clear error.

    With ``need_R=False`` (a profile needs no growth field) ``R`` may be missing and is returned as None.
    """
    for name, value in (("R", R), ("r_out", r_out)):
        if value is not None:  # a boolean or complex option is refused, not read as a number
            validate.real_scalar(name, value, finite=False)
    R = R if R is not None else data.R
    r_out = r_out if r_out is not None else data.r_out
    center = validate.real_array("center", center) if center is not None else data.center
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
    if R / r_out > MAX_R_OVER_R_OUT:
        raise ValueError(f"{data.source}: R={R!r} must be at most {MAX_R_OVER_R_OUT:g} r_out = "
                         f"{MAX_R_OVER_R_OUT * r_out:g}: the growth displacement, of order r_out (r_out/R)^2, would be "
                         "below the float64 rounding of the positions")
    return float(R), float(r_out), center


def _needs_R(field: GrowthField | None) -> bool:
    """Whether a dataset of ``field`` is fitted as the paper's sphere of ``R`` (``field`` None or ``Sphere(R)``):
    then its scene needs ``R`` (:func:`scene_of`), and its fit is the one by ``R``, bit for bit."""
    return field is None or (field.params().get("R") is not None
                             and field.to_dict() == Sphere(field.params()["R"]).to_dict())


def grain_diameter(data: DisplacementData) -> float | None:
    """Mean grain diameter ``2 mean(radii_before)`` if the file has radii (NPZ of ``oddgrowth simulate``)."""
    radii = data.meta.get("radii_before") if isinstance(data.meta, dict) else None
    if radii is None:
        return None
    radii = np.asarray(radii, dtype=float)
    return float(2 * radii.mean()) if radii.size and np.all(radii > 0) else None


def radial_range(r_out: float, *, r_min=None, r_max=None, grain: float | None = None, n_particles: int = 0):
    """``(r_min, r_max, spacing)``: the fitted radial range, defaults as in the module docstring.

    Examples
    --------
    >>> radial_range(27.0, grain=1.1)[:2]
    (0.0, 25.9)
    >>> radial_range(10.0, r_min=5.0, r_max=4.0)
    Traceback (most recent call last):
    ...
    ValueError: r_min=5.0 must be < r_max=4.0
    """
    spacing = grain if grain else (r_out * math.sqrt(math.pi / n_particles) if n_particles > 0 else 0.0)
    lo = 0.0 if r_min is None else float(r_min)
    hi = r_out - WALL_LAYER_DIAMETERS * spacing if r_max is None else float(r_max)
    if r_max is None and not hi > 0:  # the default, not a value given: say why it is empty
        raise ValueError(f"r_out={r_out!r} is not larger than one mean grain diameter ({spacing:.3g}), which the "
                         "default r_max = r_out - one grain diameter leaves out; give r_max")
    if not (math.isfinite(lo) and lo >= 0):
        raise ValueError(f"r_min={r_min!r} must be finite and >= 0")
    if not (math.isfinite(hi) and hi > 0):
        raise ValueError(f"r_max={hi!r} must be finite and > 0")
    if hi > r_out:
        raise ValueError(f"r_max={hi!r} must be <= r_out={r_out!r}")
    if not lo < hi:
        raise ValueError(f"r_min={lo!r} must be < r_max={hi!r}")
    return lo, round(hi, 12), spacing


def profile_data(data: DisplacementData, *, r_out: float, center, bins=DEFAULT_BINS, bootstrap: int = DEFAULT_BOOTSTRAP,
                 n_sectors: int = DEFAULT_SECTORS, min_count: int = MIN_BIN_COUNT, seed: int = 0, r_min=None,
                 r_max=None, R=None, growth: GrowthField | None = None, sparse: str = "merge") -> ProfiledSample:
    """Binned angle averages of ``data`` on ``[r_min, r_max]`` with bootstrap (or naive) errors (module docstring).

    ``bins``: a count of equal-width bins on ``[r_min, r_max]``, explicit edges, or an object with
    ``edges(r_min, r_max)`` (a bin width); a bin of fewer than ``min_count`` grains is merged with its
    neighbours (``sparse="merge"``, every grain used) or dropped (``"drop"``), see
    :func:`~oddgrowth.analysis.data.profiles.radial_profile`.  ``growth``: the data's growth field (:func:`growth_of`),
    recorded with the profile; ``r_min`` defaults to its domain's inner edge (``r_in`` of an inclusion, 0 otherwise).
    """
    if growth is not None and not isinstance(growth, GrowthField):
        raise TypeError(f"growth={growth!r} is not a GrowthField")
    if r_min is None and growth is not None and growth.inner_radius > 0:
        r_min = growth.inner_radius  # the inclusion's own disks are not data of the annulus
    if isinstance(bootstrap, bool) or int(bootstrap) != bootstrap or bootstrap < 0 or bootstrap == 1:
        raise ValueError(f"bootstrap={bootstrap!r} must be 0 (naive errors) or an integer >= 2")
    for name, value in (("r_out", r_out), ("r_min", r_min), ("r_max", r_max), ("R", R)):
        if value is not None:  # booleans, complex numbers and strings are refused, not read as numbers
            validate.real_scalar(name, value, finite=False)
    center = validate.real_array("center", center)
    if not hasattr(bins, "edges") and np.ndim(bins) > 0:
        bins = validate.real_array("bins", bins)
    particles = radial_components(data.positions_before, data.positions_after, center, r_out)
    grain = grain_diameter(data)
    try:
        lo, hi, _ = radial_range(r_out, r_min=r_min, r_max=r_max, grain=grain, n_particles=particles.r.size)
    except ValueError as exc:
        raise ValueError(f"{data.source}: {exc}") from None
    if hasattr(bins, "edges"):  # a bin width, resolved now that the range is known
        edges = bins.edges(lo, hi)
    elif np.ndim(bins) == 0:
        if isinstance(bins, bool) or int(bins) != bins or int(bins) < 1:
            raise ValueError(f"bins={bins!r} must be an integer >= 1 or an increasing list of edges")
        edges = np.linspace(lo, hi, int(bins) + 1)
        if not np.all(np.diff(edges) > 0):  # a range so narrow that float64 has no room for the edges
            raise ValueError(f"{data.source}: [r_min={lo:g}, r_max={hi:g}] is too narrow for {int(bins)} bins")
    else:
        edges = bins
    try:
        profile = radial_profile(particles, r_out, bins=edges, min_count=min_count, sparse=sparse)
    except ValueError as exc:
        raise ValueError(f"{data.source}: {exc} in [r_min={lo:g}, r_max={hi:g}]") from None
    reps = None
    if bootstrap:
        reps = sector_bootstrap(particles, profile, n_boot=int(bootstrap), n_sectors=n_sectors,
                                rng=np.random.default_rng(seed))
        sd = reps.std(axis=0, ddof=1)
        sigma_r, sigma_t = np.maximum(sd[0], profile.se_r), np.maximum(sd[1], profile.se_theta)
        method = (f"sector bootstrap ({int(bootstrap)} replicates, {n_sectors} sectors on {SECTOR_ROTATIONS} rotations "
                  "of the grid anchored to the particle positions), floored at naive")
    else:
        sigma_r, sigma_t = profile.se_r.copy(), profile.se_theta.copy()
        method = "naive (grains treated as independent)"
    floor = np.finfo(float).tiny
    if np.any(sigma_r <= floor) or np.any(sigma_t <= floor):
        raise ValueError(f"{data.source}: a bin has zero spread of displacements; errors cannot be estimated")
    tangential = tangential_amplitude(particles, profile, r_out, n_sectors=n_sectors)
    magnitude = tangential_magnitude(particles, profile, r_out, n_sectors=n_sectors)
    linearity = _growth_to_overlap(data, r_out, center)
    return ProfiledSample(data.source, profile, sigma_r, sigma_t, method, replicates=reps, R=R, r_out=float(r_out),
                          center=np.asarray(center, dtype=float), grain_diameter=grain, r_min=lo, r_max=hi,
                          tangential=tangential, n_unmatched=int(getattr(data, "n_unmatched", 0)), growth=growth,
                          tangential_magnitude=magnitude, growth_to_overlap=linearity)


def _growth_to_overlap(data: DisplacementData, r_out: float, center) -> dict | None:
    """The measured growth-to-overlap ratio (:func:`~oddgrowth.analysis.data.linearity.measured_growth_to_overlap`)
    when the data give the radii before and after growth, else None (a packing without contacts: None too)."""
    before, after = data.meta.get("radii_before"), data.meta.get("radii_after")
    if before is None or after is None or np.shape(before) != np.shape(after) \
            or np.shape(before) != (data.positions_before.shape[0],):
        return None
    try:
        return measured_growth_to_overlap(data.positions_before, before, after, r_out, center)
    except ValueError:
        return None


def _summary(fit: FitResult) -> dict:
    """A per-sample fit in brief: the preferred model (the single fit's rule), its chirality test and warnings,
    and each model's main parameters and flags."""
    def block(m, keys):
        return {"params": {k: float(m.params[k]) for k in keys if k in m.params},
                "stderr": {k: float(m.stderr[k]) for k in keys if k in m.stderr},
                "chi2_dof": float(m.chi2_dof), "converged": bool(m.converged), "flags": list(m.flags)}
    c = fit.chirality
    return {"model": fit.model, "warnings": list(fit.warnings),
            "chirality": {k: c.get(k) for k in ("p_value", "min_possible_p", "n_null", "chiral", "calibrated")},
            "elastic": block(fit.elastic, ("nu", *_DELTA)),
            "even": block(fit.even, ("kappa_e", "nu", "kappa_r_out2", *_DELTA)),
            "odd": block(fit.odd, ("kappa_e", "kappa_o", "nu", "kappa", "theta", "kappa_r_out2", *_DELTA))}


#: The inclusion's fitted amplitude in a per-sample summary (absent for fields with a body force).
_DELTA = ("delta", "delta_ratio")


@dataclass(frozen=True)
class DataFit:
    """Joint fit of one or more samples, with per-sample fits and the ensemble test for several."""

    joint: FitResult
    samples: list
    per_sample: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    ensemble: dict = field(default_factory=dict)
    signal: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        out = self.joint.to_dict()
        out["n_particles"] = int(sum(s.profile.n_particles for s in self.samples))
        out["n_bins"] = int(sum(s.profile.n_bins for s in self.samples))
        in_range = sum(s.profile.n_in_range for s in self.samples)
        out["n_used"] = int(sum(s.profile.n_used for s in self.samples))
        # the fraction of the grains in [r_min, r_max] that no bin uses (sparse bins dropped; 0 by default)
        out["dropped_fraction"] = 1.0 - out["n_used"] / in_range if in_range > 0 else 0.0
        out["n_samples"] = len(self.samples)
        out["sigma_method"] = self.samples[0].sigma_method
        out["warnings"] = list(dict.fromkeys(self.warnings))
        out["samples"] = [
            {"source": s.source, "n_particles": s.profile.n_particles, "n_outside": s.profile.n_outside,
             "n_bins": s.profile.n_bins, "n_dropped_bins": s.profile.n_dropped_bins,
             "n_merged_bins": s.profile.n_merged_bins, "n_in_range": s.profile.n_in_range,
             "n_used": s.profile.n_used, "dropped_fraction": s.profile.dropped_fraction, "R": s.R, "r_out": s.r_out,
             "center": None if s.center is None else [float(c) for c in s.center],
             "grain_diameter": s.grain_diameter, "r_min": s.r_min, "r_max": s.r_max,
             "n_unmatched": s.n_unmatched, "tangential": dict(s.tangential),
             "tangential_magnitude": dict(s.tangential_magnitude), "growth_to_overlap": s.growth_to_overlap,
             **({"fit": info} if info else {})}
            for s, info in zip(self.samples, self.per_sample or [None] * len(self.samples))
        ]
        if self.ensemble:
            out["ensemble"] = self.ensemble
        if self.signal:
            out["signal"] = self.signal
        return out


#: Warning for a chiral-looking single packing.  Numbers: docs/reproduce_quick/sweep.csv (the
#: ``handedness`` column of ``oddgrowth reproduce --quick``, REPRODUCTION.md).
ONE_PACKING_CHIRALITY = (
    "one packing: its chirality test and handedness describe this packing's frozen disorder, not a preferred "
    "handedness of the material (mirror symmetry gives independent packings random handedness, and the sector "
    "bootstrap underestimates the packing-to-packing scatter: 8 of 18 N = 2000 packings of the quick "
    "reproduction had a significant handedness, 4 positive and 4 negative); fit several independent packings "
    "together for the ensemble sign-flip test")


def fit_datasets(datasets, *, R=None, r_out=None, center=None, bins=DEFAULT_BINS, bootstrap: int = DEFAULT_BOOTSTRAP,
                 n_sectors: int = DEFAULT_SECTORS, min_count: int = MIN_BIN_COUNT, seed: int = 0, r_min=None,
                 r_max=None, refits: int = N_REFITS, null_replicates: int = N_NULL, per_sample: bool = True,
                 wall: str = "clamped", source: str = "leading", null_search=NULL_SEARCH,
                 workers: int = 1, local_null_nfev: int = LOCAL_NULL_NFEV, growth=None,
                 sparse: str = "merge", rattlers: str = "keep") -> DataFit:
    """Fit the elastic, even and odd models to one or several datasets (each with its own scene).

    Parameters
    ----------
    datasets : sequence of DisplacementData
    R, r_out, center : optional
        Override what the files give (each file must otherwise give them); applied to every dataset.
    bins, bootstrap, n_sectors, min_count, seed, r_min, r_max, sparse
        See :func:`profile_data`; replicate ``k`` of sample ``i`` uses seed ``seed + i``.
    refits, null_replicates, null_search, workers, local_null_nfev
        See :func:`~oddgrowth.analysis.fit.fit_profiles.fit_samples`.
    per_sample : bool
        For several datasets, also fit each alone (its summary goes to ``samples[i].fit``).
    wall, source : str
        The scene model of the fit (see :func:`~oddgrowth.analysis.fit.fit_profiles.fit_samples`).
    growth : GrowthField or mapping, optional
        The growth field, or parameters overriding each file's (:func:`growth_of`, with ``R``); each dataset is
        fitted with its own field (:mod:`~oddgrowth.analysis.fit.fields`; :data:`NOT_FITTED` is refused).
    rattlers : {"keep", "drop"}
        ``drop``: leave out each dataset's rattlers before growth
        (:func:`~oddgrowth.analysis.data.linearity.without_rattlers`; needs the grains' radii).
    """
    from ..data.linearity import without_rattlers
    from ..defaults import RATTLER_CHOICES

    if rattlers not in RATTLER_CHOICES:
        raise ValueError(f"rattlers={rattlers!r} must be one of {', '.join(RATTLER_CHOICES)}")
    datasets = list(datasets)
    if not datasets:
        raise ValueError("no input data")
    if growth is None:  # each file's field; R (if given) is its sphere radius, checked by scene_of as ever
        fields = [d.growth for d in datasets]
        for d in datasets:
            fittable(d, d.growth)
        scenes = [scene_of(d, R=R, r_out=r_out, center=center, need_R=_needs_R(d.growth))
                  for d in datasets]
        if R is not None:  # the sphere radius given beside the files' spheres
            fields = [growth_of(d, R=R) for d in datasets]
    else:  # the override: each dataset's sphere radius is its field's (R, if given, went into it)
        fields = [growth_of(d, growth=growth, R=R) for d in datasets]
        for d, g in zip(datasets, fields):
            fittable(d, g)
        scenes = [scene_of(d, R=None if g is None else g.params().get("R"), r_out=r_out, center=center,
                           need_R=_needs_R(g)) for d, g in zip(datasets, fields)]
    if rattlers == "drop":
        datasets = [without_rattlers(d, ri, c) for d, (_Ri, ri, c) in zip(datasets, scenes)]
    refuse_repeated_packings(datasets, scenes)
    profiled = [profile_data(d, r_out=ri, center=c, bins=bins, bootstrap=bootstrap, n_sectors=n_sectors,
                             min_count=min_count, seed=seed + i, r_min=r_min, r_max=r_max, R=Ri, sparse=sparse,
                             growth=None if _needs_R(g) else g)
                for i, (d, g, (Ri, ri, c)) in enumerate(zip(datasets, fields, scenes))]
    warnings = [w for d in datasets for w in getattr(d, "warnings", ())]  # the readers' counted data loss
    warnings += _large_displacement_warnings(datasets, scenes)
    warnings += _unjammed_warnings(datasets, scenes)
    for p in profiled:
        g = p.growth_to_overlap
        if g is not None and not g["linear"]:
            warnings.append(f"{p.source}: the growth changes radii by up to {g['ratio_max']:.2g} mean contact overlaps "
                            f"(rms {g['ratio_rms']:.2g}): contacts open and close, the packing rearranges, and the "
                            "linear theory describes this response only approximately")
        if p.profile.n_outside:
            warnings.append(f"{p.source}: {p.profile.n_outside} particles beyond r_out={p.r_out:g} dropped")
        if p.profile.n_dropped_bins:
            warnings.append(f"{p.source}: {p.profile.n_dropped_bins} bins with fewer than {min_count} particles "
                            f"dropped ({p.profile.dropped_fraction:.0%} of the grains in [r_min, r_max] unused)")
    if not bootstrap:
        warnings.append("errors are naive (grains independent): too small for correlated displacements; "
                        "use bootstrap > 0 for model selection")
    ensemble = {}
    if len(profiled) > 1:
        ensemble = ensemble_test([p.tangential["amplitude"] for p in profiled],
                                 [p.tangential["handedness"] for p in profiled], seed=seed)
        ensemble["tangential_magnitude"] = combine_magnitudes([p.tangential_magnitude for p in profiled])
        if ensemble["n_plus"] and ensemble["n_minus"]:
            warnings.append(f"ensemble: samples disagree on handedness ({ensemble['n_plus']} positive, "
                            f"{ensemble['n_minus']} negative); a joint theta averages them")
    try:
        joint = fit_samples([p.as_sample() for p in profiled], refits=refits, null_replicates=null_replicates,
                            ensemble=ensemble or None, seed=seed, wall=wall, source=source,
                            null_search=null_search, workers=workers, local_null_nfev=local_null_nfev)
    except ValueError as exc:  # e.g. too few bins: name the input(s)
        raise ValueError(f"{' + '.join(p.source for p in profiled)}: {exc}") from None
    warnings += joint.warnings
    if len(profiled) == 1 and (joint.chirality["chiral"] or profiled[0].tangential["handedness"]):
        warnings.append(ONE_PACKING_CHIRALITY)
    signal = signal_test(profiled, joint)
    if not signal["detected"]:
        warnings.insert(0, f"no signal: the profiles are consistent with zero displacement (chi2 improvement "
                           f"{signal['delta_chi2']:.3g} over the zero field, p = {signal['p_value']:.2g}); the "
                           "fitted parameters and their errors are meaningless")
    if not joint.odd.converged:
        warnings.append("the odd-model fit did not converge: its parameters are not a clean result")
    summaries = []
    if len(profiled) > 1 and per_sample:
        # each sample as its single fit sees it (the same bootstrap seed, errors, null replicates and rule), so
        # samples[i].fit is what fitting that file alone with the same options reports
        alone = [p if i == 0 else profile_data(d, r_out=ri, center=c, bins=bins, bootstrap=bootstrap,
                                               n_sectors=n_sectors, min_count=min_count, seed=seed, r_min=r_min,
                                               r_max=r_max, R=Ri, sparse=sparse,
                                               growth=None if _needs_R(g) else g)
                 for i, (p, d, g, (Ri, ri, c)) in enumerate(zip(profiled, datasets, fields, scenes))]
        fits = [fit_samples([p.as_sample()], refits=refits, null_replicates=null_replicates, seed=seed, wall=wall,
                            source=source, null_search=null_search, workers=workers,
                            local_null_nfev=local_null_nfev) for p in alone]
        summaries = [_summary(f) for f in fits]
        for p, f in zip(profiled, fits):  # every flag a single fit raises is raised here too
            warnings += [f"sample {p.source} alone: {w}" for w in f.warnings]
    return DataFit(joint, profiled, summaries, list(dict.fromkeys(warnings)), ensemble, signal)


#: Two samples are the same packing when their sorted particle radii and displacement components agree to this
#: fraction of ``r_out`` (absolute): a copy written as text with 8 significant digits differs by ~1e-7 ``r_out``;
#: independent packings differ by a grain spacing (~``r_out / sqrt(N)``), and so do the growths of one jammed
#: packing by different fields (their displacements differ by the growth response itself).
SAME_PACKING_RTOL = 1e-6
#: ... and their positions' rotation-invariant chirality phase (see :func:`packing_fingerprint`) to this many
#: radians (a mirror image has the opposite phase, so it is never taken for a copy).
SAME_PACKING_PHASE = 1e-6


@dataclass(frozen=True)
class PackingFingerprint:
    """What identifies a packing in a fit, whatever its file, frame, origin or particle order.

    Made by :func:`packing_fingerprint`; :meth:`same_packing` compares two.
    """

    source: str
    r_out: float
    sorted_columns: np.ndarray
    phase: float

    def same_packing(self, other: PackingFingerprint) -> bool:
        """Whether ``other`` is this packing again (sorted columns within SAME_PACKING_RTOL r_out, phases alike)."""
        if self.sorted_columns.shape != other.sorted_columns.shape:
            return False
        scale = SAME_PACKING_RTOL * max(self.r_out, other.r_out)
        if not np.all(np.abs(self.sorted_columns - other.sorted_columns) <= scale):
            return False
        return abs(math.remainder(self.phase - other.phase, 2 * math.pi)) <= SAME_PACKING_PHASE


def packing_fingerprint(data: DisplacementData, *, r_out: float, center) -> PackingFingerprint:
    """The particles inside ``r_out`` as the fit sees them, up to rotation about ``center``, translation and order.

    ``sorted_columns`` (``[3, n]``) are the sorted distances ``r`` from the centre and the sorted ``d_r`` and
    ``d_theta`` (each sorted on its own, so that a copy whose values differ by rounding still matches
    element by element); ``phase = arg(M_1^2 conj(M_2))``, ``M_k = sum_j exp(i k theta_j)`` of the positions
    before growth, is unchanged by a rotation and negated by a mirror image.  So a rotated, translated,
    reordered or re-exported copy has the fingerprint of the original, and a mirror image (``d_theta`` and the
    phase negated) has not, unless both its ``d_theta`` values and its positions are mirror-symmetric.
    """
    particles = radial_components(data.positions_before, data.positions_after, center, r_out)
    columns = np.sort(np.stack([particles.r, particles.d_r, particles.d_theta]), axis=1)
    m1 = np.sum(np.exp(1j * particles.angle))
    m2 = np.sum(np.exp(2j * particles.angle))
    return PackingFingerprint(data.source, float(r_out), columns, float(np.angle(m1 * m1 * np.conj(m2))))


def refuse_repeated_packings(datasets, scenes) -> None:
    """Refuse (``ValueError``) a list of samples that holds one packing twice, under any name (module docstring).

    ``scenes``: each dataset's ``(R, r_out, center)``.  The same packing given twice is not two independent
    samples: it would count twice in the joint fit and in the ensemble's sign-flip test (six copies of one
    handed packing reach p = 0.031, "chiral").  Mirror images are different packings and are accepted.
    """
    prints: list[PackingFingerprint] = []
    for data, (_, r_out, center) in zip(datasets, scenes):
        mine = packing_fingerprint(data, r_out=r_out, center=center)
        for earlier in prints:
            if mine.same_packing(earlier):
                raise ValueError(f"{mine.source}: the same packing as {earlier.source} (the same particle radii and "
                                 "displacements about the centre, up to rotation, translation, particle order and "
                                 f"{SAME_PACKING_RTOL:g} r_out); an ensemble needs independent packings: "
                                 "give each once")
        prints.append(mine)


#: p-value below which the best model's improvement over the zero field counts as a detected signal
#: (3 sigma, one-sided): pure noise must not be reported as a fit.
SIGNAL_P_VALUE = 0.0027
#: median |d| / r_out above which the displacements are not small (the theory is linear).
LARGE_DISPLACEMENT = 0.05


def signal_test(profiled, joint: FitResult) -> dict:
    """Is there a growth response at all? The best model's chi2 against that of ``d = 0``.

    Under pure noise the odd model (3 parameters) improves on the zero field by ``chi2(3)``; a
    detected signal needs ``p < SIGNAL_P_VALUE``. Returns ``{delta_chi2, p_value, detected, test}``.

    The errors are the fit's (bootstrap or naive), so correlated noise is judged with the same
    errors as the fit itself.
    """
    from scipy.stats import chi2 as chi2_dist

    zero = float(sum(np.sum((p.profile.d_r / p.sigma_r) ** 2) + np.sum((p.profile.d_theta / p.sigma_theta) ** 2)
                     for p in profiled))
    best = min(joint.elastic.chi2, joint.even.chi2, joint.odd.chi2)
    delta = max(zero - best, 0.0)
    p_value = float(chi2_dist.sf(delta, 3))
    return {"delta_chi2": delta, "p_value": p_value, "detected": bool(p_value < SIGNAL_P_VALUE),
            "test": "chi2 of the best model against the zero field, chi2(3) reference"}


#: Above this fraction of grains held by fewer than 3 contacts after growth, the packing lost its contact network on
#: growth.  On the 38 runs of docs/paper_protocol/protocols.md (N = 2000, P = 2 and 0.005, three protocols) the jammed
#: ones have 0.6-6.3 %, the ones that lost every contact 99.7-100 %, and one energy-minimised packing left at 5e-4
#: of its pressure (below what f_tol resolves) 19 %: 0.15 flags exactly the runs whose pressure says unjammed.
UNJAMMED_RATTLER_FRACTION = 0.15


def _unjammed_warnings(datasets, scenes) -> list:
    """A line for each dataset whose packing after growth is no longer jammed (more than
    :data:`UNJAMMED_RATTLER_FRACTION` of its grains are rattlers), found from the radii after growth the file gives;
    nothing for a file without them."""
    out = []
    for d, (_R, r_out, c) in zip(datasets, scenes, strict=True):
        after = d.meta.get("radii_after")
        if after is None or np.shape(after) != (d.positions_after.shape[0],):
            continue
        fraction = float(np.mean(find_rattlers(d.positions_after, after, r_out, c)))
        if fraction > UNJAMMED_RATTLER_FRACTION:
            out.append(f"{d.source}: {fraction:.0%} of the grains are held by fewer than 3 contacts after growth (a "
                       "jammed packing has a few per cent): the packing unjammed on growth, and its displacements "
                       "are a rearrangement, not an elastic response")
    return out


def _large_displacement_warnings(datasets, scenes) -> list:
    out = []
    for d, (_R, r_out, _c) in zip(datasets, scenes):
        step = np.hypot(*(np.asarray(d.positions_after) - np.asarray(d.positions_before)).T)
        median = float(np.median(step)) if step.size else 0.0
        if median > LARGE_DISPLACEMENT * r_out:
            out.append(f"{d.source}: displacements are not small (median |d| = {median:.3g} = "
                       f"{median / r_out:.2g} r_out): the linear theory does not apply")
    return out


def model_curves(fit: DataFit, n: int = 300) -> dict:
    """The fitted models on ``n`` radii over ``[0, r_out]`` of the first sample (for plots).

    Returns ``{"r": [n], "elastic": (d_r, d_theta), "even": ..., "odd": ...}``.
    """
    from ...numerics.bessel_solution import displacement

    R, r_out = fit.joint.R, fit.joint.r_out
    field = fit.samples[0].growth if fit.samples else None
    scene = {"R": R} if _needs_R(field) else {"growth": field}
    r = np.linspace(0.0, r_out, n)
    out = {"r": r}
    for name in ("elastic", "even", "odd"):
        m = getattr(fit.joint, name).params
        kappa = m.get("kappa", 0.0)
        out[name] = displacement(r, kappa=kappa, theta=m.get("theta", 0.0) if kappa else 0.0, nu=m["nu"],
                                 r_out=r_out, **scene)
    return out
