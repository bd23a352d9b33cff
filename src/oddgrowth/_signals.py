"""Interrupts held across code where Python would drop them (imports nothing from oddgrowth: any layer uses it)."""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from typing import Any

__all__ = ["DEFERRED_SIGNALS", "interrupts_deferred"]

#: The signals :func:`interrupts_deferred` holds: Ctrl-C and a plain ``kill`` (the command line raises
#: ``KeyboardInterrupt`` for both, see :class:`oddgrowth.cli.Terminated`).
DEFERRED_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def interrupts_deferred() -> Iterator[None]:
    """Hold Ctrl-C (SIGINT) and SIGTERM until the block ends, then deliver the first as its previous handler would.

    Python drops an exception raised where it cannot propagate: in a ctypes callback (numba's compiler,
    llvmlite, calls back into Python from C: "Exception ignored on calling ctypes callback function"), in a
    fork's ``os.register_at_fork`` hooks (logging's lock release after ``fork``), in a finalizer.  A
    KeyboardInterrupt raised by a signal arriving there is printed and lost: the run would go on as if Ctrl-C
    had not been pressed.  So the MD holds both signals while numba compiles, and the analysis while it forks
    worker processes.  The command line makes SIGTERM raise a
    KeyboardInterrupt too (:class:`oddgrowth.cli.Terminated`), so both are held.  After the block the previous
    handlers are back, and the first signal that arrived is delivered: to a Python handler by calling it, to
    the default action by raising it again (SIGTERM's default ends the process, as it would have); an ignored
    signal stays ignored.  In the main thread only (elsewhere handlers cannot be changed and the block runs as
    is).

    Examples
    --------
    >>> import signal
    >>> ran = []
    >>> try:
    ...     with interrupts_deferred():
    ...         signal.raise_signal(signal.SIGINT)
    ...         ran.append("to the end")
    ... except KeyboardInterrupt:
    ...     ran.append("then interrupted")
    >>> ran
    ['to the end', 'then interrupted']
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous: dict[int, Any] = {}
    try:
        for signum in DEFERRED_SIGNALS:
            previous[signum] = signal.signal(signum, lambda signum, frame: caught.append(signum))
        yield
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)
    if caught:
        first = caught[0]
        handler = previous[first]
        if callable(handler):
            handler(first, None)
        elif handler == signal.SIG_DFL:
            signal.raise_signal(first)
