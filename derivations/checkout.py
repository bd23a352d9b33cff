"""Where the source tree is: the repository checkout that the code generator and the errata writer update.

Generated files (``numerics/_generated.py``, ``docs/ERRATA.md``) belong to the source tree, not to an
installed copy of the package: :func:`repository_root` walks up from a folder (default: the working
directory) to the ``pyproject.toml`` whose ``[project]`` name is ``oddgrowth``.
"""

from __future__ import annotations

import re
from pathlib import Path

__all__ = ["NotInCheckoutError", "errata_path", "generated_path", "repository_root"]

PROJECT_NAME = "oddgrowth"


class NotInCheckoutError(ValueError):
    """No oddgrowth repository checkout at or above the given folder."""


def _project_name(pyproject: Path) -> str | None:
    text = pyproject.read_text(encoding="utf-8")
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10: the [project] table's name line
        match = re.search(r'^\[project\]\s*$(?:(?!^\[).)*?^name\s*=\s*"([^"]+)"', text, re.M | re.S)
        return match.group(1) if match else None
    try:
        return tomllib.loads(text).get("project", {}).get("name")
    except tomllib.TOMLDecodeError:
        return None


def repository_root(start: str | Path | None = None) -> Path:
    """The nearest folder at or above ``start`` holding oddgrowth's ``pyproject.toml``.

    Raises
    ------
    NotInCheckoutError
        If there is none (e.g. run outside the repository).

    Examples
    --------
    >>> import tempfile
    >>> repository_root(tempfile.mkdtemp())
    Traceback (most recent call last):
    ...
    oddgrowth.derivations.checkout.NotInCheckoutError: start=...: not inside an oddgrowth repository checkout ...
    """
    folder = Path.cwd() if start is None else Path(start)
    folder = folder.resolve()
    for candidate in (folder, *folder.parents):
        pyproject = candidate / "pyproject.toml"
        if pyproject.is_file() and _project_name(pyproject) == PROJECT_NAME:
            return candidate
    raise NotInCheckoutError(
        f"start={str(folder)!r}: not inside an oddgrowth repository checkout (no pyproject.toml with "
        f"[project] name = {PROJECT_NAME!r} here or above); give the output path explicitly"
    )


def generated_path(root: Path) -> Path:
    """``<root>/numerics/_generated.py``."""
    return Path(root) / "numerics" / "_generated.py"


def errata_path(root: Path) -> Path:
    """``<root>/docs/ERRATA.md``."""
    return Path(root) / "docs" / "ERRATA.md"
