"""Opening an input file: regular files only, its bytes, gzip, the format guess from the first bytes, UTF-8 lines.

:func:`_open_regular` is how every reader opens a file: anything but a regular file (a named pipe,
a device, a directory, a socket) is refused from :func:`os.stat` before it is opened, and the file
is opened without blocking and checked again (:func:`os.fstat`), so a FIFO swapped in meanwhile
cannot make a read wait for a writer forever.

:func:`_sniff` tells an NPZ (extension ``.npz`` or a zip archive's magic bytes) and a GSD file (``.gsd`` or
its magic number) from a LAMMPS dump (first non-blank bytes ``ITEM:``) and an extended XYZ file (``.xyz``,
``.extxyz``, or a count line then ``Properties=``) from any other text; a missing or unreadable file, a corrupt gzip
stream, an empty file or bytes that are not UTF-8 fail with the file's name.

Memory.  A text file is held once, as its bytes, and parsed from there a block of lines at a time
(:class:`~oddgrowth.analysis.data.readers._text._Lines`): neither the whole decoded ``str`` nor a list
of all its lines ever exists.  A plain file is refused from its size before it is read, and read
into a buffer of exactly that size; a gzip file is decompressed twice, first only to count its
bytes (a bomb is refused during this pass, having held one 64 KiB piece at a time: 0.3 MiB of
memory, measured), then into a buffer of exactly the counted size.  So the decompressed text costs
its own size, never twice it.
"""

from __future__ import annotations

import gzip
import os
import re
import stat
import zlib

from ._checks import MAX_TEXT_BYTES
from ._errors import _fail, _name, _one_line

_ZIP_MAGIC = b"PK\x03\x04"
_GZIP_MAGIC = b"\x1f\x8b"
#: The magic number every GSD file starts with, and GSD's file name ending (analysis/data/readers/hoomd_gsd.py).
GSD_MAGIC = bytes.fromhex("df65df65df65df65")
GSD_SUFFIXES = (".gsd",)
#: Extended XYZ's file name endings (analysis/data/readers/xyz.py).
XYZ_SUFFIXES = (".xyz", ".extxyz")
#: The first two lines of an extended XYZ file: a particle count alone, a comment line naming its Properties=.
_XYZ_HEAD = re.compile(rb"[ \t]*\d+[ \t]*\r?\n[^\n]*Properties=")

#: Bytes decompressed at a time (gzip's working memory is about 4 times this: 0.3 MiB measured with
#: tracemalloc, whatever the file's size).
_CHUNK = 1 << 16

#: What :func:`os.stat` can say a path is, for the message refusing it.
_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a named pipe (FIFO)"), (stat.S_ISSOCK, "a socket"),
          (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"))


def _kind(mode: int) -> str:
    return next((word for test, word in _KINDS if test(mode)), "not a regular file")


def _open_regular(path):
    """``path`` opened for binary reading if it is a regular file (symbolic links followed), else a one-line failure.

    The mode is checked before opening (opening a FIFO would wait for a writer, opening some devices
    has side effects), and again on the open descriptor, opened with ``O_NONBLOCK`` so that even a FIFO
    put in the file's place between the two checks does not block.
    """
    source = _name(path)
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError) as exc:  # ValueError: an embedded NUL byte
        _fail(source, f"cannot read ({getattr(exc, 'strerror', None) or _one_line(exc)})")
    if not stat.S_ISREG(mode):
        _fail(source, f"is {_kind(mode)}, not a regular file; oddgrowth reads data only from regular files")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        _fail(source, f"cannot read ({exc.strerror or _one_line(exc)})")
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        _fail(source, f"is {_kind(mode)}, not a regular file; oddgrowth reads data only from regular files")
    return os.fdopen(fd, "rb")


