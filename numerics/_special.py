"""``scipy.special``, imported at the first use of one of its functions, so that ``import oddgrowth.numerics`` does not.

Importing ``scipy.special`` costs more than numpy itself (about 0.1-0.2 s): it loads ``numpy.testing`` and with
it ``unittest``, ``importlib.metadata``, ``email``, ``subprocess`` and ``hashlib`` (scipy 1.17).  The evaluators
write ``special.j1(...)`` against this module instead (``from . import _special as special``); the first such
attribute imports scipy.special and binds the function here, so later calls cost one module-attribute lookup,
as with scipy.special itself.  A model, a scene, the command line's ``--help`` and every argument check run
without scipy (``tests/test_packaging.py`` checks the modules an import loads; ``benchmarks/bench_import.py``
measures the time).

Examples
--------
>>> from oddgrowth.numerics import _special as special
>>> float(special.j1(0.0))
0.0
"""

from __future__ import annotations

from typing import Any


def __getattr__(name: str) -> Any:
    if name.startswith("__"):  # module protocol probes (__path__, __wrapped__, ...): not scipy functions
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from scipy import special

    value = getattr(special, name)
    globals()[name] = value
    return value
