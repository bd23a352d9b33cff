"""The docstring examples run and print what they say."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "oddgrowth.theory.growth",
    "oddgrowth.theory.material",
    "oddgrowth.theory.scene",
    "oddgrowth.numerics.bessel_solution",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
