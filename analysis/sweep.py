"""Sweeps of the growth experiment: every combination of pressure, seed, R/r_out and growth exponent.

A sweep runs ``oddgrowth simulate`` once per combination (a *run*), in parallel worker processes,
then ``oddgrowth fit`` on every finished run (and its binned profile, for figures) and on each
*group* (the runs that differ only by seed: an ensemble), and writes one row per run to
``sweep.csv`` and ``sweep.json`` in the output folder.

The command line is the interface to the engine and the fitter (``python -m oddgrowth simulate ...``
in a subprocess): it is the stable contract of both, it isolates a crash or a leak of one run from the
others, and it lets ``KeyboardInterrupt`` stop the workers cleanly.

Layout of the output folder ``DIR``::

    DIR/runs/<name>.npz           one simulate output per run (written atomically by simulate)
    DIR/runs/<name>.npz.checkpoint.npz   simulate's checkpoint of an unfinished run (kept for resume)
    DIR/fits/<name>.fit.json      `oddgrowth fit --json` of the run, with the identity of its input
    DIR/fits/<name>.profile.json  the binned profile of the run, as `oddgrowth profile --json` has it
    DIR/fits/<group>.ensemble.json  `oddgrowth fit --json` of the group's runs together
    DIR/logs/<name>.*.log         stderr of each subprocess
    DIR/sweep.csv, DIR/sweep.json one row per run (written atomically)

**Resume.**  A run counts as done only when ``runs/<name>.npz`` loads, holds both relaxed states
(``converged_before`` and ``converged_after``) and the parameters of its name; simulate writes it
atomically, so a killed run leaves at most a checkpoint (continued with ``--resume``) and a stale
temporary file (removed).  A fit is redone only when its input file changed (size and mtime) or
its options did.  A lock file keeps two sweeps from sharing one folder.

**Shared packings.**  Runs that differ only in ``R_ratio`` or ``growth_exponent`` start from the same
jammed packing (placement and compression depend only on ``N``, the pressure, the seed and the
engine).  The first of them is simulated in full; the others start from its pre-growth state with
``--initial`` (relaxed again under the same force law: zero iterations), which skips the compression,
the most expensive phase.  ``share_packings=False`` simulates every run from scratch.

**Model-free tangential amplitude.**  Each row carries ``tangential_amplitude`` ``A`` and its error.
When the fit reports ``samples[0].tangential`` (the fitter's model-free measure) that is used;
otherwise :func:`tangential_amplitude` computes one: the least-squares amplitude of the
per-particle ``d_theta`` on the fixed positive shape ``g(x) = 4 x (1 - x)``, ``x = r/r_out``
(``A`` is the peak of the fitted shape), with a delete-one-sector jackknife error over 8 angular
sectors (correlated swirls move whole sectors; the jackknife is deterministic and mirror-invariant,
so a mirror image flips ``A`` exactly and keeps its error).  ``tangential_source`` says which.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import logging
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .._files import atomic_write

__all__ = [
    "CSV_FIELDS",
    "MAX_N",
    "MAX_RUNS",
    "MAX_VALUES",
    "MIN_N",
    "RunSpec",
    "SweepResult",
    "SweepSpec",
    "fit_summary",
    "load_sweep",
    "run_is_complete",
    "run_sweep",
    "tangential_amplitude",
]

logger = logging.getLogger(__name__)

#: At most this many values in each list of a sweep (pressures, seeds, R/r_out, growth exponents).
MAX_VALUES = 64
#: At most this many runs in one sweep (a sweep of this size at N = 2000 is about a day on 2 cores).
MAX_RUNS = 512
#: Smallest packing: below ~50 disks a radial profile has fewer bins than the fit has parameters.
MIN_N = 50
#: Largest packing: 4x the paper's N = 15000.
MAX_N = 60_000
#: Engines ``oddgrowth simulate --engine`` knows; ``None`` passes no ``--engine`` (its default).
ENGINES = ("numpy", "lammps")
#: Angular sectors of the jackknife error of the model-free tangential amplitude (as the fitter's bootstrap).
TANGENTIAL_SECTORS = 8
#: A sample's handedness is nonzero only when ``|A|`` exceeds this many standard errors (as the fitter's).
HANDEDNESS_SIGMAS = 2.0
#: Seconds between progress lines of a running sweep.
DEFAULT_PROGRESS_INTERVAL = 15.0

#: Columns of ``sweep.csv`` (every row of ``sweep.json`` has these keys and a few structured ones).
CSV_FIELDS = (
    "name", "status", "error", "N", "pressure", "seed", "R_ratio", "growth_exponent", "engine",
    "initial_from", "r_out", "R", "pressure_before", "pressure_after", "pressure_change",
    "packing_fraction_before", "packing_fraction_after", "area_ratio", "max_force_after", "wall_time",
    "model", "odd_kappa", "odd_kappa_stderr", "odd_theta", "odd_theta_stderr", "odd_nu", "odd_nu_stderr",
    "odd_kappa_r_out2", "odd_chi2_dof", "odd_converged", "even_kappa", "even_nu", "even_chi2_dof",
    "elastic_nu", "elastic_nu_stderr", "elastic_chi2_dof", "tangential_amplitude", "tangential_stderr",
    "handedness", "tangential_source", "odd_vs_even_p", "fit_warnings",
)


def _number_text(x: float) -> str:
    """Shortest text that reads back as ``x`` (``2``, ``0.005``, ``6``, ``0.25``)."""
    short = f"{x:g}"
    return short if float(short) == x else repr(float(x))


@dataclass(frozen=True)
class RunSpec:
    """One simulation of a sweep.  ``engine=None`` leaves simulate's default engine."""

    N: int
    pressure: float
    seed: int
    R_ratio: float
    growth_exponent: float
    engine: str | None = None

    @property
    def name(self) -> str:
        """File stem naming every parameter, e.g. ``N2000_P0.005_Rr6_a0.5_s1``."""
        tail = f"_{self.engine}" if self.engine else ""
        return (f"N{self.N}_P{_number_text(self.pressure)}_Rr{_number_text(self.R_ratio)}"
                f"_a{_number_text(self.growth_exponent)}_s{self.seed}{tail}")

    @property
    def group(self) -> str:
        """Name of the ensemble this run belongs to (every parameter but the seed)."""
        tail = f"_{self.engine}" if self.engine else ""
        return (f"N{self.N}_P{_number_text(self.pressure)}_Rr{_number_text(self.R_ratio)}"
                f"_a{_number_text(self.growth_exponent)}{tail}")

    @property
    def packing_key(self) -> tuple:
        """Runs with equal keys start from the same jammed packing."""
        return (self.N, self.pressure, self.seed, self.engine)

    def simulate_argv(self, out: str, *, initial: str | None = None, options: Sequence[str] = ()) -> list[str]:
        """Arguments of ``oddgrowth simulate`` for this run (without the program)."""
        argv = ["simulate", "--N", str(self.N), "--pressure", repr(float(self.pressure)), "--seed", str(self.seed),
                "--R-ratio", repr(float(self.R_ratio)), "--growth-exponent", repr(float(self.growth_exponent)),
                "--out", out, "--resume", "--progress-interval", "30"]
        if self.engine is not None:
            argv += ["--engine", self.engine]
        if initial is not None:
            argv += ["--initial", initial]
        return argv + list(options)


