"""Greedy evaluation: episodes of a policy on environments of their own, and ``eval.csv``.

The learning figures of the project are *greedy evaluation* success rates, never the moving
rate over the ε-greedy (or sampled) episodes of training, which flatters: a policy can
succeed by exploring and loop forever when it acts greedily.

* :func:`run_episodes` runs ``episodes`` episodes of a :class:`~ldlf.rl.agents.policy.Policy`
  on a vector environment, ``num_envs`` at a time, each sub-environment for one episode;
  episode ``i`` is reset with seed ``seed + i`` (the chunk of episodes ``c*B..c*B+B-1`` is
  one ``reset(seed=seed + c*B)`` of the ``B`` sub-environments), so a figure does not depend
  on how many environments ran it.  Every episode counts, long or short (no bias towards
  the ones that end first).
* :func:`eval_seed` is where the evaluation episodes of a training run start: after the
  seeds of every training sub-environment (``seed .. seed + num_envs - 1``), so no
  evaluation episode replays a training environment's seed.
* :class:`Evaluator` evaluates a learner during training (every ``period`` steps, on the
  same evaluation episodes each time) and keeps ``eval.csv`` up to date
  (:data:`EVAL_COLUMNS`, rewritten atomically after each evaluation).

Example:
    >>> rows = [EvalRow(1000, 0.5, 0.5, 120.0, 20), EvalRow(2000, 1.0, 1.0, 16.0, 20)]
    >>> import tempfile; from pathlib import Path
    >>> path = Path(tempfile.mkdtemp()) / "eval.csv"
    >>> write_eval_csv(rows, path); read_eval_csv(path) == rows
    True
"""

from __future__ import annotations

import csv
import io
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv

from ldlf.errors import ConfigError
from ldlf.rl.agents.policy import Policy
from ldlf.rl.agents.records import EpisodeRecord

__all__ = [
    "EVAL_COLUMNS",
    "EVAL_NAME",
    "EvalRow",
    "Evaluation",
    "Evaluator",
    "run_episodes",
    "eval_seed",
    "write_eval_csv",
    "read_eval_csv",
]

#: the columns of ``eval.csv``
EVAL_COLUMNS = ("step", "success_rate", "mean_return", "mean_length", "episodes")
#: the evaluation file's name in a run folder
EVAL_NAME = "eval.csv"

#: ``watch(first_episode, envs, actions)``: after each chunk's reset (actions None) and step
Watch = Callable[[int, VectorEnv, "np.ndarray | None"], None]


@dataclass(frozen=True)
class Evaluation:
    """The episodes of :func:`run_episodes` (or of ``ldlf evaluate``).

    Attributes:
        episodes: one record per episode, in episode order (``env``: the episode's index,
            ``step``: the steps of the episodes up to and including it).
        trajectory: what a watcher recorded of the first episode (``ldlf evaluate``'s
            drawing), else empty.
    """

    episodes: tuple[EpisodeRecord, ...]
    trajectory: tuple[Any, ...] = ()

    @property
    def success_rate(self) -> float:
        """The fraction of episodes that satisfied every goal."""
        return float(np.mean([bool(e.success) for e in self.episodes]))

    @property
    def mean_return(self) -> float:
        """The mean undiscounted return."""
        return float(np.mean([e.ret for e in self.episodes]))

    @property
    def mean_length(self) -> float:
        """The mean episode length in steps."""
        return float(np.mean([e.length for e in self.episodes]))

    def summary(self) -> dict[str, float | int]:
        """``success_rate``, ``mean_return``, ``mean_length`` and ``episodes`` (for JSON)."""
        return {
            "success_rate": self.success_rate,
            "mean_return": self.mean_return,
            "mean_length": self.mean_length,
            "episodes": len(self.episodes),
        }


@dataclass(frozen=True)
class EvalRow:
    """One evaluation of a training run: a row of ``eval.csv``.

    Attributes:
        step: the training's environment steps when it was evaluated.
        success_rate, mean_return, mean_length: over the evaluation's episodes.
        episodes: how many.
    """

    step: int
    success_rate: float
    mean_return: float
    mean_length: float
    episodes: int

    @classmethod
    def of(cls, step: int, evaluation: Evaluation) -> EvalRow:
        """The row of ``evaluation`` made at training step ``step``."""
        e = evaluation
        return cls(int(step), e.success_rate, e.mean_return, e.mean_length, len(e.episodes))

    def to_dict(self) -> dict[str, float | int]:
        """The row as plain values (``args.json``'s ``final_eval``)."""
        return {name: getattr(self, name) for name in EVAL_COLUMNS}


def _satisfied(info: dict[str, Any], i: int) -> bool | None:
    sat = info.get("satisfied")
    mask = info.get("_satisfied")
    if sat is None or (mask is not None and not mask[i]):
        return None
    return bool(np.all(sat[i]))


