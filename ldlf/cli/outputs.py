"""All-or-nothing output folders: every file of a command lands in its folder, or none does.

:func:`write_all` stages the files in a hidden folder *inside* the target folder (so only
the target folder needs to be writable, not its parent), checks every target before any is
touched, then moves the files in with :func:`os.replace` (atomic per file).  If a move fails,
or the command is interrupted (``KeyboardInterrupt``) while moving, the moves already done
are undone: files that existed before get their old content back (a hard link to it -- or a
copy where links are impossible -- is kept in the staging folder until the end), new files
are removed, and folders the command created are removed again.

SIGINT and SIGTERM keep the all-or-nothing promise: while :func:`write_all` runs, both are
caught (in the main thread).  One that arrives while the files are staged stops the write,
the staging folder is removed and nothing is written (:class:`Interrupted` with
``written=False``); one that arrives while the files are moved in is held until every move is
done -- renames within one folder take microseconds each -- and then reported
(``written=True``): every file is new.  Either way the message says which.

What a ``kill -9`` can leave, since no code runs then:

* killed while staging: the target folder's files are untouched; the staging folder
  ``DIR/.ldlf-staging-<pid>-<random>/`` remains;
* killed while moving: some targets hold the new content and the others their old content
  (or do not exist yet) -- every file is complete, none is half-written -- and the staging
  folder remains, with the old contents of the replaced files under ``old/``.

A staging folder whose process no longer runs is stale: the next :func:`write_all` into the
same folder recognises it by its name and removes it.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path
from types import FrameType

__all__ = ["OutputError", "Interrupted", "STAGING_PREFIX", "write_all", "remove_stale_staging"]

#: name prefix of staging folders; the writer's process id follows, then ``-`` and a suffix
STAGING_PREFIX = ".ldlf-staging-"


class OutputError(OSError):
    """The output folder cannot take the files (a target is a folder, a path is a file…)."""


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM during :func:`write_all`; the message says what is on disk.

    Attributes:
        signum: the signal.
        written: True when every file had been moved in (all new), False when none had.
    """

    def __init__(self, signum: int, written: bool, folder: Path, count: int) -> None:
        self.signum = signum
        self.written = written
        name = signal.Signals(signum).name
        what = (
            f"all {count} file{'' if count == 1 else 's'} written to {folder}"
            if written
            else f"nothing written to {folder}"
        )
        super().__init__(f"interrupted ({name}); {what}")


class _Signals:
    """SIGINT/SIGTERM while writing: stop while staging, hold while moving."""

    def __init__(self) -> None:
        self.moving = False
        self.pending: int | None = None

    def handle(self, signum: int, _frame: FrameType | None) -> None:
        first = self.pending is None
        self.pending = signum if first else self.pending
        if first and not self.moving:
            raise _Stop(signum)


class _Stop(Exception):  # noqa: N818 - internal: a signal while staging, turned into Interrupted
    def __init__(self, signum: int) -> None:
        self.signum = signum