def _float_list(name: str, values: Iterable, *, lower: float, lower_open: bool = True,
                upper: float = math.inf) -> tuple[float, ...]:
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{name}: {v!r} is not a number")
        x = float(v)
        ok = math.isfinite(x) and (x > lower if lower_open else x >= lower) and x <= upper
        if not ok:
            bound = f"> {lower:g}" if lower_open else f">= {lower:g}"
            if math.isfinite(upper):
                bound += f" and <= {upper:g}"
            raise ValueError(f"{name}: {v!r} must be finite and {bound}")
        out.append(x)
    return _checked_list(name, out)


def _checked_list(name: str, values: list) -> tuple:
    if not values:
        raise ValueError(f"{name}: the list is empty; give at least one value")
    if len(values) > MAX_VALUES:
        raise ValueError(f"{name}: {len(values)} values; at most {MAX_VALUES}")
    if len(set(values)) != len(values):
        raise ValueError(f"{name}: {values!r} has repeated values")
    return tuple(values)


@dataclass(frozen=True)
class SweepSpec:
    """Every combination of ``pressures x seeds x R_ratios x growth_exponents`` at one ``N`` and engine.

    Validated once; errors name the field (``pressures: -1.0 must be finite and > 0``).

    Examples
    --------
    >>> spec = SweepSpec(pressures=(2, 0.005), seeds=(1, 2))
    >>> [run.name for run in spec.runs()][:2]
    ['N2000_P2_Rr6_a0.5_s1', 'N2000_P2_Rr6_a0.5_s2']
    >>> SweepSpec(pressures=(), seeds=(1,))
    Traceback (most recent call last):
    ...
    ValueError: pressures: the list is empty; give at least one value
    """

    pressures: tuple[float, ...]
    seeds: tuple[int, ...]
    R_ratios: tuple[float, ...] = (6.0,)
    growth_exponents: tuple[float, ...] = (0.5,)
    N: int = 2000
    engine: str | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "pressures", _float_list("pressures", self.pressures, lower=0.0))
        set_(self, "R_ratios", _float_list("R_ratios", self.R_ratios, lower=0.5))
        set_(self, "growth_exponents", _float_list("growth_exponents", self.growth_exponents, lower=0.0, upper=2.0))
        seeds = []
        for s in self.seeds:
            if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0:
                raise ValueError(f"seeds: {s!r} must be an integer >= 0")
            seeds.append(int(s))
        set_(self, "seeds", _checked_list("seeds", seeds))
        if isinstance(self.N, bool) or not isinstance(self.N, (int, np.integer)) or not MIN_N <= self.N <= MAX_N:
            raise ValueError(f"N={self.N!r} must be an integer in [{MIN_N}, {MAX_N}]")
        set_(self, "N", int(self.N))
        if self.engine is not None and self.engine not in ENGINES:
            raise ValueError(f"engine={self.engine!r} must be one of {', '.join(ENGINES)}")
        n_runs = len(self.pressures) * len(self.seeds) * len(self.R_ratios) * len(self.growth_exponents)
        if n_runs > MAX_RUNS:
            raise ValueError(f"pressures x seeds x R_ratios x growth_exponents = {n_runs} runs; at most {MAX_RUNS}")
        names = [r.name for r in self.runs()]
        if len(set(names)) != len(names):
            raise ValueError("pressures, R_ratios or growth_exponents: values too close to tell apart in run names")

    def runs(self) -> list[RunSpec]:
        """The runs, ordered by pressure, R/r_out, growth exponent, seed (so groups are contiguous)."""
        return [RunSpec(self.N, p, s, q, a, self.engine) for p in self.pressures for q in self.R_ratios
                for a in self.growth_exponents for s in self.seeds]

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}


