"""Environments: SapientinoCase, the office world (single and batched), the four rooms.

The gymnasium ids ``ldlf/SapientinoCase-v0`` (a 400-step ``TimeLimit``, the step limit of
the seed paper's experiments), ``ldlf/OfficeWorld-v0`` (1000 steps, the reward-machine
papers' limit) and ``ldlf/FourRooms-v0`` are registered when this package is imported (one
registry: :mod:`ldlf.rl.envs.registration`); naming the module in the id imports it, so
``gymnasium.make`` works in a fresh interpreter too.  Keyword arguments of
:class:`SapientinoCase` pass through ``gymnasium.make``::

    env = gymnasium.make(
        "ldlf.rl.envs:ldlf/SapientinoCase-v0", map_file="examples/maps/three_colors.txt"
    )

Built directly, ``SapientinoCase(...)`` truncates after ``max_episode_steps=400`` too.
"""

from __future__ import annotations

from ldlf.rl.envs.dynamics import ContinuousDynamics, DiscreteDynamics
from ldlf.rl.envs.four_rooms import FOUR_ROOMS_MAP, FourRoomsEnv
from ldlf.rl.envs.grid import GridLayout, parse_grid
from ldlf.rl.envs.maps import MapError, SapientinoMap, load_map, parse_map
from ldlf.rl.envs.office import OFFICE_ATOMS, OfficeLabeler, OfficeVectorEnv, OfficeWorld
from ldlf.rl.envs.registration import ENV_ID, FOUR_ROOMS_ID, OFFICE_ENV_ID, register_envs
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
    "FOUR_ROOMS_MAP",
    "FourRoomsEnv",
    "GridLayout",
    "parse_grid",
    "MAX_EPISODE_STEPS",
    "register_envs",
]

register_envs()
