"""Environments: SapientinoCase and the office world (single and batched), labelers, maps.

Importing this package registers the gymnasium ids ``ldlf/SapientinoCase-v0`` (with a
400-step ``TimeLimit``, the step limit of the seed paper's experiments; the raw class has
none) and ``ldlf/OfficeWorld-v0`` (1000 steps, the reward-machine papers' limit).  Keyword
arguments of :class:`SapientinoCase` pass through ``gymnasium.make``::

    env = gymnasium.make("ldlf/SapientinoCase-v0", map_file="examples/maps/three_colors.txt")
"""

from __future__ import annotations

import gymnasium

from ldlf.rl.envs.dynamics import ContinuousDynamics, DiscreteDynamics
from ldlf.rl.envs.maps import MapError, SapientinoMap, load_map, parse_map
from ldlf.rl.envs.office import OFFICE_ATOMS, OfficeLabeler, OfficeVectorEnv, OfficeWorld
from ldlf.rl.envs.sapientino import SapientinoCase, SapientinoLabeler, order_formula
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
]

#: the registered gymnasium id
ENV_ID = "ldlf/SapientinoCase-v0"
#: the registered gymnasium id of the office world
OFFICE_ENV_ID = "ldlf/OfficeWorld-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="ldlf.rl.envs.sapientino:SapientinoCase",
        vector_entry_point="ldlf.rl.envs.vector:SapientinoVectorEnv",
        max_episode_steps=400,
    )

if OFFICE_ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=OFFICE_ENV_ID,
        entry_point="ldlf.rl.envs.office:OfficeWorld",
        vector_entry_point="ldlf.rl.envs.office:OfficeVectorEnv",
        max_episode_steps=1000,
    )