# ---------------------------------------------------------------------------------------------
# Reading runs and fits


def _npz_scalar(a, key, default=None):
    if key not in a.files:
        return default
    value = a[key]
    if value.ndim != 0:
        return value
    item = value.item()
    return item


def run_is_complete(path: str, run: RunSpec | None = None) -> bool:
    """True when ``path`` is a finished simulate output (both states relaxed) of ``run``.

    A missing, truncated or unreadable file is not complete.  A complete file of *another* run
    (different parameters under this name) raises ``ValueError``: it must not be silently replaced.

    Examples
    --------
    >>> run_is_complete("/nonexistent/run.npz")
    False
    """
    if not os.path.isfile(path):
        return False
    try:
        with np.load(path, allow_pickle=False) as a:
            needed = ("positions_before", "positions_after", "converged_before", "converged_after")
            if any(k not in a.files for k in needed):
                return False
            done = bool(a["converged_before"]) and bool(a["converged_after"])
            identity = {k: _npz_scalar(a, k) for k in ("N", "seed", "pressure_target", "R_ratio", "growth_exponent")}
            engine = _npz_scalar(a, "engine")
    except Exception:  # a damaged zip can raise almost anything (BadZipFile, EOFError, ValueError, OSError)
        return False
    if done and run is not None:
        expected = {"N": run.N, "seed": run.seed, "pressure_target": run.pressure, "R_ratio": run.R_ratio,
                    "growth_exponent": run.growth_exponent}
        for key, want in expected.items():
            got = identity[key]
            if got is None:
                continue
            if not np.isclose(float(got), float(want), rtol=1e-12, atol=0.0):
                raise ValueError(f"{path}: holds a run with {key}={got!r}, not {want!r}; "
                                 "move it away or use another out")
        if run.engine is not None and engine is not None and str(engine) != run.engine:
            raise ValueError(f"{path}: holds a run of engine={engine!r}, not {run.engine!r}")
    return done


def tangential_amplitude(positions_before, positions_after, center, r_out: float,
                         *, sectors: int = TANGENTIAL_SECTORS) -> tuple[float, float]:
    """Model-free amplitude ``A`` of the angle-averaged ``d_theta`` and its sector-jackknife error.

    ``A = sum_i g_i d_theta_i / sum_i g_i^2`` over the particles inside ``r_out`` (positions
    before growth relative to ``center``), ``g = 4 x (1 - x)``, ``x = r/r_out``: the peak of the
    best-fitting fixed positive shape.  The error is the delete-one-sector jackknife over
    ``sectors`` equal angular sectors.  Shapes: positions ``[n, 2]``, ``center`` ``[2]``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> x0 = rng.uniform(-1, 1, (4000, 2))
    >>> r = np.hypot(x0[:, 0], x0[:, 1]); e_t = np.stack([-x0[:, 1], x0[:, 0]], 1) / r[:, None]
    >>> x1 = x0 + 0.01 * (4 * r * (1 - r))[:, None] * e_t      # a pure swirl of peak 0.01
    >>> A, s = tangential_amplitude(x0, x1, [0, 0], 1.0)
    >>> round(A, 6), s < 1e-9
    (0.01, True)
    >>> mirror = np.array([1.0, -1.0])
    >>> round(tangential_amplitude(x0 * mirror, x1 * mirror, [0, 0], 1.0)[0], 6)
    -0.01
    """
    x0 = np.asarray(positions_before, dtype=float) - np.asarray(center, dtype=float)
    d = np.asarray(positions_after, dtype=float) - np.asarray(positions_before, dtype=float)
    r = np.hypot(x0[:, 0], x0[:, 1])
    keep = (r > 0) & (r <= r_out)
    x0, d, r = x0[keep], d[keep], r[keep]
    if r.size < 2 * sectors:
        raise ValueError(f"positions: {r.size} particles inside r_out={r_out:g}; need at least {2 * sectors}")
    d_theta = (x0[:, 0] * d[:, 1] - x0[:, 1] * d[:, 0]) / r
    x = r / r_out
    g = 4.0 * x * (1.0 - x)
    angle = np.mod(np.arctan2(x0[:, 1], x0[:, 0]), 2 * np.pi)
    sector = np.minimum((angle / (2 * np.pi / sectors)).astype(int), sectors - 1)
    gd = np.bincount(sector, weights=g * d_theta, minlength=sectors)
    gg = np.bincount(sector, weights=g * g, minlength=sectors)
    amplitude = float(gd.sum() / gg.sum())
    leave_out = (gd.sum() - gd) / (gg.sum() - gg)
    jack = math.sqrt((sectors - 1) / sectors * float(np.sum((leave_out - leave_out.mean()) ** 2)))
    return amplitude, jack


