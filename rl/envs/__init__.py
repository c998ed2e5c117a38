"""Environments: SapientinoCase and the office world (single and batched), labelers, maps.

The gymnasium ids ``ldlf/SapientinoCase-v0`` (a 400-step ``TimeLimit``, the step limit of
the seed paper's experiments), ``ldlf/OfficeWorld-v0`` (1000 steps, the reward-machine
papers' limit) and ``ldlf/FourRooms-v0`` are registered as soon as gymnasium is imported,
in any interpreter where the package is installed (see ``_ldlf_gymnasium``); importing this
package registers them too (for source checkouts).  Keyword arguments of
:class:`SapientinoCase` pass through ``gymnasium.make``::

    env = gymnasium.make("ldlf/SapientinoCase-v0", map_file="examples/maps/three_colors.txt")

Built directly, ``SapientinoCase(...)`` truncates after ``max_episode_steps=400`` too.
"""

from __future__ import annotations

import gymnasium

from ldlf.rl.envs.dynamics import ContinuousDynamics, DiscreteDynamics
from ldlf.rl.envs.maps import MapError, SapientinoMap, load_map, parse_map
from ldlf.rl.envs.office import OFFICE_ATOMS, OfficeLabeler, OfficeVectorEnv, OfficeWorld
from ldlf.rl.envs.sapientino import (
    MAX_EPISODE_STEPS,
    SapientinoCase,
    SapientinoLabeler,
    order_formula,
)
from ldlf.rl.envs.vector import SapientinoVectorEnv

__all__ = [
    "SapientinoCase",
    "SapientinoVectorEnv",
    "SapientinoLabeler",
    "order_formula",
    "SapientinoMap",
    "MapError",
    "load_map",
    "parse_map",
    "DiscreteDynamics",
    "ContinuousDynamics",
    "ENV_ID",
    "OfficeWorld",
    "OfficeVectorEnv",
    "OfficeLabeler",
    "OFFICE_ATOMS",
    "OFFICE_ENV_ID",
    "FOUR_ROOMS_ID",
    "MAX_EPISODE_STEPS",
]

#: the registered gymnasium id
ENV_ID = "ldlf/SapientinoCase-v0"
#: the registered gymnasium id of the office world
OFFICE_ENV_ID = "ldlf/OfficeWorld-v0"
#: the four-rooms gridworld of :mod:`ldlf.rl.options` (its own 1000-step limit)
FOUR_ROOMS_ID = "ldlf/FourRooms-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="ldlf.rl.envs.sapientino:registered_sapientino",
        vector_entry_point="ldlf.rl.envs.vector:SapientinoVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )

if OFFICE_ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=OFFICE_ENV_ID,
        entry_point="ldlf.rl.envs.office:OfficeWorld",
        vector_entry_point="ldlf.rl.envs.office:OfficeVectorEnv",
        max_episode_steps=1000,
    )
if FOUR_ROOMS_ID not in gymnasium.registry:
    gymnasium.register(id=FOUR_ROOMS_ID, entry_point="ldlf.rl.options.four_rooms:FourRoomsEnv")
