r"""The MD engines behind one interface, and their registry (defined here once).

Every engine is a subclass of :class:`~.base.Engine` declaring its :class:`~.base.Capabilities`, in a file of
its own: :mod:`.numpy` (oddgrowth's relaxers, on the numpy or the compiled kernel of :mod:`..kernel`) and
:mod:`.lammps` (LAMMPS on K MPI ranks).  :data:`ENGINES` maps each name to its class; :func:`engine_for`
builds one; :func:`register_engine` adds one.  A new engine is one file here, its line in this registry, and
its entry in tests/test_engine_conformance.py (docs/contributing.md, "Adding an MD engine").

Examples
--------
>>> list(ENGINES)
['numpy', 'lammps']
>>> engine_for("numpy", kernel="numpy")
NumpyEngine(kernel='numpy', mpi_ranks=1)
>>> engine_for("gromacs")
Traceback (most recent call last):
...
ValueError: engine='gromacs' is not one of ['numpy', 'lammps']
"""

from __future__ import annotations

from ..kernel import NUMBA, NUMPY, Kernel, default_kernel, kernel_for, kernel_from_environment
from .base import Capabilities, Engine, EngineError, force_phrase, force_waits, mpi_ranks_phrase, speed_phrase
from .lammps import LammpsEngine
from .numpy import NumpyEngine

__all__ = ["DEFAULT_ENGINE", "ENGINES", "NUMBA", "NUMPY", "Capabilities", "Engine", "EngineError", "Kernel",
           "LammpsEngine", "NumpyEngine", "default_kernel", "engine_class", "engine_for", "force_phrase",
           "force_waits", "kernel_for", "kernel_from_environment", "mpi_ranks_phrase", "register_engine",
           "speed_phrase"]

#: name -> engine class, in the order ``--engine`` lists them; the first is the default.
ENGINES: dict[str, type[Engine]] = {}
DEFAULT_ENGINE = "numpy"


def register_engine(cls: type[Engine]) -> type[Engine]:
    """Add the engine class ``cls`` under ``cls.name`` (usable as a class decorator); a taken name is refused."""
    if not (isinstance(cls, type) and issubclass(cls, Engine)):
        raise TypeError(f"engine={cls!r} must be a subclass of Engine")
    if cls.name in ENGINES and ENGINES[cls.name] is not cls:
        raise ValueError(f"engine={cls.name!r} is registered already ({ENGINES[cls.name].__name__})")
    ENGINES[cls.name] = cls
    return cls


def engine_class(name: str) -> type[Engine]:
    """The class registered as ``name``; ``ValueError`` naming the known ones."""
    try:
        return ENGINES[name]
    except (KeyError, TypeError):
        raise ValueError(f"engine={name!r} is not one of {list(ENGINES)}") from None


def engine_for(name: str, *, kernel: Kernel | str | None = None, mpi_ranks: int = 1) -> Engine:
    """The engine ``name`` on ``kernel`` (default :func:`~..kernel.default_kernel`) and ``mpi_ranks`` ranks."""
    return engine_class(name)(kernel, mpi_ranks)


for _engine in (NumpyEngine, LammpsEngine):
    register_engine(_engine)
