"""TensorBoard logging of a training run (``ldlf train --tensorboard DIR``), beside its CSV files.

Stable-Baselines3's convention: every run writes its event file into a sub-folder of ``DIR``
of its own, ``<ALGO>_<N>`` with ``N`` one more than the largest of the folders of that name
already there (``DQN_1``, ``DQN_2``...), and the scalars are named as SB3 names them, against
the environment steps:

* ``rollout/success_rate``, ``rollout/ep_rew_mean``, ``rollout/ep_len_mean``: over the last
  ``--window`` finished training episodes (at every progress report of the learner);
* ``rollout/exploration_rate``: the ε of a Q-learner that reports one;
* ``eval/success_rate``, ``eval/mean_reward``, ``eval/mean_ep_length``: every greedy
  evaluation (``eval.csv``'s rows);
* ``train/<name>``: every loss (and learning rate, gradient norm, KL...) the learner reports
  in its progress record (``policy_loss``, ``value_loss``, ``entropy``, ``loss``...);
* ``time/fps``: environment steps per second of wall time since the run started.

It needs the ``tensorboard`` package (``pip install 'ldlf[tb]'``); without it,
:meth:`TensorBoardLog.for_run` is a :class:`~ldlf.errors.ConfigError` saying so.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from pathlib import Path
from typing import Any

import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.training.config import Args
from ldlf.rl.training.evaluation import EvalRow

__all__ = ["TensorBoardLog", "run_folder"]

# progress-record fields that are counters or figures logged under another name
_NOT_LOSSES = {"step", "update", "episodes", "success_rate", "cpu_seconds", "epsilon"}


def run_folder(root: str | Path, name: str) -> Path:
    """``root/<name>_<N>``, ``N`` one more than the largest ``name_<k>`` in ``root`` (SB3).

    Example:
        >>> import tempfile; root = Path(tempfile.mkdtemp())
        >>> (root / "DQN_2").mkdir(); run_folder(root, "DQN").name
        'DQN_3'
    """
    base = Path(root)
    pattern = re.compile(rf"{re.escape(name)}_(\d+)")
    taken = [
        int(m.group(1))
        for p in (base.iterdir() if base.is_dir() else ())
        if (m := pattern.fullmatch(p.name))
    ]
    return base / f"{name}_{max(taken, default=0) + 1}"


class TensorBoardLog:
    """The event file of one run (see the module docstring).

    Args:
        path: the run's folder (created).
    """

    def __init__(self, path: Path) -> None:
        """Open the writer."""
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError:
            raise ConfigError(
                "--tensorboard needs the tensorboard package, which is not installed: "
                "pip install 'ldlf[tb]' (or pip install tensorboard)"
            ) from None
        self.path = Path(path)
        self.writer = SummaryWriter(log_dir=str(self.path))
        self._start = time.perf_counter()
        self._start_step: int | None = None

    @classmethod
    def for_run(cls, args: Args) -> TensorBoardLog:
        """The log of the run of ``args`` in a new sub-folder of ``args.tensorboard``."""
        assert args.tensorboard is not None
        name = "HRM" if args.options == "automaton" else args.algo.upper()
        return cls(run_folder(args.tensorboard, name))

    def _scalar(self, tag: str, value: Any, step: int) -> None:
        if isinstance(value, bool) or not isinstance(value, int | float | np.number):
            return
        if math.isfinite(float(value)):
            self.writer.add_scalar(tag, float(value), step)

    def progress(self, agent: Any, stats: Any, window: int) -> None:
        """The rollout figures of ``agent`` and the losses of its progress record ``stats``."""
        step = int(agent.global_step)
        eps = agent.episodes[-window:]
        if eps:
            self._scalar("rollout/success_rate", np.mean([bool(e.success) for e in eps]), step)
            self._scalar("rollout/ep_rew_mean", np.mean([e.ret for e in eps]), step)
            self._scalar("rollout/ep_len_mean", np.mean([e.length for e in eps]), step)
        if dataclasses.is_dataclass(stats):
            for f in dataclasses.fields(stats):
                value = getattr(stats, f.name)
                if f.name == "epsilon":
                    self._scalar("rollout/exploration_rate", value, step)
                elif f.name not in _NOT_LOSSES and isinstance(value, float):
                    self._scalar(f"train/{f.name}", value, step)
        if self._start_step is None:
            self._start_step = step
        elapsed = time.perf_counter() - self._start
        if elapsed > 0:
            self._scalar("time/fps", (step - self._start_step) / elapsed, step)

    def evaluation(self, row: EvalRow) -> None:
        """A greedy evaluation."""
        self._scalar("eval/success_rate", row.success_rate, row.step)
        self._scalar("eval/mean_reward", row.mean_return, row.step)
        self._scalar("eval/mean_ep_length", row.mean_length, row.step)

    def close(self) -> None:
        """Flush and close the event file."""
        self.writer.flush()
        self.writer.close()
