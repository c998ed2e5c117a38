"""The repository itself: no machine's absolute paths in tracked files, a licence that
matches the package metadata, the design document in the repository."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

#: an absolute path of one machine: a home, a work tree, a temporary folder (with a name)
MACHINE_PATH = re.compile(r"(?<![\w.:/-])/(?:work|home|root|tmp|Users|mnt|opt)/[\w.-]+")
#: files that may name such paths on purpose: this test (its pattern) and the CI script
ALLOWED = {"tests/test_repository.py"}


def _tracked() -> list[str]:
    try:
        out = subprocess.run(
            ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return [p for p in out.decode().split("\0") if p]


def test_no_machine_paths_in_tracked_files() -> None:
    bad = []
    for name in _tracked():
        if name in ALLOWED:
            continue
        path = ROOT / name
        try:
            data = path.read_bytes()
        except OSError:
            continue
        if b"\0" in data[:8192]:  # binary (PNG, npz, model files)
            continue
        text = data.decode("utf-8", errors="replace")
        for n, line in enumerate(text.splitlines(), 1):
            if MACHINE_PATH.search(line):
                bad.append(f"{name}:{n}: {line.strip()[:120]}")
    assert not bad, "machine paths in tracked files:\n" + "\n".join(bad)


def test_the_pattern_finds_machine_paths() -> None:
    assert MACHINE_PATH.search('"out": "/tmp/fq2"')
    assert MACHINE_PATH.search("see /work/notes/config-api.md")
    assert not MACHINE_PATH.search("examples/maps/two_colors.txt")
    assert not MACHINE_PATH.search("https://example.org/work/x")


def test_licence_matches_the_metadata() -> None:
    meta = (ROOT / "pyproject.toml").read_text()
    licence = (ROOT / "LICENSE").read_text()
    assert re.search(r'^license = "MIT"$', meta, re.MULTILINE)
    assert licence.startswith("MIT License")


def test_the_design_document_is_in_the_repository() -> None:
    text = (ROOT / "docs" / "design.md").read_text()
    assert "grammar" in text and "ldlf.automata" in text
