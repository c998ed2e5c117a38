"""``ldlf compile`` / ``sat`` / ``equiv`` (ldlf/cli/automata_commands.py), through argparse.

The subcommands are registered on a fresh argparse parser exactly as ``ldlf.cli`` does
(``register(subparsers)``), so these tests do not depend on the wiring; one test runs them
through ``ldlf.cli.main``.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ldlf import automata, evaluate, parse
from ldlf.cli.automata_commands import format_trace, register

ROOT = Path(__file__).resolve().parents[3]
LOCATED = re.compile(r"^(?P<file>.+):(?P<line>\d+):(?P<col>\d+): (?P<msg>.+)$")
needs_dot = pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' not installed")


class TTY(io.StringIO):
    def isatty(self) -> bool:
        return True


def run(argv: list[str], err: io.StringIO | None = None) -> tuple[int, str, str]:
    """Parse ``argv`` like ``ldlf`` and run the subcommand: (status, stdout, stderr)."""
    parser = argparse.ArgumentParser(prog="ldlf")
    register(parser.add_subparsers(dest="command", metavar="COMMAND", required=True))
    out = io.StringIO()
    err = io.StringIO() if err is None else err
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:
        return int(e.code or 0), out.getvalue(), err.getvalue()
    status = args.run(args, out=out, err=err)
    return status, out.getvalue(), err.getvalue()


def parse_trace(text: str) -> list[frozenset[str]]:
    """The inverse of ``format_trace`` for plain identifiers."""
    if text.strip() == "(empty trace)":
        return []
    out = []
    for line in text.strip().splitlines():
        inner = line.strip()[1:-1].strip()
        out.append(frozenset(a.strip() for a in inner.split(",")) if inner else frozenset())
    return out


@pytest.fixture
def spec(tmp_path: Path) -> Path:
    p = tmp_path / "goals.ltlf"
    p.write_text("# goals\nrgb: F(red & F(green & F blue)) @ 1.0\nsafe: G !lava @ -1.0\na U b\n")
    return p


# --- compile FILE -o DIR -----------------------------------------------------------------------
def test_compile_file_to_dot(spec: Path, tmp_path: Path) -> None:
    out_dir = tmp_path / "out"
    status, out, err = run(["compile", str(spec), "-o", str(out_dir)])
    assert status == 0, err
    assert sorted(p.name for p in out_dir.iterdir()) == ["line4.dot", "rgb.dot", "safe.dot"]
    rgb = automata.compile("F(red & F(green & F blue))")
    assert (out_dir / "rgb.dot").read_text() == rgb.to_dot(name="rgb")
    # the summary table: a header and one row per entry with its numbers
    rows = [line.split() for line in out.strip().splitlines()]
    assert rows[0] == ["name", "states", "transitions", "atoms", "time", "ms"]
    assert [r[:4] for r in rows[1:]] == [
        ["rgb", "4", str(rgb.num_transitions), "3"],
        ["safe", "2", "3", "1"],
        ["line4", "3", "5", "2"],
    ]
    assert all(float(r[4]) >= 0 for r in rows[1:])
    assert err == ""  # three entries: no progress lines


def test_compile_file_to_json(spec: Path, tmp_path: Path) -> None:
    status, _, _ = run(["compile", str(spec), "-o", str(tmp_path / "j"), "--format", "json", "-q"])
    assert status == 0
    data = json.loads((tmp_path / "j" / "safe.json").read_text())
    assert data["atoms"] == ["lava"] and data["num_states"] == 2


def test_compile_hide_sink(spec: Path, tmp_path: Path) -> None:
    status, _, _ = run(["compile", str(spec), "-o", str(tmp_path / "h"), "--hide-sink", "-q"])
    assert status == 0
    dot = (tmp_path / "h" / "safe.dot").read_text()
    assert dot == automata.compile("G !lava").to_dot(hide_sink=True, name="safe")
    assert "1 [shape" not in dot  # G !lava: state 1 is the sink


@needs_dot
@pytest.mark.parametrize(("fmt", "magic"), [("svg", b"<svg"), ("png", b"\x89PNG")])
def test_compile_images(spec: Path, tmp_path: Path, fmt: str, magic: bytes) -> None:
    status, _, err = run(["compile", str(spec), "-o", str(tmp_path / fmt), "--format", fmt])
    assert status == 0, err
    data = (tmp_path / fmt / f"rgb.{fmt}").read_bytes()
    assert magic in data[:400]


def test_compile_into_existing_folder_keeps_other_files(spec: Path, tmp_path: Path) -> None:
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "notes.txt").write_text("mine")
    (out_dir / "rgb.dot").write_text("old")
    assert run(["compile", str(spec), "-o", str(out_dir), "-q"])[0] == 0
    assert (out_dir / "notes.txt").read_text() == "mine"
    assert (out_dir / "rgb.dot").read_text().startswith('digraph "rgb"')


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_compile_all_or_nothing_on_state_limit(tmp_path: Path) -> None:
    p = tmp_path / "g.ltlf"
    p.write_text("small: F a\n\nbig: F p1 & F p2 & F p3 & F p4\nlate: G b\n")
    out_dir = tmp_path / "out"
    status, out, err = run(["compile", str(p), "-o", str(out_dir), "--max-states", "5"])
    assert status == 1
    assert not out_dir.exists()  # nothing written, not even the folder
    assert _leftovers(tmp_path) == []  # no temporary folder left behind
    assert f"{p}:3: entry 'big':" in err
    assert "at most 5 states" in err
    assert "Traceback" not in err and out == ""


def test_compile_all_or_nothing_keeps_an_existing_folder(tmp_path: Path) -> None:
    p = tmp_path / "g.ltlf"
    p.write_text("small: F a\nbig: F p1 & F p2 & F p3 & F p4\n")
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    (out_dir / "small.dot").write_text("old")
    assert run(["compile", str(p), "-o", str(out_dir), "--max-states", "5"])[0] == 1
    assert [q.name for q in out_dir.iterdir()] == ["small.dot"]
    assert (out_dir / "small.dot").read_text() == "old"


def test_compile_spec_errors_are_located(tmp_path: Path) -> None:
    p = tmp_path / "bad.ltlf"
    p.write_text("ok: F a\nbroken: G (a ->\nc: X z @ nan\nok: tt\n")
    out_dir = tmp_path / "out"
    status, out, err = run(["compile", str(p), "-o", str(out_dir)])
    assert status == 1 and out == ""
    located = [
        (m["file"], int(m["line"]), int(m["col"]))
        for line in err.splitlines()
        if (m := LOCATED.match(line))
    ]
    assert located == [(str(p), 2, 16), (str(p), 3, 10), (str(p), 4, 1)]
    assert "    broken: G (a ->" in err.splitlines()  # the excerpt under the message
    assert not out_dir.exists()


def test_compile_missing_file(tmp_path: Path) -> None:
    status, _, err = run(["compile", str(tmp_path / "nope.ltlf"), "-o", str(tmp_path / "o")])
    assert status == 1
    assert "cannot read spec file" in err and "nope.ltlf" in err
    assert not (tmp_path / "o").exists()


@needs_dot
def test_compile_output_is_a_file(spec: Path, tmp_path: Path) -> None:
    target = tmp_path / "taken"
    target.write_text("a file, not a folder")
    status, out, err = run(["compile", str(spec), "-o", str(target)])
    assert status == 1 and out == ""
    assert err.startswith(f"ldlf compile: cannot write to {target}:")
    assert target.read_text() == "a file, not a folder"
    assert _leftovers(tmp_path) == []


def test_compile_empty_spec(tmp_path: Path) -> None:
    p = tmp_path / "empty.ltlf"
    p.write_text("# nothing yet\n\n")
    status, out, err = run(["compile", str(p), "-o", str(tmp_path / "o")])
    assert status == 0
    assert err == f"ldlf compile: warning: {p} has no formulas; no automata written\n"
    assert out.split() == ["name", "states", "transitions", "atoms", "time", "ms"]
    assert list((tmp_path / "o").iterdir()) == []


@pytest.mark.parametrize("fmt", ["svg", "png"])
def test_compile_without_graphviz_blames_graphviz_not_an_entry(
    spec: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, fmt: str
) -> None:
    monkeypatch.setenv("PATH", str(tmp_path / "no-such-bin"))
    out_dir = tmp_path / "o"
    status, out, err = run(["compile", str(spec), "-o", str(out_dir), "--format", fmt])
    assert status == 1 and out == "" and not out_dir.exists()
    assert err.splitlines() == [
        f"ldlf compile: --format {fmt}: expected Graphviz 'dot' on PATH to write "
        f"{fmt.upper()} (apt-get install graphviz), actually: not found",
        f"ldlf compile: nothing written to {out_dir}",
    ]
    assert "entry" not in err
    status, _, err = run(["compile", "-e", "F a", "--format", fmt])
    assert status == 1 and "expected Graphviz 'dot'" in err


def test_progress_lines_for_many_formulas(tmp_path: Path) -> None:
    p = tmp_path / "many.ltlf"
    p.write_text("".join(f"g{i}: F p{i}\n" for i in range(12)))
    status, out, err = run(["compile", str(p), "-o", str(tmp_path / "o")])
    assert status == 0
    assert err.splitlines() == [f"[{i + 1}/12] g{i}" for i in range(12)]
    assert len(out.strip().splitlines()) == 13
    # --quiet: neither progress nor table
    assert run(["compile", str(p), "-o", str(tmp_path / "q"), "-q"])[1:] == ("", "")


def test_progress_bar_on_a_terminal(spec: Path, tmp_path: Path) -> None:
    tty = TTY()
    status, _, err = run(["compile", str(spec), "-o", str(tmp_path / "o")], err=tty)
    assert status == 0
    assert err.startswith("\r[1/3] rgb") and "\r[3/3] line4" in err
    assert "\n" not in err and err.endswith("\r")  # the bar is erased at the end


# --- compile -e FORMULA ------------------------------------------------------------------------
def test_compile_expression_to_stdout() -> None:
    status, out, err = run(["compile", "-e", "F(a & X b)"])
    assert (status, err) == (0, "")
    assert out == automata.compile("F(a & X b)").to_dot()
    status, out, _ = run(["compile", "-e", "G(a -> X b)", "--format", "json", "--hide-sink"])
    assert status == 0 and json.loads(out)["num_states"] == 3
    status, out, _ = run(["compile", "-e", "G(a -> X b)", "--hide-sink"])
    assert out == automata.compile("G(a -> X b)").to_dot(hide_sink=True)


def test_compile_expression_parse_error() -> None:
    status, out, err = run(["compile", "-e", "G(a ->)"])
    assert status == 1 and out == ""
    first, excerpt, caret = err.splitlines()
    assert first.startswith("<formula>:1:7: expected")
    assert excerpt == "    G(a ->)" and caret == "    " + " " * 6 + "^"


def test_compile_expression_state_limit() -> None:
    status, _, err = run(["compile", "-e", "F a & F b & F c", "--max-states", "2"])
    assert status == 1 and "at most 2 states" in err
    # the library names its parameter; the command line names its flag
    assert "(raise --max-states)" in err and "max_states" not in err


@pytest.mark.parametrize(
    "argv",
    [
        ["compile"],  # neither FILE nor -e
        ["compile", "goals.ltlf"],  # FILE without -o
        ["compile", "-e", "F a", "-o", "out"],  # -e with -o
        ["compile", "g.ltlf", "-e", "F a"],  # both
        ["compile", "-e", "F a", "--format", "pdf"],
        ["compile", "-e", "F a", "--max-states", "0"],
        ["compile", "-e", "F a", "--max-states", "many"],
        ["sat"],
        ["sat", "a", "b"],
        ["equiv", "a"],
        ["frobnicate"],
    ],
)
def test_bad_usage_is_status_2(argv: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    status, out, err = run(argv)
    err += capsys.readouterr().err  # argparse writes its own errors to sys.stderr
    assert status == 2
    assert out == "" and "usage:" in err and "error:" in err


# --- sat -------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "length"),
    [
        ("a & X b", 2),
        ("F(a & X(!a & X a))", 3),
        ("G a & X X tt", 3),
        ("last & a & b", 1),
        ("<(a; b)*; c>tt", 1),
        ("X X X last", 4),
    ],
)
def test_sat_prints_a_shortest_witness(text: str, length: int) -> None:
    status, out, err = run(["sat", text])
    assert (status, err) == (0, "")
    trace = parse_trace(out)
    assert len(trace) == length
    assert evaluate(parse(text), trace)


def test_sat_output_format() -> None:
    assert run(["sat", "a & b & X !c"]) == (0, "{a, b}\n{}\n", "")
    assert run(["sat", "G a"]) == (0, "(empty trace)\n", "")
    assert run(["sat", "F a & G !a"]) == (0, "unsatisfiable\n", "")
    assert run(["sat", '"red cell" & X done']) == (0, '{"red cell"}\n{done}\n', "")


def test_sat_errors() -> None:
    status, out, err = run(["sat", "a U"])
    assert status == 1 and out == "" and err.startswith("<formula>:1:4: expected")
    status, _, err = run(["sat", "F a & F b & F c", "--max-states", "3"])
    assert status == 1 and "at most 3 states" in err


def test_format_trace() -> None:
    assert format_trace([]) == "(empty trace)"
    assert format_trace([frozenset({"z", "a"}), frozenset()]) == "{a, z}\n{}"
    assert format_trace([frozenset({"G"})]) == '{"G"}'  # a keyword is quoted


# --- equiv -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("left", "right"),
    [
        ("F F a", "F a"),
        ("G a", "!F !a"),
        ("a U b", "<((a)?; true)*>(b & !end)"),
    ],
)
def test_equiv_equivalent(left: str, right: str) -> None:
    assert run(["equiv", left, right]) == (0, "equivalent\n", "")


@pytest.mark.parametrize(
    ("left", "right"),
    [
        ("F a", "G a"),
        ("X a", "WX a"),
        ("a", "b"),
        ("G F a", "F G a"),
        ("tt", "true"),
    ],
)
def test_equiv_not_equivalent(left: str, right: str) -> None:
    status, out, err = run(["equiv", left, right])
    assert status == 1 and err == ""
    head, _, rest = out.partition("\n")
    m = re.fullmatch(
        r"not equivalent: this trace satisfies the (first|second) formula, not the (first|second)",
        head,
    )
    assert m is not None and m[1] != m[2]
    trace = parse_trace(rest)
    f, g = parse(left), parse(right)
    assert evaluate(f, trace) == (m[1] == "first")
    assert evaluate(g, trace) == (m[1] == "second")


def test_equiv_names_its_arguments_apart_from_the_operators(
    capsys: pytest.CaptureFixture[str],
) -> None:
    status, out, _ = run(["equiv", "G F p", "F G p"])
    assert status == 1
    assert out.startswith("not equivalent: this trace satisfies the first formula, not the second")
    assert run(["equiv", "a"])[0] == 2
    usage = capsys.readouterr().err
    assert "LEFT RIGHT" in usage and "required: RIGHT" in usage


def test_equiv_parse_errors_are_trouble() -> None:
    status, out, err = run(["equiv", "G(a", "F )"])
    assert status == 2 and out == ""
    lines = [line for line in err.splitlines() if line.startswith("<formula>:1:")]
    assert len(lines) == 2  # both formulas are reported


# --- as a program: no tracebacks, binary output ----------------------------------------------
HARNESS = """
import argparse, sys
from ldlf.cli.automata_commands import register
p = argparse.ArgumentParser(prog="ldlf")
register(p.add_subparsers(dest="command", required=True))
a = p.parse_args(sys.argv[1:])
sys.exit(a.run(a))
"""


def _program(argv: list[str]) -> subprocess.CompletedProcess[bytes]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-c", HARNESS, *argv], capture_output=True, env=env, cwd=ROOT, check=False
    )


def test_program_errors_without_traceback(tmp_path: Path) -> None:
    for argv, status in (
        (["sat", "G("], 1),
        (["compile", "-e", "<a>"], 1),
        (["equiv", "a", "("], 2),
        (["compile", "-e", "a", "--format", "x"], 2),
    ):
        proc = _program(argv)
        assert proc.returncode == status, (argv, proc.stderr)
        assert b"Traceback" not in proc.stderr


@needs_dot
def test_program_png_to_stdout() -> None:
    proc = _program(["compile", "-e", "F a", "--format", "png"])
    assert proc.returncode == 0
    assert proc.stdout.startswith(b"\x89PNG\r\n\x1a\n")


def test_wired_into_ldlf_cli(
    spec: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from ldlf import cli

    if "cli_automata" not in Path(cli.__file__).read_text():
        pytest.skip("ldlf.cli does not register the automata subcommands yet")
    assert cli.main(["sat", "a & X b"]) == 0
    assert capsys.readouterr().out == "{a}\n{b}\n"
    assert cli.main(["compile", str(spec), "-o", str(tmp_path / "o"), "-q"]) == 0
    assert (tmp_path / "o" / "rgb.dot").exists()
    assert cli.main(["equiv", "F a", "G a"]) == 1
