"""Every docstring example in the installed package runs and prints what it says.

The modules are found by walking the package, so a new module's examples are tested without a
list to keep up to date. ``numerics/_generated.py`` (generated) and ``__main__`` are skipped.
"""

from __future__ import annotations

import doctest
import importlib
import pkgutil

import pytest

import oddgrowth

SKIP = {"oddgrowth.__main__", "oddgrowth.numerics._generated"}
#: the subpackages (each mapped from its own top-level folder, so walked one by one)
PACKAGES = ("theory", "derivations", "numerics", "analysis", "experiments", "cli", "paper_figs")


def _modules() -> list[str]:
    names = {info.name for info in pkgutil.iter_modules(oddgrowth.__path__, prefix="oddgrowth.")}
    for package in PACKAGES:
        module = importlib.import_module(f"oddgrowth.{package}")
        names.add(module.__name__)
        names.update(info.name for info in pkgutil.walk_packages(module.__path__, prefix=f"{module.__name__}."))
    return sorted(names - SKIP)


MODULES = _modules()
FLAGS = doctest.NORMALIZE_WHITESPACE | doctest.ELLIPSIS


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=FLAGS, report=True)
    assert result.failed == 0, f"{name}: {result.failed} of {result.attempted} examples failed"


def test_the_walk_finds_the_subpackages_and_their_examples():
    for package in (*PACKAGES, "numerics.md"):
        assert any(m.startswith(f"oddgrowth.{package}.") for m in MODULES), package
    finder = doctest.DocTestFinder()
    examples = sum(len(t.examples) for name in MODULES for t in finder.find(importlib.import_module(name)))
    assert examples >= 20, examples
