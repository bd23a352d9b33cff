"""Particle displacement data, as every reader returns it and the profile and fit steps consume it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["DisplacementData"]


@dataclass(frozen=True)
class DisplacementData:
    """Matched particle positions before and after growth.

    Attributes
    ----------
    source : str
        Where the data came from (file name(s)), used in error messages.
    positions_before, positions_after : ndarray, shape [n, 2]
        Matched positions (same particle in the same row), finite.
    ids : ndarray of int, shape [n], or None
    center : ndarray, shape [2], or None
        Growth centre, if the file says (NPZ ``center``, LAMMPS box centre).
    r_out, R : float or None
        Disk (container) radius and sphere radius, if the file says.
    meta : dict
        Anything else the reader found (e.g. NPZ scalars), for provenance only.
    """

    source: str
    positions_before: np.ndarray
    positions_after: np.ndarray
    ids: np.ndarray | None = None
    center: np.ndarray | None = None
    r_out: float | None = None
    R: float | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        before = np.asarray(self.positions_before, dtype=float)
        after = np.asarray(self.positions_after, dtype=float)
        for name, arr in (("positions_before", before), ("positions_after", after)):
            if arr.ndim != 2 or arr.shape[1] != 2:
                raise ValueError(f"{self.source}: {name} has shape {arr.shape}, expected [n, 2]")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{self.source}: {name} contains NaN or inf")
        if before.shape != after.shape:
            raise ValueError(f"{self.source}: {before.shape[0]} particles before but {after.shape[0]} after")
        if self.ids is not None:
            ids = np.asarray(self.ids)
            if ids.shape != (before.shape[0],):
                raise ValueError(f"{self.source}: ids has shape {ids.shape}, expected [{before.shape[0]}]")
            if np.unique(ids).size != ids.size:
                raise ValueError(f"{self.source}: duplicate particle ids")
            object.__setattr__(self, "ids", ids)
        if self.center is not None:
            center = np.asarray(self.center, dtype=float).reshape(-1)
            if center.shape != (2,) or not np.all(np.isfinite(center)):
                raise ValueError(f"{self.source}: center={self.center!r} is not two finite numbers")
            object.__setattr__(self, "center", center)
        for name in ("r_out", "R"):
            value = getattr(self, name)
            if value is not None:
                value = float(value)
                if not (np.isfinite(value) and value > 0):
                    raise ValueError(f"{self.source}: {name}={value!r} must be a finite number > 0")
                object.__setattr__(self, name, value)
        object.__setattr__(self, "positions_before", before)
        object.__setattr__(self, "positions_after", after)

    @property
    def n(self) -> int:
        return self.positions_before.shape[0]
