"""Strict JSON: what every verb writes (``--json``, ``sweep.json``, ``claims.json``, the sweep's fit caches).

JSON has no NaN or infinity; Python's :mod:`json` writes them as the bare words ``NaN``, ``Infinity`` and
``-Infinity`` unless told not to, and the parsers of other languages (JavaScript's ``JSON.parse``, ``jq``,
serde) refuse them.  So every document oddgrowth writes goes through :func:`dumps` or :func:`dump`: a
non-finite number becomes ``null`` (a fitted error that is undetermined, a p-value not computed), numpy
scalars and arrays become plain numbers and lists, and the encoder runs with ``allow_nan=False``, so a
non-finite number that slipped past the conversion fails loudly instead of writing invalid JSON.

Reading back: ``null`` stands for "no number".  The readers of oddgrowth's own documents that used to get
NaN from them (the sweep's rows from its fit caches, the figures from the profile caches) turn ``null``
back into NaN with :func:`nan_for_null` where a number is expected; older documents that hold ``NaN``
tokens still parse (:func:`json.loads` accepts them).

This module imports nothing from oddgrowth, so any layer may use it.
"""

from __future__ import annotations

import json
import math
from typing import IO, Any

__all__ = ["dump", "dumps", "finite_or_none", "nan_for_null"]


def finite_or_none(value: Any) -> Any:
    """``value`` with every non-finite float replaced by ``None``, numpy scalars and arrays as Python values.

    Dicts, lists and tuples are walked (tuples become lists, as JSON has only lists); anything else is
    returned as it is.

    >>> finite_or_none({"p": float("nan"), "x": [1.0, float("inf")], "ok": True})
    {'p': None, 'x': [1.0, None], 'ok': True}
    """
    if isinstance(value, dict):
        return {key: finite_or_none(item) for key, item in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(item) for item in value]
    if isinstance(value, bool):
        return value
    if isinstance(value, float):  # np.float64 too (a float subclass)
        return float(value) if math.isfinite(value) else None
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):  # numpy scalars and arrays
        return finite_or_none(value.tolist())
    return value


def _numpy_default(value: Any) -> Any:
    """``default`` of the encoder: numpy scalars and arrays as Python values (other types are refused)."""
    if type(value).__module__ == "numpy" and hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"Object of type {type(value).__name__} is not JSON serializable")


def dumps(value: Any, **kwargs: Any) -> str:
    """``value`` as strict JSON text: non-finite numbers as ``null`` (module docstring); ``kwargs`` as
    :func:`json.dumps` takes them (``indent``, ``sort_keys``; not ``allow_nan``).

    The common case, a document of finite numbers, is encoded in one pass by :mod:`json`'s C encoder; only a
    document it refuses for a non-finite number is converted (:func:`finite_or_none`) and encoded again.

    >>> dumps({"kappa": 0.5, "stderr": float("inf"), "p": float("nan")})
    '{"kappa": 0.5, "stderr": null, "p": null}'
    """
    if "allow_nan" in kwargs:
        raise TypeError("allow_nan: strict JSON never allows NaN (non-finite numbers are written as null)")
    try:
        return json.dumps(value, allow_nan=False, default=_numpy_default, **kwargs)
    except ValueError as exc:
        if "Out of range float values" not in str(exc):
            raise
    return json.dumps(finite_or_none(value), allow_nan=False, default=_numpy_default, **kwargs)


def dump(value: Any, fh: IO[str], **kwargs: Any) -> None:
    """Write :func:`dumps` of ``value`` to the text file ``fh``."""
    fh.write(dumps(value, **kwargs))


def nan_for_null(value: Any) -> Any:
    """A number read back from a strict document: ``None`` (a non-finite number written as ``null``) as NaN;
    lists element by element; anything else as it is.

    >>> nan_for_null(None), nan_for_null([1.0, None]), nan_for_null(2)
    (nan, [1.0, nan], 2)
    """
    if value is None:
        return math.nan
    if isinstance(value, list):
        return [nan_for_null(item) for item in value]
    return value
