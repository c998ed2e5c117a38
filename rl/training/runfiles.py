"""Run folders that cannot be silently lost: atomic files, one owner, a completion mark.

A run folder of ``ldlf train --out RUN`` is written so that a kill, a second run or a
damaged file is always noticed:

* every file is written to a temporary file in the same folder, flushed to disk and renamed
  over the old one (:func:`write_atomic`; :func:`os.replace` is atomic), so a kill leaves
  the old file or the new one, never a part;
* ``args.json`` is the completion mark: it is removed before the final writes and written
  last, with ``"complete": true`` and the SHA-256 digest of every other file
  (:class:`FinalWrites`), so a folder without it is a run that did not finish, and a file
  that no longer matches its digest was damaged or replaced (:func:`verify_file`);
* a folder is owned by one run at a time (:class:`RunLock`: an exclusive ``flock`` on
  ``RUN/.lock``, released by the kernel when the process dies, however it dies);
* a folder that already holds a run is refused unless the run is resumed or the user asks
  to overwrite it (:func:`check_reuse`).

:func:`read_args_json` and :func:`args_from_json` read ``args.json`` back (bounded size,
any nesting depth, one sentence naming the file for anything that is not the ``args.json``
of a run).
"""

from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

from ldlf.errors import ConfigError
from ldlf.rl.training.config import Args

__all__ = [
    "RunError",
    "ARGS_NAME",
    "LOCK_NAME",
    "RUN_FILES",
    "MAX_ARGS_BYTES",
    "write_atomic",
    "sha256_of",
    "RunLock",
    "check_reuse",
    "check_same_run",
    "FinalWrites",
    "read_args_json",
    "args_from_json",
    "run_args",
    "incomplete",
    "verify_file",
]

#: the run's settings and results, written last: the completion mark
ARGS_NAME = "args.json"
#: the lock file of the run that owns the folder (holds its process id)
LOCK_NAME = ".lock"
#: the files of a run that a new run in the same folder would replace
RUN_FILES = (
    "episodes.csv",
    "model.pt",
    ARGS_NAME,
    "checkpoint.pt",
    "learning_curve.png",
    "eval.csv",
)
#: ``args.json`` files larger than this are refused unread (a run's is about a kilobyte)
MAX_ARGS_BYTES = 1 << 20


class RunError(ConfigError):
    """A run folder that is in use, already holds a run, or was damaged."""


def write_atomic(path: str | os.PathLike[str], write: Callable[[Path], object]) -> Path:
    """Write ``path`` through ``write(tmp)`` into a temporary file, then rename it over ``path``.

    The temporary file lies in the same folder (a rename within one file system is atomic)
    and is flushed to disk before the rename; on any failure it is removed and ``path`` is
    left as it was.

    Returns:
        ``path`` as a :class:`~pathlib.Path`.

    Example:
        >>> import tempfile
        >>> p = Path(tempfile.mkdtemp()) / "a.txt"
        >>> write_atomic(p, lambda tmp: tmp.write_text("hi")).read_text()
        'hi'
    """
    target = Path(path)
    # the suffix kept last: writers that pick the format by it (matplotlib) see the real one
    tmp = target.with_name(f".{target.stem}.{os.getpid()}.tmp{target.suffix}")
    try:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target


