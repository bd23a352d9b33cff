"""Text tables: a text's lines, the CSV header line, named columns parsed by :func:`numpy.loadtxt`, the bad line named.

A text is held as its bytes and read through :class:`_Lines`, which decodes a block of about
:data:`_BLOCK` bytes at a time (cut at line ends): its lines are exactly ``str.splitlines()`` of the
whole decoded text, but no ``str`` of the whole text and no list of all its lines is ever made, so a
table costs its bytes plus the parsed arrays (see ``MAX_TEXT_BYTES`` in :mod:`._checks`).

The fast path is one :func:`numpy.loadtxt` call (a C parser) per block on the selected columns; only
when it fails does a line-by-line scan of that block run, to name the first offending line and field.
Integer columns (particle ids, frames) are read exactly: values that float64 holds exactly come from
the fast path, and only the others (integers beyond 2**53) are re-read from their text with
:class:`int`. The column names of both CSV layouts live here because the header finder needs them (a
``#`` comment line is the header when it names a known column, as :func:`numpy.savetxt` writes
``# x0 y0 x1 y1``).
"""

from __future__ import annotations

import bisect
import csv
import re

import numpy as np

from ._checks import FLOAT_EXACT_INTEGERS, MAX_COORDINATE, _check_values
from ._errors import _clip, _fail, _one_line

#: An integer written as one: optional sign and decimal digits (what ``int`` reads exactly).
_INTEGER_TEXT = re.compile(r"[+-]?[0-9]+")
_INT64_MIN, _INT64_MAX = -(2**63), 2**63 - 1

#: Column names of the wide CSV (positions before: x0, y0; after: x1, y1).
WIDE_COLUMNS = ("x0", "y0", "x1", "y1")
#: Column names of the long (particle-tracking) CSV, as trackpy writes them.
TRACK_COLUMNS = ("frame", "particle", "x", "y")

#: Bytes of text decoded and split at a time: its ``str`` and list of lines are the parser's working memory
#: (a few MiB), independent of the file's size.
_BLOCK = 1 << 20
#: Where ``str.splitlines`` ends a line, as UTF-8 bytes (``\r\n`` first, so that it is never cut in two);
#: a block ends just after one of these, so the lines of the blocks are the lines of the whole text.
_LINE_END = re.compile(rb"\r\n|[\n\r\x0b\x0c\x1c\x1d\x1e]|\xc2\x85|\xe2\x80[\xa8\xa9]")
_BOM = b"\xef\xbb\xbf"


class _Lines:
    """The lines of UTF-8 text held as bytes: ``len``, ``lines[k]`` and :meth:`blocks`, as ``str.splitlines()``
    of the decoded text (a leading byte-order mark dropped) would give them, decoded :data:`_BLOCK` bytes at a time.

    Construction reads every block once: bytes that are not UTF-8 and texts with nothing but whitespace fail
    (naming ``source``) before any parsing, as a decode of the whole text would.
    """

    def __init__(self, source, raw):
        self.source = source
        self._raw = raw
        self._spans: list[tuple[int, int]] = []
        self._first: list[int] = []  # index of each block's first line
        self._cached: tuple[int, list] = (-1, [])
        size, pos, count, blank = len(raw), len(_BOM) if raw[:len(_BOM)] == _BOM else 0, 0, True
        while pos < size:
            found = _LINE_END.search(raw, min(pos + _BLOCK, size))
            end = found.end() if found else size
            text = self._decode(pos, end)
            blank = blank and text.isspace()
            self._spans.append((pos, end))
            self._first.append(count)
            count += len(text.splitlines())
            pos = end
        self._count = count
        if blank:
            _fail(source, "empty file")

    def _decode(self, start, end) -> str:
        try:
            return self._raw[start:end].decode("utf-8")
        except UnicodeDecodeError:
            _fail(self.source, "not UTF-8 text, and not an NPZ archive")

    def __len__(self) -> int:
        return self._count

    def _block(self, b: int) -> list:
        if self._cached[0] != b:
            self._cached = (b, self._decode(*self._spans[b]).splitlines())
        return self._cached[1]

    def __getitem__(self, k: int) -> str:
        """Line ``k`` (``0 <= k < len(self)``)."""
        b = bisect.bisect_right(self._first, k) - 1
        return self._block(b)[k - self._first[b]]

    def blocks(self, start: int = 0, stop: int | None = None):
        """``(first, lines)`` for the lines ``start ... stop - 1``, a block at a time (``first``: the index of
        ``lines[0]``)."""
        stop = self._count if stop is None else min(stop, self._count)
        if start >= stop:
            return
        b = bisect.bisect_right(self._first, start) - 1
        while b < len(self._spans) and self._first[b] < stop:
            block, first = self._block(b), self._first[b]
            lo, hi = max(start - first, 0), min(stop - first, len(block))
            if lo < hi:
                yield first + lo, block[lo:hi]
            b += 1


