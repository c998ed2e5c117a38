"""Every page of ``docs/`` stays true: its code blocks run (see ``tests/codeblocks.py``)."""

from __future__ import annotations

from pathlib import Path

import pytest
from codeblocks import ROOT, blocks, run_page, unmarked

PAGES = sorted((ROOT / "docs").glob("*.md"))
#: blocks that cannot run in a test (install commands, runs of millions of steps); few
MAX_NO_RUN = 12


def test_docs_have_pages() -> None:
    assert len(PAGES) >= 8


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_block_runs_or_says_why_not(page: Path) -> None:
    bad = unmarked(page)
    assert not bad, [f"{b.where}: ```{b.lang} without <!-- no-run: ... -->" for b in bad]


def test_few_blocks_are_not_run() -> None:
    skipped = [b.where for p in PAGES for b in blocks(p) if b.no_run is not None]
    assert len(skipped) <= MAX_NO_RUN, skipped


@pytest.mark.parametrize(
    "page",
    [p for p in PAGES if any(b.lang in ("python", "sh") for b in blocks(p))],
    ids=lambda p: p.name,
)
def test_page_blocks_run(
    page: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The page's blocks, in order, in a scratch folder that sees ``examples/``."""
    monkeypatch.chdir(tmp_path)
    assert run_page(page, tmp_path) >= 1
