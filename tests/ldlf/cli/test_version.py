"""``ldlf --version`` prints the version of pyproject.toml, and the changelog has its entry."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from ldlf.cli import main

ROOT = Path(__file__).resolve().parents[3]
_PYPROJECT = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
VERSION = re.search(r'^version = "([^"]+)"', _PYPROJECT, re.M).group(1)  # type: ignore[union-attr]


def test_version_flag_prints_the_project_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"ldlf {VERSION}"


def test_changelog_has_the_version() -> None:
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    releases = re.findall(r"^## (\d+\.\d+\.\d+)", text, re.M)
    assert releases[0] == VERSION
    assert releases == sorted(releases, key=lambda v: tuple(map(int, v.split("."))), reverse=True)
