"""Every Sphinx cross-reference of the package's docstrings names something that exists.

A role (``:mod:``, ``:class:``, ``:func:``, ``:meth:``, ``:attr:``, ``:data:``, ``:exc:``)
whose target is a dotted name of the package must resolve: the longest prefix that imports
is a module, the rest are attributes of it (a dataclass field or an annotated attribute
counts).  The short spellings of the old top-level names (``rl.wrapper``, ``automata.dfa``)
are dangling by definition: the installed names are ``ldlf.rl``, ``ldlf.automata``.  Only
the source is read (:mod:`re`); the targets are imported once each.
"""

from __future__ import annotations

import importlib
import re
from functools import cache
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("ldlf", "automata", "rl", "examples", "benchmarks")
ROLE = re.compile(r":(?:mod|class|func|meth|attr|data|exc|obj):`~?((?:ldlf|rl|automata)\.[\w.]+)`")
OLD = ("rl.", "automata.")


def _references() -> list[tuple[str, int, str]]:
    found = []
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*.py")):
            if path.is_relative_to(ROOT / "ldlf") and path.parent.is_symlink():
                continue
            text = path.read_text(encoding="utf-8")
            for match in ROLE.finditer(text):
                line = text.count("\n", 0, match.start()) + 1
                found.append((str(path.relative_to(ROOT)), line, match.group(1)))
    return found


def _has(obj: Any, name: str) -> tuple[bool, Any]:
    if hasattr(obj, name):
        return True, getattr(obj, name)
    fields = getattr(obj, "__dataclass_fields__", {})
    hints = getattr(obj, "__annotations__", {}) if isinstance(obj, type) else {}
    return name in fields or name in hints, None


@cache
def _resolves(target: str) -> bool:
    parts = target.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            ok, obj = _has(obj, name)
            if not ok:
                return False
        return True
    return False


REFERENCES = _references()


def test_the_references_are_found() -> None:
    assert len(REFERENCES) > 100


@pytest.mark.parametrize("folder", FOLDERS)
def test_every_reference_resolves(folder: str) -> None:
    bad = [
        f"{path}:{line}: {target}"
        + (" (write the installed name, ldlf.…)" if target.startswith(OLD) else "")
        for path, line, target in REFERENCES
        if path.startswith(folder + "/") and (target.startswith(OLD) or not _resolves(target))
    ]
    assert not bad, "dangling cross-references:\n" + "\n".join(bad)
