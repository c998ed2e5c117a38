"""A training run's whole state on disk (``checkpoint.pt``), for ``ldlf train --resume``.

:func:`ldlf.rl.training.train.train` with ``args.out`` saves a checkpoint every
``args.checkpoint_every`` updates and after the last one; with ``args.resume`` it continues
the run from the newest.
A checkpoint holds everything the continuation depends on, so that a run stopped and
resumed makes exactly the episodes and weights of the run never stopped:

* the agent's (its ``get_state()``): weights, optimiser state, the action-sampling
  generator, step and update counters, the observations it acts on next, the running
  episodes' return and length sums, every finished episode's record;
* the environments' (their ``get_state()``): each robot's position, heading, speed and step
  count, the base env's generator, and the automaton states of the product wrapper;
* the run's :class:`~ldlf.rl.training.config.Args` (as ``args.json`` has them).

It is written to a temporary file in the same folder, flushed to disk and renamed over the
old one (:func:`os.replace` is atomic), so a kill leaves the previous checkpoint or the new
one, never half of one.  The state is stored as the bytes of an inner ``torch.save`` with
their SHA-256 digest beside them, so a file damaged later (a flipped bit) is refused.  It is
read like ``model.pt``: with ``torch.load(weights_only=True)``, which
never runs code from the file.

Which runs can be saved: agents with ``get_state``/``set_state`` (A2C and PPO, the
:class:`~ldlf.rl.agents.rollout.RolloutAgent` trainers, and tabular Q,
:class:`~ldlf.rl.agents.qlearning.TabularQ`) on environments with the same pair (the batched
vector, ``--vector batched``); :func:`unsupported` says why not for the others (DQN, HRM,
``--vector sync``).
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from ldlf.errors import ConfigError
from ldlf.rl.agents.checkpoint import CheckpointError, load_bytes, load_object
from ldlf.rl.training.config import RESUMABLE_FIELDS, Args, shown_value
from ldlf.rl.training.runfiles import args_from_json, write_atomic

__all__ = [
    "CHECKPOINT_NAME",
    "Checkpoint",
    "unsupported",
    "save_checkpoint",
    "read_checkpoint",
    "check_resumable",
    "restore",
]

#: the checkpoint's file name in a run folder
CHECKPOINT_NAME = "checkpoint.pt"
_FORMAT = "ldlf-run-checkpoint-2"
#: checkpoints before the digest: read as they are
_FORMAT_1 = "ldlf-run-checkpoint-1"
_EXPECTED = f"expected the {CHECKPOINT_NAME} of a run of ldlf train (format {_FORMAT})"


@dataclass(frozen=True)
class Checkpoint:
    """A checkpoint read back by :func:`read_checkpoint`.

    Attributes:
        path: the file.
        args: the run's settings.
        agent: the agent's state (for its ``set_state``).
        envs: the environments' state (for their ``set_state``).
    """

    path: Path
    args: Args
    agent: dict[str, Any]
    envs: dict[str, Any]

    @property
    def steps(self) -> int:
        """The environment steps the run had made."""
        return int(self.agent["global_step"])

    @property
    def updates(self) -> int:
        """The updates the run had made."""
        return int(self.agent["num_updates"])


def unsupported(agent: object, envs: object) -> str | None:
    """Why the run of ``agent`` on ``envs`` cannot be checkpointed, or None if it can."""
    if not hasattr(agent, "get_state") or not hasattr(agent, "set_state"):
        return f"a {type(agent).__name__} agent cannot save its training state"
    if not hasattr(envs, "get_state") or not hasattr(envs, "set_state"):
        return f"a {type(envs).__name__} cannot save its environments' state (--vector batched can)"
    if type(envs).__name__ == "VectorTemporalGoalWrapper" and not hasattr(
        getattr(envs, "env", None), "get_state"
    ):
        return "its base vector environment cannot save its state"
    return None


def _tensors(obj: Any) -> Any:
    """``obj`` with every numpy array a tensor (what the weights-only reader accepts)."""
    if isinstance(obj, np.ndarray):
        return torch.from_numpy(np.ascontiguousarray(obj).copy())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return {k: _tensors(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return type(obj)(_tensors(v) for v in obj)
    return obj


def save_checkpoint(path: str | os.PathLike[str], agent: Any, envs: Any, args: Args) -> None:
    """Write the run's state to ``path`` atomically (see the module docstring).

    Raises:
        ConfigError: the agent or the environments cannot save their state
            (:func:`unsupported`).
        OSError: the folder cannot be written (the old checkpoint is then untouched).
    """
    why = unsupported(agent, envs)
    if why is not None:
        raise ConfigError(f"cannot checkpoint this run: {why}")
    inner = io.BytesIO()
    torch.save(
        {
            "args": json.dumps(args.to_dict(), default=str),
            "agent": _tensors(agent.get_state()),
            "envs": _tensors(envs.get_state()),
        },
        inner,
    )
    payload = inner.getvalue()
    state = {
        "format": _FORMAT,
        "sha256": hashlib.sha256(payload).hexdigest(),
        "payload": torch.frombuffer(bytearray(payload), dtype=torch.uint8),
    }
    write_atomic(path, lambda tmp: torch.save(state, tmp))


def read_checkpoint(run: str | os.PathLike[str]) -> Checkpoint:
    """The checkpoint of the run folder ``run`` (or of the file ``run`` itself).

    Raises:
        CheckpointError: no such folder or checkpoint, a file that is not one, or one whose
            content no longer matches its digest (one sentence naming the file).
    """
    where = Path(run)
    if not where.exists():
        raise CheckpointError(f"{where}: no such run folder to resume")
    path = where / CHECKPOINT_NAME if where.is_dir() else where
    if not path.is_file():
        raise CheckpointError(
            f"{where} has no {CHECKPOINT_NAME} to resume from (a run writes it with --out, "
            "every --checkpoint-every updates; --vector sync runs, dqn and HRM write none)"
        )
    state = load_object(path, _EXPECTED)
    if not isinstance(state, dict) or state.get("format") not in (_FORMAT, _FORMAT_1):
        raise CheckpointError(f"{path} is not a checkpoint that can be resumed; {_EXPECTED}")
    if state["format"] == _FORMAT:
        payload, digest = state.get("payload"), state.get("sha256")
        if not isinstance(payload, torch.Tensor) or payload.dtype != torch.uint8:
            raise CheckpointError(f"{path} is not a checkpoint that can be resumed; {_EXPECTED}")
        data = payload.numpy().tobytes()
        if hashlib.sha256(data).hexdigest() != digest:
            raise CheckpointError(
                f"{path} does not match the SHA-256 digest stored with it: the checkpoint was "
                "damaged after it was written; expected an intact checkpoint"
            )
        state = load_bytes(data, str(path), _EXPECTED)
        if not isinstance(state, dict):
            raise CheckpointError(f"{path} is not a checkpoint that can be resumed; {_EXPECTED}")
    try:
        text = state["args"]
        if not isinstance(text, str):
            raise TypeError(f"args of type {type(text).__name__}")
        args = args_from_json(json.loads(text), path)
        agent, envs = state["agent"], state["envs"]
        if not isinstance(agent, dict) or not isinstance(envs, dict):
            raise TypeError("agent or envs state that is not a dict")
    except (KeyError, TypeError, ValueError, RecursionError) as e:
        if isinstance(e, ConfigError):
            raise CheckpointError(str(e)) from None
        why = "args nested too deep" if isinstance(e, RecursionError) else e
        raise CheckpointError(f"{path} is not a checkpoint that can be resumed: {why}") from None
    return Checkpoint(path, args, dict(agent), dict(envs))


def _shown(value: Any) -> str:
    return "(not given)" if value is None else shown_value(value)


def check_resumable(saved: Args, args: Args) -> None:
    """Raise unless ``args`` continue the run of ``saved``.

    Only :data:`~ldlf.rl.training.config.RESUMABLE_FIELDS` may differ (the budget, outputs,
    checkpoints).

    Raises:
        ConfigError: one sentence naming the first field that differs.
    """
    where = args.resume or args.out
    if saved.algo != args.algo:
        raise ConfigError(
            f"{where} was trained with algo {saved.algo}, not {args.algo}; expected the run's "
            f"trainer (leave algo out to keep it)",
            fields=["algo"],
        )
    a, b = saved.to_dict(), args.to_dict()
    differing = [
        (name, a[name], b.get(name))
        for name in a
        if name not in RESUMABLE_FIELDS and name not in ("algo", "agent") and a[name] != b.get(name)
    ] + [
        (name, v, b["agent"].get(name))
        for name, v in a["agent"].items()
        if v != b["agent"].get(name)
    ]
    if differing:
        name, was, now = differing[0]
        raise ConfigError(
            f"{where} was trained with {name} {_shown(was)}, not {_shown(now)}; expected the "
            f"run's settings (leave {name} out to keep it)",
            fields=[name],
        )


def restore(agent: Any, envs: Any, checkpoint: Checkpoint) -> None:
    """Put the agent and its environments back into the checkpoint's state.

    Raises:
        ConfigError: they cannot restore a state (:func:`unsupported`), or the state does not
            fit them.
    """
    why = unsupported(agent, envs)
    if why is not None:
        raise ConfigError(f"cannot resume this run: {why}")
    try:
        envs.set_state(checkpoint.envs)
        agent.set_state(checkpoint.agent)
    except (KeyError, RuntimeError, ValueError, TypeError, IndexError, AttributeError) as e:
        raise CheckpointError(
            f"{checkpoint.path} does not fit the run it names: {str(e).splitlines()[0][:200]}"
        ) from None
