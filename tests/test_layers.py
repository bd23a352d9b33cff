"""Dependencies run one way: derivations -> theory -> numerics -> analysis -> paper_figs -> experiments -> cli.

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
LAYERS = {"derivations": 0, "theory": 1, "numerics": 2, "analysis": 3, "paper_figs": 4, "experiments": 5, "cli": 6}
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
KNOWN_CLI_SUBPROCESSES: set[str] = set()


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


# -- no import cycles -----------------------------------------------------------------------------------------------
#: Module name -> source file, for every module of the package (``oddgrowth.numerics.md.forces`` -> its path).
MODULES = {_module_name(p): p for p in SOURCES}
#: Function-level imports that still close a cycle, each with what holds it.  Every other import (at module level,
#: under ``TYPE_CHECKING`` or in a function) must leave the package's import graph without cycles.
ALLOWED_CYCLE_EDGES = {
    ("oddgrowth.numerics.md.engines.base", "oddgrowth.numerics.md.engines"):
        "Engine.check_options names the engines that run on several MPI ranks from the registry, which is built "
        "from the engine classes that subclass Engine",
    ("oddgrowth.numerics.md.engines.lammps", "oddgrowth.numerics.md.lammps_engine"):
        "the LAMMPS engine class calls the LAMMPS driver, which takes MAX_MPI_RANKS, MISSING_EXTRA and "
        "EngineError from the engines package; the driver module loads only when a LAMMPS relaxation runs",
}


def _module_of(target: str) -> str | None:
    """The module of ours that ``import target`` runs: ``target`` itself or its longest prefix that is a module."""
    while target and target not in MODULES:
        target = target.rpartition(".")[0]
    return target or None


def _import_edges(path: Path) -> dict[str, bool]:
    """Modules of ours that ``path`` imports -> whether every such import sits inside a function.

    ``from pkg import name`` is an import of ``pkg.name`` when that is a module, else of ``pkg``; imports under
    ``TYPE_CHECKING`` count (they are the same arrow for a reader and for a type checker).
    """
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    tree = ast.parse(path.read_text(), str(path))
    in_function = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            in_function |= {id(inner) for inner in ast.walk(node) if inner is not node}
    edges: dict[str, bool] = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [f"{module}.{a.name}" if f"{module}.{a.name}" in MODULES else module for a in node.names]
        else:
            continue
        for target in targets:
            found = _module_of(target) if target == "oddgrowth" or target.startswith("oddgrowth.") else None
            if found and found != name:
                edges[found] = edges.get(found, True) and id(node) in in_function
    return edges


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_the_cycle_check_sees_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}}) == [["a", "b"]]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []
    edges = _import_edges(ROOT / "numerics" / "md" / "engines" / "lammps.py")
    assert edges["oddgrowth.numerics.md.lammps_engine"] is True, "a function-level import is seen as one"
    assert edges["oddgrowth.numerics.md.engines.base"] is False


def test_no_module_imports_one_that_imports_it_back():
    """No import cycle in the package, direct (``forces`` <-> ``wall``) or longer, except the listed
    function-level imports; each of those must still exist and still be inside a function (the list cannot rot)."""
    edges = {name: _import_edges(path) for name, path in MODULES.items()}
    for (importer, imported), reason in ALLOWED_CYCLE_EDGES.items():
        assert edges[importer].get(imported) is True, f"{importer} -> {imported} ({reason}) is gone or module-level"
    graph = {name: {t for t in targets if (name, t) not in ALLOWED_CYCLE_EDGES} for name, targets in edges.items()}
    assert _cycles(graph) == [], "import cycles (each list: modules that import each other)"
