"""Shared MD test systems (imported by the tests/test_md_*.py files)."""

import numpy as np

from oddgrowth.numerics.md import forces, neighbors


def overlapping_cluster(n=12, seed=0, rc=3.2):
    """Disks squeezed into a small container: many pair and wall overlaps."""
    rng = np.random.default_rng(seed)
    radii = rng.choice([0.4, 0.5, 0.6, 0.7], size=n)
    rho = (rc - 0.3) * np.sqrt(rng.random(n))
    ang = 2 * np.pi * rng.random(n)
    pos = np.column_stack((rho * np.cos(ang), rho * np.sin(ang)))
    return pos, forces.Disks(radii, rc)


def energy_of(pos, disks):
    return forces.elastic_energy(pos, disks, neighbors.build(pos, disks.radii, skin=1.0))


#: seconds a call may stay blocked on a named pipe before the test unblocks it and fails (a hang guard: the
#: refusal it tests takes milliseconds, and a reader of the pipe would otherwise wait for ever)
FIFO_GUARD_SECONDS = 60


def call_unless_blocked_on(fifo, fn):
    """``fn()``, run in a thread; if it is still blocked on ``fifo`` after :data:`FIFO_GUARD_SECONDS`, the pipe is
    given a writer that closes at once (the reader sees the end of the file) and an ``AssertionError`` is raised.
    Returns what ``fn`` returned; an exception of ``fn`` is raised here."""
    import os
    import threading

    outcome = {}

    def target():
        try:
            outcome["value"] = fn()
        except BaseException as exc:  # handed to the caller
            outcome["error"] = exc

    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    worker.join(FIFO_GUARD_SECONDS)
    if worker.is_alive():
        os.close(os.open(fifo, os.O_WRONLY))  # the blocked reader gets EOF
        worker.join()
        raise AssertionError(f"the call blocked reading the named pipe {fifo}")
    if "error" in outcome:
        raise outcome["error"]
    return outcome.get("value")
