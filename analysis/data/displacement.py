"""Particle displacement data, as every reader returns it and the profile and fit steps consume it.

Besides the matched positions, a :class:`DisplacementData` says what did not make it in:
``n_unmatched`` counts the particles the reader had to leave out because they have no partner in
the other frame (a tracking CSV), and ``warnings`` holds one human-readable line per such loss
(each starting with the file name), for the pipeline to print. Nothing is dropped silently.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ...theory import validate
from ...theory.growth import GrowthField, Sphere, field_from_dict

__all__ = ["MAX_COORDINATE", "DisplacementData"]

#: Largest accepted |coordinate| (file length unit). Differences, squares and sums of squares of
#: coordinates up to this size stay far below the float64 overflow at 1.8e308, so no later step
#: meets an inf; real data are many orders of magnitude smaller.
MAX_COORDINATE = 1e100


@dataclass(frozen=True)
class DisplacementData:
    """Matched particle positions before and after growth.

    Attributes
    ----------
    source : str
        Where the data came from (file name(s)), used in error messages.
    positions_before, positions_after : ndarray, shape [n, 2]
        Matched positions (same particle in the same row), finite.
    ids : ndarray of int64, shape [n], or None
        Particle ids, exact integers (never floats: 2**53 and 2**53 + 1 stay distinct).
    center : ndarray, shape [2], or None
        Growth centre, if the file says (NPZ ``center``, LAMMPS box centre).
    r_out, R : float or None
        Disk (container) radius and sphere radius, if the file says.  ``R`` is the radius of a sphere field
        (set whenever ``growth`` is a field with a sphere radius, None otherwise).
    growth : GrowthField or None
        The growth field the data were grown by, if the file says (NPZ ``growth_json``), without its disk
        (``r_out`` places it: ``growth.on_disk(r_out)``); given ``R`` and no field, the paper's sphere
        ``Sphere(R)`` (the rule for every reader and every file written before growth fields existed).  A
        field given with ``r_out`` is kept without it.
    meta : dict
        Anything else the reader found (e.g. NPZ scalars), for provenance only.
    n_unmatched : int
        Particles the reader left out because they are missing from one of the two frames
        (tracking CSV: rows of either frame without a partner); 0 when nothing was left out.
    warnings : tuple of str
        One line per loss or doubt the reader noticed, each starting with ``source``
        (e.g. ``"tracks.csv: 1000 of 3000 particles of frame 0 are missing from frame 1 ..."``);
        empty when there is nothing to say.

    Examples
    --------
    >>> import numpy as np
    >>> data = DisplacementData("run.csv", np.zeros((2, 2)), [[0.1, 0.0], [0.0, 0.2]], ids=[4, 9])
    >>> data.n, data.n_unmatched, data.warnings, data.growth
    (2, 0, (), None)
    >>> DisplacementData("run.npz", np.zeros((1, 2)), np.zeros((1, 2)), R=450.0).growth
    Sphere(R=450.0, amplitude=1.0)
    """

    source: str
    positions_before: np.ndarray
    positions_after: np.ndarray
    ids: np.ndarray | None = None
    center: np.ndarray | None = None
    r_out: float | None = None
    R: float | None = None
    meta: dict = field(default_factory=dict)
    n_unmatched: int = 0
    warnings: tuple[str, ...] = ()
    growth: GrowthField | None = None

    def __post_init__(self):
        try:  # complex, boolean, string, structured or masked coordinates are refused, not misread
            before = validate.real_array("positions_before", self.positions_before)
            after = validate.real_array("positions_after", self.positions_after)
            center = None if self.center is None else validate.real_array("center", self.center)
            for name in ("r_out", "R"):
                if getattr(self, name) is not None:
                    validate.real_scalar(name, getattr(self, name), finite=False)
        except TypeError as exc:
            raise TypeError(f"{self.source}: {exc}") from None
        for name, arr in (("positions_before", before), ("positions_after", after)):
            if arr.ndim != 2 or arr.shape[1] != 2:
                raise ValueError(f"{self.source}: {name} has shape {arr.shape}, expected [n, 2]")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{self.source}: {name} contains NaN or inf")
            largest = max(float(arr.max()), -float(arr.min())) if arr.size else 0.0  # no copy of the array
            if largest > MAX_COORDINATE:
                raise ValueError(f"{self.source}: {name} has a coordinate of magnitude {largest:.3g}, "
                                 f"beyond the limit {MAX_COORDINATE:g}")
        if before.shape != after.shape:
            raise ValueError(f"{self.source}: {before.shape[0]} particles before but {after.shape[0]} after")
        if self.ids is not None:
            ids = np.asarray(self.ids)
            if ids.dtype.kind not in "iu" and ids.size:
                raise ValueError(f"{self.source}: ids has dtype {ids.dtype}, expected integers")
            if ids.dtype.kind == "u" and ids.size and ids.max() > np.iinfo(np.int64).max:
                raise ValueError(f"{self.source}: ids beyond the 64-bit signed integer range")
            ids = ids.astype(np.int64)
            if ids.shape != (before.shape[0],):
                raise ValueError(f"{self.source}: ids has shape {ids.shape}, expected [{before.shape[0]}]")
            if np.unique(ids).size != ids.size:
                raise ValueError(f"{self.source}: duplicate particle ids")
            object.__setattr__(self, "ids", ids)
        if self.center is not None:
            center = center.reshape(-1)
            if center.shape != (2,) or not np.all(np.isfinite(center)):
                raise ValueError(f"{self.source}: center={self.center!r} is not two finite numbers")
            if np.max(np.abs(center)) > MAX_COORDINATE:
                raise ValueError(f"{self.source}: center={self.center!r} is beyond the limit {MAX_COORDINATE:g}")
            object.__setattr__(self, "center", center)
        for name in ("r_out", "R"):
            self._check_length(name)
        self._settle_growth()
        if isinstance(self.n_unmatched, bool) or not isinstance(self.n_unmatched, (int, np.integer)) \
                or self.n_unmatched < 0:
            raise ValueError(f"{self.source}: n_unmatched={self.n_unmatched!r} must be an integer >= 0")
        object.__setattr__(self, "n_unmatched", int(self.n_unmatched))
        notes = (self.warnings,) if isinstance(self.warnings, str) else tuple(self.warnings)
        if not all(isinstance(note, str) for note in notes):
            raise ValueError(f"{self.source}: warnings={self.warnings!r} must be strings")
        object.__setattr__(self, "warnings", notes)
        object.__setattr__(self, "positions_before", before)
        object.__setattr__(self, "positions_after", after)

    def _check_length(self, name: str) -> None:
        value = getattr(self, name)
        if value is not None:
            value = float(value)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{self.source}: {name}={value!r} must be a finite number > 0")
            if value > MAX_COORDINATE:
                raise ValueError(f"{self.source}: {name}={value!r} is beyond the limit {MAX_COORDINATE:g}")
            object.__setattr__(self, name, value)

    def _settle_growth(self) -> None:
        """``growth`` without its disk, and ``R`` and ``growth`` consistent (module docstring of the class)."""
        field = self.growth
        if field is None:
            if self.R is not None:
                object.__setattr__(self, "growth", Sphere(self.R))
            return
        if not isinstance(field, GrowthField):
            raise TypeError(f"{self.source}: growth={field!r} is not a GrowthField (oddgrowth.theory.growth)")
        if field.r_out is not None:  # the data's r_out places it; a field is a value of its parameters alone
            field = field_from_dict(field.to_dict())
        own_R = field.params().get("R")
        if self.R is not None and own_R is not None and float(own_R) != float(self.R):
            raise ValueError(f"{self.source}: R={self.R!r} differs from the R={own_R!r} of growth={field!r}")
        if self.R is not None and own_R is None:
            raise ValueError(f"{self.source}: R={self.R!r} is given but growth={field!r} has no sphere radius")
        object.__setattr__(self, "growth", field)
        if own_R is not None:
            object.__setattr__(self, "R", own_R)
            self._check_length("R")

    @property
    def n(self) -> int:
        return self.positions_before.shape[0]

    def mirrored(self) -> DisplacementData:
        """The mirror image: every position reflected through the horizontal line through ``center`` (``y -> 2 c_y
        - y``; ``y -> -y`` without a centre), all else kept.  By mirror symmetry it is an equally valid packing of
        the same material: its radial displacements are the same, its tangential ones change sign.

        Examples
        --------
        >>> d = DisplacementData("run.npz", [[1.0, 3.0]], [[1.5, 2.0]], center=[0.0, 2.0])
        >>> m = d.mirrored()
        >>> m.positions_before.tolist(), m.positions_after.tolist(), m.source
        ([[1.0, 1.0]], [[1.5, 2.0]], 'run.npz (mirror)')
        """
        from dataclasses import replace

        cy = 0.0 if self.center is None else float(self.center[1])

        def flip(xy: np.ndarray) -> np.ndarray:
            return np.column_stack([xy[:, 0], 2.0 * cy - xy[:, 1]])

        return replace(self, source=f"{self.source} (mirror)", positions_before=flip(self.positions_before),
                       positions_after=flip(self.positions_after), meta=dict(self.meta))