@contextlib.contextmanager
def _caught(signals: _Signals) -> Iterator[None]:
    """Route SIGINT and SIGTERM to ``signals`` (main thread only), then restore them."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    kept = {s: signal.signal(s, signals.handle) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in kept.items():
            signal.signal(s, handler)


def write_all(folder: Path, files: Sequence[tuple[str, bytes]]) -> None:
    """Write ``files`` (name, content) into ``folder``: all of them, or none.

    Args:
        folder: the output folder; created (with its parents) when missing, and removed
            again if the write fails.
        files: plain file names (no separators) and their contents.

    Raises:
        OSError: a folder cannot be created or written, a target cannot be replaced
            (:class:`OutputError` for the cases found by the checks).  Nothing is left
            behind: no new file, no staging folder, no folder created by this call.

    Example:
        >>> import pathlib, tempfile
        >>> out = pathlib.Path(tempfile.mkdtemp()) / "out"
        >>> write_all(out, [("a.dot", b"digraph {}"), ("b.dot", b"digraph {}")])
        >>> sorted(p.name for p in out.iterdir())
        ['a.dot', 'b.dot']
    """
    names = [name for name, _ in files]
    for name in names:
        if not name or os.sep in name or name in (".", ".."):
            raise ValueError(f"expected a plain file name, actually: {name!r}")
    signals = _Signals()
    try:
        with _caught(signals):
            _write_all(folder, files, names, signals)
    except _Stop as stop:
        raise Interrupted(stop.signum, False, folder, len(files)) from None
    if signals.pending is not None:  # held while moving: every file is in place
        raise Interrupted(signals.pending, True, folder, len(files))


def _write_all(
    folder: Path, files: Sequence[tuple[str, bytes]], names: list[str], signals: _Signals
) -> None:
    created: list[Path] = []
    try:
        created = _make_folders(folder)
        remove_stale_staging(folder)
        staging = Path(tempfile.mkdtemp(prefix=f"{STAGING_PREFIX}{os.getpid()}-", dir=folder))
        try:
            new, old = staging / "new", staging / "old"
            new.mkdir()
            old.mkdir()
            for name, data in files:
                (new / name).write_bytes(data)
            _check_targets(folder, names)
            signals.moving = True  # from here a signal waits for the last move (or undo)
            _move_in(folder, new, old, names)
        finally:
            signals.moving = True  # the clean-up is not interrupted either
            shutil.rmtree(staging, ignore_errors=True)
    except BaseException:
        for d in reversed(created):
            try:
                d.rmdir()
            except OSError:
                break  # not empty (someone else wrote there) or gone: leave it
        raise


def remove_stale_staging(folder: Path) -> list[Path]:
    """Remove the staging folders in ``folder`` left by processes that no longer run.

    Returns:
        The folders removed.
    """
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        if not entry.name.startswith(STAGING_PREFIX) or not entry.is_dir(follow_symlinks=False):
            continue
        pid_text = entry.name[len(STAGING_PREFIX) :].partition("-")[0]
        if not pid_text.isdigit() or _running(int(pid_text)):
            continue
        shutil.rmtree(entry.path, ignore_errors=True)
        removed.append(Path(entry.path))
    return removed


def _running(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True  # someone else's process (or not a pid): not ours to judge
    return True


def _make_folders(folder: Path) -> list[Path]:
    """Create ``folder`` and its missing parents; the folders created, outermost first."""
    missing: list[Path] = []
    p = folder
    while not os.path.lexists(p):
        missing.append(p)
        if p.parent == p:
            break
        p = p.parent
    if os.path.lexists(p) and not p.is_dir():
        what = "the output folder" if p == folder else "a folder on the way"
        raise OutputError(f"{p} is a file, not a folder ({what})")
    created: list[Path] = []
    try:
        for d in reversed(missing):
            d.mkdir()
            created.append(d)
    except BaseException:
        for d in reversed(created):
            d.rmdir()
        raise
    return created


def _check_targets(folder: Path, names: Sequence[str]) -> None:
    """Every target can be replaced by a file: none is a folder or a special file."""
    for name in names:
        target = folder / name
        if not os.path.lexists(target) or target.is_symlink():
            continue
        if target.is_dir():
            raise OutputError(f"{target} is a folder, so it cannot be replaced by a file")
        if not target.is_file():
            raise OutputError(f"{target} is not a regular file, so it is not replaced")


def _install(src: Path, dst: Path) -> None:
    """Move one staged file into place (atomic); a seam for the tests' injected failures."""
    os.replace(src, dst)


def _keep_old(target: Path, backup: Path) -> None:
    try:
        os.link(target, backup, follow_symlinks=False)
    except OSError:  # a file system without hard links: a copy does as well
        shutil.copy2(target, backup, follow_symlinks=False)


def _move_in(folder: Path, new: Path, old: Path, names: Sequence[str]) -> None:
    done: list[tuple[Path, Path | None]] = []
    try:
        for name in names:
            target = folder / name
            backup = None
            if os.path.lexists(target):
                backup = old / name
                _keep_old(target, backup)
            _install(new / name, target)
            done.append((target, backup))
    except BaseException:
        for target, backup in reversed(done):  # undo, newest first
            try:
                if backup is None:
                    os.unlink(target)
                else:
                    os.replace(backup, target)
            except OSError:
                pass  # best effort: the others are still restored
        raise
