"""Write one benchmark's table into its own section of BENCHMARKS.md.

Each benchmark script owns the block between ``<!-- BEGIN name -->`` and
``<!-- END name -->``; other sections are left untouched.  The file is
written to a temporary name and renamed, so it is never half-written.
"""

from __future__ import annotations

import json
import os
import platform
import re
import tempfile
from pathlib import Path

BENCHMARKS_MD = Path(__file__).resolve().parent.parent / "BENCHMARKS.md"
HEADER = "# Benchmarks\n\nEach section is written by the script it names; rerun the command to reproduce it.\n"


def machine_line() -> str:
    import numpy
    import scipy

    return (
        f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"numpy {numpy.__version__}, scipy {scipy.__version__}."
    )


def write_section(name: str, body: str, path: Path = BENCHMARKS_MD) -> None:
    begin, end = f"<!-- BEGIN {name} -->", f"<!-- END {name} -->"
    block = f"{begin}\n{body.rstrip()}\n{end}\n"
    text = path.read_text() if path.exists() else HEADER
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end) + r"\n?", re.S)
    text = pattern.sub(lambda _m: block, text) if pattern.search(text) else text.rstrip() + "\n\n" + block
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".BENCHMARKS.", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


def merged_rows(path, rows: list[dict], key, defaults: dict | None = None, keep=None) -> list[dict]:
    """The JSON list of rows at ``path`` with ``rows`` merged in (a new row replaces the old one of the same
    ``key(row)``); nothing is written.  ``defaults``: values for keys that rows written by an earlier version of
    the script lack; ``keep(row)``: which of the old rows to keep (default: all)."""
    previous: list[dict] = []
    if os.path.exists(path):  # read after the runs: another benchmark may have added rows meanwhile
        with open(path) as fh:
            previous = json.load(fh)
    for row in previous:
        for name, value in (defaults or {}).items():
            row.setdefault(name, value)
    merged = {key(r): r for r in previous if keep is None or keep(r)}
    merged.update({key(r): r for r in rows})
    return list(merged.values())


def write_rows(path, rows: list[dict]) -> None:
    """Write the JSON list of rows at ``path`` atomically (a temporary name, then renamed)."""
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(path)), prefix=".rows.", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(rows, fh, indent=1)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


def merge_rows(path, rows: list[dict], key, defaults: dict | None = None) -> list[dict]:
    """:func:`merged_rows`, written back with :func:`write_rows`; returns the merged rows."""
    merged = merged_rows(path, rows, key, defaults)
    write_rows(path, merged)
    return merged
