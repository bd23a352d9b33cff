"""The fits of a sweep as library calls: the options every fit gets, and the documents of a fit and of a profile.

:class:`FitOptions` holds what ``oddgrowth fit`` can be told about a run file (the scene overrides, the binning and
errors, the chirality test's null replicates, the model's wall and source, ...), as the keyword arguments of
:func:`~oddgrowth.analysis.fit.datasets.fit_datasets`, each defaulting to the library's default
(:mod:`oddgrowth.analysis.defaults`).  :func:`fit_document` is the document ``oddgrowth fit --json`` prints for the
same inputs and options (``fit_datasets(...).to_dict()``); :func:`profile_document` the binned profile of one run,
as ``oddgrowth profile --json`` has it.  A sweep's workers call them (:mod:`.worker`); the command line parses its
flags into a :class:`FitOptions` and prints the same documents.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields, replace
from typing import Any

from ...analysis.defaults import (
    DEFAULT_BINS,
    DEFAULT_BOOTSTRAP,
    MAX_BINS,
    MAX_BOOTSTRAP,
    MAX_REPLICATES,
    MAX_SEED,
    N_NULL,
    N_REFITS,
    RATTLER_CHOICES,
)

__all__ = [
    "MAX_BINS",
    "MAX_BOOTSTRAP",
    "MAX_REPLICATES",
    "SOURCES",
    "WALLS",
    "FitOptions",
    "fit_document",
    "profile_document",
]

#: The model's container wall (clamped: d(r_out) = 0, the paper; sliding: frictionless) and its growth source.
WALLS = ("clamped", "sliding")
SOURCES = ("leading", "exact")


class BinWidth(float):
    """A bin width (length), as opposed to a bin count; resolved to edges once ``r_out`` is known."""

    def edges(self, r_min: float, r_max: float):
        import numpy as np

        n_float = np.ceil((r_max - r_min) / self - 1e-12)
        if not n_float <= MAX_BINS:
            raise ValueError(f"bin_width={float(self)!r} gives {n_float:.3g} bins on [{r_min:g}, {r_max:g}]; "
                             f"at most {MAX_BINS} bins (a width >= {(r_max - r_min) / MAX_BINS:.3g})")
        n = max(int(n_float), 1)
        return np.append(r_min + np.arange(n) * float(self), r_max)


def _integer(name: str, value, lowest: int, highest: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lowest <= value <= highest:
        raise ValueError(f"{name}={value!r} must be an integer in [{lowest}, {highest}]")
    return int(value)


def _length(name: str, value, *, positive: bool) -> float | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not (value > 0 if positive else value >= 0):
        raise ValueError(f"{name}={value!r} must be a finite number {'> 0' if positive else '>= 0'}")
    return float(value)


@dataclass(frozen=True)
class FitOptions:
    """The options of every fit of a sweep (the keyword arguments of
    :func:`~oddgrowth.analysis.fit.datasets.fit_datasets`; None: the file's value or the library's choice).

    ``bins``: equal-width radial bins, or ``bin_width`` (a length) instead; ``bootstrap``: sector-bootstrap
    replicates (0: naive errors); ``seed``: of the bootstrap; ``R``, ``r_out``, ``center``: override the file's
    scene; ``r_min``, ``r_max``: the fitted radial range; ``growth``: override of the file's growth field
    (:func:`~oddgrowth.analysis.fit.datasets.growth_of`); ``null_replicates``, ``refits``: the chirality test's
    calibration and the refits of an optimum next to a resonance; ``wall``, ``source``: the model's wall and
    growth source; ``workers``: processes refitting the null replicates (the result does not depend on it);
    ``rattlers``: ``keep`` or ``drop`` the rattlers before growth
    (:func:`~oddgrowth.analysis.data.linearity.without_rattlers`).
    Checked once: ``ValueError`` naming the field.

    >>> FitOptions(null_replicates=39).changed()
    {'null_replicates': 39}
    >>> FitOptions(bins=0)
    Traceback (most recent call last):
    ...
    ValueError: bins=0 must be an integer in [1, 10000]
    """

    bins: int = DEFAULT_BINS
    bin_width: float | None = None
    bootstrap: int = DEFAULT_BOOTSTRAP
    seed: int = 0
    R: float | None = None
    r_out: float | None = None
    center: tuple[float, float] | None = None
    r_min: float | None = None
    r_max: float | None = None
    growth: dict | None = None
    null_replicates: int = N_NULL
    refits: int = N_REFITS
    wall: str = "clamped"
    source: str = "leading"
    workers: int = 1
    rattlers: str = "keep"

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "bins", _integer("bins", self.bins, 1, MAX_BINS))
        set_(self, "bin_width", _length("bin_width", self.bin_width, positive=True))
        set_(self, "bootstrap", _integer("bootstrap", self.bootstrap, 0, MAX_BOOTSTRAP))
        if self.bootstrap == 1:
            raise ValueError("bootstrap=1 must be 0 (naive errors) or >= 2")
        set_(self, "seed", _integer("seed", self.seed, 0, MAX_SEED))
        for name in ("R", "r_out", "r_max"):
            set_(self, name, _length(name, getattr(self, name), positive=True))
        set_(self, "r_min", _length("r_min", self.r_min, positive=False))
        if self.r_min is not None and self.r_max is not None and not self.r_min < self.r_max:
            raise ValueError(f"r_min={self.r_min} must be < r_max={self.r_max}")
        if self.center is not None:
            center = tuple(self.center)
            if len(center) != 2 or not all(isinstance(x, (int, float)) and math.isfinite(x) for x in center):
                raise ValueError(f"center={self.center!r} must be two finite numbers (x, y)")
            set_(self, "center", tuple(float(x) for x in center))
        if self.growth is not None and not isinstance(self.growth, dict):
            raise TypeError(f"growth={self.growth!r} must be a dict of the field's name and parameters")
        set_(self, "null_replicates", _integer("null_replicates", self.null_replicates, 0, MAX_REPLICATES))
        set_(self, "refits", _integer("refits", self.refits, 0, MAX_REPLICATES))
        if self.wall not in WALLS:
            raise ValueError(f"wall={self.wall!r} must be one of {', '.join(WALLS)}")
        if self.source not in SOURCES:
            raise ValueError(f"source={self.source!r} must be one of {', '.join(SOURCES)}")
        if self.rattlers not in RATTLER_CHOICES:
            raise ValueError(f"rattlers={self.rattlers!r} must be one of {', '.join(RATTLER_CHOICES)}")
        set_(self, "workers", _integer("workers", self.workers, 1, os.cpu_count() or 1))

    def changed(self) -> dict:
        """The options that differ from their defaults, as JSON values (a fit record's identity)."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value != f.default:
                out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    def to_dict(self) -> dict:
        """Every option as JSON values (:meth:`from_dict` reads it back)."""
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, doc: dict) -> FitOptions:
        return cls(**doc)

    def with_binning(self, *, bins: int | None = None, bootstrap: int | None = None) -> FitOptions:
        """These options with ``bins``/``bootstrap`` where given (a sweep's own, under the fit options)."""
        changes: dict[str, Any] = {k: v for k, v in (("bins", bins), ("bootstrap", bootstrap)) if v is not None}
        return replace(self, **changes) if changes else self

    def fit_kwargs(self) -> dict:
        """The keyword arguments of :func:`~oddgrowth.analysis.fit.datasets.fit_datasets`."""
        bins: Any = BinWidth(self.bin_width) if self.bin_width is not None else self.bins
        return {"R": self.R, "r_out": self.r_out, "center": None if self.center is None else list(self.center),
                "bins": bins, "bootstrap": self.bootstrap, "seed": self.seed, "r_min": self.r_min,
                "r_max": self.r_max, "refits": self.refits, "null_replicates": self.null_replicates,
                "wall": self.wall, "source": self.source, "workers": self.workers, "growth": self.growth,
                "rattlers": self.rattlers}