def sha256_of(path: str | os.PathLike[str]) -> str:
    """The hexadecimal SHA-256 digest of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


class RunLock:
    """Exclusive ownership of a run folder while a run writes it (a context manager).

    An exclusive, non-blocking ``flock`` on ``folder/.lock``, which holds the owner's process
    id for the message a second run gets.  The kernel releases the lock when the process
    ends, however it ends (a SIGKILL included); the file is removed on a normal release.
    """

    def __init__(self, folder: str | os.PathLike[str]) -> None:
        """Prepare the lock of ``folder`` (taken by ``__enter__``)."""
        self.folder = Path(folder)
        self.path = self.folder / LOCK_NAME
        self._fd: int | None = None

    def __enter__(self) -> RunLock:
        """Take the lock.

        Raises:
            RunError: another process holds it.
        """
        self.folder.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as e:
                os.close(fd)
                if e.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise
                raise RunError(
                    f"{self.folder} is in use by another ldlf train ({self._owner()}); "
                    "expected a run folder that no other run writes"
                ) from None
            try:  # the file may have been removed by its last owner meanwhile: lock anew
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
        self._fd = fd
        return self

    def _owner(self) -> str:
        try:
            pid = self.path.read_text(encoding="ascii").strip()
        except (OSError, UnicodeDecodeError):
            pid = ""
        return f"process {pid}" if pid.isdigit() else "a process"

    def __exit__(
        self,
        kind: type[BaseException] | None,
        value: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Release the lock and remove the lock file."""
        if self._fd is not None:
            self.path.unlink(missing_ok=True)
            os.close(self._fd)
            self._fd = None


def check_reuse(folder: str | os.PathLike[str], args: Args, *, overwrite: bool) -> None:
    """Refuse to start a run in a folder that holds another, unless resumed or overwritten.

    With ``overwrite`` the old run's files are removed (``args.json``, the completion mark,
    first).  A run resumed in its own folder continues the folder's run
    (:func:`check_same_run` checks it); resumed into another ``--out``, that folder is
    checked as a new run's.

    Raises:
        RunError: the folder holds a run and neither ``overwrite`` nor a resume of it was
            asked for.
    """
    where = Path(folder)
    if args.resume is not None:
        source = Path(args.resume)
        source = source if source.is_dir() else source.parent
        if source.resolve() == where.resolve():
            return  # the run continues in its own folder
    found = [n for n in RUN_FILES if (where / n).exists()]
    if not found:
        return
    if not overwrite:
        what = "a finished run" if ARGS_NAME in found else "an unfinished run"
        raise RunError(
            f"{where} already holds {what} ({', '.join(found)}); expected a new folder, "
            f"--resume {where} to continue it, or --overwrite to replace it"
        )
    for name in (ARGS_NAME, *[n for n in RUN_FILES if n != ARGS_NAME]):
        (where / name).unlink(missing_ok=True)


def check_same_run(folder: str | os.PathLike[str], checkpoint_args: Args) -> None:
    """Refuse a checkpoint resumed into ``folder`` whose ``args.json`` is of another algorithm.

    A folder without ``args.json`` (a run that did not finish) is not checked.

    Raises:
        RunError: the algorithms differ (e.g. a PPO checkpoint copied into an A2C run).
        ConfigError: a bad ``args.json``.
    """
    path = Path(folder) / ARGS_NAME
    if not path.is_file():
        return
    algo = read_args_json(path).get("algo", "a2c")
    if algo != checkpoint_args.algo:
        raise RunError(
            f"{path} is a run of --algo {algo}, but the checkpoint resumed there is of --algo "
            f"{checkpoint_args.algo}; expected the checkpoint of that run"
        )


class FinalWrites:
    """The final files of a run: each atomically, ``args.json`` last with the digests.

    Creating it removes the folder's ``args.json`` (the run is incomplete from then on);
    :meth:`put` writes one file, :meth:`finish` writes ``args.json`` with ``"complete":
    true`` and the digests of the files put.
    """

    def __init__(self, folder: str | os.PathLike[str]) -> None:
        """Start the final writes into ``folder``."""
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        (self.folder / ARGS_NAME).unlink(missing_ok=True)
        self.digests: dict[str, str] = {}

    def put(self, name: str, write: Callable[[Path], object]) -> Path:
        """Write ``folder/name`` atomically by ``write(tmp)``; its digest goes to ``args.json``."""
        path = write_atomic(self.folder / name, write)
        self.digests[name] = sha256_of(path)
        return path

    def finish(self, meta: Mapping[str, Any]) -> Path:
        """Write ``args.json``: ``meta``, ``"complete": true`` and the digests (last)."""
        text = json.dumps(
            {**meta, "complete": True, "sha256": dict(self.digests)}, indent=2, default=str
        )
        return write_atomic(self.folder / ARGS_NAME, lambda tmp: tmp.write_text(text + "\n"))


