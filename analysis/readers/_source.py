"""Opening an input file: its bytes, gzip, the format guess from the first bytes, UTF-8 decoding.

:func:`_sniff` tells an NPZ (extension ``.npz`` or a zip archive's magic bytes) from a LAMMPS dump
(first non-blank bytes ``ITEM:``) from any other text; a missing or unreadable file, a corrupt gzip
stream, an empty file or bytes that are not UTF-8 fail with the file's name.
"""

from __future__ import annotations

import gzip

from ._errors import _fail, _name, _one_line

_ZIP_MAGIC = b"PK\x03\x04"
_GZIP_MAGIC = b"\x1f\x8b"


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
            raw = head + fh.read()
    except OSError as exc:
        _fail(source, f"cannot read ({exc.strerror or _one_line(exc)})")
    if raw.startswith(_GZIP_MAGIC):
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError) as exc:
            _fail(source, f"corrupt gzip file ({_one_line(exc)})")
    head = raw.lstrip()[:64]
    if head.startswith(b"ITEM:"):
        return "lammps", raw
    return "text", raw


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
