"""oddgrowth: odd dipole screening with differential growth; one command, several verbs.

Each verb lives in its own module of this package that defines ``add_parser(subparsers)``; heavy
imports happen inside the verb's ``run`` so that ``oddgrowth --help`` stays fast. Errors in the
arguments or the input are one line on stderr and exit status 2, never a traceback; the library
names fields (``r_out=0.0 must be > 0``) and :func:`main` names them as the verb's flags
(``--r-out=0.0 must be > 0``).

Exit status: 0 success; 2 bad arguments or input (or no unique answer, e.g. an exact resonance);
3 a relaxation that did not converge (``simulate``); 130 interrupted (SIGINT); 141 output pipe closed;
143 terminated (SIGTERM, handled as SIGINT is: children stopped, checkpoints kept, one line).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import math
import os
import re
import signal
import sys
import threading

#: verb -> module providing ``add_parser(subparsers)``
VERBS = {
    "solve": "oddgrowth.cli.solve",
    "demo": "oddgrowth.cli.demo",
    "simulate": "oddgrowth.cli.simulate",
    "derive": "oddgrowth.cli.derive",
    "profile": "oddgrowth.cli.profile",
    "fit": "oddgrowth.cli.fit",
    "sweep": "oddgrowth.cli.sweep",
    "reproduce": "oddgrowth.cli.reproduce",
}

#: a negative number in any float notation (argparse's own pattern misses ``-4.3e-08``)
NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|nan)$", re.IGNORECASE)


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where SIGINT raises ``KeyboardInterrupt``, so that every clean-up of an interrupt runs.

    A subclass of ``KeyboardInterrupt``: the library's handlers (a checkpoint kept, a sweep's children
    stopped) need not know the difference; :func:`main` exits with status 143 instead of 130.
    """


#: exit status of an interrupt (SIGINT) and of a termination (SIGTERM): 128 + the signal number
EXIT_INTERRUPTED = 128 + signal.SIGINT
EXIT_TERMINATED = 128 + signal.SIGTERM


def interrupt_status(exc: KeyboardInterrupt) -> tuple[int, str]:
    """Exit status and word (``interrupted`` / ``terminated``) of ``exc``."""
    if isinstance(exc, Terminated):
        return EXIT_TERMINATED, "terminated"
    return EXIT_INTERRUPTED, "interrupted"


def _raise_terminated(signum, frame):
    raise Terminated()


@contextlib.contextmanager
def sigterm_as_interrupt():
    """While active (in the main thread), SIGTERM raises :class:`Terminated`; the previous handler is restored.

    Outside the main thread signal handlers cannot be set, and nothing changes.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def parse_float(flag: str, text: str, *, positive: bool = False) -> float:
    """``--flag`` value as a finite float (``> 0`` if ``positive``); errors name the flag and the value.

    >>> parse_float("theta", "-4.3e-08")
    -4.3e-08
    >>> parse_float("R", "0", positive=True)
    Traceback (most recent call last):
    ...
    ValueError: --R='0' must be > 0
    """
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--{flag}={text!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"--{flag}={text!r} is not finite; it must be a finite real number")
    if positive and not value > 0:
        raise ValueError(f"--{flag}={text!r} must be > 0")
    return value


def parse_int(flag: str, text: str, *, minimum: int, maximum: int) -> int:
    """``--flag`` value as an integer in ``[minimum, maximum]``; errors name the flag, value and range.

    Sizes are bounded before any allocation, so an absurd value fails at once.

    >>> parse_int("bins", "30", minimum=1, maximum=10_000)
    30
    >>> parse_int("bins", "1e9", minimum=1, maximum=10_000)
    Traceback (most recent call last):
    ...
    ValueError: --bins='1e9' must be an integer in [1, 10000]
    """
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"--{flag}={text!r} must be an integer in [{minimum}, {maximum}]") from None
    if not minimum <= value <= maximum:
        raise ValueError(f"--{flag}={value} must be an integer in [{minimum}, {maximum}]")
    return value


class _Formatter(argparse.RawDescriptionHelpFormatter):
    """Help that states every default (unless the help text already does)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text.lower() or action.default in (None, False, argparse.SUPPRESS) or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _Formatter)
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_NUMBER  # `--theta -4.3e-08` is a value, not a flag

    def error(self, message):  # argparse's own usage errors: one line, status 2
        raise CliError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="oddgrowth", description=(__doc__ or "").splitlines()[0])
    sub = parser.add_subparsers(dest="verb", metavar="VERB", parser_class=_Parser)
    sub.required = True
    for module in VERBS.values():
        try:
            importlib.import_module(module).add_parser(sub)
        except ModuleNotFoundError as exc:  # a verb whose module is missing must not hide the others
            if exc.name != module:
                raise
    return parser


