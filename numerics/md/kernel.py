r"""The pair-force kernel as a value: :data:`NUMPY` (array passes) or :data:`NUMBA` (the loops of :mod:`.jit`).

A :class:`Kernel` is carried by the system (:attr:`.forces.Disks.kernel`) and by the engine
(:attr:`.engines.Engine.kernel`); every function with a compiled twin (pair forces, wall contacts, the
neighbour-list check, the largest force, FIRE's updates) asks the kernel it is given, never a process-wide
switch.  Both kernels give bitwise identical results (:mod:`.jit`), so the choice changes speed only.

``Disks`` built without a kernel take :func:`default_kernel` (``auto``: numba when it is installed and
imports).  The environment variable ``ODDGROWTH_KERNEL`` (``auto``, ``numpy``, ``numba``) is a user override
read once, by the command line (:func:`kernel_from_environment`), which passes the kernel down.

Examples
--------
>>> kernel_for("numpy")
Kernel(name='numpy')
>>> kernel_for("numpy").compiled
False
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from . import jit

__all__ = ["KERNEL_NAMES", "NUMBA", "NUMPY", "Kernel", "default_kernel", "kernel_for", "kernel_from_environment"]

#: The kernels there are (``auto`` is a choice among them, not a kernel).
KERNEL_NAMES = ("numpy", "numba")


@dataclass(frozen=True)
class Kernel:
    """A pair-force kernel: ``"numpy"`` or ``"numba"`` (:mod:`.jit`, bitwise the numpy one's results)."""

    name: str

    def __post_init__(self):
        if self.name not in KERNEL_NAMES:
            raise ValueError(f"kernel={self.name!r} is not one of {list(KERNEL_NAMES)}")

    @property
    def compiled(self) -> bool:
        """Whether the compiled loops of :mod:`.jit` run (numba must then be importable)."""
        return self.name == "numba"


NUMPY = Kernel("numpy")
NUMBA = Kernel("numba")


def kernel_for(name: str | Kernel = "auto") -> Kernel:
    """The :class:`Kernel` called ``name`` (``"auto"``: numba when installed and importable, else numpy).

    ``"numba"`` without a working numba is a ``ValueError`` naming the cause (:func:`.jit.kernel_choice`).

    Examples
    --------
    >>> kernel_for("fortran")
    Traceback (most recent call last):
    ...
    ValueError: kernel='fortran' is not one of 'auto', 'numpy', 'numba'
    """
    if isinstance(name, Kernel):
        return name
    return Kernel(jit.kernel_choice({jit.KERNEL_VARIABLE: name}, what="kernel"))


def kernel_from_environment(environ=None) -> Kernel:
    """The kernel ``ODDGROWTH_KERNEL`` selects (default ``auto``): the command line's one read of it."""
    return Kernel(jit.kernel_choice(environ))


@functools.cache
def default_kernel() -> Kernel:
    """The kernel of ``Disks`` built without one: ``auto`` (chosen once; a broken numba warns once)."""
    return kernel_for("auto")
