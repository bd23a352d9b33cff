"""Text tables: the CSV header line, named columns parsed by :func:`numpy.loadtxt`, the bad line named.

The fast path is one :func:`numpy.loadtxt` call (a C parser) on the selected columns; only when it
fails does a line-by-line scan run, to name the first offending line and field. Integer columns
(particle ids, frames) are read exactly: values that float64 holds exactly come from the fast path,
and only the others (integers beyond 2**53) are re-read from their text with :class:`int`. The
column names of both CSV layouts live here because the header finder needs them (a ``#`` comment
line is the header when it names a known column, as :func:`numpy.savetxt` writes ``# x0 y0 x1 y1``).
"""

from __future__ import annotations

import csv
import re

import numpy as np

from ._checks import FLOAT_EXACT_INTEGERS, MAX_COORDINATE, _beyond_limit
from ._errors import _clip, _fail, _one_line

#: An integer written as one: optional sign and decimal digits (what ``int`` reads exactly).
_INTEGER_TEXT = re.compile(r"[+-]?[0-9]+")
_INT64_MIN, _INT64_MAX = -(2**63), 2**63 - 1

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
    """Named columns plus the file line number and text of every row (to re-read integers exactly)."""

    line_numbers: np.ndarray
    lines: list
    fields: dict
    delimiter: str | None

    def exact_integers(self, source, name, rows):
        """Exact int64 values of the float column ``name`` at the row indices ``rows``."""
        return _integer_column(source, self[name][rows], [self.lines[r] for r in rows], self.fields[name],
                               delimiter=self.delimiter, line_numbers=self.line_numbers[rows], what=name)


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
        fields = _split(source, k + 1, raw, delimiter)
        names = [field.strip().strip('"').strip("'").strip().lower() for field in fields]
        if comment and not known & set(names):
            continue
        return _Header(names, delimiter, k + 1), lines[k + 1:]
    _fail(source, "empty file" if not text.strip() else "no header line (only comments)")


def _csv_columns(source, header, data_lines, wanted, need, *, integers=(), coordinates=()):
    """Parse the ``wanted`` columns of a CSV body into a :class:`_Table`.

    Columns named in ``integers`` become exact int64 arrays (see :func:`_integer_column`), the others
    float arrays (:meth:`_Table.exact_integers` reads a subset of rows of one exactly); the
    ``coordinates`` columns must be finite and within :data:`MAX_COORDINATE`.
    """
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
    line_numbers = [header.line_number + 1 + j for j in keep]
    values = _loadtxt(source, rows, use, delimiter=header.delimiter,
                      first_line=None, names=wanted, n_columns=len(header.names), line_numbers=line_numbers)
    table = _Table()
    table.line_numbers = np.array(line_numbers)
    table.lines, table.fields, table.delimiter = rows, dict(zip(wanted, use)), header.delimiter
    for k, name in enumerate(wanted):
        table[name] = values[:, k]
    for name in integers:
        if name in table:
            table[name] = table.exact_integers(source, name, np.arange(len(rows)))
    if coordinates:
        block = np.column_stack([table[name] for name in coordinates])
        finite = np.all(np.isfinite(block), axis=1)
        if not np.all(finite):
            bad = int(np.flatnonzero(~finite)[0])
            column = int(np.flatnonzero(~np.isfinite(block[bad]))[0])
            _fail(source, f"line {table.line_numbers[bad]}: column {coordinates[column]} is "
                          f"{float(block[bad, column])!r} (NaN or inf)")
        beyond = _beyond_limit(block)
        if beyond.size:
            bad = int(beyond[0])
            column = int(np.argmax(np.abs(block[bad])))
            _fail(source, f"line {table.line_numbers[bad]}: column {coordinates[column]} is "
                          f"{float(block[bad, column]):.3g}, beyond the limit {MAX_COORDINATE:g} in magnitude")
    return table


def _integer_column(source, values, lines, field, *, delimiter, line_numbers, what):
    """Exact int64 values of one column, given its float parse ``values`` and the text ``lines``.

    A float that is integral and below 2**53 in magnitude is the integer written (``3``, ``3.0``,
    ``1e3``); any other row is re-read from its text: a plain integer literal within int64 is taken
    exactly (``9007199254740993``), anything else fails naming the line.
    """
    exact = np.isfinite(values) & (values == np.round(values)) & (np.abs(values) < FLOAT_EXACT_INTEGERS)
    out = np.zeros(values.shape, dtype=np.int64)
    out[exact] = values[exact].astype(np.int64)
    for k in np.flatnonzero(~exact):
        number = line_numbers[k]
        fields = _split(source, number, lines[k], delimiter)
        token = fields[field].strip().strip('"').strip() if field < len(fields) else ""
        if _INTEGER_TEXT.fullmatch(token):
            # more than 19 significant digits is beyond int64 (and int() refuses > 4300 digits)
            value = int(token) if len(token.lstrip("+-").lstrip("0")) <= 19 else _INT64_MAX + 1
            if not _INT64_MIN <= value <= _INT64_MAX:
                _fail(source, f"line {number}: {what} {_clip(token)} is outside the 64-bit integer range")
            out[k] = value
        elif np.isfinite(values[k]) and values[k] == np.round(values[k]):
            _fail(source, f"line {number}: {what} {_clip(token)} is written as a float beyond 2**53, where floats "
                          f"cannot hold every integer; write it as an integer")
        else:
            _fail(source, f"line {number}: {what} {_clip(token)} is not an integer")
    return out


def _split(source, number, line, delimiter):
    """The fields of one line (whitespace-separated, or csv with ``delimiter``)."""
    if delimiter is None:
        return line.split()
    try:
        return next(csv.reader([line], delimiter=delimiter), [])
    except csv.Error as exc:
        _fail(source, f"line {number}: cannot split into fields ({_one_line(exc)})")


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
        fields = _split(source, number, line, delimiter)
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
