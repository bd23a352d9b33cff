"""Resume of a sweep: which runs are done, which fits are still valid, the folder's spec and its lock.

A run counts as done only when its NPZ is an intact archive (the CRC of every member checked, so a
damaged file is redone rather than read), holds both relaxed states (``converged_before`` and
``converged_after``) and the parameters of its name (:func:`run_status`, :func:`run_is_complete`);
simulate writes it atomically, so a killed run leaves at most a checkpoint (continued with
``--resume``) and a stale temporary file (:func:`remove_stale_temporaries`).  A cached fit is valid
while it is a record of the sweep's own form (:data:`CACHE_KEYS`) and the *identity* of its inputs
(size and mtime of each file) and its options are unchanged (:func:`file_identity`, :func:`read_cache`);
a record of any other form is stale, and says why.  A folder holds one sweep: a finished sweep's
``sweep.json`` names its runs, and a sweep of other runs is refused there (:func:`spec_conflict`).
:func:`folder_lock` keeps two sweeps from sharing one folder.
"""

from __future__ import annotations

import contextlib
import json
import os
import zipfile
from collections.abc import Sequence

import numpy as np

from .spec import PAPER_FIELD, PARAMETER_LISTS, RELAXER_FIELDS, RunSpec, SweepSpec

__all__ = ["CACHE_KEYS", "LOCK_ATTEMPTS", "RAW_FIT_SUFFIX", "cached_document", "file_identity", "folder_lock",
           "npz_scalar", "read_cache",
           "read_document", "remove_stale_temporaries", "run_is_complete", "run_status", "spec_conflict"]

#: Keys of a cached fit or profile record: ``identity`` (what it was made from), ``ok``, and ``document``
#: (an object, when ``ok``) or ``error`` (a string, when not).
CACHE_KEYS = ("identity", "ok")
#: Suffix of a fit's raw output (its ``--json`` on stdout, ``fits/<name>.fit.json.out``) while the fit runs; made
#: into the record ``fits/<name>.fit.json`` and removed when the fit ends, or when the sweep is interrupted.
RAW_FIT_SUFFIX = ".out"
#: Members of a finished simulate output a sweep reads (both states; both relaxations converged).
RUN_KEYS = ("positions_before", "positions_after", "converged_before", "converged_after")


def npz_scalar(a, key, default=None):
    """``a[key]`` of an open NPZ as a Python scalar (an array stays an array; a missing key is ``default``)."""
    if key not in a.files:
        return default
    value = a[key]
    if value.ndim != 0:
        return value
    item = value.item()
    return item


def _archive_damage(path: str) -> str:
    """Why ``path`` is not an intact ZIP archive (``""`` when every member's CRC is right)."""
    try:
        with zipfile.ZipFile(path) as archive:
            bad = archive.testzip()  # reads every member, checking its CRC
    except Exception as exc:  # a damaged zip can raise almost anything (BadZipFile, EOFError, zlib.error, OSError)
        return f"damaged ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'unreadable'})"
    return f"damaged (member {bad!r} fails its CRC check)" if bad is not None else ""


def run_status(path: str, run: RunSpec | None = None) -> tuple[bool, str]:
    """``(complete, reason)``: whether ``path`` is a finished simulate output of ``run``, and if not why.

    ``reason`` is ``""`` for a complete or a missing file, else one line: a damaged archive (a member
    failing its CRC check, a truncated or foreign file), a missing member, a relaxation that did not
    converge.  A complete file of *another* run (different parameters under this name) raises
    ``ValueError``: it must not be silently replaced.

    Examples
    --------
    >>> run_status("/nonexistent/run.npz")
    (False, '')
    """
    if not os.path.lexists(path):
        return False, ""
    if not os.path.isfile(path):
        return False, "not a regular file"
    damage = _archive_damage(path)
    if damage:
        return False, damage
    try:
        with np.load(path, allow_pickle=False) as a:
            missing = [k for k in RUN_KEYS if k not in a.files]
            if missing:
                return False, f"not a finished simulate output (no {', '.join(missing)})"
            converged = bool(a["converged_before"]), bool(a["converged_after"])
            identity = {k: npz_scalar(a, k) for k in ("N", "seed", "pressure_target", "R_ratio", "growth_exponent")}
            engine = npz_scalar(a, "engine")
            recorded = npz_scalar(a, "growth_json")
    except Exception as exc:  # intact archive, unreadable array (a header that is not numpy's)
        return False, f"damaged ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else 'unreadable'})"
    done = all(converged)
    if done and run is not None:
        expected: dict[str, float] = {"N": run.N, "seed": run.seed, "pressure_target": run.pressure,
                                      "growth_exponent": run.growth_exponent}
        if run.R_ratio is not None:  # a field without a sphere radius: simulate records R_ratio as NaN
            expected["R_ratio"] = run.R_ratio
        for key, want in expected.items():
            got = identity[key]
            if got is None:
                continue
            if not np.isclose(float(got), float(want), rtol=1e-12, atol=0.0):
                raise ValueError(f"{path}: holds a run with {key}={got!r}, not {want!r}; "
                                 "move it away or use another out")
        if run.engine is not None and engine is not None and str(engine) != run.engine:
            raise ValueError(f"{path}: holds a run of engine={engine!r}, not {run.engine!r}")
        got, want_field = _recorded_field(recorded), _run_field(run)
        if got != want_field:
            raise ValueError(f"{path}: holds a run of the growth field {got}, not {want_field}; move it away or use "
                             "another out")
    if not done:
        return False, f"unfinished (the {'growth' if converged[0] else 'compression'} relaxation did not converge)"
    return True, ""


