"""Dependencies run one way: derivations -> theory -> numerics -> analysis -> paper_figs -> cli.

Every ``import`` of every source module is resolved (relative imports included) and checked against
the layer order; ``oddgrowth._files`` (the atomic-write helper) and ``oddgrowth._signals`` (interrupts held
where Python would drop them), which import nothing of ours, may be used by any layer. This is a static
check of the source tree: it sees imports inside functions too.
"""

from __future__ import annotations

import ast
import itertools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: folder -> (subpackage, rank); a module may import only ranks <= its own (its own folder included)
LAYERS = {"derivations": 0, "theory": 1, "numerics": 2, "analysis": 3, "paper_figs": 4, "cli": 5}
ANYWHERE = {"oddgrowth._files", "oddgrowth._signals"}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(["oddgrowth", *parts])


def _imports(path: Path) -> list[str]:
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append(target)
            found += [f"{target}.{alias.name}" for alias in node.names]  # `from . import x` imports x
    return [t for t in found if t == "oddgrowth" or t.startswith("oddgrowth.")]


def _layer(target: str) -> int | None:
    parts = target.split(".")
    return LAYERS.get(parts[1]) if len(parts) > 1 else None


SOURCES = sorted(p for folder in LAYERS for p in (ROOT / folder).rglob("*.py"))


def test_the_check_sees_every_layer():
    assert {p.relative_to(ROOT).parts[0] for p in SOURCES} == set(LAYERS)
    assert _imports(ROOT / "numerics" / "md" / "wall.py"), "relative imports must resolve"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_imports_point_down_the_layers(path):
    own = LAYERS[path.relative_to(ROOT).parts[0]]
    upward = [t for t in _imports(path) if t not in ANYWHERE and (_layer(t) is not None and _layer(t) > own)]
    assert not upward, f"{path.relative_to(ROOT)} imports upward: {sorted(set(upward))}"


#: Module names that start the command line: ``python -m oddgrowth`` (its ``__main__``) or the CLI package.
CLI_MODULES = {"oddgrowth", "oddgrowth.__main__", "oddgrowth.cli", "oddgrowth.cli.__main__"}
#: The one library module that still starts the command line as a subprocess: the sweep's workers run
#: ``python -m oddgrowth simulate/fit``.  Issue 29's "Experiments as a library" bullet replaces it (workers that
#: call the library's simulate and fit functions); then this set is empty.  Any other module is a failure.
KNOWN_CLI_SUBPROCESSES = {"analysis/sweep_jobs.py"}


def _starts_the_cli(path: Path) -> list[int]:
    """Lines of ``path`` with an argv literal that starts the command line: ``[..., "-m", "oddgrowth", ...]``
    (also ``oddgrowth.cli``/``__main__``) or a list whose first item is the ``oddgrowth`` console script."""
    lines = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if not isinstance(node, (ast.List, ast.Tuple)):
            continue
        items = [e.value if isinstance(e, ast.Constant) and isinstance(e.value, str) else None for e in node.elts]
        module_run = any(a == "-m" and b in CLI_MODULES for a, b in itertools.pairwise(items))
        if module_run or (items and items[0] == "oddgrowth"):
            lines.append(node.lineno)
    return lines


def test_the_check_sees_a_cli_subprocess(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text('import subprocess, sys\nsubprocess.run([sys.executable, "-m", "oddgrowth", "simulate"])\n'
                   'subprocess.run(["oddgrowth", "fit"])\nsubprocess.run([sys.executable, "-m", "oddgrowth.cli"])\n'
                   'subprocess.run([sys.executable, "-m", "oddgrowth.numerics.md.lammps_worker"])\n')
    assert _starts_the_cli(bad) == [2, 3, 4]  # a worker module of the library is not the command line


def test_no_library_module_starts_the_command_line_as_a_subprocess():
    """The library never runs ``python -m oddgrowth`` (CONVENTIONS.md, "the library owns the experiment"); the
    command line (cli/) may, and the known exception above until issue 29's experiments bullet is done."""
    found = {str(p.relative_to(ROOT)) for p in SOURCES if p.relative_to(ROOT).parts[0] != "cli" and _starts_the_cli(p)}
    assert found == KNOWN_CLI_SUBPROCESSES, f"new library modules start the command line: {sorted(found)}"
