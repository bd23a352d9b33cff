"""Opening an input file: its bytes, gzip, the format guess from the first bytes, UTF-8 decoding.

:func:`_sniff` tells an NPZ (extension ``.npz`` or a zip archive's magic bytes) from a LAMMPS dump
(first non-blank bytes ``ITEM:``) from any other text; a missing or unreadable file, a corrupt gzip
stream, an empty file or bytes that are not UTF-8 fail with the file's name. Text is read (and
gunzipped) at most :data:`~oddgrowth.analysis.readers.MAX_TEXT_BYTES` bytes at a time, so a huge
file or a gzip bomb fails before it fills the memory.
"""

from __future__ import annotations

import gzip
import io
import os
import re
import zlib

from ._checks import MAX_TEXT_BYTES
from ._errors import _fail, _name, _one_line

_ZIP_MAGIC = b"PK\x03\x04"
_GZIP_MAGIC = b"\x1f\x8b"


_CHUNK = 1 << 20  # read in 1 MiB pieces: read(limit) would reserve the whole limit up front


def _read_limited(stream, limit: int) -> bytes:
    """At most ``limit + 1`` bytes of ``stream`` (one more than allowed tells "too large")."""
    chunks, total = [], 0
    while total <= limit:
        chunk = stream.read(min(_CHUNK, limit + 1 - total))
        if not chunk:
            break
        chunks.append(chunk)
        total += len(chunk)
    return b"".join(chunks)


def _sniff(path):
    """Return (kind, raw bytes or None): kind is 'npz', 'lammps' or 'text'."""
    source = _name(path)
    try:
        with open(path, "rb") as fh:
            head = fh.read(len(_ZIP_MAGIC))
            if source.lower().endswith(".npz") or head == _ZIP_MAGIC:
                if not head:
                    _fail(source, "empty file")
                return "npz", None
            size = os.fstat(fh.fileno()).st_size  # a regular file is refused before it is read
            _check_text_size(source, size, "")
            raw = head + _read_limited(fh, MAX_TEXT_BYTES - len(head))  # a pipe or device: at most the limit
    except OSError as exc:
        _fail(source, f"cannot read ({exc.strerror or _one_line(exc)})")
    _check_text_size(source, len(raw), "")
    if raw.startswith(_GZIP_MAGIC):
        try:
            with gzip.GzipFile(fileobj=io.BytesIO(raw)) as stream:
                raw = _read_limited(stream, MAX_TEXT_BYTES)
        except (OSError, EOFError, zlib.error) as exc:
            _fail(source, f"corrupt gzip file ({_one_line(exc)})")
        _check_text_size(source, len(raw), " after decompression")
    blank = re.match(rb"\s*", raw)
    start = blank.end() if blank else 0
    if raw[start:start + 5] == b"ITEM:":
        return "lammps", raw
    return "text", raw


def _check_text_size(source, n_bytes, when):
    """Fail if ``n_bytes`` exceeds :data:`MAX_TEXT_BYTES`."""
    if n_bytes > MAX_TEXT_BYTES:
        _fail(source, f"is larger than {MAX_TEXT_BYTES} bytes{when}, the limit of the text readers "
                      f"(write large data sets as NPZ)")


def _decode(source, raw) -> str:
    """UTF-8 text (a byte-order mark is dropped); empty or blank files fail."""
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        _fail(source, "not UTF-8 text, and not an NPZ archive")
    if not text.strip():
        _fail(source, "empty file")
    return text


def _read_text(path) -> str:
    """The decoded text of a text-format file (an NPZ fails)."""
    source = _name(path)
    kind, raw = _sniff(path)
    if kind == "npz":
        _fail(source, "is an NPZ archive, not a text file")
    return _decode(source, raw)
