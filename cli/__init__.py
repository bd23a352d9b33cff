"""oddgrowth: odd dipole screening with differential growth; one command, several verbs.

Each verb lives in its own module that defines ``add_parser(subparsers)``;
heavy imports happen inside the verb's ``run`` so that ``oddgrowth --help``
stays fast.  Errors in the arguments or the input are one line on stderr and
exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import math
import sys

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


class CliError(Exception):
    """A user error: printed as one line, exit status 2."""


def parse_float(flag: str, text: str, *, positive: bool = False) -> float:
    """``--flag`` value as a finite float (``> 0`` if ``positive``); errors name the flag and the value."""
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"--{flag}={text!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"--{flag}={text!r} is not finite; it must be a finite real number")
    if positive and not value > 0:
        raise ValueError(f"--{flag}={text!r} must be > 0")
    return value


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own usage errors: one line, status 2
        raise CliError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="oddgrowth", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="verb", metavar="VERB", parser_class=_Parser)
    sub.required = True
    for verb, module in VERBS.items():
        try:
            importlib.import_module(module).add_parser(sub)
        except ModuleNotFoundError as exc:  # a verb whose module is missing must not hide the others
            if exc.name != module:
                raise
    return parser


def main(argv=None) -> int:
    from ..theory.errors import ResonanceError

    try:
        args = build_parser().parse_args(argv)
        return int(args.run(args) or 0)
    except (CliError, ValueError, TypeError, ResonanceError, OSError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"oddgrowth: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("oddgrowth: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
