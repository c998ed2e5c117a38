"""HRM on the project's tasks: the batched SapientinoCase colour order and the office world.

:class:`~ldlf.rl.agents.hrm.HRM` is the agent; these factories choose its environment,
goal, labeler and state numbering the way ``ldlf train --algo q --options automaton`` and
``examples/options/hrm_sapientino.py`` run it.

Example:
    >>> from ldlf.rl.agents.config import HRMConfig
    >>> from ldlf.rl.training.hrm_tasks import make_sapientino_hrm
    >>> agent = make_sapientino_hrm(HRMConfig(), num_envs=4, seed=0)
    >>> agent.learn(400).steps >= 400, agent.options[0].name
    (True, 'q0->1')
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ldlf.rl.agents.config import HRMConfig
from ldlf.rl.agents.hrm import HRM, make_hrm
from ldlf.rl.agents.product_states import GridCellStates, GridHeadingStates
from ldlf.rl.envs import SapientinoVectorEnv, order_formula
from ldlf.rl.envs.maps import SapientinoMap
from ldlf.rl.envs.office import OFFICE_ATOMS, OfficeVectorEnv
from ldlf.rl.labelers import IndexLabeler

__all__ = ["make_sapientino_hrm", "make_office_hrm"]


def make_sapientino_hrm(
    config: HRMConfig | None = None,
    *,
    map_file: str | Path | SapientinoMap | None = None,
    colors: Sequence[str] | None = None,
    seed: int = 0,
    num_envs: int = 16,
    max_episode_steps: int = 400,
) -> HRM:
    """HRM on the batched discrete SapientinoCase with the colour-order goal.

    Args:
        config: the settings.
        map_file: a map file or parsed map (None: the built-in two-colour map).
        colors: the goal's colour order (default: the map legend's).
        seed: the run's seed.
        num_envs: sub-environments of the batch.
        max_episode_steps: their episode limit.
    """
    base = SapientinoVectorEnv(
        num_envs,
        map_file,
        None if colors is None else list(colors),
        max_episode_steps=max_episode_steps,
    )
    goals = [(order_formula(base.colors), 1.0)]
    labeler = IndexLabeler("beep_color_index", base.map_colors)
    states = GridHeadingStates.from_env(base)
    # episodes start on an unlabelled state: no beep at reset
    return make_hrm(base, goals, labeler, states, config, seed=seed, start_letters=[0])


def make_office_hrm(
    task: str | Path,
    config: HRMConfig | None = None,
    *,
    seed: int = 0,
    num_envs: int = 16,
    max_episode_steps: int = 1000,
) -> HRM:
    """HRM on the batched office world with a task spec file (``examples/office/*.ltlf``).

    Args:
        task: the reward-spec file of the task.
        config: the settings.
        seed: the run's seed.
        num_envs: sub-environments of the batch.
        max_episode_steps: their episode limit (the papers' 1000).
    """
    base = OfficeVectorEnv(num_envs, max_episode_steps=max_episode_steps)
    labeler = IndexLabeler("object_index", OFFICE_ATOMS)
    states = GridCellStates(12, 9)
    return make_hrm(base, str(task), labeler, states, config, seed=seed, start_letters=[0])