def _block(doc: dict, name: str) -> dict | None:
    block = doc.get(name)
    if not isinstance(block, dict):
        return None
    params = block.get("params", block)
    stderr = block.get("stderr", {})
    return {"params": {k: v for k, v in params.items() if isinstance(v, (int, float))},
            "stderr": {k: v for k, v in stderr.items() if isinstance(v, (int, float))},
            "chi2_dof": block.get("chi2_dof"), "converged": block.get("converged"),
            "warnings": list(block.get("warnings", []))}


def fit_summary(doc: dict) -> dict:
    """What a sweep needs from an ``oddgrowth fit --json`` document, in either of its formats.

    Reads the blocks ``elastic``, ``odd`` and (newer format) ``even``; ``samples[i].tangential``
    and ``chirality`` (newer: the odd-versus-even test of the joint fit); ``ensemble``
    (``chiral``/``p_value`` newer, ``supports_nonzero_theta``/``sign_test_p`` older; the older
    ensemble's signs are those of the fitted ``kappa_o``, so they are marked ``"model-based"``).
    Missing pieces are ``None``.

    Examples
    --------
    >>> old = {"model": "odd", "odd": {"params": {"kappa": 0.02, "theta": 0.5, "nu": 0.3},
    ...        "stderr": {"kappa": 0.01, "theta": 0.1, "nu": 0.1}}, "elastic": {"params": {"nu": 0.2}},
    ...        "r_out": 27.0, "samples": [{"source": "a.npz"}]}
    >>> s = fit_summary(old)
    >>> s["model"], s["odd"]["params"]["nu"], s["even"], s["tangential"]
    ('odd', 0.3, None, [None])
    """
    samples = doc.get("samples") or []
    tangential = []
    for sample in samples:
        t = sample.get("tangential") if isinstance(sample, dict) else None
        tangential.append({"amplitude": t.get("amplitude"), "stderr": t.get("stderr"),
                           "handedness": t.get("handedness")} if isinstance(t, dict) else None)
    ensemble = doc.get("ensemble")
    ens = None
    if isinstance(ensemble, dict):
        if "p_value" in ensemble or "chiral" in ensemble:
            ens = {"chiral": ensemble.get("chiral"), "p_value": ensemble.get("p_value"),
                   "test": ensemble.get("test"), "n_plus": ensemble.get("n_plus"),
                   "n_minus": ensemble.get("n_minus"), "n_zero": ensemble.get("n_zero"),
                   "basis": "model-free"}
        else:
            ens = {"chiral": ensemble.get("supports_nonzero_theta"), "p_value": ensemble.get("sign_test_p"),
                   "test": "sign test on sign(kappa_o)", "n_plus": ensemble.get("n_positive"),
                   "n_minus": ensemble.get("n_negative"), "n_zero": ensemble.get("n_unsigned"),
                   "basis": "model-based"}
    chirality = doc.get("chirality")
    odd_vs_even = ({"p_value": chirality.get("p_value"), "chiral": chirality.get("chiral"),
                    "test": chirality.get("test")} if isinstance(chirality, dict) else None)
    return {"model": doc.get("model"), "elastic": _block(doc, "elastic"), "even": _block(doc, "even"),
            "odd": _block(doc, "odd"), "r_out": doc.get("r_out"), "R": doc.get("R"),
            "warnings": list(doc.get("warnings", [])), "tangential": tangential, "ensemble": ens,
            "odd_vs_even": odd_vs_even}


# ---------------------------------------------------------------------------------------------
# Running subprocesses


@dataclass
class _Job:
    name: str
    argv: list[str]
    log_path: str
    stdout_path: str | None = None
    after: str | None = None  # name of a job that must succeed first
    argv_if_after_failed: list[str] | None = None
    # filled in while running
    proc: Any = None
    started: float = 0.0
    seconds: float = 0.0
    returncode: int | None = None
    error: str = ""


def _last_line(path: str) -> str:
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            lines = [ln.strip() for ln in fh if ln.strip()]
    except OSError:
        return ""
    errors = [ln for ln in lines if "error" in ln.lower()]
    return (errors or lines or [""])[-1][:500]


def _fmt_seconds(s: float) -> str:
    s = max(0.0, s)
    if s < 90:
        return f"{s:.0f}s"
    if s < 5400:
        return f"{s / 60:.1f}min"
    return f"{s / 3600:.1f}h"


