"""Loading a network's weights from a ``model.pt`` checkpoint, safely and with clear errors.

A checkpoint is untrusted input: it is read with ``torch.load(weights_only=True)``, which
never runs code from the file, and every way the read can fail -- not a torch file, a
truncated or damaged archive, objects other than tensors (the sign of a malicious file), a
state dict for a different network -- becomes one :class:`CheckpointError` sentence.  Torch's
own messages are never shown: for a rejected file they advise re-running with
``weights_only=False``, which would execute whatever the file contains.
"""

from __future__ import annotations

import errno
import io
import os
import pickle
import warnings
import zipfile
from collections.abc import Mapping
from typing import Any

import torch

from ldlf.errors import LdlfError

__all__ = ["CheckpointError", "load_state", "load_object", "load_bytes", "load_into"]

_EXPECTED = "expected a model.pt written by ldlf train (a state dict of tensors)"


class CheckpointError(LdlfError, ValueError):
    """A checkpoint file that cannot be loaded, or does not fit the network."""


def load_state(path: str | os.PathLike[str]) -> dict[str, torch.Tensor]:
    """The state dict stored in ``path``, read without running any code from the file.

    Raises:
        CheckpointError: the file is not such a checkpoint (one sentence naming the file).
        OSError: the file cannot be read.

    Example:
        >>> import tempfile, torch
        >>> path = tempfile.mktemp(suffix=".pt")
        >>> torch.save({"w": torch.zeros(2)}, path)
        >>> load_state(path)["w"].shape
        torch.Size([2])
        >>> with open(path, "wb") as f:
        ...     _ = f.write(b"not a checkpoint")
        >>> load_state(path)
        Traceback (most recent call last):
        ...
        ldlf.rl.agents.checkpoint.CheckpointError: ... is not a checkpoint that can be loaded: ...
    """
    name = os.fspath(path)
    state = load_object(name)
    if not isinstance(state, Mapping) or not all(
        isinstance(k, str) and isinstance(v, torch.Tensor) for k, v in state.items()
    ):
        raise _error(name, f"it holds a {type(state).__name__}, not a state dict of tensors")
    return dict(state)


def load_object(path: str | os.PathLike[str], expected: str = _EXPECTED) -> Any:
    """What ``torch.save`` stored in ``path``, read with ``weights_only=True`` (no code runs).

    Args:
        path: the file.
        expected: the end of the error sentence (what the file should have been).

    Raises:
        CheckpointError: not a torch file, damaged or truncated, or holding objects other
            than tensors and plain containers (one sentence naming the file).
        OSError: the file cannot be read.
    """
    name = os.fspath(path)
    with open(name, "rb"):
        pass  # missing or unreadable: the OSError says so
    return _torch_load(name, name, expected)


def load_bytes(data: bytes, name: str, expected: str = _EXPECTED) -> Any:
    """What ``torch.save`` stored in ``data``, bytes read from ``name`` (as :func:`load_object`).

    Raises:
        CheckpointError: as :func:`load_object`.
    """
    return _torch_load(io.BytesIO(data), name, expected)


def _torch_load(source: str | io.BytesIO, name: str, expected: str) -> Any:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # protocol notes of the weights-only unpickler
            state = torch.load(source, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as e:
        reason = (
            "it holds objects other than tensors, which are never unpickled"
            if "weights only" in str(e).lower()
            else "it is not a torch file"
        )
        raise _error(name, reason, expected) from None
    except EOFError:
        raise _error(name, "it is empty or truncated", expected) from None
    except OSError as e:
        if e.errno != errno.EINVAL:  # a read error of the disk, not of the content
            raise
        # torch seeks past the end of a truncated archive (EINVAL)
        raise _error(name, "it is truncated or damaged", expected) from None
    except RuntimeError as e:
        reason = (
            "it is truncated or not a torch file (no zip central directory)"
            if "central directory" in str(e)
            else "it is not a torch file, or it is damaged"
        )
        raise _error(name, reason, expected) from None
    except (zipfile.BadZipFile, KeyError, ValueError, TypeError, IndexError):
        raise _error(name, "it is not a torch file, or it is damaged", expected) from None
    return state


def load_into(module: torch.nn.Module, path: str | os.PathLike[str]) -> None:
    """Load the weights of ``path`` into ``module`` (same names and shapes required).

    Raises:
        CheckpointError: the file is not a checkpoint, or was saved from a different network.
        OSError: the file cannot be read.
    """
    state = load_state(path)
    try:
        module.load_state_dict(state)
    except RuntimeError as e:
        # torch lists every missing, unexpected and mis-shaped entry; the first says enough
        lines = [ln.strip() for ln in str(e).splitlines()[1:] if ln.strip()]
        first = lines[0].rstrip(".") if lines else "the names or shapes differ"
        raise CheckpointError(
            f"{os.fspath(path)} was saved from a different network than "
            f"{type(module).__name__} ({first[:200]}); expected a model.pt of a run with the "
            "same network kind, hidden size and goals"
        ) from None


def _error(name: str, reason: str, expected: str = _EXPECTED) -> CheckpointError:
    return CheckpointError(f"{name} is not a checkpoint that can be loaded: {reason}; {expected}")
