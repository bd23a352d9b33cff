"""Dependencies run one way: derivations -> theory -> numerics -> analysis -> paper_figs -> cli.

Every ``import`` of every source module is resolved (relative imports included) and checked against
the layer order; ``oddgrowth._files`` (the atomic-write helper) and ``oddgrowth._signals`` (interrupts held
where Python would drop them), which import nothing of ours, may be used by any layer. This is a static
check of the source tree: it sees imports inside functions too.
"""

from __future__ import annotations

import ast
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