def _recorded_field(text) -> dict:
    """The growth field a run file records (``growth_json`` without the sphere's ``R``, which ``R_ratio`` checks);
    a file without it (written before growth fields existed) holds the paper's sphere."""
    if not text:
        return _run_field(None)
    doc = json.loads(str(text))
    doc.pop("R", None)
    return doc


def _run_field(run: RunSpec | None) -> dict:
    """The growth field of ``run`` as a run file records it (without ``R``; the paper's sphere in full)."""
    from ...theory.growth import field_from_dict

    if run is not None and run.growth_document is not None:
        return run.growth_document
    doc = field_from_dict({"name": PAPER_FIELD, "R": 1.0}).to_dict()  # the paper's field: its parameters' defaults
    doc.pop("R")
    return doc


def run_is_complete(path: str, run: RunSpec | None = None) -> bool:
    """True when ``path`` is a finished simulate output (both states relaxed) of ``run`` (:func:`run_status`).

    A missing, truncated, damaged or unreadable file is not complete.  A complete file of *another* run
    (different parameters under this name) raises ``ValueError``: it must not be silently replaced.

    Examples
    --------
    >>> run_is_complete("/nonexistent/run.npz")
    False
    """
    return run_status(path, run)[0]


def _values(specs: Sequence[dict], field: str) -> list:
    values = set()
    for spec in specs:
        value = spec.get(field)
        for v in value if isinstance(value, (list, tuple)) else [value]:
            values.add(v)
    return sorted(values, key=repr)


def spec_conflict(out: str, specs: Sequence[SweepSpec], *, extend: bool = False) -> str:
    """Why the folder ``out`` holds a sweep other than ``specs`` (``""`` when it holds none, or these runs).

    ``extend``: a folder holding other runs is no conflict (an experiment that runs its sweeps in stages into one
    folder and may be resumed with more seeds, :mod:`oddgrowth.experiments.regime_map`, asks for it explicitly);
    each run file is still checked against its run by name when it is resumed.

    A finished sweep's ``sweep.json`` names its runs; the same runs (in any order of the lists) are a
    resume.  Other runs are refused rather than merged into its table: ensembles, figures and claims are
    computed over the table's rows, and a silent merge would mix grids (e.g. ``N = 200`` and ``N = 2000``).
    The reason names what differs (the lists of the specs, or the runs).  An unreadable ``sweep.json`` or
    one of another program is a conflict too (it would be replaced).  Options that are not part of a run
    (fit options, workers, MPI ranks) may change on a resume: the fits they change are redone.
    """
    path = os.path.join(out, "sweep.json")
    if not os.path.lexists(path):
        return ""
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
        before = {str(row["name"]) for row in doc["runs"]}
        earlier = [s for s in doc["specs"] if isinstance(s, dict)]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        return f"its sweep.json is not a readable sweep document ({type(exc).__name__}: {exc}); move it away"
    now = [s.to_dict() for s in specs]
    names = {r.name for s in specs for r in s.runs()}
    if names == before or extend:
        return ""
    fields = [f for f in ("N", "engine", "pressures", "seeds", "R_ratios", "growth_exponents", "growths",
                          *PARAMETER_LISTS.values(), *RELAXER_FIELDS) if _values(earlier, f) != _values(now, f)]
    if fields:
        what = "; ".join(f"{f} {_values(earlier, f)} there, {_values(now, f)} here" for f in fields)
    else:
        missing, new = sorted(before - names), sorted(names - before)
        what = f"{len(before)} runs there, {len(names)} here ({len(missing)} not in this spec, {len(new)} new)"
    return f"holds a finished sweep of another spec ({what}); give another folder, or its spec to resume it"



#: Times :func:`folder_lock` opens the lock file again when the file it locked was removed meanwhile (by the sweep
#: that released it, between this one's open and its lock).  Each retry needs another sweep to take and release
#: the lock in that gap, so a second attempt almost always succeeds; the bound only keeps a pathological folder
#: from looping forever.
LOCK_ATTEMPTS = 100


def _open_lock(path: str):
    """The lock file ``path``, created if missing and opened for appending (its content is never used)."""
    return open(path, "a+")


