"""The ``Example:`` sections of the public docstrings run and are right."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "ldlf",
    "ldlf.semantics",
    "ldlf.spec",
    "ldlf.cli",
    "ldlf.reader",
    "ldlf.printer",
    "ldlf.nnf",
    "ldlf.translate",
    "ldlf.atoms",
]


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
