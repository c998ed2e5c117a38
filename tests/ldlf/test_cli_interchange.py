"""``ldlf check -e`` and ``ldlf compile --format mona|rm`` through ``ldlf.cli.main``."""

from __future__ import annotations

from pathlib import Path

import pytest

from ldlf import automata
from ldlf.automata import DFA
from ldlf.automata.reward_machine import read_rm
from ldlf.cli import main


def test_check_expr_ok_with_its_reading(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "-e", "Y true & b", "-e", "b", "-e", "G(a -> F b)"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "<formula>: OK (PPLTL)",
        "<formula>: OK (propositional)",
        "<formula>: OK (LTLf/LDLf)",
    ]


def test_check_expr_error_is_located(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "-e", "F a | Y b"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("<formula>:1:7: expected a pure-past or a future formula")
    assert "    F a | Y b\n          ^" in err
    assert main(["check", "-q", "-e", "a &"]) == 1
    assert capsys.readouterr().err.strip() == (
        "<formula>:1:4: expected a formula, found end of input"
    )


def test_check_expr_and_files_together(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "g.ltlf"
    p.write_text("coffee: office & Y(!office S coffee)\n")
    assert main(["check", str(p), "-e", "H a"]) == 0
    out = capsys.readouterr().out
    assert "<formula>: OK (PPLTL)" in out and f"{p}: 1 formula OK" in out


def test_check_needs_something(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check"]) == 2
    assert "give FILE... or -e FORMULA" in capsys.readouterr().err


def test_compile_mona_and_rm_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "goals.ltlf"
    spec.write_text("coffee: office & Y(!office S coffee) @ 2.5\nvisit: F(office & X F mail)\n")
    for fmt, ext in (("mona", "dfa"), ("rm", "txt")):
        out = tmp_path / fmt
        assert main(["compile", str(spec), "-o", str(out), "--format", fmt, "-q"]) == 0
        assert sorted(x.name for x in out.iterdir()) == [f"coffee.{ext}", f"visit.{ext}"]
    coffee = automata.compile("office & Y(!office S coffee)")
    assert DFA.from_mona((tmp_path / "mona" / "coffee.dfa").read_text()) == coffee
    rm = read_rm((tmp_path / "rm" / "coffee.txt").read_text())
    assert {r for *_, r in rm.transitions} == {0.0, 2.5}  # the entry's reward
    visit = read_rm((tmp_path / "rm" / "visit.txt").read_text())
    assert visit.terminal == {2}


def test_compile_expr_rm_to_stdout(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compile", "-e", "F a", "--format", "rm"]) == 0
    assert capsys.readouterr().out.splitlines()[:2] == [
        "0 # initial state",
        "[1] # terminal states",
    ]


def test_compile_bad_atom_for_a_format_is_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = tmp_path / "g.ltlf"
    spec.write_text('red: F "red cell"\n')
    assert main(["compile", str(spec), "-o", str(tmp_path / "o"), "--format", "mona"]) == 1
    err = capsys.readouterr().err
    assert "entry 'red'" in err and "MONA identifiers" in err
    assert not (tmp_path / "o").exists()
