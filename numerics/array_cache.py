"""Memoisation on the contents of a float array (the project's one cache).

Functions of a radius grid alone (series coefficients, mode shapes) are evaluated hundreds of times
on the same grid during a fit. :func:`cache_on_array` memoises such a function on the shape, dtype
and bytes of its single array argument, keeping the ``maxsize`` most recently used grids. Cached
results are returned read-only (arrays, or tuples of arrays), so a caller cannot corrupt them.
"""

from __future__ import annotations

import functools
from collections import OrderedDict
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

__all__ = ["cache_on_array"]

F = TypeVar("F", bound=Callable[..., Any])


def _freeze(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    elif isinstance(value, tuple):
        for item in value:
            _freeze(item)
    return value


def cache_on_array(maxsize: int) -> Callable[[F], F]:
    """Decorator: memoise ``f(u)`` on the contents of the array ``u``; LRU with ``maxsize`` entries.

    Examples
    --------
    >>> calls = []
    >>> @cache_on_array(maxsize=2)
    ... def double(u):
    ...     calls.append(1)
    ...     return 2 * u
    >>> u = np.arange(3.0)
    >>> double(u)[2], double(u.copy())[2], len(calls)
    (np.float64(4.0), np.float64(4.0), 1)
    >>> double(u).flags.writeable
    False
    """
    if maxsize < 1:
        raise ValueError(f"maxsize={maxsize!r} must be >= 1")

    def decorate(f: F) -> F:
        store: OrderedDict[tuple, Any] = OrderedDict()

        @functools.wraps(f)
        def wrapper(u: np.ndarray) -> Any:
            u = np.ascontiguousarray(u)
            key = (u.shape, u.dtype.str, u.tobytes())
            if key in store:
                store.move_to_end(key)
                return store[key]
            value = _freeze(f(u))
            store[key] = value
            if len(store) > maxsize:
                store.popitem(last=False)
            return value

        wrapper.cache_clear = store.clear  # type: ignore[attr-defined]
        return wrapper  # type: ignore[return-value]

    return decorate
