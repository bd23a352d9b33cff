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
``tests/data/experiments/{sweep,reproduce}/`` from the commands of :data:`SWEEP_ARGS` and :data:`REPRODUCE_ARGS`,
and ``host.json``, the :func:`arithmetic_fingerprint` of the machine that made them; rerun it whenever the rows or
claims change on purpose, and say why in the commit.

**Another machine, other last digits.** The outputs are byte for byte the reference's only where floating point
rounds as on the machine that made it: another CPU's BLAS kernels (OpenBLAS picks them by CPU) round dot products
otherwise in the last place.  Measured between two hosts of this workplace (an earlier one, its CPU not recorded,
and an AMD EPYC, 2026-12-25): the P = 2 rows of the tiny sweep agree to 8.3e-6 relative (a fitted nu of a flat
likelihood; most cells to 1e-10), while jamming at P = 0.005 amplifies the round-off into another jammed packing
(r_out 6.2657 against 6.2615 at N = 100) and so other fits and verdicts.  The test compares bytes where the
fingerprint is the reference's and, elsewhere, what round-off cannot change (:data:`RTOL` for the runs at
:data:`TOLERANT_PRESSURE`, the rows, columns and claims for the rest); the library call and the command line on one
machine agree byte for byte everywhere.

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
import hashlib
import io
import json
import os
import platform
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
#: the machine that made the reference (:func:`arithmetic_fingerprint`)
HOST = os.path.join(HERE, "host.json")
#: on another machine, the runs jammed at this pressure must match the reference to :data:`RTOL` (relative) in every
#: number (they converge without rearranging: 8.3e-6 at most between two hosts); the others only in kind
TOLERANT_PRESSURE = 2.0
RTOL = 1e-4
#: columns left out of that comparison: the largest force left where the relaxation stopped (below f_tol; its digits
#: are those of the stopping step, 3e-4 relative apart between the two hosts)
RESIDUAL_COLUMNS = ("max_force_after",)
#: the BLAS threads of the fingerprint, as the MD verbs run (their products' rounding depends on the thread count)
_ONE_THREAD = {name: "1" for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")}


def arithmetic_fingerprint() -> str:
    """A hash of how this machine rounds what the runs compute: matrix products and solves (BLAS and LAPACK, whose
    kernels depend on the CPU), reductions and elementary functions (numpy's SIMD loops).  Independent of
    oddgrowth's code, so a change of that code cannot change it.  Computed in an interpreter of its own with one BLAS
    thread, as the runs are (the rounding of a product depends on the thread count too)."""
    done = subprocess.run([sys.executable, os.path.abspath(__file__), "--fingerprint"], check=True,
                          capture_output=True, text=True, env={**os.environ, **_ONE_THREAD})
    return done.stdout.strip()


def _fingerprint_here() -> str:
    import numpy as np

    rng = np.random.default_rng(20261225)
    a, b = rng.standard_normal((97, 89)), rng.standard_normal((89, 83))
    v = rng.standard_normal(10007)
    square = a[:89] @ a[:89].T + 89 * np.eye(89)
    parts = (a @ b, v @ v, np.sum(v), np.sqrt(np.abs(v)), np.exp(v / 4), np.hypot(v, v[::-1]),
             np.linalg.solve(square, b[:, 0]), np.linalg.eigvalsh(square))
    digest = hashlib.sha256()
    for part in parts:
        digest.update(np.ascontiguousarray(part, dtype=np.float64).tobytes())
    return digest.hexdigest()


def host_record() -> dict:
    """What :data:`HOST` holds: the fingerprint, and for a reader the machine and the numpy that made it."""
    import numpy as np

    cpu = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            cpu = next((line.split(":", 1)[1].strip() for line in fh if line.startswith("model name")), "")
    except OSError:
        pass
    return {"fingerprint": arithmetic_fingerprint(), "machine": platform.machine(), "cpu": cpu,
            "numpy": np.__version__}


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
    with open(HOST, "w", encoding="utf-8") as fh:
        json.dump(host_record(), fh, indent=1)
        fh.write("\n")


if __name__ == "__main__":
    if sys.argv[1:] == ["--fingerprint"]:
        print(_fingerprint_here())
    else:
        main()