class _Header:
    """The header line: lower-cased column names, the delimiter (None: whitespace), its line number."""

    __slots__ = ("delimiter", "line_number", "names")

    def __init__(self, names, delimiter, line_number):
        self.names, self.delimiter, self.line_number = names, delimiter, line_number


def _data_rows(first: int, block: list):
    """``(rows, line_numbers)``: the data rows of a block of CSV body lines (``block[0]`` is line index ``first``)
    and their 1-based line numbers; blank lines and ``#`` comments are skipped, as :func:`numpy.loadtxt` would.

    A block without either (the usual case) is returned as it is, with no per-line work in Python.
    """
    stripped = list(map(str.strip, block))
    if all(stripped) and not any(map(_is_comment, stripped)):
        return block, range(first + 1, first + 1 + len(block))
    keep = [j for j, text in enumerate(stripped) if text and text[0] != "#"]
    return [block[j] for j in keep], [first + j + 1 for j in keep]


def _is_comment(text: str) -> bool:
    return text.startswith("#")


class _Table(dict):
    """Named columns of a CSV body; where each data row is in the file is found again when a message needs it.

    No per-row index is kept: :attr:`plan` holds, per block of the body, the index of its first line, the
    number of data rows before it and its number of lines; :meth:`line_index` rescans only the blocks of the
    rows asked for.
    """

    array: np.ndarray
    lines: _Lines
    plan: list
    fields: dict
    delimiter: str | None

    def line_index(self, rows) -> np.ndarray:
        """The 0-based line index of each data row ``rows`` (row ordinals, any order)."""
        rows = np.asarray(rows, dtype=np.int64)
        out = np.empty(rows.shape, dtype=np.int64)
        starts = np.array([before for _, before, _ in self.plan])
        which = np.searchsorted(starts, rows, side="right") - 1
        for b in np.unique(which):
            first_line, before, length = self.plan[b]
            _, numbers = _data_rows(*next(self.lines.blocks(first_line, first_line + length)))
            chosen = which == b
            out[chosen] = np.asarray(numbers)[rows[chosen] - before] - 1
        return out

    def line_number(self, row: int) -> int:
        """The 1-based line number of data row ``row`` (for messages)."""
        return int(self.line_index([row])[0]) + 1

    def exact_integers(self, source, name, rows=None):
        """Exact int64 values of the float column ``name`` at the row ordinals ``rows`` (None: every row)."""
        values = self[name] if rows is None else self[name][rows]
        ordinals = np.arange(values.size) if rows is None else np.asarray(rows)

        def locate(ks):
            lines = self.line_index(ordinals[ks])
            return [(int(i) + 1, self.lines[int(i)]) for i in lines]

        return _integer_column(source, values, locate, self.fields[name], delimiter=self.delimiter, what=name)


def _csv_header(source, lines):
    """Find the header line: the first non-blank line, skipping leading ``#`` comment lines unless
    they name known columns (``np.savetxt(header=...)`` writes ``# x0 y0 x1 y1``).  The body starts at
    line index ``header.line_number``."""
    known = set(WIDE_COLUMNS) | set(TRACK_COLUMNS) | {"id"}
    for first, block in lines.blocks():
        for j, line in enumerate(block):
            raw = line.strip()
            if not raw:
                continue
            comment = raw.startswith("#")
            raw = raw.lstrip("#").strip()
            delimiter = next((d for d in (",", "\t", ";") if d in raw), None)
            fields = _split(source, first + j + 1, raw, delimiter)
            names = [field.strip().strip('"').strip("'").strip().lower() for field in fields]
            if comment and not known & set(names):
                continue
            return _Header(names, delimiter, first + j + 1)
    _fail(source, "no header line (only comments)")


