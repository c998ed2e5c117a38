"""All-or-nothing output folders (ldlf/cli/outputs.py), alone and through ``ldlf compile``.

Failures are injected at the one seam where a staged file is moved into place
(``outputs._install``); a blocked target is a folder where a file should go; a kill during
the moves is a real ``SIGKILL`` of a subprocess, and SIGINT/SIGTERM are real signals sent to
a real ``ldlf compile`` of 3,000 formulas while it stages or moves its files.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from ldlf.cli import main, outputs
from ldlf.cli.outputs import STAGING_PREFIX, OutputError, remove_stale_staging, write_all

ROOT = Path(__file__).resolve().parents[3]
THREE = "a: F x\nb: G y\nc: x U y\n"


def _staging(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(STAGING_PREFIX))


def _files(folder: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted(folder.iterdir()) if p.is_file()}


@pytest.fixture
def three(tmp_path: Path) -> Path:
    p = tmp_path / "three.ltlf"
    p.write_text(THREE)
    return p


def _fail_on(monkeypatch: pytest.MonkeyPatch, call: int, exc: BaseException) -> list[Path]:
    """Make the ``call``-th move into place raise ``exc``; returns the moves' sources."""
    calls: list[Path] = []
    real = outputs._install

    def install(src: Path, dst: Path) -> None:
        calls.append(src)
        if len(calls) == call:
            raise exc
        real(src, dst)

    monkeypatch.setattr(outputs, "_install", install)
    return calls