def _sniff(path):
    """Return (kind, raw bytes or None): kind is 'npz', 'gsd' (both binary: no bytes), 'lammps', 'xyz' or 'text'.

    NPZ and GSD by the file name's extension or their magic bytes; extended XYZ by the extension (``.xyz``,
    ``.extxyz``, before an optional ``.gz``) or by its first two lines (a particle count alone, then a comment
    line with ``Properties=``); LAMMPS by its first ``ITEM:``."""
    source = _name(path)
    lower = source.lower()
    with _open_regular(path) as fh:
        try:
            head = fh.read(len(GSD_MAGIC))
            if lower.endswith(".npz") or head[:len(_ZIP_MAGIC)] == _ZIP_MAGIC:
                if not head:
                    _fail(source, "empty file")
                return "npz", None
            if lower.endswith(GSD_SUFFIXES) or head == GSD_MAGIC:
                if not head:
                    _fail(source, "empty file")
                return "gsd", None
            if head.startswith(_GZIP_MAGIC):
                raw = _gunzip(source, fh)
            else:
                size = os.fstat(fh.fileno()).st_size  # refused from its size, before it is read
                _check_text_size(source, size, "")
                fh.seek(0)
                raw = _read_exactly(fh, size)
        except OSError as exc:
            _fail(source, f"cannot read ({exc.strerror or _one_line(exc)})")
    blank = re.match(rb"\s*", raw)
    start = blank.end() if blank else 0
    if raw[start:start + 5] == b"ITEM:":
        return "lammps", raw
    if lower.removesuffix(".gz").endswith(XYZ_SUFFIXES) or _XYZ_HEAD.match(raw, start):
        return "xyz", raw
    return "text", raw


def _read_exactly(stream, size: int, piece: int | None = None) -> bytearray:
    """The next ``size`` bytes of ``stream`` (fewer if it ends first) in one buffer of that size, read into it
    ``piece`` bytes at a time (None: all at once; a gzip stream would decompress a whole request into a
    temporary ``bytes`` first)."""
    buffer = bytearray(size)
    view = memoryview(buffer)
    filled = 0
    while filled < size:
        got = stream.readinto(view[filled:size if piece is None else min(size, filled + piece)])
        if not got:
            break
        filled += got
    view.release()
    if filled < size:
        del buffer[filled:]
    return buffer


def _gunzip(source, fh) -> bytearray:
    """The decompressed bytes of the gzip file ``fh``: counted first (a bomb fails having held 1 MiB), then read."""
    try:
        fh.seek(0)
        total = 0
        with gzip.GzipFile(fileobj=fh, mode="rb") as stream:
            while True:
                piece = stream.read(_CHUNK)
                if not piece:
                    break
                total += len(piece)
                _check_text_size(source, total, " after decompression")
        fh.seek(0)
        with gzip.GzipFile(fileobj=fh, mode="rb") as stream:
            return _read_exactly(stream, total, _CHUNK)
    except (EOFError, zlib.error, gzip.BadGzipFile) as exc:
        _fail(source, f"corrupt gzip file ({_one_line(exc)})")


def _check_text_size(source, n_bytes, when):
    """Fail if ``n_bytes`` exceeds :data:`MAX_TEXT_BYTES`."""
    if n_bytes > MAX_TEXT_BYTES:
        _fail(source, f"is larger than {MAX_TEXT_BYTES} bytes{when}, the limit of the text readers "
                      f"(write large data sets as NPZ)")


def _decode(source, raw):
    """The text of ``raw`` as :class:`~oddgrowth.analysis.data.readers._text._Lines` (UTF-8, a byte-order mark dropped);
    bytes that are not UTF-8 and empty or blank files fail."""
    from ._text import _Lines

    return _Lines(source, raw)


def _read_text(path):
    """The lines of a text-format file (an NPZ fails)."""
    source = _name(path)
    kind, raw = _sniff(path)
    if kind in ("npz", "gsd"):
        _fail(source, f"is {'an NPZ archive' if kind == 'npz' else 'a GSD file'}, not a text file")
    return _decode(source, raw)
