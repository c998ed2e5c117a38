"""Registers ldlf's gymnasium ids whenever gymnasium is imported, without importing ldlf.

Gymnasium up to 0.29 loaded third-party environments from the ``gymnasium.envs``
entry-point group; gymnasium 1.0 removed that plugin system (ldlf needs gymnasium >= 1.1), so
the wheel installs ``_ldlf_gymnasium.pth`` instead, whose one line calls :func:`install` at
interpreter start.  :func:`install` only puts a finder on
``sys.meta_path``; nothing is imported until gymnasium itself is.  Once ``gymnasium.envs``
has run, the ids below are registered with string entry points, so ldlf, torch and the
environment modules load only when an id is made.  Set ``LDLF_NO_GYMNASIUM_HOOK=1`` to
switch the hook off.

This module is top-level (not ``ldlf._...``) on purpose: importing anything under ``ldlf``
would run ``ldlf/__init__`` (the parser and its grammar) in every Python process.
"""

from __future__ import annotations

# Only modules that every interpreter has loaded at start-up already: importlib.abc, typing
# and collections.abc would cost ~15 ms in each Python process of the environment.
import importlib.machinery
import os
import sys
from types import ModuleType

__all__ = ["ENV_SPECS", "install", "register_envs"]

_TARGET = "gymnasium.envs"

#: id -> keyword arguments of ``gymnasium.register``; ``ldlf.rl.envs`` registers the same
#: (tests/rl/envs/test_registration.py checks that the two agree).
ENV_SPECS: dict[str, dict[str, object]] = {
    "ldlf/SapientinoCase-v0": {
        "entry_point": "ldlf.rl.envs.sapientino:registered_sapientino",
        "vector_entry_point": "ldlf.rl.envs.vector:SapientinoVectorEnv",
        "max_episode_steps": 400,
    },
    "ldlf/OfficeWorld-v0": {
        "entry_point": "ldlf.rl.envs.office:OfficeWorld",
        "vector_entry_point": "ldlf.rl.envs.office:OfficeVectorEnv",
        "max_episode_steps": 1000,
    },
    "ldlf/FourRooms-v0": {"entry_point": "ldlf.rl.options.four_rooms:FourRoomsEnv"},
}


def register_envs() -> None:
    """Register every id of :data:`ENV_SPECS` that gymnasium does not know yet."""
    from gymnasium.envs.registration import register, registry

    for env_id, kwargs in ENV_SPECS.items():
        if env_id not in registry:
            register(id=env_id, **kwargs)


class _RegisteringLoader:
    """Runs gymnasium.envs' own loader, then registers ldlf's ids (a loader by protocol)."""

    def __init__(self, inner: importlib.machinery.SourceFileLoader) -> None:
        self._inner = inner

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return self._inner.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        self._inner.exec_module(module)
        try:
            register_envs()
        except Exception as error:  # never break `import gymnasium` for its other users
            print(f"ldlf: could not register gymnasium ids: {error}", file=sys.stderr)

    def __getattr__(self, name: str) -> object:
        if name == "_inner":
            raise AttributeError(name)
        # get_source, get_filename, ... for inspect, pkgutil and tracebacks
        return getattr(self._inner, name)


class _Finder:
    """A meta path finder (by protocol) that wraps the loader of ``gymnasium.envs``."""

    def find_spec(
        self,
        fullname: str,
        path: list[str] | None,
        target: ModuleType | None = None,
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname != _TARGET:
            return None
        sys.meta_path.remove(self)  # one shot: gymnasium.envs is imported once
        spec = importlib.machinery.PathFinder.find_spec(fullname, path, target)
        if spec is None or spec.loader is None:
            return None
        spec.loader = _RegisteringLoader(spec.loader)  # type: ignore[arg-type]
        return spec


def install() -> None:
    """Arrange for :func:`register_envs` to run right after ``gymnasium.envs`` is imported.

    If gymnasium is already imported, registers at once.  Idempotent.
    """
    if os.environ.get("LDLF_NO_GYMNASIUM_HOOK"):
        return
    if _TARGET in sys.modules:
        register_envs()
    elif not any(isinstance(f, _Finder) for f in sys.meta_path):
        sys.meta_path.insert(0, _Finder())
