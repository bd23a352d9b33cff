"""Output files: check a target before the work, write it atomically after (the project's one helper).

Every file oddgrowth writes (NPZ results and checkpoints, CSV, PNG/PDF figures, generated source,
``docs/ERRATA.md``, ``BENCHMARKS.md``) goes through :func:`atomic_write`: the bytes go to a temporary
file in the target's folder, are flushed to disk, and replace the target by ``os.replace`` only when
complete, so a reader never sees a half-written file and a failure leaves nothing behind.

:func:`check_output_target` is called before any expensive work: a target must be a new path in an
existing folder, or an existing regular file. Devices, pipes, sockets and directories are refused
(replacing ``/dev/full`` or a named pipe by a regular file would silently change what the user
asked for), and so is a target that is one of the command's own inputs or files it must not replace
(``protect``: the same path, a hard link or a symbolic link to it). This module imports nothing from
oddgrowth, so any layer may use it.
"""

from __future__ import annotations

import contextlib
import os
import stat
from collections.abc import Iterator
from typing import IO

__all__ = ["atomic_write", "check_output_target", "same_file"]


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """True if ``a`` and ``b`` name one file: the same path, a hard link, or a symbolic link to it.

    A path that does not exist is the same file as another only if both resolve to one path
    (``os.path.realpath``), so a new target beside an input is never mistaken for it.

    >>> import tempfile, os
    >>> folder = tempfile.mkdtemp()
    >>> a = os.path.join(folder, "a.npz"); _ = open(a, "wb").close()
    >>> os.link(a, os.path.join(folder, "b.npz"))
    >>> same_file(a, os.path.join(folder, "b.npz")), same_file(a, os.path.join(folder, "c.npz"))
    (True, False)
    """
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist (or cannot be inspected): compare the resolved paths
        return os.path.realpath(a) == os.path.realpath(b)


def check_output_target(path: str | os.PathLike[str], *, what: str = "output",
                        suffixes: tuple[str, ...] | None = None,
                        protect: dict[str, str | os.PathLike[str]] | None = None) -> str:
    """Return ``path`` as a string if it can be written atomically, else raise ``ValueError``.

    Parameters
    ----------
    path : path-like
        The file to be written.
    what : str
        How the error names the target (a field name, or a command-line flag in the CLI).
    suffixes : tuple of str, optional
        Allowed file extensions (lower case, with the dot); ``None`` allows any.
    protect : dict, optional
        Files the target must not be, by how the error names them (``{"--initial": path}``): the
        command's inputs, another run's checkpoint. ``None`` values are skipped.

    Examples
    --------
    >>> import tempfile, os
    >>> folder = tempfile.mkdtemp()
    >>> check_output_target(os.path.join(folder, "run.npz"), suffixes=(".npz",)).endswith("run.npz")
    True
    >>> check_output_target(folder)
    Traceback (most recent call last):
    ...
    ValueError: output=...: is a directory; give a file name
    >>> data = os.path.join(folder, "data.csv"); _ = open(data, "w").close()
    >>> check_output_target(data, what="--csv", protect={"input": data})
    Traceback (most recent call last):
    ...
    ValueError: --csv=...: is the input ...; it would be overwritten (give another file name)
    """
    text = os.fspath(path)
    if not text:
        raise ValueError(f"{what}: the path is empty")
    try:
        mode = os.stat(text).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise ValueError(f"{what}={text!r}: cannot be inspected ({exc.strerror})") from None
    if mode is not None:
        if stat.S_ISDIR(mode):
            raise ValueError(f"{what}={text!r}: is a directory; give a file name")
        if not stat.S_ISREG(mode):
            raise ValueError(f"{what}={text!r}: is not a regular file (a device, pipe or socket); "
                             "oddgrowth writes only regular files")
    for name, protected in (protect or {}).items():
        if protected is not None and same_file(text, protected):
            raise ValueError(f"{what}={text!r}: is the {name} {os.fspath(protected)!r}; it would be overwritten "
                             "(give another file name)")
    if suffixes is not None and os.path.splitext(text)[1].lower() not in suffixes:
        allowed = ", ".join(suffixes)
        raise ValueError(f"{what}={text!r}: the file type must be one of {allowed}")
    folder = os.path.dirname(os.path.abspath(text))
    if not os.path.isdir(folder):
        raise ValueError(f"{what}={text!r}: folder {folder!r} does not exist")
    # Create (and remove) a file where atomic_write will: os.access misses read-only file systems, /proc and
    # root's view of a folder without write permission, which would fail only at the first write, after the work.
    probe = os.path.join(folder, f".{os.path.basename(text)}.{os.getpid()}.{os.urandom(4).hex()}.probe")
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
    except OSError as exc:
        raise ValueError(f"{what}={text!r}: folder {folder!r} is not writable ({exc.strerror})") from None
    os.unlink(probe)
    return text


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike[str], mode: str = "wb") -> Iterator[IO]:
    """Open a temporary file beside ``path`` for writing; on success it replaces ``path``.

    ``mode`` is ``"wb"`` or ``"w"`` (text, UTF-8, ``\\n`` line ends). The new file gets the user's
    umask (not ``mkstemp``'s 0600). On any exception the temporary file is removed and ``path`` is
    left as it was.

    Examples
    --------
    >>> import tempfile, os
    >>> target = os.path.join(tempfile.mkdtemp(), "a.txt")
    >>> with atomic_write(target, "w") as fh:
    ...     _ = fh.write("hello")
    >>> open(target).read()
    'hello'
    """
    if mode not in ("wb", "w"):
        raise ValueError(f"mode={mode!r} must be 'wb' or 'w'")
    target = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(target))
    base = os.path.basename(target)
    tmp = os.path.join(folder, f".{base}.{os.getpid()}.{os.urandom(4).hex()}.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        if mode == "w":
            fh: IO = os.fdopen(fd, "w", encoding="utf-8", newline="\n")
        else:
            fh = os.fdopen(fd, "wb")
        with fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
