"""How the readers fail: one-line :class:`ValueError` messages that start with the file name.

:func:`_fail` is the only ``raise`` of the readers package (a test checks this textually), so every
message has the same shape: ``"<file>: <problem>"`` on one line. The small argument checks
(``frame=``, ``frames=``, options that do not apply to a format) live here too, because their
errors name the file as well.
"""

from __future__ import annotations

import numbers
import os
from typing import NoReturn


def _name(path) -> str:
    """The file name as it appears in messages (``str`` of a path, decoded bytes)."""
    return os.fsdecode(path) if isinstance(path, (str, bytes, os.PathLike)) else str(path)


def _one_line(message) -> str:
    """Collapse any whitespace (newlines of numpy's messages included) to single spaces."""
    return " ".join(str(message).split())


def _clip(text, width=40):
    """Shorten a quoted piece of the input so that a message stays one readable line."""
    return text if len(text) <= width else text[:width] + "..."


class _InputError(ValueError):
    """The readers' own :class:`ValueError`, so that a ``try`` around library calls can let it pass.

    ``source`` and ``problem`` are the two parts of the message (``"<source>: <problem>"``), so that a command
    line can word the problem's argument names as its flags without touching the file name.
    """

    def __init__(self, source: str, problem: str | None = None):
        if problem is None:  # unpickled from its message alone (args): the parts are not known apart
            self.source, self.problem = "", _one_line(source)
            super().__init__(self.problem)
            return
        self.source, self.problem = _one_line(source), _one_line(problem)
        super().__init__(f"{self.source}: {self.problem}")


def _fail(source, message) -> NoReturn:
    """Raise the readers' :class:`ValueError`: one line, starting with ``source``."""
    raise _InputError(str(source), str(message))


def _reject_options(source, what, **options):
    """Fail if an option meant for another format (``after``, ``frame``, ``frames``) was given."""
    given = [name for name, value in options.items() if value is not None]
    if given:
        hint = {"after": "after= is only for LAMMPS dumps, XYZ and GSD files",
                "frame": "frame= is only for LAMMPS dumps, XYZ and GSD files (use frames=(A, B) for a tracking CSV)",
                "frames": "frames= is only for tracking CSVs, LAMMPS dumps, XYZ and GSD files"}
        _fail(source, f"{hint[given[0]]}, and this is {what}")


def _integer(source, name, value) -> int:
    """A python integer argument (``bool`` and integral floats are refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        _fail(source, f"{name}={value!r} is not an integer")
    return int(value)


def _pair(source, name, value) -> tuple[int, int]:
    """A pair of integer arguments ``(A, B)``."""
    try:
        first, second = value
    except (TypeError, ValueError):
        _fail(source, f"{name}={value!r} must be a pair of integers (A, B)")
    return _integer(source, f"{name}[0]", first), _integer(source, f"{name}[1]", second)


def _int_token(source, line_number, text, what) -> int:
    """An integer written in the file (a LAMMPS header value), exactly."""
    try:
        return int(text)
    except ValueError:
        _fail(source, f"line {line_number}: {what} {_clip(text)!r} is not an integer")


def _frame_choice(source, frame, frames, *, one_file: bool, count=None) -> tuple[int, int, tuple[str, str]]:
    """``(first, second, labels)``: which frames a trajectory reader takes, from its ``frame=``/``frames=`` arguments.

    ``one_file``: both frames come from ``source`` (``frames=(A, B)``, or the only two frames when not given:
    ``count()`` is the number of frames the file holds); otherwise each of two files gives one frame
    (``frame=`` for both, its last by default, or ``frames=(A, B)``).  ``labels`` name the argument of each frame in
    the reader's messages.
    """
    if frame is not None and frames is not None:
        _fail(source, "give frame= or frames=, not both")
    if one_file:
        if frame is not None:
            _fail(source, "frame= picks the frame of each of two files (after=FILE); for two frames of this file give "
                          "frames=(A, B)")
        if frames is None:
            n = count()
            if n != 2:
                _fail(source, f"the file has {n} frame{'s' if n != 1 else ''}: give frames=(A, B) (the frames before "
                              "and after growth), or the after-growth file too (after=FILE)")
            frames = (0, 1)
        return (*_pair(source, "frames", frames), ("frames[0]", "frames[1]"))
    if frames is not None:
        return (*_pair(source, "frames", frames), ("frames[0]", "frames[1]"))
    first = -1 if frame is None else _integer(source, "frame", frame)
    return first, first, ("frame", "frame")