# --- the cases, through the command line -----------------------------------------
def test_a_blocked_target_writes_nothing(
    three: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blk = tmp_path / "blk"
    (blk / "b.dot").mkdir(parents=True)
    assert main(["compile", str(three), "-o", str(blk), "-q"]) == 1
    err = capsys.readouterr().err
    assert f"{blk / 'b.dot'} is a folder" in err and "nothing written" in err
    assert sorted(p.name for p in blk.iterdir()) == ["b.dot"]  # no a.dot, no staging
    assert "Traceback" not in err


def test_a_failing_move_is_rolled_back(
    three: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.dot").write_text("old a")
    (out / "notes.txt").write_text("mine")
    calls = _fail_on(monkeypatch, 3, OSError(28, "No space left on device"))
    assert main(["compile", str(three), "-o", str(out), "-q"]) == 1
    assert len(calls) == 3  # a and b were moved in, c failed: both undone
    assert _files(out) == {"a.dot": "old a", "notes.txt": "mine"}
    assert _staging(out) == []
    err = capsys.readouterr().err
    assert f"cannot write to {out}: No space left on device" in err


def test_a_failing_move_removes_the_folders_it_created(
    three: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    _fail_on(monkeypatch, 2, OSError(5, "Input/output error"))
    assert main(["compile", str(three), "-o", str(tmp_path / "new" / "deep"), "-q"]) == 1
    assert not (tmp_path / "new").exists()


def test_an_interrupt_while_moving_is_rolled_back(
    three: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    out.mkdir()
    (out / "b.dot").write_text("old b")
    _fail_on(monkeypatch, 3, KeyboardInterrupt())
    assert main(["compile", str(three), "-o", str(out), "-q"]) == 130
    assert capsys.readouterr().err == "ldlf compile: interrupted, nothing written\n"
    assert _files(out) == {"b.dot": "old b"}
    assert _staging(out) == []


def test_the_files_are_staged_inside_the_folder(
    three: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "out"
    calls = _fail_on(monkeypatch, 0, OSError())  # never fails: records the sources
    assert main(["compile", str(three), "-o", str(out), "-q"]) == 0
    assert len(calls) == 3
    assert all(src.parent.parent.parent == out for src in calls)  # out/.ldlf-staging-*/new/
    assert all(src.parent.parent.name.startswith(STAGING_PREFIX) for src in calls)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "three.ltlf"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_parent_is_not_needed(three: Path, tmp_path: Path) -> None:
    parent = tmp_path / "parent"
    out = parent / "out"
    out.mkdir(parents=True)
    parent.chmod(0o555)
    try:
        assert main(["compile", str(three), "-o", str(out), "-q"]) == 0
        assert sorted(p.name for p in out.iterdir()) == ["a.dot", "b.dot", "c.dot"]
    finally:
        parent.chmod(0o755)


def test_empty_output_name_is_bad_usage(three: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compile", str(three), "-o", "", "-q"]) == 2
    assert "-o needs a folder name" in capsys.readouterr().err


def test_output_below_a_file(
    three: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "afile").write_text("x")
    assert main(["compile", str(three), "-o", str(tmp_path / "afile" / "out"), "-q"]) == 1
    err = capsys.readouterr().err
    assert f"{tmp_path / 'afile'} is a file, not a folder" in err
    assert "File exists" not in err


def test_an_interrupt_while_compiling(
    three: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from ldlf import automata

    def interrupted(*_args: object, **_kw: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(automata, "compile", interrupted)
    assert main(["compile", str(three), "-o", str(tmp_path / "out")]) == 130
    assert capsys.readouterr().err.endswith("ldlf compile: interrupted, nothing written\n")
    assert not (tmp_path / "out").exists()


# --- stale staging folders -------------------------------------------------------------------
def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_staging_folders_are_removed(three: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    stale = out / f"{STAGING_PREFIX}{_dead_pid()}-x1y2" / "new"
    stale.mkdir(parents=True)
    (stale / "a.dot").write_text("half")
    live = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        busy = out / f"{STAGING_PREFIX}{live.pid}-abcd"
        busy.mkdir()
        mine = out / ".ldlf-stagingish"  # not a staging folder: never touched
        mine.mkdir()
        assert main(["compile", str(three), "-o", str(out), "-q"]) == 0
        assert _staging(out) == [busy.name]
        assert mine.is_dir()
    finally:
        live.kill()
        live.wait()
    assert remove_stale_staging(out) == [busy]


# --- write_all on its own ----------------------------------------------------------------
def test_write_all_refuses_paths_as_names(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="plain file name"):
        write_all(tmp_path, [("../x.dot", b"")])


def test_write_all_output_is_a_file(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("keep")
    with pytest.raises(OutputError, match="is a file, not a folder"):
        write_all(tmp_path / "f", [("a.dot", b"new")])
    assert (tmp_path / "f").read_text() == "keep"


def test_write_all_replaces_a_symlinked_target_by_a_file(tmp_path: Path) -> None:
    (tmp_path / "elsewhere").write_text("untouched")
    (tmp_path / "a.dot").symlink_to(tmp_path / "elsewhere")
    write_all(tmp_path, [("a.dot", b"new")])
    assert not (tmp_path / "a.dot").is_symlink()
    assert (tmp_path / "a.dot").read_text() == "new"
    assert (tmp_path / "elsewhere").read_text() == "untouched"


KILLED = """
import sys, time
from pathlib import Path
from ldlf.cli import outputs
real = outputs._install
count = 0
def slow(src, dst):
    global count
    real(src, dst)
    count += 1
    if count == 100:
        print("moving", flush=True)
    if count >= 100:
        time.sleep(0.01)
outputs._install = slow
outputs.write_all(Path(sys.argv[1]), [(f"f{i:04}.dot", b"new %d" % i * 50) for i in range(3000)])
"""


def test_a_kill_while_moving_leaves_whole_files_and_a_stale_folder(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    for i in range(0, 3000, 2):  # every other file exists with old content
        (out / f"f{i:04}.dot").write_bytes(b"old %d" % i)
    proc = subprocess.Popen(
        [sys.executable, "-c", KILLED, str(out)], cwd=ROOT, stdout=subprocess.PIPE
    )
    assert proc.stdout is not None and proc.stdout.readline() == b"moving\n"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    proc.stdout.close()
    files = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    new = [n for n, data in files.items() if data.startswith(b"new")]
    assert 100 <= len(new) < 3000
    for name, data in files.items():  # each file complete: all old or all new
        i = int(name[1:5])
        assert data in (b"old %d" % i, b"new %d" % i * 50), name
    assert len(_staging(out)) == 1  # what the kill leaves, as documented
    write_all(out, [("g.dot", b"next run")])
    assert _staging(out) == []


def test_out_of_memory_while_compiling(
    three: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from ldlf import automata

    def exhausted(*_args: object, **_kw: object) -> None:
        raise MemoryError

    monkeypatch.setattr(automata, "compile", exhausted)
    assert main(["compile", str(three), "-o", str(tmp_path / "out"), "-q"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("ldlf compile: out of memory") and "nothing written" in err
    assert not (tmp_path / "out").exists()


# --- SIGINT and SIGTERM against a real ldlf compile --------------------------------------
SIGNALLED = """
import functools, sys, time
from ldlf import automata
from ldlf.cli import main, outputs
automata.compile = functools.lru_cache(automata.compile)  # 7 distinct formulas: fast
where = sys.argv[3]
real_install, real_check = outputs._install, outputs._check_targets
count = 0
def slow_install(src, dst):
    global count
    real_install(src, dst)
    count += 1
    if count == 100 and where == "moving":
        print("moving", flush=True)
    if count >= 100:
        time.sleep(0.0005)
def slow_check(folder, names):
    if where == "staged":
        print("staged", flush=True)
        time.sleep(30)
    real_check(folder, names)
outputs._install, outputs._check_targets = slow_install, slow_check
sys.exit(main(["compile", sys.argv[1], "-o", sys.argv[2], "-q"]))
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
@pytest.mark.parametrize("where", ["moving", "staged"])
def test_a_signal_during_compile_keeps_all_or_nothing(
    tmp_path: Path, sig: signal.Signals, where: str
) -> None:
    n = 3000
    spec = tmp_path / "many.ltlf"
    spec.write_text("".join(f"f{i:04}: F x{i % 7}\n" for i in range(n)))
    out = tmp_path / "out"
    out.mkdir()
    for i in range(0, n, 2):  # every other file exists with old content
        (out / f"f{i:04}.dot").write_text(f"old {i}")
    proc = subprocess.Popen(
        [sys.executable, "-c", SIGNALLED, str(spec), str(out), where],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stdout.readline() == f"{where}\n".encode()
    os.kill(proc.pid, sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    files = {p.name: p.read_text() for p in out.iterdir() if p.is_file()}
    new = sorted(name for name, text in files.items() if text.startswith("digraph"))
    if where == "moving":  # held until the last move: every file new
        assert len(new) == n and len(files) == n
        assert (
            err.decode()
            == f"ldlf compile: interrupted ({sig.name}); all {n} files written to {out}\n"
        )
    else:  # stopped before the first move: every file old
        assert new == [] and files == {f"f{i:04}.dot": f"old {i}" for i in range(0, n, 2)}
        assert err.decode() == f"ldlf compile: interrupted ({sig.name}); nothing written to {out}\n"
    assert _staging(out) == []
