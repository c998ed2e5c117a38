"""Attributes of a package imported on first use (PEP 562's module ``__getattr__``).

``ldlf.rl`` and ``ldlf.rl.agents`` name their public classes at the top, but importing
them costs gymnasium and torch; the command line's parser reads only their configs.  A
package sets ``__getattr__ = lazy_attributes(__name__, {"Name": "package.module", ...})``
(with the same names imported under ``TYPE_CHECKING`` for type checkers).

Example:
    >>> get = lazy_attributes("ldlf", {"to_str": "ldlf.printer"})
    >>> get("to_str").__module__
    'ldlf.printer'
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_attributes"]


def lazy_attributes(package: str, table: Mapping[str, str]) -> Callable[[str], Any]:
    """A module ``__getattr__`` that imports ``table[name]`` and caches the attribute.

    Args:
        package: the package's ``__name__``.
        table: attribute name -> the module that defines it.
    """

    def __getattr__(name: str) -> Any:
        if name not in table:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(table[name]), name)
        setattr(sys.modules[package], name, value)
        return value

    return __getattr__
