"""The ``ldlf`` command line: exit statuses 0/1/2 and the ``FILE:LINE:COL: message`` format."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from ldlf import ConfigError
from ldlf.cli import main

LOCATED = re.compile(r"^(?P<file>.+):(?P<line>\d+):(?P<col>\d+): (?P<msg>expected .+)$")


@pytest.fixture
def good(tmp_path: Path) -> Path:
    p = tmp_path / "good.ltlf"
    p.write_text("# goals\nrgb: F(red & F(green & F blue)) @ 1.0\nsafe: G !lava @ -1.0\n")
    return p


@pytest.fixture
def bad(tmp_path: Path) -> Path:
    p = tmp_path / "bad.ltlf"
    p.write_text("a: F x\nb: G (\nc: X z @ nan\na: tt\n")
    return p


def _located_lines(text: str) -> list[tuple[str, int, int, str]]:
    out = []
    for line in text.splitlines():
        m = LOCATED.match(line)
        if m:
            out.append((m["file"], int(m["line"]), int(m["col"]), m["msg"]))
    return out


def test_check_ok(good: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(good)]) == 0
    captured = capsys.readouterr()
    assert captured.out == f"{good}: 2 formulas OK\n"
    assert captured.err == ""


def test_check_reports_every_error(bad: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", str(bad)]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert [(f, ln, col) for f, ln, col, _ in _located_lines(captured.err)] == [
        (str(bad), 2, 7),
        (str(bad), 3, 10),
        (str(bad), 4, 1),
    ]
    # below each error: the offending line and a caret under the column
    lines = captured.err.splitlines()
    i = lines.index(f"{bad}:3:10: expected a reward (a number such as 1.0 or -0.5), found 'nan'")
    assert lines[i + 1] == "    c: X z @ nan"
    assert lines[i + 2] == "    " + " " * 9 + "^"


def test_check_several_files(
    good: Path, bad: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "missing.ltlf"
    assert main(["check", str(good), str(bad), str(missing)]) == 1
    captured = capsys.readouterr()
    assert captured.out == f"{good}: 2 formulas OK\n"
    assert len(_located_lines(captured.err)) == 3
    assert f"cannot read spec file '{missing}'" in captured.err
    assert "Traceback" not in captured.err


def test_check_quiet(good: Path, bad: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "-q", str(good), str(bad)]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert len(captured.err.splitlines()) == 3  # one line per error, no excerpts
    assert all(LOCATED.match(line) for line in captured.err.splitlines())


def test_check_one_formula_and_empty_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    one, empty = tmp_path / "one.ltlf", tmp_path / "empty.ltlf"
    one.write_text("F a\n")
    empty.write_text("# nothing yet\n")
    assert main(["check", str(one), str(empty)]) == 0
    assert capsys.readouterr().out == f"{one}: 1 formula OK\n{empty}: 0 formulas OK\n"


def test_check_unreadable_and_binary_files(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    binary = tmp_path / "binary.ltlf"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    assert main(["check", str(binary), str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "not UTF-8" in err and f"cannot read spec file '{tmp_path}'" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("argv", [[], ["check"], ["bogus"], ["check", "--bogus", "x"]])
def test_bad_usage_is_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == 2
    assert "usage: ldlf" in capsys.readouterr().err


def test_help_is_0(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert all(cmd in out for cmd in ("check", "compile", "sat", "equiv"))
    assert main(["check", "--help"]) == 0
    assert "FILE" in capsys.readouterr().out


def test_examples_check(examples_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    files = sorted(str(p) for p in examples_dir.glob("*.ltlf"))
    assert main(["check", *files]) == 0
    assert capsys.readouterr().out.count("OK\n") == len(files)


def test_python_dash_m(good: Path, bad: Path, repo_root: Path) -> None:
    env = {
        **os.environ,
        "PYTHONPATH": str(repo_root) + os.pathsep + os.environ.get("PYTHONPATH", ""),
    }

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [sys.executable, "-m", "ldlf", *args],
            capture_output=True,
            text=True,
            cwd=repo_root,
            env=env,
            timeout=60,
        )

    ok = run("check", str(good))
    assert (ok.returncode, ok.stdout) == (0, f"{good}: 2 formulas OK\n")
    failed = run("check", str(bad))
    assert failed.returncode == 1
    assert _located_lines(failed.stderr)[0] == (
        str(bad),
        2,
        7,
        "expected a formula, found end of input",
    )
    assert "Traceback" not in failed.stderr
    usage = run("check")
    assert usage.returncode == 2 and "usage:" in usage.stderr


def test_check_standard_input(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import io

    monkeypatch.setattr(sys, "stdin", io.StringIO("a: F x\nb: G (\n"))
    assert main(["check", "-"]) == 1
    assert _located_lines(capsys.readouterr().err) == [
        ("<stdin>", 2, 7, "expected a formula, found end of input")
    ]
    monkeypatch.setattr(sys, "stdin", io.StringIO("F x\n"))
    assert main(["check", "-"]) == 0
    assert capsys.readouterr().out == "<stdin>: 1 formula OK\n"


def test_a_bug_shows_its_traceback_and_asks_for_a_report(
    good: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import ldlf.cli

    def broken(args: object) -> int:
        raise KeyError("internal")  # neither the project's error nor OSError: a bug

    monkeypatch.setattr(ldlf.cli, "cmd_check", broken)
    assert main(["check", str(good)]) == ldlf.cli.EXIT_BUG == 70
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "KeyError: 'internal'" in err
    assert err.rstrip().splitlines()[-1] == f"ldlf check: {ldlf.cli.reporting.BUG_HINT}"


@pytest.mark.parametrize(
    "error",
    [
        ConfigError("expected a positive number of envs, actually: 0"),
        PermissionError(13, "Permission denied", "out/model.pt"),
    ],
)
def test_bad_input_is_a_message(
    error: Exception, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import ldlf.cli

    def failing(args: object) -> int:
        raise error

    monkeypatch.setattr(ldlf.cli, "cmd_check", failing)
    assert main(["check", "x.ltlf"]) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.startswith("ldlf check: ")
    assert ("out/model.pt: Permission denied" in err) == isinstance(error, OSError)
