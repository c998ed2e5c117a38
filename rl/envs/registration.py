"""The one registry of ldlf's gymnasium ids, registered on import of :mod:`ldlf.rl.envs`.

Gymnasium's documented conventions both work: import the package first, or name the module
in the id, which makes ``gymnasium.make`` import it::

    import ldlf.rl.envs, gymnasium
    env = gymnasium.make("ldlf/SapientinoCase-v0")
    env = gymnasium.make("ldlf.rl.envs:ldlf/SapientinoCase-v0")  # no import needed

The entry points are strings, so registering imports no environment module.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any

import gymnasium

__all__ = ["ENV_ID", "OFFICE_ENV_ID", "FOUR_ROOMS_ID", "ENV_SPECS", "register_envs"]

#: the SapientinoCase id (a 400-step ``TimeLimit``, the seed paper's step limit)
ENV_ID = "ldlf/SapientinoCase-v0"
#: the office world of the reward-machine papers (their 1000-step limit)
OFFICE_ENV_ID = "ldlf/OfficeWorld-v0"
#: the four-rooms gridworld of :mod:`ldlf.rl.options` (its own 1000-step limit)
FOUR_ROOMS_ID = "ldlf/FourRooms-v0"

#: id -> keyword arguments of ``gymnasium.register``
ENV_SPECS: MappingProxyType[str, dict[str, Any]] = MappingProxyType(
    {
        ENV_ID: {
            "entry_point": "ldlf.rl.envs.sapientino:registered_sapientino",
            "vector_entry_point": "ldlf.rl.envs.vector:SapientinoVectorEnv",
            "max_episode_steps": 400,
        },
        OFFICE_ENV_ID: {
            "entry_point": "ldlf.rl.envs.office:OfficeWorld",
            "vector_entry_point": "ldlf.rl.envs.office:OfficeVectorEnv",
            "max_episode_steps": 1000,
        },
        FOUR_ROOMS_ID: {"entry_point": "ldlf.rl.envs.four_rooms:FourRoomsEnv"},
    }
)


def register_envs() -> tuple[str, ...]:
    """Register every id of :data:`ENV_SPECS` that gymnasium does not know yet; idempotent.

    Returns:
        The ids (all of them, registered now or before).
    """
    for env_id, kwargs in ENV_SPECS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, **kwargs)
    return tuple(ENV_SPECS)