def _run_jobs(jobs: list[_Job], *, workers: int, python: str, log: Callable[[str], None], label: str,
              progress_interval: float, env: dict | None) -> None:
    """Run ``jobs`` with at most ``workers`` at a time; dependencies by ``after``; progress with an ETA."""
    by_name = {j.name: j for j in jobs}
    waiting = list(jobs)
    running: list[_Job] = []
    finished: list[_Job] = []
    t0 = time.monotonic()
    last_report = -math.inf

    def report(force=False):
        nonlocal last_report
        now = time.monotonic()
        if not force and now - last_report < progress_interval:
            return
        last_report = now
        done = [j for j in finished if j.returncode == 0]
        failed = len(finished) - len(done)
        if done:
            mean = sum(j.seconds for j in done) / len(done)
            left = mean * len(waiting) + sum(max(mean - (now - j.started), 0.0) for j in running)
            eta = "ETA ~" + _fmt_seconds(left / max(1, min(workers, len(waiting) + len(running))))
        else:
            eta = "ETA unknown"
        log(f"{label}: {len(finished)}/{len(jobs)} done" + (f" ({failed} failed)" if failed else "")
            + f", {len(running)} running, {len(waiting)} waiting; elapsed {_fmt_seconds(now - t0)}, {eta}")

    def start(job: _Job):
        argv = job.argv
        dep = by_name.get(job.after) if job.after else None
        if dep is not None and dep.returncode != 0 and job.argv_if_after_failed is not None:
            argv = job.argv_if_after_failed
        with contextlib.ExitStack() as stack:
            out: Any = stack.enter_context(open(job.stdout_path, "wb")) if job.stdout_path else subprocess.DEVNULL
            err = stack.enter_context(open(job.log_path, "wb"))
            job.proc = subprocess.Popen([python, "-m", "oddgrowth", *argv], stdout=out, stderr=err,
                                        stdin=subprocess.DEVNULL, env=env)
        job.started = time.monotonic()
        running.append(job)

    def ready(job: _Job) -> bool:
        dep = by_name.get(job.after) if job.after else None
        return dep is None or dep.returncode is not None

    if not jobs:
        return
    report(force=True)
    try:
        while waiting or running:
            for job in list(running):
                rc = job.proc.poll()
                if rc is None:
                    continue
                job.returncode, job.seconds = rc, time.monotonic() - job.started
                if rc != 0:
                    job.error = _last_line(job.log_path) or f"exit status {rc}"
                    log(f"{label}: {job.name} failed: {job.error}")
                running.remove(job)
                finished.append(job)
                last_report = -math.inf
            while len(running) < workers:
                nxt = next((j for j in waiting if ready(j)), None)
                if nxt is None:
                    break
                dep = by_name.get(nxt.after) if nxt.after else None
                waiting.remove(nxt)
                if dep is not None and dep.returncode != 0 and nxt.argv_if_after_failed is None:
                    nxt.returncode, nxt.error = -1, f"not run: {dep.name} failed"
                    finished.append(nxt)
                    continue
                start(nxt)
            report()
            if running:
                time.sleep(0.2)
    except BaseException:
        for job in running:
            with contextlib.suppress(OSError):
                job.proc.terminate()
        for job in running:
            with contextlib.suppress(Exception):
                job.proc.wait(timeout=30)
        raise


# ---------------------------------------------------------------------------------------------
# The sweep


@dataclass
class SweepResult:
    """What :func:`run_sweep` did and found.  ``rows``: one dict per run (keys :data:`CSV_FIELDS` + more)."""

    specs: tuple[SweepSpec, ...]
    out: str
    rows: list[dict]
    groups: list[dict]
    simulated: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"format": "oddgrowth-sweep", "version": 1, "specs": [s.to_dict() for s in self.specs], "out": self.out,
                "simulated": self.simulated, "skipped": self.skipped, "failed": self.failed,
                "runs": self.rows, "groups": self.groups}


@contextlib.contextmanager
def _folder_lock(path: str):
    import fcntl

    fh = open(path, "a+")  # noqa: SIM115
    try:
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise ValueError(f"out={os.path.dirname(path)!r} is in use by another sweep (lock {path})") from None
        yield
    finally:
        fh.close()


def _remove_stale_temporaries(folder: str) -> list[str]:
    """Temporary files of writers that died (``.<name>.<pid>.<hex>.tmp``); safe under the folder lock."""
    removed = []
    for entry in os.listdir(folder):
        if entry.startswith(".") and entry.endswith(".tmp"):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(os.path.join(folder, entry))
                removed.append(entry)
    return removed


def _file_identity(path: str) -> dict:
    st = os.stat(path)
    return {"size": st.st_size, "mtime_ns": st.st_mtime_ns}


def _cached(path: str, identity: dict) -> dict | None:
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError):
        return None
    return doc if doc.get("identity") == identity else None


def _run_values(path: str) -> dict:
    with np.load(path, allow_pickle=False) as a:
        v = {k: _npz_scalar(a, k) for k in ("r_out", "R", "pressure_before", "pressure_after",
                                            "packing_fraction_before", "packing_fraction_after", "area_ratio",
                                            "max_force_after", "wall_time_total", "initial_file")}
        center = np.asarray(a["center"], dtype=float) if "center" in a.files else np.zeros(2)
        amplitude, stderr = tangential_amplitude(a["positions_before"], a["positions_after"], center,
                                                 float(v["r_out"]))
    v["jackknife_amplitude"], v["jackknife_stderr"] = amplitude, stderr
    return v


