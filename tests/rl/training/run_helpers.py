"""Helpers of the run-folder tests: rewriting the state inside a checkpoint."""

from __future__ import annotations

import hashlib
import io
from collections.abc import Callable
from pathlib import Path
from typing import Any

import torch

from ldlf.rl.training.resume import CHECKPOINT_NAME


def rewrite_checkpoint(run: Path, change: Callable[[dict[str, Any]], object]) -> None:
    """Change the state inside a checkpoint and store it again with a matching digest."""
    path = run / CHECKPOINT_NAME
    outer = torch.load(path, weights_only=True)
    inner = torch.load(io.BytesIO(outer["payload"].numpy().tobytes()), weights_only=True)
    change(inner)
    buf = io.BytesIO()
    torch.save(inner, buf)
    data = buf.getvalue()
    outer["sha256"] = hashlib.sha256(data).hexdigest()
    outer["payload"] = torch.frombuffer(bytearray(data), dtype=torch.uint8)
    torch.save(outer, path)
