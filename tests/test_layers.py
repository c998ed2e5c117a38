"""The layers import in one direction: ``grammar -> ldlf -> automata -> rl``.

Only the command line (``ldlf/cli/``, ``ldlf/__main__.py``) is a composition root that may
import every layer.  The test reads each module's imports with :mod:`ast` (nothing is
imported), so a violation anywhere in a function body is found too, and so are the imports
of the docstring examples (they run as doctests).  It also checks that no
code, test, example or benchmark uses the old top-level names (``import automata`` would
pick up ``automata-lib`` where that package is installed).
"""

from __future__ import annotations

import ast
import doctest
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# folder -> (installed package, packages it must not import)
LAYERS = {
    "ldlf": ("ldlf", ("ldlf.automata", "ldlf.rl", "ldlf.cli")),
    "automata": ("ldlf.automata", ("ldlf.rl", "ldlf.cli")),
    "rl": ("ldlf.rl", ("ldlf.cli",)),
}
ROOTS = {ROOT / "ldlf" / "cli", ROOT / "ldlf" / "__main__.py"}
OLD_NAMES = ("automata", "rl", "grammar")


def _imports(path: Path) -> list[tuple[int, str]]:
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    found = _imports_of(tree)
    for node in ast.walk(tree):
        if not isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef):
            continue
        doc = ast.get_docstring(node)
        line = node.body[0].lineno if node.body else 0
        for example in doctest.DocTestParser().get_examples(doc or ""):
            found += [(line + example.lineno, n) for _, n in _imports_of(ast.parse(example.source))]
    return found


def _imports_of(tree: ast.AST) -> list[tuple[int, str]]:
    found: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.append((node.lineno, node.module))
            found += [(node.lineno, f"{node.module}.{a.name}") for a in node.names]
    return found


def _is_under(name: str, package: str) -> bool:
    return name == package or name.startswith(package + ".")


def _modules(folder: Path) -> list[Path]:
    return [p for p in sorted(folder.rglob("*.py")) if not any(p.is_relative_to(r) for r in ROOTS)]


@pytest.mark.parametrize("folder", sorted(LAYERS))
def test_layer_imports_point_down_only(folder: str) -> None:
    _, forbidden = LAYERS[folder]
    bad = [
        f"{path.relative_to(ROOT)}:{line}: imports {name}"
        for path in _modules(ROOT / folder)
        for line, name in _imports(path)
        if any(_is_under(name, f) for f in forbidden)
    ]
    assert not bad, "\n".join(bad)


# sub-layers of ``rl/``, lowest first: the product MDP (its top-level modules), the tabular
# MDP machinery, the environments, the options framework, GVFs, the agents (HRM among them,
# over options), option-critic (its neural variant reuses the agents' layer_init), the
# training application, the integrations.  Each sub-package imports only those before it.
RL_ORDER = (
    "tabular",
    "envs",
    "options",
    "gvf",
    "agents",
    "option_critic",
    "training",
    "integrations",
)
RL_SUBLAYERS = {
    f"rl/{name}": tuple(f"ldlf.rl.{above}" for above in RL_ORDER[i + 1 :])
    for i, name in enumerate(RL_ORDER)
}


def test_every_rl_sub_package_has_a_layer() -> None:
    packages = {p.parent.name for p in (ROOT / "rl").glob("*/__init__.py")}
    assert packages == set(RL_ORDER)


PRODUCT_MDP = ("goals", "product", "wrapper", "vector_wrapper", "labelers", "counterfactual")


@pytest.mark.parametrize("folder", sorted(RL_SUBLAYERS))
def test_rl_sublayers_point_down_only(folder: str) -> None:
    forbidden = RL_SUBLAYERS[folder]
    bad = [
        f"{path.relative_to(ROOT)}:{line}: imports {name}"
        for path in _modules(ROOT / folder)
        for line, name in _imports(path)
        if any(_is_under(name, f) for f in forbidden)
    ]
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("module", PRODUCT_MDP)
def test_product_mdp_imports_no_learner(module: str) -> None:
    path = ROOT / "rl" / f"{module}.py"
    # (its docstring examples wrap an environment of ldlf.rl.envs)
    forbidden = tuple(f"ldlf.rl.{name}" for name in RL_ORDER if name != "envs")
    bad = [
        f"{module}.py:{line}: imports {n}"
        for line, n in _imports(path)
        if any(_is_under(n, f) for f in forbidden)
    ]
    assert not bad, "\n".join(bad)


def test_composition_root_exists_and_imports_the_layers() -> None:
    names = {n for p in (ROOT / "ldlf" / "cli").rglob("*.py") for _, n in _imports(p)}
    assert any(_is_under(n, "ldlf.automata") for n in names)
    assert any(_is_under(n, "ldlf.rl") for n in names)


@pytest.mark.parametrize("folder", ["ldlf", "automata", "rl", "tests", "examples", "benchmarks"])
def test_no_old_top_level_names(folder: str) -> None:
    bad = [
        f"{path.relative_to(ROOT)}:{line}: imports {name}"
        for path in sorted((ROOT / folder).rglob("*.py"))
        for line, name in _imports(path)
        if name.split(".")[0] in OLD_NAMES
    ]
    assert not bad, "\n".join(bad)
