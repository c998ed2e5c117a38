"""Small composable labelers: ``labeler(obs, info) -> set of atom names``.

A labeler turns what an environment shows after a step (its observation and ``info``) into
the letter the goal automata read.  :class:`~ldlf.rl.wrapper.TemporalGoalWrapper` accepts any
callable; the classes here cover the common cases and compose:

* :class:`FunctionLabeler` -- a plain function (with an optional reset hook);
* :class:`InfoKeyLabeler` -- an atom name, a set of names, or None from ``info[key]``;
* :class:`UnionLabeler` -- the union of several labelers' letters (resets all of them);
* :class:`IndexLabeler` -- the batched case: ``info[key]`` holds one atom index per
  sub-environment (-1 for none), as ``SapientinoVectorEnv``'s ``"beep_color_index"``; it
  returns a boolean matrix for :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`.

What a labeler may read: the observation and the ``info`` dict of the reset or step (the
base environment's, before the product wrapper adds its own keys).  When that is not
enough (MiniGrid keeps the carried object and the doors' states inside the environment), a
labeler may take a third positional argument, the environment itself:
``labeler(obs, info, env)``; it gets the environment the product wrapper wraps, and reads
the raw environment's attributes through ``env.unwrapped`` (:func:`bind_env`).  A labeler
may also name the atoms it can return in an ``atoms`` attribute: ``ldlf train`` then
reports spec atoms it can never produce, and accepts those extra atoms in its output.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ldlf.errors import ConfigError

__all__ = [
    "FunctionLabeler",
    "InfoKeyLabeler",
    "UnionLabeler",
    "IndexLabeler",
    "takes_env",
    "bind_env",
]


def takes_env(labeler: Callable[..., Any]) -> bool:
    """Whether ``labeler`` takes the environment as a third positional argument.

    True when it has at least three required positional parameters (``obs, info, env``),
    or ``*args``.

    Example:
        >>> takes_env(lambda obs, info: set()), takes_env(lambda obs, info, env: set())
        (False, True)
    """
    try:
        sig = inspect.signature(labeler)
    except (TypeError, ValueError):  # a builtin without a signature: the plain convention
        return False
    positional = 0
    for p in sig.parameters.values():
        if p.kind is p.VAR_POSITIONAL:
            return True
        if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is p.empty:
            positional += 1
    return positional >= 3


def bind_env(
    labeler: Callable[..., Iterable[str]], env: Any
) -> Callable[[Any, Mapping[str, Any]], Iterable[str]]:
    """``labeler`` as ``(obs, info) -> atoms``: a three-argument labeler gets ``env`` bound.

    Example:
        >>> lab = bind_env(lambda obs, info, env: {env}, "the env")
        >>> lab(None, {})
        {'the env'}
    """
    if not takes_env(labeler):
        return labeler

    def bound(obs: Any, info: Mapping[str, Any]) -> Iterable[str]:
        return labeler(obs, info, env)

    return bound


class FunctionLabeler:
    """A labeler from a function, with an optional hook called at every env reset.

    Args:
        fn: ``fn(obs, info) -> iterable of atom names``.
        reset: called with no arguments at every reset of the wrapped environment.

    Example:
        >>> lab = FunctionLabeler(lambda obs, info: {"low"} if obs < 0 else set())
        >>> lab(-1.0, {}), lab(2.0, {})
        ({'low'}, set())
    """

    def __init__(
        self,
        fn: Callable[[Any, Mapping[str, Any]], Iterable[str]],
        reset: Callable[[], object] | None = None,
    ) -> None:
        """Wrap ``fn`` (see the class docstring)."""
        if not callable(fn):
            raise TypeError(f"expected fn callable as fn(obs, info), actually: {type(fn).__name__}")
        if reset is not None and not callable(reset):
            raise TypeError(f"expected reset callable or None, actually: {type(reset).__name__}")
        self.fn = fn
        self._reset = reset

    def reset(self) -> None:
        """Call the reset hook, if any."""
        if self._reset is not None:
            self._reset()

    def __call__(self, obs: Any, info: Mapping[str, Any]) -> set[str]:
        """The atoms ``fn`` says are true."""
        out = self.fn(obs, info)
        return out if out.__class__ is set else set(out)


class InfoKeyLabeler:
    """The atoms an environment reports in ``info[key]``: a name, a set of names, or None.

    A missing key or None gives the empty letter; a ``str`` is one atom; any other iterable
    is a set of atoms.  With ``atoms``, only those are kept (others are dropped).

    Args:
        key: the ``info`` key.
        atoms: if given, the atoms to keep.

    Example:
        >>> lab = InfoKeyLabeler("beep_color")
        >>> lab(None, {"beep_color": "red"}), lab(None, {"beep_color": None}), lab(None, {})
        ({'red'}, set(), set())
    """

    def __init__(self, key: str, atoms: Iterable[str] | None = None) -> None:
        """Read ``info[key]`` (see the class docstring)."""
        self.key = key
        self.atoms: frozenset[str] | None = None if atoms is None else frozenset(atoms)

    def __call__(self, obs: Any, info: Mapping[str, Any]) -> set[str]:
        """The atoms named by ``info[key]``."""
        v = info.get(self.key)
        if v is None:
            return set()
        if isinstance(v, str):
            out = {v}
        elif isinstance(v, Iterable):
            out = set(v)
        else:
            raise TypeError(
                f"expected info[{self.key!r}] as an atom name, a set of names or "
                f"None, actually: {type(v).__name__} {v!r}"
            )
        if self.atoms is not None:
            out &= self.atoms
        return out


class UnionLabeler:
    """The union of the letters of several labelers; ``reset`` resets each that can.

    Example:
        >>> hot = FunctionLabeler(lambda obs, info: {"lava"} if info.get("hot") else ())
        >>> lab = UnionLabeler(InfoKeyLabeler("beep_color"), hot)
        >>> sorted(lab(None, {"beep_color": "red", "hot": True}))
        ['lava', 'red']
    """

    def __init__(self, *labelers: Callable[[Any, Mapping[str, Any]], Iterable[str]]) -> None:
        """Combine ``labelers`` (at least one)."""
        if not labelers:
            raise ConfigError("expected at least one labeler, actually: none")
        for lab in labelers:
            if not callable(lab):
                raise TypeError(f"expected callable labelers, actually: {type(lab).__name__}")
        self.labelers = labelers

    def reset(self) -> None:
        """Reset every labeler that has a ``reset`` method."""
        for lab in self.labelers:
            r = getattr(lab, "reset", None)
            if callable(r):
                r()

    def __call__(self, obs: Any, info: Mapping[str, Any]) -> set[str]:
        """The union of the labelers' letters."""
        out: set[str] = set()
        for lab in self.labelers:
            out.update(lab(obs, info))
        return out


