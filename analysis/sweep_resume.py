"""Resume of a sweep: which runs are done, which fits are still valid, and the lock of the folder.

A run counts as done only when its NPZ loads, holds both relaxed states (``converged_before`` and
``converged_after``) and the parameters of its name (:func:`run_is_complete`); simulate writes it
atomically, so a killed run leaves at most a checkpoint (continued with ``--resume``) and a stale
temporary file (:func:`remove_stale_temporaries`).  A cached fit is valid while the *identity* of its
inputs (size and mtime of each file) and its options are unchanged (:func:`file_identity`,
:func:`cached_document`).  :func:`folder_lock` keeps two sweeps from sharing one folder.
"""

from __future__ import annotations

import contextlib
import json
import os

import numpy as np

from .sweep_spec import RunSpec

__all__ = ["cached_document", "file_identity", "folder_lock", "npz_scalar", "read_document",
           "remove_stale_temporaries", "run_is_complete"]


def npz_scalar(a, key, default=None):
    """``a[key]`` of an open NPZ as a Python scalar (an array stays an array; a missing key is ``default``)."""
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
            identity = {k: npz_scalar(a, k) for k in ("N", "seed", "pressure_target", "R_ratio", "growth_exponent")}
            engine = npz_scalar(a, "engine")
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



@contextlib.contextmanager
def folder_lock(path: str):
    """Hold an exclusive lock on ``path`` (created) while active; ``ValueError`` when another sweep holds it."""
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


def remove_stale_temporaries(folder: str) -> list[str]:
    """Temporary files of writers that died (``.<name>.<pid>.<hex>.tmp``); safe under the folder lock."""
    removed = []
    for entry in os.listdir(folder):
        if entry.startswith(".") and entry.endswith(".tmp"):
            with contextlib.suppress(FileNotFoundError):
                os.unlink(os.path.join(folder, entry))
                removed.append(entry)
    return removed


def file_identity(path: str) -> dict:
    """What identifies the content of ``path`` for the caches: its size and modification time."""
    st = os.stat(path)
    return {"size": st.st_size, "mtime_ns": st.st_mtime_ns}


def cached_document(path: str, identity: dict) -> dict | None:
    """The JSON document at ``path`` if it was made from inputs of this ``identity``, else ``None``."""
    try:
        with open(path, encoding="utf-8") as fh:
            doc = json.load(fh)
    except (OSError, ValueError):
        return None
    return doc if doc.get("identity") == identity else None



def read_document(path: str) -> dict:
    """The JSON document at ``path``, or ``{"ok": False, "error": ...}`` when it cannot be read."""
    try:
        with open(path, encoding="utf-8") as fh:
            return json.load(fh)
    except (OSError, ValueError) as exc:
        return {"ok": False, "error": f"{path}: {exc}"}
