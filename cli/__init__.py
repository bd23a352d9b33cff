"""oddgrowth: odd dipole screening with differential growth; one command, several verbs.

Each verb lives in its own module of this package that defines ``add_parser(subparsers)``; heavy
imports happen inside the verb's ``run`` so that ``oddgrowth --help`` stays fast. Errors in the
arguments or the input are one line on stderr and exit status 2, never a traceback; the library
names fields (``r_out=0.0 must be > 0``) and :func:`main` names them as the verb's flags
(``--r-out=0.0 must be > 0``).

Exit status: 0 success; 2 bad arguments or input (or no unique answer, e.g. an exact resonance);
3 a relaxation that did not converge (``simulate``); 130 interrupted (SIGINT); 141 output pipe closed;
143 terminated (SIGTERM, handled as SIGINT is: children stopped, checkpoints kept, one line).  The line of
an interrupt of a long verb (simulate, fit, sweep, reproduce) says how to resume, or that there is nothing
to resume (:func:`_interrupted`).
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
    "moduli": "oddgrowth.cli.moduli",
    "regime-map": "oddgrowth.cli.regime_map",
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
        # main prints "oddgrowth: error: "; a verb's parser adds its verb ("fit: the following arguments ...")
        verb = self.prog.removeprefix("oddgrowth").strip()
        raise CliError(f"{verb}: {message}" if verb else message)


def build_parser() -> argparse.ArgumentParser:
    from oddgrowth import __version__

    parser = _Parser(prog="oddgrowth", description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--version", action="version", version=f"oddgrowth {__version__}")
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
#: A library's advice in Python syntax inside a message: ``give source='exact' or no source``, ``pass R=...``.
#: ``give``/``pass`` only with a value (``does not give center`` is no advice), ``or no`` without one.
_ADVICE = re.compile(r"\b(?:(give|pass) ([A-Za-z_][A-Za-z0-9_]*)=('?)([^'\s,;()]*)\3|(or no) ([A-Za-z_][A-Za-z0-9_]*))"
                     r"(?=[\s,;.)]|$)")


def _flag_of(parser: argparse.ArgumentParser, field: str) -> str | None:
    """The (longest) flag of the verb's option whose destination is ``field``, if any."""
    for action in parser._actions:
        if action.dest == field and action.option_strings:
            return max(action.option_strings, key=len)
    return None


def flag_message(message: str, parser: argparse.ArgumentParser | None) -> str:
    """Name a library field as the verb's flag: ``r_out=0.0 ...`` -> ``--r-out=0.0 ...``, and its advice
    ``give source='exact' or no source`` -> ``give --source exact or no --source``.

    Only a leading field name, or one that follows ``give``, ``pass`` or ``or no``, that is the destination of
    one of the verb's options is rewritten; anything else (file names, ``--flag`` already) is left as it is.
    """
    if parser is None:
        return message
    match = _FIELD.match(message)
    if match is not None:
        flag = _flag_of(parser, match.group(1))
        if flag is not None:
            message = flag + message[len(match.group(1)):]

    def advice(m: re.Match) -> str:
        verb, field, value = (m.group(1), m.group(2), m.group(4)) if m.group(1) else (m.group(5), m.group(6), "")
        flag = _flag_of(parser, field)
        if flag is None:
            return m.group(0)
        return f"{verb} {flag}" + (f" {value}" if value else "")

    return _ADVICE.sub(advice, message)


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
SINGLE_THREADED_VERBS = ("simulate", "sweep", "reproduce", "regime-map")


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


#: The line of an interrupt before the command line was parsed (no verb yet: nothing was done).
BEFORE_START = " before the command started: nothing was done, nothing to resume; rerun the same command"


def _interrupted(exc: BaseException, args: argparse.Namespace | None) -> int:
    """Print the one line of an interrupt (Ctrl-C) or a termination (SIGTERM) and return its exit status.

    A long verb says what to do next: its parser's ``on_interrupt(args)`` default (a verb's ``run`` may replace it
    on ``args`` as its work goes on) gives the rest of the line, how to resume or that there is nothing to resume
    ("; checkpoint ... kept: rerun with --resume").  An interrupt that arrives before the command line is parsed
    says that nothing was done; the short verbs say only ``interrupted``.
    """
    status, word = interrupt_status(exc) if isinstance(exc, KeyboardInterrupt) else (EXIT_INTERRUPTED, "interrupted")
    advice = getattr(args, "on_interrupt", None)
    if args is None:
        tail = BEFORE_START
    else:
        try:
            tail = advice(args) if advice is not None else ""
        except Exception:  # the advice looks at files: never let it hide the interrupt
            tail = ""
    print(f"oddgrowth: {word}{tail}", file=sys.stderr)
    return status


def _main(argv: list[str] | None) -> int:
    parser: argparse.ArgumentParser | None = None
    verb_parser = None
    args: argparse.Namespace | None = None
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        verb_parser = _verb_parser(parser, getattr(args, "verb", None))
        if getattr(args, "verb", None) in SINGLE_THREADED_VERBS:
            _single_threaded_blas()
        return int(args.run(args) or 0)
    except KeyboardInterrupt as exc:
        return _interrupted(exc, args)
    except ImportError as exc:
        if not _caused_by_interrupt(exc):
            raise
        # Ctrl-C while numpy/scipy were being imported: some packages re-raise it as an ImportError
        return _interrupted(exc, args)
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