def _row(run: RunSpec, status: str, error: str, initial_from: str, values: dict | None, fit: dict | None) -> dict:
    row: dict[str, Any] = dict.fromkeys(CSV_FIELDS)
    row.update(name=run.name, status=status, error=error, N=run.N, pressure=run.pressure, seed=run.seed,
               R_ratio=run.R_ratio, growth_exponent=run.growth_exponent, engine=run.engine or "",
               initial_from=initial_from)
    if values:
        initial = values.get("initial_file")
        if initial:  # what the file says it started from (a run resumed from an older sweep may differ)
            row["initial_from"] = os.path.splitext(os.path.basename(str(initial)))[0]
        for key in ("r_out", "R", "pressure_before", "pressure_after", "packing_fraction_before",
                    "packing_fraction_after", "area_ratio", "max_force_after"):
            row[key] = values.get(key)
        row["wall_time"] = values.get("wall_time_total")
        pb, pa = values.get("pressure_before"), values.get("pressure_after")
        if pb and pa is not None:
            row["pressure_change"] = (pa - pb) / pb
        row["tangential_amplitude"] = values["jackknife_amplitude"]
        row["tangential_stderr"] = values["jackknife_stderr"]
        row["tangential_source"] = "sweep: sector-jackknife projection on 4x(1-x)"
    if fit:
        row["model"] = fit["model"]
        odd, even, el = fit["odd"], fit["even"], fit["elastic"]
        if odd:
            p, s = odd["params"], odd["stderr"]
            row.update(odd_kappa=p.get("kappa"), odd_kappa_stderr=s.get("kappa"), odd_theta=p.get("theta"),
                       odd_theta_stderr=s.get("theta"), odd_nu=p.get("nu"), odd_nu_stderr=s.get("nu"),
                       odd_chi2_dof=odd["chi2_dof"], odd_converged=odd["converged"])
            r_out = fit.get("r_out") or row["r_out"]
            if p.get("kappa") is not None and r_out:
                row["odd_kappa_r_out2"] = p["kappa"] * r_out**2
        if even:
            p = even["params"]
            kappa = p.get("kappa", p.get("kappa_e"))
            row.update(even_kappa=kappa, even_nu=p.get("nu"), even_chi2_dof=even["chi2_dof"])
        if el:
            row.update(elastic_nu=el["params"].get("nu"), elastic_nu_stderr=el["stderr"].get("nu"),
                       elastic_chi2_dof=el["chi2_dof"])
        if fit.get("odd_vs_even"):
            row["odd_vs_even_p"] = fit["odd_vs_even"]["p_value"]
        t = fit["tangential"][0] if fit["tangential"] else None
        if t and t.get("amplitude") is not None:
            row.update(tangential_amplitude=t["amplitude"], tangential_stderr=t["stderr"],
                       tangential_source="fit: samples[0].tangential")
            if t.get("handedness") is not None:
                row["handedness"] = int(t["handedness"])
        warnings = list(fit["warnings"])
        for block in (odd, even, el):
            if block:
                warnings += [w for w in block["warnings"] if w not in warnings]
        row["fit_warnings"] = " | ".join(warnings)
    if row["handedness"] is None and row["tangential_amplitude"] is not None:
        a, s = row["tangential_amplitude"], row["tangential_stderr"]
        row["handedness"] = int(np.sign(a)) if abs(a) > HANDEDNESS_SIGMAS * s else 0
    return row


def _write_outputs(result: SweepResult) -> None:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_FIELDS)
    for row in result.rows:
        writer.writerow(["" if row.get(k) is None else (repr(row[k]) if isinstance(row[k], float) else row[k])
                         for k in CSV_FIELDS])
    with atomic_write(os.path.join(result.out, "sweep.csv"), "w") as fh:
        fh.write(buffer.getvalue())
    with atomic_write(os.path.join(result.out, "sweep.json"), "w") as fh:
        json.dump(result.to_dict(), fh, indent=1, allow_nan=True)
        fh.write("\n")


