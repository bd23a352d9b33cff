"""Reference outputs of a tiny ``oddgrowth sweep`` and ``oddgrowth reproduce`` (tests/test_experiments_reference.py).

First made with the command line of main at 88220d8 (before the sweeps called the library in their workers, issue
29). The identity with that old code was proven at e750e29 (the refactor: the sweeps' workers call the library,
before the issue-30 merge): tests/test_experiments_reference.py passed there byte for byte for both the sweep and
the reproduction, the library call and the command line. The outputs then changed on purpose (issue 30: the fit's
calibrated handedness cut, 2.365 s instead of 2 s, leaves two P = 0.005 packings unsigned and drops their
one-packing chirality warning; the fit warns beyond the linear regime, at P = 0.005, since main 1a9ab51; the rows
gained the columns ``tangential_magnitude_p``, ``_statistic``, ``growth_to_overlap``, ``_rms``, ``relax_method``,
``drag``; ``claims.json`` gained ``by_exponent``; the rows gained ``unjammed_after`` and the pressure claim names
the packings that unjammed on growth: one of the tiny reproduction's P = 0.005 packings does), so the files are
regenerated with the current code, and the test
now checks that the library call and the command line agree with each other and with the last regeneration. ``python
tests/data/make_experiments_reference.py`` (about two minutes on 2 cores) writes
``tests/data/experiments/{sweep,reproduce}/`` from the commands of :data:`SWEEP_ARGS` and :data:`REPRODUCE_ARGS`;
rerun it whenever the rows or claims change on purpose, and say why in the commit.

Normalised (:func:`normalise`), since they differ from run to run or from folder to folder:

- ``wall_time`` (each run's simulate wall time) and ``fit_seconds`` (of each run's and each group's fit): set to
  null in ``sweep.json`` and emptied in ``sweep.csv``;
- ``out`` (the output folder as given) in ``sweep.json`` and ``claims.json``: ``"OUT"``, and every path in that
  folder, wherever it stands (the ``figures`` of ``claims.json``, a fit's warning naming its run file in
  ``fit_warnings`` of ``sweep.csv`` and ``sweep.json``): ``OUT/fig1.png``, ``OUT/runs/...``.

Nothing else is changed: every other byte of ``sweep.csv``, ``sweep.json``, ``claims.json`` and ``claims.md`` is the
command's.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "experiments")
#: the fits' options of both commands: few null replicates and refits (a tiny run; the numbers are not the point)
FIT_ARGS = "--null-replicates 3 --refits 2"
#: a sweep of 4 runs (2 seeds x 2 curvatures at P = 2, N = 100) from 2 shared packings, and its 2 ensembles
SWEEP_ARGS = ("sweep", "--pressures", "2", "--seeds", "1,2", "--N", "100", "--R-ratios", "4,6",
              f"--fit-args={FIT_ARGS}", "--workers", "2", "--quiet")
#: the paper's experiment at N = 100, 2 seeds, its two scenes and R/r_out = 6: 12 runs from 4 packings (the last 4
#: the P = 0.005 packings grown uniformly); no figures (tests/test_reproduce.py draws them)
REPRODUCE_ARGS = ("reproduce", "--N", "100", "--seeds", "1,2", "--pressures", "2,0.005", "--R-ratios", "6",
                  f"--fit-args={FIT_ARGS}", "--workers", "2", "--quiet", "--no-figures")
#: the files compared, per command
SWEEP_FILES = ("sweep.csv", "sweep.json")
REPRODUCE_FILES = ("sweep.csv", "sweep.json", "claims.json", "claims.md")


#: ``"wall_time": <number>`` and ``"fit_seconds": <number>`` in a JSON document (any number, or null)
_TIMES = re.compile(r'("(?:wall_time|fit_seconds)": )(?:-?[0-9][0-9.eE+-]*|null)')


def normalise(name: str, text: str, out: str) -> str:
    """The text of output file ``name`` of a command run with ``--out out``, normalised as the module says (the
    text edited in place: every other byte stays the command's)."""
    if name == "sweep.csv":
        rows = list(csv.reader(io.StringIO(text)))
        column = rows[0].index("wall_time")
        for row in rows[1:]:
            row[column] = ""
        rows = [[cell.replace(out + os.sep, "OUT/") for cell in row] for row in rows]
        buffer = io.StringIO()
        csv.writer(buffer, lineterminator="\n").writerows(rows)
        return buffer.getvalue()
    if name in ("sweep.json", "claims.json"):
        text = _TIMES.sub(r"\1null", text)
        quoted = json.dumps(out)[1:-1]  # the folder as JSON writes it
        text = text.replace(f'"out": "{quoted}"', '"out": "OUT"')
        return text.replace(f"{quoted}{os.sep}", "OUT/")
    return text


def normalised_outputs(out: str, names) -> dict:
    """``{name: normalised text}`` of the files ``names`` in the folder ``out``."""
    texts = {}
    for name in names:
        with open(os.path.join(out, name), encoding="utf-8") as fh:
            texts[name] = normalise(name, fh.read(), out)
    return texts


def main() -> None:
    for label, args, names in (("sweep", SWEEP_ARGS, SWEEP_FILES), ("reproduce", REPRODUCE_ARGS, REPRODUCE_FILES)):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, label)
            subprocess.run([sys.executable, "-m", "oddgrowth", *args, "--out", out], check=True,
                           stdout=subprocess.DEVNULL)
            os.makedirs(os.path.join(HERE, label), exist_ok=True)
            for name, text in normalised_outputs(out, names).items():
                with open(os.path.join(HERE, label, name), "w", encoding="utf-8") as fh:
                    fh.write(text)


if __name__ == "__main__":
    main()
