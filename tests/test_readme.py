"""The README stays true: CI runs its second set-up command verbatim, every Python block of
it runs, and so does every ``sh`` block of ``ldlf`` commands."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from codeblocks import ROOT, blocks, run_page, unmarked

README = ROOT / "README.md"


def _readme_commands() -> list[str]:
    text = README.read_text(encoding="utf-8")
    block = re.search(r"```bash\n(.*?)```", text, re.S)
    assert block is not None, "README.md must open with a bash block of two commands"
    return [ln for ln in block.group(1).splitlines() if ln and not ln.startswith("#")]


def test_readme_opens_with_two_commands() -> None:
    cmds = _readme_commands()
    assert len(cmds) == 2
    assert "pip install" in cmds[0] and "ldlf " in cmds[0]
    assert "pytest" in cmds[1]


def test_ci_runs_the_readme_test_command() -> None:
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert _readme_commands()[1] in ci


def test_readme_example_file_exists() -> None:
    first = _readme_commands()[0]
    for token in first.split():
        if token.startswith("examples/"):
            assert (ROOT / token).is_file(), token


def test_readme_has_python_and_shell_blocks() -> None:
    langs = [b.lang for b in blocks(README)]
    assert langs.count("python") >= 2 and langs.count("sh") >= 1


def test_readme_blocks_run_or_say_why_not() -> None:
    """The opening ``bash`` block (the two commands) is checked above; the rest run."""
    opening = blocks(README)[0]
    assert opening.lang == "bash"
    assert [b.where for b in unmarked(README) if b != opening] == []


def test_readme_blocks_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The Python and ``sh`` blocks, in order, in a scratch folder (tests/codeblocks.py)."""
    monkeypatch.chdir(tmp_path)
    assert run_page(README, tmp_path) >= 3
