"""Argument checks shared by the model, the solvers, the MD and the readers (public: every layer uses them).

Every message names the argument, its value and the allowed range, e.g.
``"nu=1.2 is outside (-1, 1)"``; the command line prints it unchanged.
"""

from __future__ import annotations

import math
import numbers

import numpy as np


def real_scalar(name: str, value) -> float:
    """Return ``value`` as a finite Python float or raise naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise TypeError(f"{name}={value!r} is not a real number")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name}={value!r} is not finite; it must be a finite real number")
    return value


def open_interval(name: str, value, low: float, high: float) -> float:
    value = real_scalar(name, value)
    if not low < value < high:
        raise ValueError(f"{name}={value!r} is outside ({low:g}, {high:g})")
    return value


def positive(name: str, value) -> float:
    value = real_scalar(name, value)
    if not value > 0:
        raise ValueError(f"{name}={value!r} must be > 0")
    return value


def non_negative(name: str, value) -> float:
    value = real_scalar(name, value)
    if not value >= 0:
        raise ValueError(f"{name}={value!r} must be >= 0")
    return value


def curvature_radius(R, r_out: float) -> float:
    """``R`` must exceed ``r_out / 2`` for ``c = sqrt(4 - (r_out/R)^2)`` to be real and positive."""
    R = real_scalar("R", R)
    if not r_out / 2 < R:
        raise ValueError(f"R={R!r} must be > r_out/2 = {r_out / 2!r} (so that c = sqrt(4 - (r_out/R)^2) > 0)")
    return R


def wrap_angle(theta: float) -> float:
    """Wrap ``theta`` to (-pi, pi]; values already inside are returned unchanged (bit for bit)."""
    if -math.pi < theta <= math.pi:
        return theta
    wrapped = math.remainder(theta, 2 * math.pi)
    return math.pi if wrapped <= -math.pi else wrapped


def radii(r, r_out: float) -> np.ndarray:
    """Return ``r`` as a float array; every entry must be finite and in [0, r_out]."""
    arr = np.asarray(r, dtype=float)
    if arr.size and not np.all(np.isfinite(arr)):
        bad = float(arr[~np.isfinite(arr)].flat[0])
        raise ValueError(f"r={bad!r} is not finite; r must lie in [0, r_out] = [0, {r_out!r}]")
    if arr.size and (arr.min() < 0 or arr.max() > r_out):
        bad = arr.min() if arr.min() < 0 else arr.max()
        raise ValueError(f"r={float(bad)!r} is outside [0, r_out] = [0, {r_out!r}]")
    return arr
