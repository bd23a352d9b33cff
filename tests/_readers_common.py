"""Shared by the reader tests: the example writers, tolerances of printed numbers, a random scene, the error check."""

from __future__ import annotations

import contextlib
import importlib.util
import signal
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data" / "readers"
_spec = importlib.util.spec_from_file_location("make_reader_examples", DATA / "make_examples.py")
examples = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(examples)

#: Digits the text writers print; a value read back is within half a unit in the last place.
DIGITS = 8
#: Relative tolerance of a number printed with DIGITS significant digits (0.5 ulp of the printout, x2 margin).
TEXT_RTOL = 10.0 ** (1 - DIGITS)
BOX = [[-30.0, 50.0], [-45.0, 35.0], [-0.5, 0.5]]


def scene(seed, n=30):
    rng = np.random.default_rng(seed)
    before = rng.uniform(-25.0, 25.0, (n, 2))
    after = before + rng.normal(0.0, 0.3, (n, 2))
    ids = rng.permutation(np.arange(1, 4 * n))[:n]
    return rng, before, after, ids


def expect_error(match, source, call, *args, **kwargs):
    """The call raises ValueError matching ``match``; the message is one line starting with ``source``."""
    with pytest.raises(ValueError, match=match) as info:
        call(*args, **kwargs)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(source)), message
    return message


def by_id(ids, array):
    return array[np.argsort(ids)]


#: Seconds any one read may take in the hang tests: far above the milliseconds a small file costs,
#: far below a hang (a regression that loops forever fails here instead of stalling the suite).
READ_TIME_LIMIT = 10.0


@contextlib.contextmanager
def time_limit(seconds=READ_TIME_LIMIT):
    """Raise TimeoutError in the block after ``seconds`` (SIGALRM; the main thread of a Unix process)."""
    def expire(signum, frame):
        raise TimeoutError(f"a read took more than {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
