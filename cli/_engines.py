"""The names ``--engine`` takes: the MD engine registry's (:data:`oddgrowth.numerics.md.engines.ENGINES`).

The registry (which imports numpy) is read when argparse converts a value, never when the parser is built or
its help printed (``oddgrowth simulate --help`` imports no numpy), so ``--engine`` has a ``type`` and no
``choices``; a name not registered is argparse's own "invalid choice" error (exit status 2).
"""

from __future__ import annotations

import argparse

__all__ = ["engine_name"]


def engine_name(value: str) -> str:
    """``value`` if it names a registered engine, else ``argparse.ArgumentTypeError`` listing them.

    Examples
    --------
    >>> engine_name("lammps")
    'lammps'
    >>> engine_name("gromacs")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: invalid choice: 'gromacs' (choose from 'numpy', 'lammps')
    """
    from ..numerics.md.engines import ENGINES

    if value not in ENGINES:
        raise argparse.ArgumentTypeError(f"invalid choice: {value!r} (choose from "
                                         + ", ".join(repr(name) for name in ENGINES) + ")")
    return value
