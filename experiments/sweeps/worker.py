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
Exit status: 0 done; 1 failed (one line ``oddgrowth <kind>: error: <why>`` on stderr, which the sweep's row
quotes); 3 a relaxation did not converge (its checkpoint kept); 130/143 interrupted/terminated.
"""

from __future__ import annotations

import json
import logging
import signal
import sys

__all__ = ["EXIT_FAILED", "EXIT_NOT_CONVERGED", "WORKER_CODE", "Terminated", "main", "run_job", "worker_argv"]

#: The program of a worker process (``python -c``): this module's :func:`main`.
WORKER_CODE = "from oddgrowth.experiments.sweeps.worker import main; main()"
#: The logger of the MD library's progress records (printed on the job's stderr, its log).
PROGRESS_LOGGER = "oddgrowth.numerics.md"
#: Exit status of a job that failed (its reason on stderr), and of a simulation that did not converge.
EXIT_FAILED = 1
EXIT_NOT_CONVERGED = 3
#: Exit status of a job interrupted (SIGINT) or terminated (SIGTERM): 128 + the signal number.
EXIT_INTERRUPTED = 128 + signal.SIGINT
EXIT_TERMINATED = 128 + signal.SIGTERM


class Terminated(KeyboardInterrupt):
    """SIGTERM in a worker: unwinds like Ctrl-C (checkpoints kept, temporaries removed)."""


def worker_argv(python: str) -> list[str]:
    """The command line of a worker process run by the interpreter ``python``."""
    return [python, "-c", WORKER_CODE]


def _terminated(signum, frame):
    raise Terminated()


def main() -> None:
    """Read one job document from stdin, run it, exit with its status (module docstring)."""
    signal.signal(signal.SIGTERM, _terminated)
    try:
        job = json.load(sys.stdin)
    except ValueError as exc:
        print(f"oddgrowth worker: error: the job is not a JSON document ({exc})", file=sys.stderr)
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
        print(f"oddgrowth worker: error: kind={kind!r} is not simulate or fit", file=sys.stderr)
        return EXIT_FAILED
    except Terminated:
        print(f"oddgrowth {kind}: terminated", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print(f"oddgrowth {kind}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except MemoryError:
        print(f"oddgrowth {kind}: error: not enough memory for this input; reduce its size", file=sys.stderr)
        return EXIT_FAILED
    except Exception as exc:  # one line for the sweep's row, never a traceback of a user's error
        text = str(exc).strip()
        message = text.splitlines()[0] if text else type(exc).__name__
        if not isinstance(exc, (ValueError, TypeError, OSError)):
            message = f"{type(exc).__name__}: {message}"
        print(f"oddgrowth {kind}: error: {message}", file=sys.stderr)
        return EXIT_FAILED


def _simulate(job: dict) -> int:
    from ...numerics.md.engines import kernel_from_environment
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
    except RelaxationError as exc:
        print(f"oddgrowth simulate: error: not converged: {str(exc).splitlines()[0]} (the checkpoint is kept: the "
              "sweep resumes it)", file=sys.stderr)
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
