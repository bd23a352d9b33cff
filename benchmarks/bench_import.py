"""Import cost of ``import oddgrowth, oddgrowth.numerics`` against the ``import numpy, scipy.special`` floor.

Run: ``python benchmarks/bench_import.py [--python PYTHON] [--runs 41]``.  Each measurement is a fresh interpreter
(``PYTHON -c``, run from an empty folder so that only the installed package counts) timing its own import
statement with ``time.perf_counter`` (the interpreter's start-up, the same for all, is left out); the statements
alternate run by run, so that a change of the machine's load hits all of them alike, and the medians are
reported.  Measure a regular install (``python -m venv /tmp/venv-import && /tmp/venv-import/bin/pip install .``
and ``--python /tmp/venv-import/bin/python``): an editable install adds its finder's cost to every import.
Writes the ``bench_import`` section of BENCHMARKS.md.

The goal (issue 27): the package's import at most 1.2x the floor.  ``import oddgrowth.numerics`` does not import
scipy.special (``numerics/_special.py`` imports it at the first use of a Bessel function), so the first solve
pays it; that row is reported too.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import write_section

#: the statements timed, in the order of each round: (label, setup, timed statement)
STATEMENTS = (
    ("floor: `import numpy, scipy.special`", "", "import numpy, scipy.special"),
    ("`import oddgrowth, oddgrowth.numerics`", "", "import oddgrowth, oddgrowth.numerics"),
    ("`import numpy` alone", "", "import numpy"),
    ("import + first `oddgrowth.displacement` call", "",
     "import oddgrowth, oddgrowth.numerics; oddgrowth.displacement([37.5], kappa=0.026, theta=0.5236, nu=0.35, "
     "R=450.0, r_out=75.0)"),
    ("`oddgrowth --help` (parser built, help printed)", "import contextlib, io",
     "from oddgrowth.cli import main\nwith contextlib.redirect_stdout(io.StringIO()), "
     "contextlib.suppress(SystemExit): main(['--help'])"),
)
#: the issue's target: the package's import at most this many times the floor's
TARGET_RATIO = 1.2

TIMER = """
import time
{setup}
start = time.perf_counter()
{statement}
print(time.perf_counter() - start)
"""


def _time(python: str, setup: str, statement: str, cwd: str) -> float:
    code = TIMER.format(setup=setup, statement=statement)
    out = subprocess.run([python, "-c", code], capture_output=True, text=True, cwd=cwd, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def _versions(python: str, cwd: str) -> str:
    code = ("import platform, os, numpy, scipy, oddgrowth, importlib.util as u; "
            "origin = u.find_spec('oddgrowth').origin; "
            "print(f'{platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, numpy '"
            "f'{numpy.__version__}, scipy {scipy.__version__}; oddgrowth from {origin}')")
    return subprocess.run([python, "-c", code], capture_output=True, text=True, cwd=cwd, check=True).stdout.strip()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--python", default=sys.executable, help="interpreter whose install is measured")
    parser.add_argument("--runs", type=int, default=41, help="fresh interpreters per statement (default 41)")
    parser.add_argument("--no-write", action="store_true", help="print only; leave BENCHMARKS.md alone")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as empty:
        for _, setup, statement in STATEMENTS:  # warm the file cache and the .pyc files once
            _time(args.python, setup, statement, empty)
        times: list[list[float]] = [[] for _ in STATEMENTS]
        for _ in range(args.runs):
            for i, (_, setup, statement) in enumerate(STATEMENTS):
                times[i].append(_time(args.python, setup, statement, empty))
        machine = _versions(args.python, empty)
    medians = [statistics.median(t) for t in times]
    floor = medians[0]
    rows = ["| statement | median [ms] | min [ms] | / floor |", "|---|---:|---:|---:|"]
    for (label, _, _), median, t in zip(STATEMENTS, medians, times):
        rows.append(f"| {label} | {median * 1e3:.1f} | {min(t) * 1e3:.1f} | {median / floor:.2f}x |")
    ratio = medians[1] / floor
    verdict = "met" if ratio <= TARGET_RATIO else "NOT met"
    command = f"python benchmarks/bench_import.py --python {args.python}" + (
        f" --runs {args.runs}" if args.runs != 41 else "")
    body = "\n".join([
        "## Import cost (issue 27)",
        "",
        f"Command: `{command}` (a regular `pip install .` in its own venv). Machine: {machine}.",
        f"Medians of {args.runs} fresh interpreters per statement, the statements alternating; each times its own "
        "import (the interpreter's start-up left out).",
        "",
        *rows,
        "",
        f"`import oddgrowth, oddgrowth.numerics` / floor = {ratio:.2f}x (target <= {TARGET_RATIO}x: {verdict}). "
        "scipy.special is imported at the first Bessel function a call needs (`numerics/_special.py`), so the "
        "package's import no longer loads it, nor what it drags in (numpy.testing, unittest, importlib.metadata, "
        "email, subprocess, hashlib); the first solve pays it (the row above). `tests/test_packaging.py` checks "
        "the modules an import loads, without timing.",
    ])
    print(body)
    if not args.no_write:
        write_section("bench_import", body)
    return 0


if __name__ == "__main__":
    sys.exit(main())
