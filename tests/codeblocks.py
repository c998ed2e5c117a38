"""Run the fenced code blocks of a markdown page (the README and every page of ``docs/``).

A page's blocks run in order, in one scratch folder that sees the repository's
``examples/``, sharing one namespace for the Python blocks, so a page reads as a tutorial:

* ````python`` blocks are executed; one with a ``title="name.py"`` (mkdocs-material shows
  it as the file's name) is first written to that file, so later blocks and commands can
  import it;
* ````sh`` blocks hold ``ldlf`` commands, one a line, each run in process and expected to
  exit 0;
* ````text`` blocks are output, diagrams or grammar excerpts, not code;
* any other fence (``bash`` for install commands, a 1M-step run) must follow a line
  ``<!-- no-run: why -->``, and is then skipped.
"""

from __future__ import annotations

import re
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
NO_RUN = re.compile(r"<!--\s*no-run:\s*(\S.*?)\s*-->\s*$")
FENCE = re.compile(r"^```([A-Za-z]*)([^\n]*)\n(.*?)^```", re.S | re.M)
TITLE = re.compile(r'title="([^"]+)"')
RUN = ("python", "sh")
NOT_CODE = ("text",)


@dataclass(frozen=True)
class Block:
    """One fenced block: its page, first line of code, language, text and no-run reason."""

    page: Path
    line: int
    lang: str
    code: str
    no_run: str | None
    title: str | None = None

    @property
    def where(self) -> str:
        """``page:line`` for messages."""
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def blocks(page: Path) -> list[Block]:
    """Every fenced block of ``page``, in order."""
    text = page.read_text(encoding="utf-8")
    found = []
    for m in FENCE.finditer(text):
        before = text[: m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        marker = NO_RUN.search(before)
        line = text.count("\n", 0, m.start()) + 2
        title = TITLE.search(m.group(2))
        found.append(
            Block(
                page,
                line,
                m.group(1),
                m.group(3),
                marker and marker.group(1),
                title and title.group(1),
            )
        )
    return found


def unmarked(page: Path) -> list[Block]:
    """Blocks that neither run nor are text, and carry no ``no-run`` marker."""
    return [b for b in blocks(page) if b.lang not in RUN + NOT_CODE and b.no_run is None]


def run_page(page: Path, scratch: Path) -> int:
    """Run every runnable block of ``page`` in ``scratch`` (the caller chdirs there).

    Returns the number of blocks run.  An ``AssertionError`` names the failing line.
    """
    import torch

    from ldlf.cli import main

    torch.set_num_threads(1)
    link = scratch / "examples"
    if not link.exists():
        link.symlink_to(ROOT / "examples")
    namespace: dict[str, object] = {"__name__": "__docs__"}
    ran = 0
    sys.path.insert(0, str(scratch))
    try:
        for b in blocks(page):
            if b.no_run is not None or b.lang not in RUN:
                continue
            ran += 1
            if b.lang == "python":
                if b.title is not None:
                    (scratch / b.title).write_text(b.code, encoding="utf-8")
                exec(compile(b.code, b.where, "exec"), namespace)
                continue
            for i, command in enumerate(b.code.splitlines()):
                argv = shlex.split(command, comments=True)
                if not argv:
                    continue
                where = f"{b.page.relative_to(ROOT)}:{b.line + i}"
                assert argv[0] == "ldlf", f"{where}: expected an ldlf command, got {command!r}"
                assert main(argv[1:]) == 0, f"{where}: {command}"
    finally:
        sys.path.remove(str(scratch))
    return ran