def _names_the_same_file(fh, path: str) -> bool:
    """Whether ``path`` still names the file open as ``fh`` (it was not removed or replaced since it was opened)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return False
    opened = os.fstat(fh.fileno())
    return (st.st_dev, st.st_ino) == (opened.st_dev, opened.st_ino)


@contextlib.contextmanager
def folder_lock(path: str):
    """Hold an exclusive lock on ``path`` (created) while active, and remove it on release; ``ValueError`` when
    another sweep holds it or the lock file cannot be created.

    The lock is ``flock`` on the file: the kernel releases it when its holder dies, so the file of a sweep that
    was killed outright (SIGKILL, which no clean-up survives) is left behind but not held, and the next sweep
    takes it (and removes it when done).  The holder removes the file before it lets the lock go; another sweep
    may have opened it just before, and would then lock a file that no longer has this name, so after taking
    the lock it checks that ``path`` still names the file it locked and otherwise opens ``path`` again
    (at most :data:`LOCK_ATTEMPTS` times).

    Examples
    --------
    >>> import os, tempfile
    >>> lock = os.path.join(tempfile.mkdtemp(), ".sweep.lock")
    >>> with folder_lock(lock):
    ...     os.path.exists(lock)
    True
    >>> os.path.exists(lock)
    False
    """
    import fcntl

    where = os.path.dirname(path)
    for _ in range(LOCK_ATTEMPTS):
        try:
            fh = _open_lock(path)
        except OSError as exc:
            raise ValueError(f"out={where!r}: cannot create the lock file {path!r} ({exc.strerror or exc})") from None
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            raise ValueError(f"out={where!r} is in use by another sweep (lock {path})") from None
        if _names_the_same_file(fh, path):
            break
        fh.close()  # released and removed by its holder between the open and the lock: open the new one
    else:
        raise ValueError(f"out={where!r}: the lock file {path!r} was replaced {LOCK_ATTEMPTS} times while it was "
                         "taken; is another program removing it?")
    try:
        yield
    finally:
        try:
            if _names_the_same_file(fh, path):
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(path)  # still held: a sweep that opened it meanwhile sees it gone, and opens anew
        finally:
            fh.close()


def remove_stale_temporaries(folder: str) -> list[str]:
    """Temporary files of writers that died (``.<name>.<pid>.<hex>.tmp``) and the raw outputs of fits of a sweep
    that was killed outright (``<name>.json`` + :data:`RAW_FIT_SUFFIX`); safe under the folder lock (the sweep
    holding it writes them anew).  Returns the names removed."""
    removed = []
    for entry in os.listdir(folder):
        if (entry.startswith(".") and entry.endswith(".tmp")) or entry.endswith(".json" + RAW_FIT_SUFFIX):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(os.path.join(folder, entry))
                removed.append(entry)
    return removed


def file_identity(path: str) -> dict:
    """What identifies the content of ``path`` for the caches: its size and modification time."""
    st = os.stat(path)
    return {"size": st.st_size, "mtime_ns": st.st_mtime_ns}


def _record_problem(doc) -> str:
    """Why ``doc`` is not a cached record of a sweep (``""`` when it is one)."""
    if not isinstance(doc, dict):
        return f"a JSON {type(doc).__name__}, not an object"
    missing = [k for k in CACHE_KEYS if k not in doc]
    if missing:
        return f"an object without {', '.join(missing)}"
    if not isinstance(doc["ok"], bool):
        return f"ok={doc['ok']!r} is not true or false"
    if doc["ok"] and not isinstance(doc.get("document"), dict):
        return "ok without a document object"
    if not doc["ok"] and not isinstance(doc.get("error"), str):
        return "a failure without an error message"
    return ""


def read_cache(path: str, identity: dict) -> tuple[dict | None, str]:
    """``(record, reason)``: the cached record at ``path`` if it was made from inputs of this ``identity``.

    ``record`` is ``None`` when there is none to reuse; ``reason`` then says why when the file exists but
    is not a record of a sweep (unreadable, not JSON, a list, an object missing keys: damaged, so worth
    a progress line) and is ``""`` when it is missing or made from other inputs (the ordinary stale cache).

    Examples
    --------
    >>> import json, os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "run.fit.json")
    >>> _ = open(path, "w").write(json.dumps([1, 2]))
    >>> read_cache(path, {"input": {}})
    (None, 'a JSON list, not an object')
    """
    if not os.path.lexists(path):
        return None, ""
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError) as exc:
        return None, f"unreadable ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})"
    problem = _record_problem(doc)
    if problem:
        return None, problem
    return (doc, "") if doc["identity"] == identity else (None, "")


def cached_document(path: str, identity: dict) -> dict | None:
    """The cached record at ``path`` if made from inputs of this ``identity``, else ``None`` (:func:`read_cache`)."""
    return read_cache(path, identity)[0]



def read_document(path: str) -> dict:
    """The cached record at ``path``, or ``{"ok": False, "error": ...}`` when it is not a readable record."""
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError) as exc:
        return {"ok": False, "error": f"{path}: {exc}"}
    problem = _record_problem(doc)
    return {"ok": False, "error": f"{path}: {problem}"} if problem else doc
