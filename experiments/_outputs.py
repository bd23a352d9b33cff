"""What the experiments share about their output folders."""

from __future__ import annotations

import os
from collections.abc import Iterable

__all__ = ["check_outputs"]


def check_outputs(out: str, names: Iterable[str]) -> None:
    """Refuse, before any run, a folder ``out`` whose files ``names`` could not be written afterwards (``ValueError``
    naming ``out``: one is a folder, or not writable)."""
    from .._files import check_output_target

    if out and os.path.isdir(out):
        for name in names:
            check_output_target(os.path.join(out, name), what="out")