def run_episodes(
    policy: Policy,
    envs: VectorEnv,
    episodes: int,
    *,
    seed: int,
    max_steps: int,
    options: dict[str, Any] | None = None,
    watch: Watch | None = None,
) -> Evaluation:
    """Run ``episodes`` episodes of ``policy`` on ``envs`` (see the module docstring).

    Args:
        policy: acts on the batches of ``envs``.
        envs: a vector of product environments (``NEXT_STEP`` or ``SAME_STEP`` autoreset).
        episodes: how many (>= 1).
        seed: episode ``i`` is reset with ``seed + i``.
        max_steps: an episode still running after this many steps ends there, truncated
            (a guard for environments without a time limit).
        options: passed to every ``reset``.
        watch: called after each reset and step (see :data:`Watch`).

    Raises:
        ConfigError: ``episodes`` < 1.
    """
    if episodes < 1:
        raise ConfigError(f"expected episodes >= 1, actually: {episodes}")
    mode = envs.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
    same_step = AutoresetMode(mode) == AutoresetMode.SAME_STEP
    n = int(envs.num_envs)
    found: list[tuple[int, float, int, bool | None, bool]] = []
    for first in range(0, episodes, n):
        count = min(n, episodes - first)
        obs, _ = envs.reset(seed=seed + first, options=options)
        if watch is not None:
            watch(first, envs, None)
        active = np.arange(n) < count
        start = np.ones(n, dtype=bool)
        ret, length = np.zeros(n), np.zeros(n, dtype=np.int64)
        while active.any():
            actions = policy.act(obs, start)
            obs, reward, term, trunc, info = envs.step(actions)
            if watch is not None:
                watch(first, envs, actions)
            term, trunc = np.asarray(term, dtype=bool), np.asarray(trunc, dtype=bool)
            ret += np.where(active, np.asarray(reward, dtype=np.float64), 0.0)
            length += active
            done = active & (term | trunc | (length >= max_steps))
            final = info.get("final_info", info) if same_step else info
            for i in np.flatnonzero(done).tolist():
                ok = _satisfied(final, i)
                found.append((first + i, float(ret[i]), int(length[i]), ok, bool(term[i])))
            active &= ~done
            start = done
    found.sort()
    records, steps = [], 0
    for i, r, length_i, ok, terminated in found:
        steps += length_i
        records.append(EpisodeRecord(steps, i, r, length_i, ok, terminated))
    return Evaluation(tuple(records))


def eval_seed(seed: int, num_envs: int) -> int:
    """The first evaluation episode's seed of a run seeded ``seed`` over ``num_envs`` envs.

    The training sub-environments are reset with ``seed .. seed + num_envs - 1`` (one
    seed per sub-environment, or ``seed`` for a batch's generator); the evaluation episodes
    take ``eval_seed, eval_seed + 1, ...``, which are all larger.

    Example:
        >>> eval_seed(0, 128)
        128
    """
    return int(seed) + int(num_envs)


def write_eval_csv(rows: Sequence[EvalRow], path: str | os.PathLike[str]) -> None:
    """Write ``eval.csv`` (:data:`EVAL_COLUMNS`) atomically: the old file or the new one."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(EVAL_COLUMNS)
    for r in rows:
        w.writerow(
            [r.step, f"{r.success_rate:.4f}", f"{r.mean_return:.6g}", f"{r.mean_length:.2f}"]
            + [r.episodes]
        )
    target = Path(path)
    tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(buf.getvalue(), encoding="utf-8")
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def read_eval_csv(path: str | os.PathLike[str]) -> list[EvalRow]:
    """The rows of an ``eval.csv`` written by :func:`write_eval_csv`.

    Raises:
        ConfigError: not such a file (``FILE:LINE: expected ..., actually ...``).
        OSError: the file cannot be read.
    """
    name = Path(path)
    with open(name, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows or tuple(rows[0]) != EVAL_COLUMNS:
        found = rows[0] if rows else "an empty file"
        raise ConfigError(
            f"{name}:1: expected the header of ldlf train's eval.csv "
            f"({','.join(EVAL_COLUMNS)}), actually: {found}"
        )
    out = []
    for line, row in enumerate(rows[1:], start=2):
        try:
            step, rate, ret, length, count = row
            out.append(EvalRow(int(step), float(rate), float(ret), float(length), int(count)))
        except ValueError:
            raise ConfigError(
                f"{name}:{line}: expected {', '.join(EVAL_COLUMNS)} numbers, actually: "
                f"{','.join(row)}"
            ) from None
    return out


@dataclass
class Evaluator:
    """Greedy evaluations of a learner during its training, and its ``eval.csv``.

    Args:
        make_envs: builds the evaluation environments (once, at the first evaluation).
        episodes: episodes per evaluation.
        seed: the first episode's seed (:func:`eval_seed`); the same episodes every time.
        max_steps: see :func:`run_episodes`.
        period: evaluate when the training passes a multiple of ``period`` steps (0: only
            when called explicitly, e.g. the final evaluation).
        path: the ``eval.csv`` to keep up to date, or None.
        rows: the evaluations so far (a resumed run starts with the ones before its
            checkpoint).
    """

    make_envs: Callable[[], VectorEnv]
    episodes: int
    seed: int
    max_steps: int
    period: int = 0
    path: Path | None = None
    rows: list[EvalRow] = field(default_factory=list)
    #: wall-clock seconds spent evaluating (building the environments included)
    seconds: float = 0.0
    _envs: VectorEnv | None = None

    def due(self, step: int) -> bool:
        """Whether training step ``step`` has passed the next multiple of ``period``."""
        if self.period <= 0:
            return False
        last = self.rows[-1].step if self.rows else 0
        return step // self.period > last // self.period

    def evaluate(self, agent: Any) -> EvalRow:
        """Evaluate ``agent.policy(greedy=True)`` now; the row is kept and written."""
        start = time.perf_counter()
        if self._envs is None:
            self._envs = self.make_envs()
        policy = agent.policy(greedy=True, seed=self.seed)
        ev = run_episodes(
            policy, self._envs, self.episodes, seed=self.seed, max_steps=self.max_steps
        )
        row = EvalRow.of(int(agent.global_step), ev)
        self.rows.append(row)
        if self.path is not None:
            write_eval_csv(self.rows, self.path)
        self.seconds += time.perf_counter() - start
        return row

    def close(self) -> None:
        """Close the evaluation environments."""
        if self._envs is not None:
            self._envs.close()
            self._envs = None
