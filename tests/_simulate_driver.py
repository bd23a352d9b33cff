"""Run ``oddgrowth simulate`` and send the process a signal at an event of the run, not after a time.

Usage (as a script, the subprocess of a test)::

    python _simulate_driver.py '{"signal": "SIGTERM", "at": "checkpoint", "phase": "compress", "kind": "barostat",
                                 "iteration": 20, "events": "events.txt"}' simulate --N 120 ...

The event is one of

- ``"at": "checkpoint"``: right after the first checkpoint written in ``phase`` whose relaxer state is of
  ``kind`` (``"barostat"``, ``"fire"``, ...; ``null``: no relaxer state) at iteration ``>= iteration``
  (run it with ``--checkpoint-interval 0``, a checkpoint at every step; the earlier ones, which that one
  replaces, are not written);
- ``"at": "call"``, ``"target": "module:name"``: when the run calls that function (looked up in the module, so
  the module's own calls see the hook), just before the call, which then goes on (a held signal lets it finish).

Then the process sends itself ``signal`` (``SIGKILL``, ``SIGINT``, ``SIGTERM``), as a user's ``kill`` would at that
moment, however fast the run is.  ``events`` (optional) is a file that gets one line per hook event: ``signal``
when the signal was sent, ``returned`` when the hooked call returned after it (so a test can tell that a held
signal let the call finish).  The hook fires once.  The exit status is the command's (``oddgrowth.cli.main``).
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import sys


def _note(spec: dict, line: str) -> None:
    if spec.get("events"):
        with open(spec["events"], "a", encoding="utf-8") as fh:
            fh.write(line + "\n")


def _send(spec: dict) -> None:
    _note(spec, "signal")
    os.kill(os.getpid(), getattr(signal, spec["signal"]))


def _install(spec: dict) -> None:
    fired: list[bool] = []
    if spec["at"] == "checkpoint":
        from oddgrowth.numerics.md import protocol

        original = protocol.save_checkpoint

        def save_checkpoint(path, run):
            if fired:
                return original(path, run)
            state = run.relax_state
            kind = None if state is None else str(state.to_arrays()["relax_kind"])
            iteration = -1 if state is None else int(state.iteration)
            if run.phase == spec["phase"] and kind == spec.get("kind") and iteration >= spec.get("iteration", 0):
                original(path, run)
                fired.append(True)
                _send(spec)
            # else: not written.  With --checkpoint-interval 0 every step asks for a checkpoint; the one awaited
            # replaces all earlier ones, so only it is written (thousands of writes would only slow the run).

        protocol.save_checkpoint = save_checkpoint
    elif spec["at"] == "call":
        module_name, name = spec["target"].split(":")
        module = importlib.import_module(module_name)
        original = getattr(module, name)

        def hooked(*args, **kwargs):
            if fired:
                return original(*args, **kwargs)
            fired.append(True)
            _send(spec)
            result = original(*args, **kwargs)
            _note(spec, "returned")
            return result

        setattr(module, name, hooked)
    else:
        raise ValueError(f"unknown event {spec['at']!r}")


def main() -> int:
    spec = json.loads(sys.argv[1])
    # Ctrl-C raises KeyboardInterrupt even when the test runs as a background job (started with SIGINT ignored)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    _install(spec)
    from oddgrowth.cli import main as oddgrowth

    return oddgrowth(sys.argv[2:])


if __name__ == "__main__":
    sys.exit(main())
