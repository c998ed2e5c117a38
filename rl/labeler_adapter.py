"""A single-environment labeler run inside each sub-environment of a vector env.

A user's labeler is a plain function ``labeler(obs, info) -> set of atom names`` (or
``labeler(obs, info, env)``, see :func:`~ldlf.rl.labelers.bind_env`), written for one
environment.  :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper` reads a *batch*
labeler instead.  This module adapts the first to the second without asking the user:

* :class:`LetterInfo` wraps each sub-environment: after every ``reset`` and ``step`` it calls
  the labeler on that sub-environment's own observation and ``info`` (and the environment,
  for a three-argument labeler), checks the atoms, and stores the letter as an integer
  bitmask over :attr:`LetterInfo.atoms` in ``info["ldlf_letter"]``;
* :class:`InfoLetterLabeler` is the batch labeler that reads those bitmasks back from the
  vector env's ``info`` as the boolean matrix ``[num_envs, len(atoms)]``.

Example:
    >>> import gymnasium as gym
    >>> from gymnasium.vector import SyncVectorEnv
    >>> make = lambda: LetterInfo(gym.make("CartPole-v1"), lambda o, i: {"left"} if o[0] < 0
    ...                           else set(), ("left",))
    >>> envs = SyncVectorEnv([make, make])
    >>> _, info = envs.reset(seed=[1, 2])
    >>> InfoLetterLabeler(("left",))(None, info).shape
    (2, 1)
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.labelers import bind_env
from ldlf.rl.wrapper import LabelError, labels_set

__all__ = ["LetterInfo", "InfoLetterLabeler", "LETTER_KEY", "MAX_ATOMS"]

#: the ``info`` key of the letter bitmask
LETTER_KEY = "ldlf_letter"
#: atoms of an adapted labeler at most (its letters index ``2**atoms`` table columns)
MAX_ATOMS = 16


def _check_atoms(atoms: Sequence[str]) -> tuple[str, ...]:
    out = tuple(atoms)
    if not out or len(set(out)) != len(out) or len(out) > MAX_ATOMS:
        raise ConfigError(
            f"expected 1 to {MAX_ATOMS} distinct atoms for an adapted labeler, actually: "
            f"{list(out)}"
        )
    return out


class LetterInfo(gym.Wrapper[Any, Any, Any, Any]):
    """Puts the letter of ``labeler`` into ``info["ldlf_letter"]`` (see the module docstring).

    Args:
        env: one environment.
        labeler: ``labeler(obs, info)`` or ``labeler(obs, info, env)`` (``env``: this
            wrapper's ``env``) returning a set of atom names.
        atoms: the atoms of the bitmask, bit ``j`` for ``atoms[j]`` (the goals' atoms).
        allowed: atoms the labeler may also return (ignored); any other atom is an error.
            None: any atom is allowed.
        name: how error messages name the labeler (e.g. its ``module:function`` entry).

    Raises:
        LabelError: (at ``reset``/``step``) the labeler returned something other than a set
            of strings, or an atom outside ``atoms`` and ``allowed``, or raised.
    """

    def __init__(
        self,
        env: gym.Env[Any, Any],
        labeler: Callable[..., Iterable[str]],
        atoms: Sequence[str],
        allowed: Iterable[str] | None = None,
        name: str | None = None,
    ) -> None:
        super().__init__(env)
        self.atoms = _check_atoms(atoms)
        self._bits = {a: 1 << j for j, a in enumerate(self.atoms)}
        self._allowed = None if allowed is None else frozenset(allowed) | frozenset(self.atoms)
        self._label = bind_env(labeler, env)
        reset = getattr(labeler, "reset", None)
        self._labeler_reset: Callable[[], object] | None = reset if callable(reset) else None
        self.name = name or f"the labeler {getattr(labeler, '__name__', type(labeler).__name__)}"

    def letter(self, obs: Any, info: Mapping[str, Any], when: str) -> int:
        """The bitmask of the labeler's atoms on ``obs`` and ``info`` (validated)."""
        try:
            out = self._label(obs, info)
        except LabelError:
            raise
        except Exception as e:  # the user's code: one sentence, not our traceback
            raise LabelError(
                f"expected {self.name} to label the observation {when}, "
                f"actually it raised {type(e).__name__}: {e}"
            ) from e
        try:
            labels = labels_set(out)
        except LabelError as e:
            raise LabelError(f"{self.name} {when}: {e}") from None
        if self._allowed is not None and not labels <= self._allowed:
            bad = sorted(labels - self._allowed)
            raise LabelError(
                f"expected {self.name} to return atoms among "
                f"{sorted(self._allowed)} (the spec's atoms, and the labeler's own atoms "
                f"attribute if any), actually: {bad} {when}"
            )
        mask = 0
        for a in labels:
            mask |= self._bits.get(a, 0)
        return mask

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the labeler (if it can) and the environment; label the first observation."""
        if self._labeler_reset is not None:
            self._labeler_reset()
        obs, info = self.env.reset(seed=seed, options=options)
        info = dict(info)
        info[LETTER_KEY] = self.letter(obs, info, "at reset")
        return obs, info

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        """Step the environment and label the new observation."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        info = dict(info)
        info[LETTER_KEY] = self.letter(obs, info, "after a step")
        return obs, reward, terminated, truncated, info


class InfoLetterLabeler:
    """The batch labeler of vector envs whose sub-environments are :class:`LetterInfo`.

    Args:
        atoms: the atoms of the bitmasks (the :class:`LetterInfo` ones, same order).
    """

    def __init__(self, atoms: Sequence[str]) -> None:
        self.atoms = _check_atoms(atoms)
        self._weights = (1 << np.arange(len(self.atoms))).astype(np.int64)

    def __call__(self, obs: Any, info: Mapping[str, Any]) -> np.ndarray:
        """Boolean matrix ``[num_envs, len(atoms)]`` of ``info["ldlf_letter"]``."""
        if LETTER_KEY not in info:
            raise ConfigError(
                f"expected info[{LETTER_KEY!r}] from LetterInfo-wrapped sub-environments, "
                f"actually: keys {sorted(k for k in info if not k.startswith('_'))}"
            )
        masks = np.asarray(info[LETTER_KEY], dtype=np.int64)
        return (masks[:, None] & self._weights[None, :]) != 0