def _csv_columns(source, header, lines, wanted, need, *, integers=(), coordinates=()):
    """Parse the ``wanted`` columns of the CSV body (the lines after ``header``) into a :class:`_Table`.

    Columns named in ``integers`` become exact int64 arrays (see :func:`_integer_column`), the others
    float arrays (:meth:`_Table.exact_integers` reads a subset of rows of one exactly); the
    ``coordinates`` columns must be finite and within :data:`MAX_COORDINATE`.  The data rows are
    counted first and parsed into one array of exactly that size, a block at a time.
    """
    missing = [name for name in wanted if name not in header.names]
    if missing:
        _fail(source, f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                      f"(need {', '.join(need)})")
    for name in wanted:
        if header.names.count(name) > 1:
            _fail(source, f"column {name} appears {header.names.count(name)} times in the header")
    use = [header.names.index(name) for name in wanted]
    # blank and comment lines are skipped, as np.loadtxt does
    plan, n_rows = [], 0
    for first, block in lines.blocks(header.line_number):
        plan.append((first, n_rows, len(block)))
        n_rows += len(_data_rows(first, block)[0])
    if not n_rows:
        _fail(source, "no data rows after the header")
    _check_values(source, f"the table ({', '.join(wanted)})", n_rows, len(use))
    values = np.empty((n_rows, len(use)))
    row = 0
    for first, block in lines.blocks(header.line_number):
        rows, numbers = _data_rows(first, block)
        if rows:
            values[row:row + len(rows)] = _loadtxt(source, rows, use, delimiter=header.delimiter, first_line=None,
                                                   names=wanted, n_columns=len(header.names), line_numbers=numbers)
            row += len(rows)
    table = _Table()
    table.array, table.lines, table.plan = values, lines, plan
    table.fields, table.delimiter = dict(zip(wanted, use)), header.delimiter
    for k, name in enumerate(wanted):
        table[name] = values[:, k]
    for name in integers:
        if name in table:
            table[name] = table.exact_integers(source, name)
    for why, bad in (("nan", lambda column: ~np.isfinite(column)),  # NaN first, as a row scan would
                     ("beyond", lambda column: (column > MAX_COORDINATE) | (column < -MAX_COORDINATE))):
        hits = []
        for name in coordinates:
            mask = bad(table[name])
            if mask.any():
                hits.append(int(np.argmax(mask)))
        if hits:
            _coordinate_failure(source, table, coordinates, min(hits), why)
    return table


def _coordinate_failure(source, table, coordinates, row, why):
    """Fail naming the first bad coordinate of data row ``row``: NaN/inf (``why="nan"``) or beyond the limit."""
    xy = np.array([float(table[name][row]) for name in coordinates])
    number = table.line_number(row)
    if why == "nan":
        column = int(np.flatnonzero(~np.isfinite(xy))[0])
        _fail(source, f"line {number}: column {coordinates[column]} is {float(xy[column])!r} (NaN or inf)")
    column = int(np.argmax(np.abs(xy)))
    _fail(source, f"line {number}: column {coordinates[column]} is {float(xy[column]):.3g}, beyond the limit "
                  f"{MAX_COORDINATE:g} in magnitude")


def _integer_column(source, values, locate, field, *, delimiter, what):
    """Exact int64 values of one column, given its float parse ``values``; ``locate(ks)`` gives the
    ``(line number, text)`` of the rows ``ks`` whose float is not exact.

    A float that is integral and below 2**53 in magnitude is the integer written (``3``, ``3.0``,
    ``1e3``); any other row is re-read from its text: a plain integer literal within int64 is taken
    exactly (``9007199254740993``), anything else fails naming the line.
    """
    exact = np.isfinite(values) & (values == np.round(values)) & (np.abs(values) < FLOAT_EXACT_INTEGERS)
    out = np.zeros(values.shape, dtype=np.int64)
    out[exact] = values[exact].astype(np.int64)
    inexact = np.flatnonzero(~exact)
    if not inexact.size:
        return out
    for k, (number, line) in zip(inexact, locate(inexact)):
        fields = _split(source, number, line, delimiter)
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