def run_sweep(spec: SweepSpec | Sequence[SweepSpec], out: str, *, workers: int = 1, share_packings: bool = True,
              bins: int | None = None, bootstrap: int | None = None, simulate_options: Sequence[str] = (),
              fit_options: Sequence[str] = (),
              log: Callable[[str], None] | None = None, progress_interval: float = DEFAULT_PROGRESS_INTERVAL,
              python: str | None = None, env: dict | None = None, refit: bool = False) -> SweepResult:
    """Run (or resume) the sweep ``spec`` in folder ``out``; return and write its rows.

    Parameters
    ----------
    spec : SweepSpec or sequence of SweepSpec
        The runs (of several specs: their union, each run once, in order).
    out : str
        Output folder (created if missing; its parent must exist).
    workers : int
        Subprocesses at a time, ``1 <= workers <= os.cpu_count()``.
    share_packings : bool
        Start runs that differ only in ``R_ratio``/``growth_exponent`` from one jammed packing
        (``--initial``); see the module docstring.
    bins, bootstrap : int, optional
        ``--bins`` and ``--bootstrap`` of ``oddgrowth fit``/``profile`` (default: theirs).
    refit : bool
        Redo every fit even when its cached result matches the input file and options (after the
        fitter itself changed: the cache knows the inputs, not the fitter's version).
    simulate_options : sequence of str
        Extra arguments of every ``oddgrowth simulate`` (e.g. ``("--pressure-rtol", "0.05")``).  They
        are not part of a run's name: a finished run is not redone when they change.
    fit_options : sequence of str
        Extra arguments of every ``oddgrowth fit`` (e.g. ``("--null-replicates", "0")``); unlike the
        simulate options they are part of a fit's cache identity.
    log : callable, optional
        Receives progress lines (default: this module's logger at INFO).
    python : str, optional
        Interpreter for the subprocesses (default ``sys.executable``).

    Returns
    -------
    SweepResult
        ``rows`` has one dict per run (``status`` ``"ok"`` or ``"failed"`` with ``error``).
    """
    specs = (spec,) if isinstance(spec, SweepSpec) else tuple(spec)
    if not specs or not all(isinstance(s, SweepSpec) for s in specs):
        raise TypeError("spec: expected a SweepSpec or a non-empty sequence of them")
    runs = list({r.name: r for s in specs for r in s.runs()}.values())
    if len(runs) > MAX_RUNS:
        raise ValueError(f"spec: {len(runs)} runs in all; at most {MAX_RUNS}")
    cores = os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= cores:
        raise ValueError(f"workers={workers!r} must be an integer in [1, {cores}] (the cores of this machine)")
    for name, value, lowest in (("bins", bins, 4), ("bootstrap", bootstrap, 0)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < lowest):
            raise ValueError(f"{name}={value!r} must be an integer >= {lowest}")
    if bootstrap == 1:
        raise ValueError("bootstrap=1 must be 0 (naive errors) or >= 2")
    out = os.fspath(out)
    parent = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(parent):
        raise ValueError(f"out={out!r}: folder {parent!r} does not exist")
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"out={out!r} exists and is not a folder")
    log = log or logger.info
    python = python or sys.executable
    runs_dir, fits_dir, logs_dir = (os.path.join(out, d) for d in ("runs", "fits", "logs"))
    for d in (out, runs_dir, fits_dir, logs_dir):
        os.makedirs(d, exist_ok=True)
    with _folder_lock(os.path.join(out, ".sweep.lock")):
        for d in (runs_dir, fits_dir):
            stale = _remove_stale_temporaries(d)
            if stale:
                log(f"sweep: removed {len(stale)} stale temporary file(s) in {d}")
        return _sweep_locked(specs, runs, out, runs_dir, fits_dir, logs_dir, workers=workers,
                             share_packings=share_packings, fit_options=tuple(fit_options),
                             bins=bins, bootstrap=bootstrap, simulate_options=tuple(simulate_options), log=log,
                             progress_interval=progress_interval, python=python, env=env, refit=refit)