class IndexLabeler:
    """Batched labels from ``info[key]``: one index into ``atoms`` per sub-environment.

    ``info[key]`` is an integer array of shape ``[num_envs]``; entry ``i`` is the index in
    :attr:`atoms` of the one atom true in sub-environment ``i``, or -1 for none (e.g.
    ``IndexLabeler("beep_color_index", env.map_colors)`` for ``SapientinoVectorEnv``).

    Args:
        key: the ``info`` key.
        atoms: the atom of each index.

    Example:
        >>> lab = IndexLabeler("beep_color_index", ("red", "green"))
        >>> lab(None, {"beep_color_index": np.array([-1, 1, 0])}).astype(int).tolist()
        [[0, 0], [0, 1], [1, 0]]
    """

    def __init__(self, key: str, atoms: Sequence[str]) -> None:
        """Read ``info[key]`` (see the class docstring)."""
        self.key = key
        self.atoms: tuple[str, ...] = tuple(atoms)
        if not self.atoms or len(set(self.atoms)) != len(self.atoms):
            raise ConfigError(
                f"expected distinct atoms, at least one, actually: {list(self.atoms)}"
            )
        # row k is the letter of index k; the last row (index -1) is the empty letter
        self._rows = np.vstack(
            [np.eye(len(self.atoms), dtype=bool), np.zeros((1, len(self.atoms)), dtype=bool)]
        )

    def indices(self, info: Mapping[str, Any]) -> np.ndarray:
        """``info[key]`` validated: an integer array of indices in ``-1..len(atoms)-1``."""
        idx = np.asarray(info[self.key])
        if idx.ndim != 1 or idx.dtype.kind not in "iu":  # (cheaper than np.issubdtype)
            raise TypeError(
                f"expected info[{self.key!r}] as a 1-d integer array, actually: "
                f"{idx.dtype} array of shape {idx.shape}"
            )
        if idx.size and (idx.min() < -1 or idx.max() >= len(self.atoms)):
            raise ConfigError(
                f"expected indices in -1..{len(self.atoms) - 1}, actually: "
                f"min {idx.min()}, max {idx.max()}"
            )
        return idx

    def __call__(self, obs: Any, info: Mapping[str, Any]) -> np.ndarray:
        """Boolean matrix ``[num_envs, len(atoms)]``: which atoms are true where."""
        return self._rows[self.indices(info)]
