"""Text tables: the CSV header line, named columns parsed by :func:`numpy.loadtxt`, the bad line named.

The fast path is one :func:`numpy.loadtxt` call (a C parser) on the selected columns; only when it
fails does a line-by-line scan run, to name the first offending line and field. The column names of
both CSV layouts live here because the header finder needs them (a ``#`` comment line is the header
when it names a known column, as :func:`numpy.savetxt` writes ``# x0 y0 x1 y1``).
"""

from __future__ import annotations

import csv

import numpy as np

from ._errors import _clip, _fail, _one_line

#: Column names of the wide CSV (positions before: x0, y0; after: x1, y1).
WIDE_COLUMNS = ("x0", "y0", "x1", "y1")
#: Column names of the long (particle-tracking) CSV, as trackpy writes them.
TRACK_COLUMNS = ("frame", "particle", "x", "y")


class _Header:
    """The header line: lower-cased column names, the delimiter (None: whitespace), its line number."""

    __slots__ = ("delimiter", "line_number", "names")

    def __init__(self, names, delimiter, line_number):
        self.names, self.delimiter, self.line_number = names, delimiter, line_number


class _Table(dict):
    """Named float columns plus the file line number of every row."""

    line_numbers: np.ndarray


def _csv_header(source, text):
    """Find the header line: the first non-blank line, skipping leading ``#`` comment lines unless
    they name known columns (``np.savetxt(header=...)`` writes ``# x0 y0 x1 y1``)."""
    lines = text.splitlines()
    known = set(WIDE_COLUMNS) | set(TRACK_COLUMNS) | {"id"}
    for k, line in enumerate(lines):
        raw = line.strip()
        if not raw:
            continue
        comment = raw.startswith("#")
        raw = raw.lstrip("#").strip()
        delimiter = next((d for d in (",", "\t", ";") if d in raw), None)
        fields = raw.split() if delimiter is None else next(csv.reader([raw], delimiter=delimiter), [])
        names = [field.strip().strip('"').strip("'").strip().lower() for field in fields]
        if comment and not known & set(names):
            continue
        return _Header(names, delimiter, k + 1), lines[k + 1:]
    _fail(source, "empty file" if not text.strip() else "no header line (only comments)")


def _csv_columns(source, header, data_lines, wanted, need, check_finite=True):
    """Parse the ``wanted`` columns of a CSV body into a :class:`_Table` of float arrays."""
    missing = [name for name in wanted if name not in header.names]
    if missing:
        _fail(source, f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                      f"(need {', '.join(need)})")
    for name in wanted:
        if header.names.count(name) > 1:
            _fail(source, f"column {name} appears {header.names.count(name)} times in the header")
    use = [header.names.index(name) for name in wanted]
    # line numbers of data rows (blank and comment lines are skipped, as np.loadtxt does)
    keep = [j for j, line in enumerate(data_lines) if line.strip() and not line.lstrip().startswith("#")]
    if not keep:
        _fail(source, "no data rows after the header")
    rows = [data_lines[j] for j in keep]
    values = _loadtxt(source, rows, use, delimiter=header.delimiter,
                      first_line=None, names=wanted, n_columns=len(header.names),
                      line_numbers=[header.line_number + 1 + j for j in keep])
    table = _Table()
    table.line_numbers = np.array([header.line_number + 1 + j for j in keep])
    for k, name in enumerate(wanted):
        table[name] = values[:, k]
    if check_finite:
        finite = np.all(np.isfinite(values), axis=1)
        if not np.all(finite):
            bad = int(np.flatnonzero(~finite)[0])
            column = wanted[int(np.flatnonzero(~np.isfinite(values[bad]))[0])]
            value = float(values[bad, wanted.index(column)])
            _fail(source, f"line {table.line_numbers[bad]}: column {column} is {value!r} (NaN or inf)")
    return table


def _loadtxt(source, lines, use, *, delimiter, first_line, names, n_columns, line_numbers=None):
    """``np.loadtxt`` of the ``use`` columns; on failure, find and name the offending line."""
    try:
        values = np.loadtxt(lines, delimiter=delimiter, usecols=use, comments=None, dtype=float, ndmin=2,
                            quotechar='"' if delimiter is not None else None)
    except ValueError as exc:
        values = None
        numpy_message = _one_line(exc)
    if values is not None and values.shape[0] == len(lines):
        return values
    # slow path: locate the problem
    for k, line in enumerate(lines):
        number = line_numbers[k] if line_numbers is not None else first_line + k
        if delimiter is None:
            fields = line.split()
        else:
            fields = next(csv.reader([line], delimiter=delimiter), [])
        if not line.strip():
            _fail(source, f"line {number}: blank line inside the data")
        if len(fields) <= max(use):
            _fail(source, f"line {number}: {len(fields)} fields, expected {n_columns}")
        for name, col in zip(names, use):
            if not _is_number(fields[col]):
                _fail(source, f"line {number}: column {name} value {_clip(fields[col].strip())!r} is not a number")
    _fail(source, f"could not parse the data ({numpy_message if values is None else 'row count mismatch'})")


def _is_number(text) -> bool:
    """Whether ``float(text)`` parses (the slow path's test of one field)."""
    try:
        float(text)
    except ValueError:
        return False
    return True
