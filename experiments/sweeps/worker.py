"""One job of a sweep in a process of its own: a simulation or a fit, by the library's functions (no command line).

The sweep starts each job as ``python -c "<WORKER_CODE>"`` (:func:`worker_argv`) with the job's document, one JSON
object, on its stdin, its stderr the job's locked log and its stdout the job's output file (:mod:`.jobs`):

- ``{"kind": "simulate", "parameters": <SimulationParameters.to_json()>, "out": PATH, "initial": PATH or null,
  "progress_interval": SECONDS}``: :func:`~oddgrowth.numerics.md.protocol.simulate` of those parameters into
  ``out``, resuming from its checkpoint when there is one (so a stopped run continues), with the compiled kernel
  of the environment (:func:`~oddgrowth.numerics.md.engines.kernel_from_environment`) and its progress lines on
  stderr;
- ``{"kind": "fit", "inputs": [PATH, ...], "options": <FitOptions.to_dict()>}``: :func:`.fits.fit_document` of the
  inputs, printed as one strict JSON object on stdout.

A process of its own isolates a crash or a leak of one run from the others, and lets the sweep stop a job
(SIGTERM: raised here as :class:`Terminated`, so a simulation ends as an interrupted one, its checkpoint kept).
Exit status and last line on stderr, those of the ``oddgrowth simulate``/``fit`` command line a sweep ran before
(issue 29: a sweep's rows and logs read as they did): 0 done; 2 failed, ``oddgrowth: error: <why>`` (the line the
sweep's row quotes); 3 a relaxation did not converge (its checkpoint kept), ``oddgrowth: error: not converged: ...``;
130/143 interrupted/terminated, ``oddgrowth: interrupted`` / ``oddgrowth: terminated`` followed, for a simulation,
by where its checkpoint is (:func:`stop_advice`).
"""

from __future__ import annotations

import json
import logging
import os
import signal
import sys

__all__ = ["EXIT_FAILED", "EXIT_NOT_CONVERGED", "WORKER_CODE", "Terminated", "main", "run_job", "stop_advice",
           "worker_argv"]

#: The program of a worker process (``python -c``): this module's :func:`main`.
WORKER_CODE = "from oddgrowth.experiments.sweeps.worker import main; main()"
#: The logger of the MD library's progress records (printed on the job's stderr, its log).
PROGRESS_LOGGER = "oddgrowth.numerics.md"
#: Exit status of a job that failed (its reason on stderr), and of a simulation that did not converge: those of the
#: command line (``oddgrowth: error: ...`` exits 2; ``simulate`` not converged exits 3).
EXIT_FAILED = 2
EXIT_NOT_CONVERGED = 3
#: What a simulation that did not converge says to do next (the words of ``oddgrowth simulate``).
NOT_CONVERGED_HINT = "rerun with --resume and a larger --max-iterations"
#: Exit status of a job interrupted (SIGINT) or terminated (SIGTERM): 128 + the signal number.
EXIT_INTERRUPTED = 128 + signal.SIGINT
EXIT_TERMINATED = 128 + signal.SIGTERM


class Terminated(KeyboardInterrupt):
    """SIGTERM in a worker: unwinds like Ctrl-C (checkpoints kept, temporaries removed)."""


def worker_argv(python: str) -> list[str]:
    """The command line of a worker process run by the interpreter ``python``."""
    return [python, "-c", WORKER_CODE]


def stop_advice(out: str) -> str:
    """The rest of the line of a simulation into ``out`` that was stopped: its checkpoint, or that there is none.

    The words of ``oddgrowth simulate`` (``cli/simulate.py``'s ``interrupt_advice``), which a sweep's simulation
    logs said before issue 29:

    >>> stop_advice("/nonexistent/run.npz")
    '; no checkpoint was written yet, so there is nothing to resume: rerun the same command to start again'
    """
    from ...numerics.md.checkpoint import default_checkpoint_path

    checkpoint = default_checkpoint_path(out)
    if os.path.exists(checkpoint):
        return f"; checkpoint {checkpoint} kept: rerun with --resume"
    return "; no checkpoint was written yet, so there is nothing to resume: rerun the same command to start again"


def _terminated(signum, frame):
    raise Terminated()


def main() -> None:
    """Read one job document from stdin, run it, exit with its status (module docstring)."""
    signal.signal(signal.SIGTERM, _terminated)
    try:
        job = json.load(sys.stdin)
    except ValueError as exc:
        print(f"oddgrowth: error: the job is not a JSON document ({exc})", file=sys.stderr)
        sys.exit(EXIT_FAILED)
    sys.exit(run_job(job))


def run_job(job: dict) -> int:
    """Run the job document ``job`` (module docstring) here; its exit status."""
    kind = job.get("kind")
    try:
        if kind == "simulate":
            return _simulate(job)
        if kind == "fit":
            return _fit(job)
        print(f"oddgrowth: error: kind={kind!r} is not simulate or fit", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt as exc:
        word, status = ("terminated", EXIT_TERMINATED) if isinstance(exc, Terminated) else \
            ("interrupted", EXIT_INTERRUPTED)
        print(f"oddgrowth: {word}{_advice(job)}", file=sys.stderr)
        return status
    except MemoryError:
        print("oddgrowth: error: not enough memory for this input; reduce its size", file=sys.stderr)
        return EXIT_FAILED
    except Exception as exc:  # one line for the sweep's row, never a traceback of a user's error
        text = str(exc).strip()
        message = text.splitlines()[0] if text else type(exc).__name__
        if not isinstance(exc, (ValueError, TypeError, OSError)):
            message = f"{type(exc).__name__}: {message}"
        print(f"oddgrowth: error: {message}", file=sys.stderr)
        return EXIT_FAILED


def _advice(job: dict) -> str:
    """The rest of a stopped job's line: a simulation's checkpoint (:func:`stop_advice`); nothing for a fit."""
    if job.get("kind") != "simulate" or not isinstance(job.get("out"), str):
        return ""
    try:
        return stop_advice(job["out"])
    except Exception:  # the advice looks at files: never let it hide the interrupt
        return ""


def _simulate(job: dict) -> int:
    from ...numerics.md.engines import EngineError, kernel_from_environment
    from ...numerics.md.parameters import SimulationParameters
    from ...numerics.md.protocol import simulate
    from ...numerics.md.result import RelaxationError

    params = SimulationParameters.from_json(job["parameters"])
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("oddgrowth simulate: %(message)s"))
    root = logging.getLogger(PROGRESS_LOGGER)
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    try:
        simulate(params, job["out"], resume=True, initial=job.get("initial"),
                 progress_interval=float(job.get("progress_interval", 30.0)), kernel=kernel_from_environment())
    except EngineError as exc:  # the LAMMPS engine's LammpsError among them: its own words, as simulate says them
        print(f"oddgrowth: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return EXIT_FAILED
    except RelaxationError as exc:
        print(f"oddgrowth: error: not converged: {str(exc).splitlines()[0]} ({NOT_CONVERGED_HINT})", file=sys.stderr)
        return EXIT_NOT_CONVERGED
    finally:
        root.removeHandler(handler)
    return 0


def _fit(job: dict) -> int:
    from ..._json import dumps as strict_dumps
    from .fits import FitOptions, fit_document

    document = fit_document(list(job["inputs"]), FitOptions.from_dict(job.get("options") or {}))
    sys.stdout.write(strict_dumps(document) + "\n")
    sys.stdout.flush()
    return 0