def read_args_json(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The object of an ``args.json`` (bounded size, any nesting).

    Raises:
        ConfigError: too large, not UTF-8, not JSON, nested too deep, or not an object (one
            sentence naming the file).
        OSError: the file cannot be read.
    """
    name = Path(path)
    with open(name, "rb") as fh:
        data = fh.read(MAX_ARGS_BYTES + 1)
    expected = "expected the args.json of a run of ldlf train (a JSON object)"
    if len(data) > MAX_ARGS_BYTES:
        raise ConfigError(f"{name}: {expected}, actually: more than {MAX_ARGS_BYTES} bytes")
    try:
        meta = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise ConfigError(f"{name}: {expected}, actually: not UTF-8 (byte {e.start})") from None
    except RecursionError:
        raise ConfigError(f"{name}: {expected}, actually: values nested too deep") from None
    except ValueError as e:
        raise ConfigError(f"{name}: {expected}, actually: not JSON ({e})") from None
    if not isinstance(meta, dict):
        raise ConfigError(f"{name}: {expected}, actually: a JSON {type(meta).__name__}")
    return meta


def args_from_json(meta: Any, where: str | os.PathLike[str]) -> Args:
    """The :class:`~ldlf.rl.training.config.Args` of an ``args.json`` object read from ``where``.

    Raises:
        ConfigError: not the settings of a run (one sentence naming ``where``).
    """
    expected = f"{os.fspath(where)}: expected the settings of a run of ldlf train"
    if not isinstance(meta, dict):
        raise ConfigError(f"{expected}, actually: a JSON {type(meta).__name__}")
    try:
        return Args.from_dict(meta)
    except ConfigError as e:
        raise ConfigError(f"{expected}, actually: {e}") from None
    except (ValueError, TypeError, AttributeError, KeyError, RecursionError, OverflowError) as e:
        text = str(e).splitlines()[0][:200] if str(e) else type(e).__name__
        raise ConfigError(f"{expected}, actually: {text}") from None


def run_args(folder: str | os.PathLike[str]) -> tuple[Args, dict[str, Any]]:
    """The settings of a run folder and its whole ``args.json`` object.

    Raises:
        ConfigError: a bad ``args.json`` (:func:`read_args_json`, :func:`args_from_json`).
        OSError: it cannot be read (a missing one included).
    """
    path = Path(folder) / ARGS_NAME
    meta = read_args_json(path)
    return args_from_json(meta, path), meta


def incomplete(folder: str | os.PathLike[str]) -> str | None:
    """Why the run in ``folder`` is not complete (a sentence), or None if it finished."""
    where = Path(folder)
    path = where / ARGS_NAME
    if not path.is_file():
        how = (
            "killed, or still running; its checkpoint.pt can be resumed"
            if (where / "checkpoint.pt").is_file()
            else "killed, or still running"
        )
        return (
            f"{where} is an incomplete run: it has no {ARGS_NAME}, which a run writes last ({how})"
        )
    try:
        meta = read_args_json(path)
    except (ConfigError, OSError):
        return None  # the reader of the settings reports a bad args.json
    if meta.get("complete", True) is not True:  # runs before the mark have no such field
        return f"{where} is an incomplete run: its {ARGS_NAME} does not mark it complete"
    return None


def verify_file(folder: str | os.PathLike[str], name: str, meta: Mapping[str, Any]) -> None:
    """Refuse ``folder/name`` if it does not match the digest ``args.json`` stored for it.

    Runs written before the digests (no ``sha256`` in ``meta``) are not checked.

    Raises:
        RunError: a digest mismatch: the file was damaged or replaced after the run.
    """
    digests = meta.get("sha256")
    if not isinstance(digests, dict) or name not in digests:
        return
    path = Path(folder) / name
    if sha256_of(path) != digests[name]:
        raise RunError(
            f"{path} does not match the SHA-256 digest its run stored in {ARGS_NAME}: the "
            "file was damaged or replaced after the run; expected the file the run wrote"
        )
