"""Fixtures shared by the front-end tests (the hypothesis profiles live in tests/conftest.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The repository checkout (where ``python -m ldlf`` is importable)."""
    return ROOT


@pytest.fixture(scope="session")
def examples_dir() -> Path:
    """``examples/``, with the spec files ``*.ltlf``."""
    return ROOT / "examples"
