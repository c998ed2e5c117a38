"""The arguments an example script records beside its figures, with no machine's paths.

A path inside the repository is recorded relative to the repository's root; a path outside
it (a temporary folder, another checkout) only by its name, so that the JSON files under
``figures/`` say what was run without naming any one machine's folders.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]


def portable(value: Any) -> Any:
    """``value`` with an absolute path made relative to the repository (or cut to its name)."""
    if isinstance(value, bool | int | float) or value is None:
        return value
    if isinstance(value, list | tuple):
        return [portable(v) for v in value]
    text = str(value)
    if isinstance(value, Path) or text.startswith("/"):
        path = Path(text).resolve()
        return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else path.name
    return text


def recorded_args(args: argparse.Namespace) -> dict[str, Any]:
    """The script's arguments as JSON values, paths made portable (see the module docstring)."""
    return {k: portable(v) for k, v in vars(args).items()}