_FIELD = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)(=|: | is | must )")


def flag_message(message: str, parser: argparse.ArgumentParser | None) -> str:
    """Name a library field as the verb's flag: ``r_out=0.0 ...`` -> ``--r-out=0.0 ...``.

    Only a leading field name that is the destination of one of the verb's options is rewritten;
    anything else (file names, ``--flag`` already) is left as it is.
    """
    match = _FIELD.match(message)
    if parser is None or match is None:
        return message
    field = match.group(1)
    for action in parser._actions:
        if action.dest == field and action.option_strings:
            flag = max(action.option_strings, key=len)
            return flag + message[len(field):]
    return message


def _verb_parser(parser: argparse.ArgumentParser, verb: str | None) -> argparse.ArgumentParser | None:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and verb in action.choices:
            return action.choices[verb]
    return None


def _caused_by_interrupt(exc: BaseException) -> bool:
    seen: set[int] = set()
    cause: BaseException | None = exc
    while cause is not None and id(cause) not in seen:
        if isinstance(cause, KeyboardInterrupt):
            return True
        seen.add(id(cause))
        cause = cause.__cause__ or cause.__context__
    return False


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


#: Verbs whose work is MD: the BLAS of numpy is limited to one thread for them (see _single_threaded_blas).
SINGLE_THREADED_VERBS = ("simulate", "sweep", "reproduce")


def _single_threaded_blas() -> None:
    """One BLAS thread for the MD verbs, unless the user set the variables (effective before numpy's import).

    The MD loops take dot products of 2N-element arrays, which OpenBLAS splits over threads: a
    barostat step at N = 15000 costs twice the CPU with the default threads and no less wall time
    (``benchmarks/bench_blas_threads.py``; with the cores busy, the extra CPU becomes wall time).
    Runs of a sweep run side by side in processes anyway.
    """
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")


def main(argv: list[str] | None = None) -> int:
    """Run ``oddgrowth VERB ...``; return the exit status (never raises for user errors)."""
    with sigterm_as_interrupt():
        return _main(argv)


def _main(argv: list[str] | None) -> int:
    parser: argparse.ArgumentParser | None = None
    verb_parser = None
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        verb_parser = _verb_parser(parser, getattr(args, "verb", None))
        if getattr(args, "verb", None) in SINGLE_THREADED_VERBS:
            _single_threaded_blas()
        return int(args.run(args) or 0)
    except KeyboardInterrupt as exc:
        status, word = interrupt_status(exc)
        print(f"oddgrowth: {word}", file=sys.stderr)
        return status
    except ImportError as exc:
        if not _caused_by_interrupt(exc):
            raise
        # Ctrl-C while numpy/scipy were being imported: some packages re-raise it as an ImportError
        print("oddgrowth: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # the reader went away (e.g. `oddgrowth fit ... | head -1`): stop quietly, as Unix tools do
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except MemoryError:
        print("oddgrowth: error: not enough memory for this input; reduce its size", file=sys.stderr)
        return 2
    except (CliError, ValueError, TypeError, OSError, ArithmeticError) as exc:
        from ..numerics.chebyshev import SpectralResolutionError
        from ..theory.errors import ResonanceError

        if isinstance(exc, ArithmeticError) and not isinstance(exc, (OverflowError, ResonanceError,
                                                                     SpectralResolutionError)):
            raise  # ZeroDivisionError, FloatingPointError: a bug, not a user error
        if isinstance(exc, OverflowError):
            message = "overflow in float64 arithmetic: an input is too large for this computation"
        else:
            message = flag_message(_one_line(exc), verb_parser)
        print(f"oddgrowth: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
