"""Text no encoding can carry, and control characters, through the command line (issue 22).

A lone surrogate reaches the program three ways: the escape ``\\u{d800}`` in a quoted atom,
a command-line argument that is not UTF-8 (Python decodes its bad bytes as U+DC80..U+DCFF),
and a standard input that is not UTF-8.  Each is one located sentence and exit status 1,
never ``UnicodeEncodeError``; an error message that echoes a control character shows it
escaped.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from ldlf import ParseError, parse
from ldlf.cli import main
from ldlf.cli.reporting import printable
from ldlf.formula import FACTORY

ROOT = Path(__file__).resolve().parents[3]


def _ldlf(*argv: str | bytes, stdin: bytes = b"") -> subprocess.CompletedProcess[bytes]:
    return subprocess.run(
        [
            sys.executable.encode(),
            b"-m",
            b"ldlf",
            *(a if isinstance(a, bytes) else a.encode() for a in argv),
        ],
        input=stdin,
        capture_output=True,
        cwd=ROOT,
        timeout=60,
        env={**os.environ, "PYTHONIOENCODING": "utf-8"},
    )


@pytest.mark.parametrize(
    "argv",
    [
        ["check", "-e", 'F "\\u{d800}"'],
        ["sat", 'F "\\u{d800}"'],
        ["compile", "-e", 'F "\\u{dfff}"'],
    ],
)
def test_a_surrogate_escape_is_a_located_error(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.startswith("<formula>:1:4: expected a code point") and "surrogate" in err
    assert "Traceback" not in err


def test_a_surrogate_escape_in_a_spec_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = tmp_path / "s.ltlf"
    spec.write_text('a: F x\nb: F "\\u{d800}"\n', encoding="utf-8")
    assert main(["check", str(spec)]) == 1
    assert f"{spec}:2:7: expected a code point" in capsys.readouterr().err
    assert main(["compile", str(spec), "-o", str(tmp_path / "out")]) == 1
    assert f"{spec}:2:7: expected a code point" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("argv", [[b"check", b"-e"], [b"sat"], [b"compile", b"-e"]])
def test_an_argument_that_is_not_utf8(argv: list[bytes]) -> None:
    r = _ldlf(*argv, b'F "\xff"')
    assert r.returncode == 1, r.stderr
    err = r.stderr.decode()
    assert err.startswith(
        "<formula>:1:4: expected UTF-8 text, found the byte 0xff (the text is not UTF-8)"
    ), err
    assert "Traceback" not in err


def test_stdin_that_is_not_utf8_reads_like_a_file(tmp_path: Path) -> None:
    data = b'a: F x\nb: F "\xff"\n'
    (tmp_path / "s.ltlf").write_bytes(data)
    from_file = _ldlf("check", str(tmp_path / "s.ltlf")).stderr.decode()
    r = _ldlf("check", "-", stdin=data)
    assert r.returncode == 1
    assert r.stderr.decode() == from_file.replace(str(tmp_path / "s.ltlf"), "<stdin>")
    assert r.stderr.decode().startswith("<stdin>:2:7: expected UTF-8 text, found the byte 0xff")


def test_the_library_refuses_surrogates() -> None:
    with pytest.raises(ParseError, match="found the lone surrogate U\\+D800"):
        parse("F \ud800")
    with pytest.raises(ValueError, match="Unicode characters"):
        FACTORY.atom("a\udcff")


def test_messages_escape_control_characters(tmp_path: Path) -> None:
    run = tmp_path / "run"
    run.mkdir()
    (run / "episodes.csv").write_bytes(
        b"step,env,return,length,success,terminated\n1,0,a\x00\x1b[2Jb,1,1,1\n"
    )
    r = _ldlf("plot", str(run), "--out", str(tmp_path / "p.png"))
    assert r.returncode == 1
    err = r.stderr.decode()
    assert "\x00" not in err and "\x1b" not in err
    assert "actually: 1,0,a\\x00\\x1b[2Jb,1,1,1" in err
    assert printable("a\tb\nc\u2028") == "a\\tb\nc\\u2028"


OUT_OF_MEMORY = """
import os, resource, sys
from ldlf.cli import main
with open("/proc/self/statm", "rb") as fh:
    used = int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
resource.setrlimit(resource.RLIMIT_AS, (used + (60 << 20), resource.RLIM_INFINITY))
sys.exit(main(["compile", "-e", "Y " * 30 + "a"]))
"""


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/statm").exists(), reason="Linux only")
def test_out_of_memory_is_one_sentence() -> None:
    # Y^30 a needs 2^31 states; 60 MB above the start-up size it runs out (about 40 s).  Without the
    # guard of automata/memory.py CPython could lose the MemoryError while unwinding
    # (SystemError: error return without exception set, a traceback and exit 70)
    r = subprocess.run(
        [sys.executable, "-c", OUT_OF_MEMORY], capture_output=True, cwd=ROOT, timeout=600
    )
    err = r.stderr.decode()
    assert r.returncode == 1, err
    assert err.startswith("ldlf compile: out of memory") and err.endswith("nothing written\n")
    assert "Traceback" not in err and "SystemError" not in err