def _sweep_locked(specs, runs, out, runs_dir, fits_dir, logs_dir, *, workers, share_packings, fit_options, bins,
                  bootstrap,
                  simulate_options, log, progress_interval, python, env, refit) -> SweepResult:
    path = {r.name: os.path.join(runs_dir, r.name + ".npz") for r in runs}
    done = {r.name for r in runs if run_is_complete(path[r.name], r)}
    skipped = [r.name for r in runs if r.name in done]
    if skipped:
        log(f"sweep: {len(skipped)} of {len(runs)} runs already complete (resumed)")

    # packing sharing: a complete run of each packing key is its source, else the first in order
    source: dict[tuple, RunSpec] = {}
    for r in sorted(runs, key=lambda r: r.name not in done):
        source.setdefault(r.packing_key, r)
    initial_from: dict[str, str] = {}
    jobs = []
    for r in runs:
        if r.name in done:
            continue
        src = source[r.packing_key]
        full = r.simulate_argv(path[r.name], options=simulate_options)
        log_path = os.path.join(logs_dir, r.name + ".simulate.log")
        if share_packings and src is not r:
            initial_from[r.name] = src.name
            jobs.append(_Job(r.name, r.simulate_argv(path[r.name], initial=path[src.name], options=simulate_options),
                             log_path, after=src.name if src.name not in done else None,
                             argv_if_after_failed=full))
        else:
            jobs.append(_Job(r.name, full, log_path))
    _run_jobs(jobs, workers=workers, python=python, log=log, label="sweep simulate",
              progress_interval=progress_interval, env=env)
    errors = {j.name: j.error for j in jobs if j.returncode != 0}
    for j in jobs:
        if j.returncode == 0 and not run_is_complete(path[j.name], next(r for r in runs if r.name == j.name)):
            errors[j.name] = "simulate exited 0 but wrote no complete output"
    simulated = [j.name for j in jobs if j.name not in errors]
    complete = [r for r in runs if r.name not in errors]

    # fits and profiles of every complete run
    fit_options = (["--bins", str(bins)] if bins is not None else []) + \
                  (["--bootstrap", str(bootstrap)] if bootstrap is not None else []) + list(fit_options)
    fit_jobs, pending = [], []
    for r in complete:
        ident = {"input": _file_identity(path[r.name]), "options": fit_options}
        target = os.path.join(fits_dir, f"{r.name}.fit.json")
        if refit or _cached(target, ident) is None:
            raw = target + ".out"
            fit_jobs.append(_Job(f"{r.name}.fit", ["fit", path[r.name], "--json", *fit_options],
                                 os.path.join(logs_dir, f"{r.name}.fit.log"), stdout_path=raw))
            pending.append((fit_jobs[-1], raw, target, ident))
        target = os.path.join(fits_dir, f"{r.name}.profile.json")
        if refit or _cached(target, ident) is None:
            with atomic_write(target, "w") as fh:
                json.dump({"identity": ident, **_profile_document(path[r.name], bins, bootstrap)}, fh, allow_nan=True)
    groups: dict[str, list[RunSpec]] = {}
    for r in complete:
        groups.setdefault(r.group, []).append(r)
    for gname, members in groups.items():
        if len(members) < 2:
            continue
        ident = {"inputs": [_file_identity(path[r.name]) for r in members], "options": fit_options}
        target = os.path.join(fits_dir, f"{gname}.ensemble.json")
        if refit or _cached(target, ident) is None:
            raw = target + ".out"
            fit_jobs.append(_Job(f"{gname}.ensemble", ["fit", *(path[r.name] for r in members), "--json", *fit_options],
                                 os.path.join(logs_dir, f"{gname}.ensemble.log"), stdout_path=raw))
            pending.append((fit_jobs[-1], raw, target, ident))
    _run_jobs(fit_jobs, workers=workers, python=python, log=log, label="sweep fit",
              progress_interval=progress_interval, env=env)
    for job, raw, target, ident in pending:
        doc: dict[str, Any]
        if job.returncode == 0:
            try:
                with open(raw, encoding="utf-8") as fh:
                    doc = {"identity": ident, "ok": True, "document": json.load(fh)}
            except (OSError, ValueError) as exc:
                doc = {"identity": ident, "ok": False, "error": f"unreadable fit output: {exc}"}
        else:
            doc = {"identity": ident, "ok": False, "error": job.error}
        with atomic_write(target, "w") as fh:
            json.dump(doc, fh, allow_nan=True)
        with contextlib.suppress(FileNotFoundError):
            os.unlink(raw)

    rows = []
    for r in runs:
        if r.name in errors:
            rows.append(_row(r, "failed", errors[r.name], initial_from.get(r.name, ""), None, None))
            continue
        values = _run_values(path[r.name])
        fit_doc = _read_cached(os.path.join(fits_dir, f"{r.name}.fit.json"))
        fit = fit_summary(fit_doc["document"]) if fit_doc.get("ok") else None
        row = _row(r, "ok", "" if fit else f"fit failed: {fit_doc.get('error', '')}", "", values, fit)
        row["fit_file"] = os.path.relpath(os.path.join(fits_dir, f"{r.name}.fit.json"), out)
        row["profile_file"] = os.path.relpath(os.path.join(fits_dir, f"{r.name}.profile.json"), out)
        row["run_file"] = os.path.relpath(path[r.name], out)
        rows.append(row)
    group_rows = []
    for gname, members in groups.items():
        entry: dict[str, Any] = {"group": gname, "runs": [r.name for r in members], "pressure": members[0].pressure,
                                 "R_ratio": members[0].R_ratio, "growth_exponent": members[0].growth_exponent,
                                 "N": members[0].N, "engine": members[0].engine or ""}
        if len(members) >= 2:
            doc = _read_cached(os.path.join(fits_dir, f"{gname}.ensemble.json"))
            if doc.get("ok"):
                summary = fit_summary(doc["document"])
                entry.update(ok=True, model=summary["model"], ensemble=summary["ensemble"],
                             odd=summary["odd"], even=summary["even"], elastic=summary["elastic"])
            else:
                entry.update(ok=False, error=doc.get("error", ""))
        group_rows.append(entry)
    result = SweepResult(specs, out, rows, group_rows, simulated=simulated, skipped=skipped,
                         failed=[r.name for r in runs if r.name in errors])
    _write_outputs(result)
    log(f"sweep: {len(simulated)} simulated, {len(skipped)} resumed, {len(result.failed)} failed; "
        f"wrote {os.path.join(out, 'sweep.csv')} and sweep.json")
    return result


def _profile_document(path: str, bins: int | None, bootstrap: int | None) -> dict:
    """The binned profile of one run, as ``oddgrowth profile --json`` gives it (in process: cheap)."""
    from .pipeline import profile_data, scene_of
    from .readers import read_displacements

    options = {k: v for k, v in (("bins", bins), ("bootstrap", bootstrap)) if v is not None}
    try:
        data = read_displacements(path)
        _, r_out, center = scene_of(data, need_R=False)
        sample = profile_data(data, r_out=r_out, center=center, seed=0, **options)
    except Exception as exc:  # a profile is an extra for the figures: record, never stop the sweep
        return {"ok": False, "error": f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"}
    return {"ok": True, "document": {"samples": [sample.to_dict()]}}


def _read_cached(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, ValueError) as exc:
        return {"ok": False, "error": f"{path}: {exc}"}


def load_sweep(out: str) -> dict:
    """The ``sweep.json`` document of a finished sweep in folder ``out``."""
    path = os.path.join(os.fspath(out), "sweep.json")
    with open(path, encoding="utf-8") as fh:
        return json.load(fh)
