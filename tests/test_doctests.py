"""Every docstring example of every installed module runs and is right.

The modules are those of the packages pyproject.toml installs (``ldlf``, ``ldlf.cli``,
``ldlf.automata``, ``ldlf.rl``, ...), imported under their installed names: this is
``pytest --doctest-modules`` over the packages, which pytest itself cannot collect from the
repository's folders (it would import ``automata/dfa.py`` as ``automata.dfa``).
"""

from __future__ import annotations

import doctest
import importlib
import importlib.util
import pkgutil
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
#: modules of an optional extra -> the package they need (left out where it is missing)
OPTIONAL = {"ldlf.rl.integrations.rllib": "ray", "ldlf.rl.integrations.sb3": "stable_baselines3"}


def _installed_packages() -> list[str]:
    # (tomllib is Python 3.11+; the list is one bracketed block of quoted names)
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    block = re.search(r"^packages = \[(.*?)\]", text, re.S | re.M)
    assert block is not None, "pyproject.toml: [tool.setuptools] packages = [...]"
    return re.findall(r'"([\w.]+)"', block.group(1))


def _modules() -> list[str]:
    names: set[str] = set()
    for package in _installed_packages():
        names.add(package)
        path = importlib.import_module(package).__path__
        for info in pkgutil.iter_modules(path, package + "."):
            if not info.ispkg:
                names.add(info.name)
    missing = {m for m, needs in OPTIONAL.items() if importlib.util.find_spec(needs) is None}
    return sorted(n for n in names - missing if n.rsplit(".", 1)[-1] != "__main__")


MODULES = _modules()


def test_every_layer_is_collected() -> None:
    for name in ("ldlf.formula", "ldlf.cli", "ldlf.automata.dfa", "ldlf.rl.wrapper"):
        assert name in MODULES


def test_the_public_api_has_examples() -> None:
    finder = doctest.DocTestFinder()
    with_examples = {
        name
        for name in MODULES
        if any(t.examples for t in finder.find(importlib.import_module(name)))
    }
    assert len(with_examples) >= 30, sorted(set(MODULES) - with_examples)


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name: str) -> None:
    import torch

    torch.set_num_threads(1)
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    for test in finder.find(module):
        runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples failed in {name}"
