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


def merge_rows(path, rows: list[dict], key, defaults: dict | None = None) -> list[dict]:
    """Merge ``rows`` into the JSON list of rows at ``path`` (a new row replaces the old one of the same
    ``key(row)``), write it atomically and return the merged rows.  ``defaults``: values for keys that rows
    written by an earlier version of the script lack."""
    previous: list[dict] = []
    if os.path.exists(path):
        with open(path) as fh:
            previous = json.load(fh)
    for row in previous:
        for name, value in (defaults or {}).items():
            row.setdefault(name, value)
    merged = {key(r): r for r in previous}
    merged.update({key(r): r for r in rows})
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(path)), prefix=".rows.", suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(list(merged.values()), fh, indent=1)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)
    return list(merged.values())
