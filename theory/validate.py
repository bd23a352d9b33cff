"""Argument checks shared by the model, the solvers, the MD and the readers (public: every layer uses them).

Every message names the argument, its value and the allowed range, e.g.
``"nu=1.2 is outside (-1, 1)"``; the command line prints it unchanged.
"""

from __future__ import annotations

import math
import numbers
import sys

import numpy as np

#: numpy dtype kinds taken as real numbers: signed and unsigned integers and floats (any width: float32 and
#: int8 are read exactly).  Everything else is refused rather than converted, because ``np.asarray(x,
#: dtype=float)`` silently misreads it: booleans become 0/1, complex numbers lose their imaginary part (a
#: warning at most), structured records are read as zeros, numeric strings are parsed, objects are
#: whatever their ``__float__`` says, and dates become day counts.
REAL_DTYPE_KINDS = "iuf"
#: what the messages say is allowed
ALLOWED = "real numbers (int or float)"


#: longest repr of a refused value a message quotes (a big list would otherwise fill the screen)
MAX_REPR = 80


def _type_name(value) -> str:
    return type(value).__name__


def value_repr(value) -> str:
    """``repr(value)`` for a message: one line; arrays by shape and dtype; long ones shortened.

    >>> value_repr(np.zeros((2, 3), dtype=complex))
    '<ndarray of shape (2, 3), dtype complex128>'
    """
    if isinstance(value, np.ndarray):
        return f"<{_type_name(value)} of shape {value.shape}, dtype {value.dtype}>"
    text = " ".join(repr(value).split())
    return text if len(text) <= MAX_REPR else text[: MAX_REPR - 3] + "..."


def real_scalar(name: str, value, *, finite: bool = True) -> float:
    """Return ``value`` as a Python float (finite unless ``finite=False``) or raise naming ``name``.

    Accepted: Python and numpy integers and floats (``np.float32`` too).  Refused with a ``TypeError``: booleans
    (``kappa=True``), complex numbers, strings, arrays (also 0-d) and anything else.

    Examples
    --------
    >>> real_scalar("kappa", 2)
    2.0
    >>> real_scalar("kappa", True)
    Traceback (most recent call last):
    ...
    TypeError: kappa=True is not a real number: it must be an int or a float, got bool
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise TypeError(f"{name}={value_repr(value)} is not a real number: it must be an int or a float, "
                        f"got {_type_name(value)}")
    value = float(value)
    if finite and not math.isfinite(value):
        raise ValueError(f"{name}={value!r} is not finite; it must be a finite real number")
    return value


def _dtype_description(dtype: np.dtype) -> str:
    """``complex128``, ``bool``, ``str``, ``bytes``, ``object``, ``structured dtype [('a', '<f8')]``, ..."""
    if dtype.fields is not None:
        return f"structured dtype {dtype.descr}"
    return {"U": "str", "S": "bytes", "O": "object", "b": "bool"}.get(dtype.kind, dtype.name)


def _is_masked(value) -> bool:
    masked = sys.modules.get("numpy.ma")  # without numpy.ma imported there is no masked array to refuse
    return masked is not None and isinstance(value, masked.MaskedArray)


def _holds_booleans(value) -> bool:
    """Whether a (nested) list or tuple has a boolean among its numbers (numpy reads ``[True, 2.5]`` as floats)."""
    if not isinstance(value, (list, tuple)):
        return False
    return any(isinstance(item, (bool, np.bool_)) for item in np.asarray(value, dtype=object).flat)


def real_array(name: str, value) -> np.ndarray:
    """Return ``value`` as a float64 array (the same object if it already is one) or raise naming ``name``.

    Accepted: integer and float arrays, lists and scalars (any numpy width).  Refused with a ``TypeError``
    naming the argument: complex, boolean, string and bytes, object, structured and date dtypes, masked arrays
    (the mask would be ignored) and lists holding booleans (:data:`REAL_DTYPE_KINDS` says why).  Values are not
    range-checked here.

    Examples
    --------
    >>> real_array("r", [0, 37.5]).tolist()
    [0.0, 37.5]
    >>> real_array("r", np.array([30 + 5j]))
    Traceback (most recent call last):
    ...
    TypeError: r must be real numbers (int or float), got complex128
    """
    if _is_masked(value):
        raise TypeError(f"{name} must be {ALLOWED}, got a masked array (its mask would be ignored); "
                        "pass .compressed() or .filled(value)")
    try:
        arr = np.asarray(value)
    except ValueError as exc:  # ragged nested lists
        raise ValueError(f"{name} is not an array of numbers ({exc})") from None
    if arr.dtype.kind not in REAL_DTYPE_KINDS:
        raise TypeError(f"{name} must be {ALLOWED}, got {_dtype_description(arr.dtype)}")
    if _holds_booleans(value):
        raise TypeError(f"{name} must be {ALLOWED}, got a list holding booleans")
    return np.asarray(arr, dtype=float)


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


def radii(r, r_out: float, r_in: float = 0.0) -> np.ndarray:
    """Return ``r`` as a float array (:func:`real_array`); every entry must be finite and in [r_in, r_out]
    (``r_in = 0``: the whole disk; an inclusion's scene is the annulus)."""
    arr = real_array("r", r)
    domain = f"[0, r_out] = [0, {r_out!r}]" if r_in == 0.0 else f"[r_in, r_out] = [{r_in!r}, {r_out!r}]"
    if arr.size and not np.all(np.isfinite(arr)):
        bad = float(arr[~np.isfinite(arr)].flat[0])
        raise ValueError(f"r={bad!r} is not finite; r must lie in {domain}")
    if arr.size and (arr.min() < r_in or arr.max() > r_out):
        bad = arr.min() if arr.min() < r_in else arr.max()
        raise ValueError(f"r={float(bad)!r} is outside {domain}")
    return arr
