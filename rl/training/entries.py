"""ENTRY strings to objects: ``module:attribute``, ``path/file.py:attribute``, gymnasium ids.

The ``--env``, ``--env-wrapper`` and ``--labeler`` flags of ``ldlf train`` name Python objects
by entry (see :mod:`ldlf.rl.training.environments`).  A module is imported with the working
directory on ``sys.path``; a ``.py`` path is loaded as a file.  Every failure is one
:class:`~ldlf.errors.ConfigError` sentence naming the flag: no such module or file, no such
attribute, an import that raised, a factory that raised or returned no environment.

Example:
    >>> load_entry("ldlf.rl.envs:OfficeWorld", "--env").__name__
    'OfficeWorld'
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import re
import sys
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

import gymnasium as gym

from ldlf.errors import ConfigError
from ldlf.rl.labelers import IndexLabeler

__all__ = ["load_entry", "env_maker", "wrapped", "load_labeler", "is_batch", "declared_atoms"]

_ENTRY = re.compile(r"^(?P<module>[^:]+):(?P<attr>[A-Za-z_][A-Za-z0-9_.]*)$")
#: how an unknown --env is told apart (the named environments)
_NAMED_HINT = "['sapientino', 'office', 'four-rooms']"


def _import_module(name: str, what: str) -> ModuleType:
    """The module ``name`` (dotted, or a ``.py`` file path), the working directory on the path."""
    if name.endswith(".py") or os.sep in name or "/" in name:
        path = Path(name)
        if not path.is_file():
            raise ConfigError(f"expected {what} in an existing file, actually: no file {name!r}")
        mod_name = "_ldlf_user_" + re.sub(r"\W", "_", str(path.resolve()))
        if mod_name in sys.modules:
            return sys.modules[mod_name]
        spec = importlib.util.spec_from_file_location(mod_name, path)
        if spec is None or spec.loader is None:
            raise ConfigError(f"expected {what} in a Python file, actually: {name!r}")
        module = importlib.util.module_from_spec(spec)
        sys.modules[mod_name] = module
        try:
            spec.loader.exec_module(module)
        except Exception as e:
            del sys.modules[mod_name]
            raise ConfigError(
                f"expected {what}'s file {name} to import, actually it raised "
                f"{type(e).__name__}: {e}"
            ) from e
        return module
    cwd = os.getcwd()
    if cwd not in sys.path and "" not in sys.path:
        sys.path.insert(0, cwd)  # module:attribute from the working directory, as documented
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as e:
        missing = e.name or name
        raise ConfigError(
            f"expected {what} in an importable module (from the working directory or "
            f"PYTHONPATH), actually: no module named {missing!r}"
        ) from None
    except Exception as e:
        raise ConfigError(
            f"expected {what}'s module {name} to import, actually it raised {type(e).__name__}: {e}"
        ) from e


def load_entry(entry: str, what: str) -> Any:
    """The object of a ``module:attribute`` (or ``file.py:attribute``) entry.

    Args:
        entry: the text given.
        what: how messages name it (``"--labeler"``).

    Raises:
        ConfigError: not of that form, no such module or file, no such attribute.

    Example:
        >>> load_entry("ldlf.rl.envs:OfficeWorld", "--env").__name__
        'OfficeWorld'
    """
    m = _ENTRY.match(entry)
    if m is None:
        raise ConfigError(
            f"expected {what} as module:attribute or path/to/file.py:attribute, actually: {entry!r}"
        )
    module = _import_module(m["module"], f"{what} {entry}")
    obj: Any = module
    for part in m["attr"].split("."):
        if not hasattr(obj, part):
            raise ConfigError(
                f"expected {what} {entry} to name an attribute of {m['module']}, actually: "
                f"it has no attribute {part!r}"
            )
        obj = getattr(obj, part)
    return obj


def _registered(env_id: str) -> bool:
    """Whether gymnasium knows ``env_id``, importing the package its prefix names if needed."""
    if env_id in gym.registry:
        return True
    ns, _, name = env_id.rpartition("/")
    prefix = (ns or name.split("-")[0]).lower().replace("-", "_")
    for candidate in (prefix, f"{prefix}_py"):  # minigrid, ale_py
        if re.fullmatch(r"[a-z_][a-z0-9_]*", candidate) is None:
            continue
        try:
            found = importlib.util.find_spec(candidate) is not None
        except (ImportError, ValueError):
            found = False
        if found:
            try:
                importlib.import_module(candidate)
            except Exception:  # noqa: BLE001 - a broken plugin: the id is reported unknown
                continue
            if env_id in gym.registry:
                return True
    return False


def env_maker(entry: str, kwargs: dict[str, Any], max_steps: int) -> Callable[..., gym.Env]:
    """``make(render_mode=None) -> env`` for a gymnasium id or a ``module:attribute``.

    The environment is bounded by a ``TimeLimit`` of ``max_steps`` (a gymnasium id: its
    ``max_episode_steps``); an id not registered yet is looked for by importing the package
    its prefix names (``MiniGrid-...``: ``minigrid``).

    Raises:
        ConfigError: an unknown id, a bad entry (see :func:`load_entry`), or (when called)
            a constructor that raises or returns something other than an environment.
    """
    if ":" not in entry:
        if not _registered(entry):
            raise ConfigError(
                f"expected --env as a registered gymnasium id, module:attribute or one of "
                f"{_NAMED_HINT}, actually: {entry!r} (no such id is registered)"
            )

        def make_id(render_mode: str | None = None) -> gym.Env:
            extra = {} if render_mode is None else {"render_mode": render_mode}
            return gym.make(
                entry, max_episode_steps=max_steps, disable_env_checker=True, **kwargs, **extra
            )

        return _checked_maker(make_id, entry)
    factory = load_entry(entry, "--env")
    if isinstance(factory, gym.Env) or not callable(factory):
        raise ConfigError(
            f"expected --env {entry} to be a class or function that makes a gymnasium env, "
            f"actually: {type(factory).__name__} (an instance cannot make one per "
            "sub-environment)"
        )

    def make_attr(render_mode: str | None = None) -> gym.Env:
        extra = {} if render_mode is None else {"render_mode": render_mode}
        env = factory(**kwargs, **extra)
        if not isinstance(env, gym.Env):
            raise ConfigError(
                f"expected --env {entry} to return a gymnasium.Env, actually: {type(env).__name__}"
            )
        return gym.wrappers.TimeLimit(env, max_steps)

    return _checked_maker(make_attr, entry)


def _checked_maker(make: Callable[..., gym.Env], entry: str) -> Callable[..., gym.Env]:
    def checked(render_mode: str | None = None) -> gym.Env:
        try:
            return make(render_mode)
        except ConfigError:
            raise
        except Exception as e:  # the user's constructor and its keyword arguments
            raise ConfigError(
                f"expected --env {entry} (with --env-kwargs) to make an environment, "
                f"actually it raised {type(e).__name__}: {e}"
            ) from e

    return checked


def wrapped(make: Callable[..., gym.Env], wrappers: Sequence[str]) -> Callable[..., gym.Env]:
    """``make`` followed by the ``--env-wrapper`` entries, innermost first.

    Raises:
        ConfigError: a bad entry, or (when called) a wrapper that raises.
    """
    if not wrappers:
        return make
    classes = [(w, load_entry(w, "--env-wrapper")) for w in wrappers]
    for w, cls in classes:
        if not callable(cls):
            raise ConfigError(
                f"expected --env-wrapper {w} to be a wrapper class or function, actually: "
                f"{type(cls).__name__}"
            )

    def make_wrapped(render_mode: str | None = None) -> gym.Env:
        env = make(render_mode)
        for w, cls in classes:
            try:
                env = cls(env)
            except Exception as e:
                raise ConfigError(
                    f"expected --env-wrapper {w} to wrap the environment, actually it raised "
                    f"{type(e).__name__}: {e}"
                ) from e
        return env

    return make_wrapped


def is_batch(labeler: Any) -> bool:
    """Whether ``labeler`` is batched: an ``IndexLabeler``, or an object with ``batch = True``."""
    return isinstance(labeler, IndexLabeler) or bool(getattr(labeler, "batch", False))


def load_labeler(entry: str) -> tuple[Any, str]:
    """The labeler of ``--labeler entry`` (a class is instantiated) and its entry text.

    Raises:
        ConfigError: a bad entry, a class that cannot be made, or not a callable.
    """
    obj = load_entry(entry, "--labeler")
    if isinstance(obj, type):  # a labeler class: one instance
        try:
            obj = obj()
        except Exception as e:
            raise ConfigError(
                f"expected --labeler {entry} to be a labeler or a class made without "
                f"arguments, actually it raised {type(e).__name__}: {e}"
            ) from e
    if not callable(obj):
        raise ConfigError(
            f"expected --labeler {entry} to be a function labeler(obs, info) -> set of atom "
            f"names, actually: {type(obj).__name__}"
        )
    return obj, entry


def declared_atoms(labeler: Any) -> tuple[str, ...] | None:
    """The atoms a labeler says it can return (its ``atoms`` attribute), or None."""
    atoms = getattr(labeler, "atoms", None)
    if atoms is None:
        return None
    if isinstance(atoms, str) or not isinstance(atoms, Iterable):
        raise ConfigError(
            f"expected the labeler's atoms attribute as a collection of atom names, "
            f"actually: {type(atoms).__name__} {atoms!r}"
        )
    return tuple(str(a) for a in atoms)
