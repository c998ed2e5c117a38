"""The results page and the README's headline table are what the data files say today."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = importlib.util.spec_from_file_location(
    "results_pages", ROOT / "benchmarks" / "results_pages.py"
)
assert SPEC is not None and SPEC.loader is not None
results_pages = importlib.util.module_from_spec(SPEC)
SPEC.loader.exec_module(results_pages)


def test_results_page_is_up_to_date() -> None:
    """Regenerate and compare: run ``python benchmarks/results_pages.py`` after new data."""
    assert (ROOT / "docs" / "results.md").read_text(encoding="utf-8") == results_pages.page()


def test_readme_headline_is_up_to_date() -> None:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert results_pages.readme(text) == text
    assert results_pages.headline() in text


def test_check_mode(tmp_path: Path, monkeypatch) -> None:
    """``--check`` exits 0 now, and 1 when the page on disk differs."""
    assert results_pages.main(["--check"]) == 0
    stale = tmp_path / "results.md"
    stale.write_text("old\n", encoding="utf-8")
    monkeypatch.setattr(results_pages, "PAGE", stale)
    assert results_pages.main(["--check"]) == 1


def test_every_table_names_its_command_and_hardware() -> None:
    page = results_pages.page()
    sections = page.split("\n## ")[1:]
    for section in sections:
        if section.startswith("All option figures"):
            continue
        assert "python " in section, section[:60]
        assert "Hardware" in section or "Machine:" in section, section[:60]
