"""mkdocs hooks: the pages link to the repository's data files and figures as they lie.

A page of ``docs/`` links ``../examples/...`` or ``../benchmarks/...`` (right when the
markdown is read in the repository); the built site serves those files under ``repo/``.
The files are added to the build and the links rewritten before mkdocs validates them, so
a link to a file that does not exist still fails the strict build.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parent
FOLDERS = ("examples", "benchmarks")
SUFFIXES = {".png", ".svg", ".gif", ".csv", ".json", ".log", ".ltlf", ".txt"}
LINK = re.compile(r"\]\(\.\./(examples|benchmarks)/")


def on_files(files: Files, config: Any) -> Files:
    """Add the repository's figures and data files under ``repo/``."""
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*")):
            if path.is_file() and path.suffix in SUFFIXES and "runs" not in path.parts:
                uri = "repo/" + path.relative_to(ROOT).as_posix()
                files.append(File.generated(config, uri, abs_src_path=str(path)))
    return files


def on_page_markdown(markdown: str, page: Any, config: Any, files: Files) -> str:
    """Point ``../examples/...`` links of a top-level page at the copies under ``repo/``."""
    depth = page.file.src_uri.count("/")
    return LINK.sub(lambda m: "](" + "../" * depth + "repo/" + m.group(1) + "/", markdown)


try:  # the griffe extension below is loaded by mkdocstrings (mkdocs.yml: extensions)
    import griffe
except ImportError:  # pragma: no cover - only the docs extra has griffe
    griffe = None  # type: ignore[assignment]

EXAMPLE = re.compile(r"^(\s*)Example:\s*$", re.M)

if griffe is not None:

    class ExampleSections(griffe.Extension):
        """Read the project's ``Example:`` docstring sections as Google ``Examples:``.

        The house style writes ``Example:`` above doctests; griffe knows only the plural,
        and would render the doctest as markdown (where an output such as ``[8, 16]`` after
        a line ending in ``]`` reads as a reference link).
        """

        def on_instance(self, *, obj: Any, **kwargs: Any) -> None:
            """Rename the section before the docstring is parsed."""
            if obj.docstring is not None:
                obj.docstring.value = EXAMPLE.sub(r"\1Examples:", obj.docstring.value)