def fit_document(inputs: Sequence[str], options: FitOptions | None = None) -> dict:
    """The fit of the run files ``inputs`` together (one: a run's fit; several: an ensemble), as the document
    ``oddgrowth fit --json`` prints (:meth:`~oddgrowth.analysis.fit.datasets.DataFit.to_dict`).

    Raises what the readers and the fitter raise (``ValueError`` naming the file or the option).
    """
    from ...analysis.data.readers import read_displacements
    from ...analysis.fit.datasets import check_fittable_override, fit_datasets

    options = options or FitOptions()
    check_fittable_override(options.growth)
    datasets = [read_displacements(path) for path in inputs]
    if datasets and options.growth is None and all(d.growth is not None and not d.growth.coherent_response
                                                   for d in datasets):
        return _profiles_only(datasets, options)
    return fit_datasets(datasets, **options.fit_kwargs()).to_dict()


def _profiles_only(datasets, options: FitOptions) -> dict:
    """The "fit" of runs grown by a field no material responds to (uniform growth): no model, the profiles with
    their tangential magnitude tests and, for several runs, the tests' combination (the null of the chirality
    rule, :func:`~oddgrowth.experiments.claims.uniform_null_rows`)."""
    from ...analysis.fit.datasets import profile_data, scene_of
    from ...analysis.fit.tangential import combine_magnitudes

    kw = options.fit_kwargs()
    samples = []
    for data in datasets:
        _, r_out, center = scene_of(data, r_out=options.r_out, center=options.center, need_R=False)
        samples.append(profile_data(data, r_out=r_out, center=center, bins=kw["bins"], bootstrap=options.bootstrap,
                                    seed=options.seed, r_min=options.r_min, r_max=options.r_max,
                                    growth=data.growth).to_dict())
    doc: dict[str, Any] = {"model": "none", "samples": samples,
                           "warnings": [f"{datasets[0].growth.describe()}: no material responds to this growth "
                                        "coherently (the model's displacement is 0): profiles and their tangential "
                                        "magnitude tests only"]}
    if len(samples) > 1:
        doc["ensemble"] = {"tangential_magnitude": combine_magnitudes([s["tangential_magnitude"] for s in samples])}
    return doc


def profile_document(path: str, bins: int | None = None, bootstrap: int | None = None) -> dict:
    """The binned profile of one run, as ``oddgrowth profile --json`` gives it (in process: cheap), in a record:
    ``{"ok": True, "document": {"samples": [...]}}``, or ``{"ok": False, "error": ...}`` (a profile is an extra
    for the figures: recorded, never stopping the sweep)."""
    from ...analysis.data.readers import read_displacements
    from ...analysis.fit.datasets import profile_data, scene_of

    options: dict[str, Any] = {k: v for k, v in (("bins", bins), ("bootstrap", bootstrap)) if v is not None}
    try:
        data = read_displacements(path)
        _, r_out, center = scene_of(data, need_R=False)
        sample = profile_data(data, r_out=r_out, center=center, seed=0, growth=data.growth, **options)
    except Exception as exc:  # a profile is an extra for the figures: record, never stop the sweep
        return {"ok": False, "error": f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"}
    return {"ok": True, "document": {"samples": [sample.to_dict()]}}
