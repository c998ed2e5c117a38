"""``--algo auto`` (the default): the trainer chosen from the environment's spaces.

The rule, measured on the shipped maps (``examples/your_env/measure.py``; the issue's table:
on three colours HRM reached 0.9 training success at 17-33k steps, tabular Q + CRM at 66-106k,
DQN + CRM at 58-60k):

* discrete actions and a **small discrete grid** observation (a named grid world, or a
  ``Discrete``/``MultiDiscrete``/integer ``Box`` space of at most
  :data:`~ldlf.rl.training.environments.GRID_CELLS` cells): HRM, tabular Q-learning of the
  goal automaton's options (``--algo q --options automaton``);
* discrete actions and any other observation: DQN with counterfactual experience (CRM), the
  observation encoded as its space asks (``encoding auto``: a float vector scaled to
  [-1, 1], an image through a small CNN, see :mod:`ldlf.rl.agents.encoders`);
* ``Box`` actions: ``sac`` when a trainer of that name is registered, else an error.

A2C and PPO stay one flag away (``--algo a2c``, ``--algo ppo``).

Example:
    >>> import pathlib, tempfile
    >>> from ldlf.rl.training.config import Args
    >>> spec = pathlib.Path(tempfile.mkdtemp()) / "coffee.ltlf"
    >>> _ = spec.write_text("F(coffee & F office)")
    >>> args, why = choose_learner(Args(env="office", spec=str(spec)))
    >>> args.learner, why.endswith("is a small discrete grid (the cells of the grid world office)")
    ('q + hrm', True)
"""

from __future__ import annotations

from dataclasses import replace

from gymnasium import spaces

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import DQNConfig, HRMConfig
from ldlf.rl.training.config import ALGORITHMS, Args
from ldlf.rl.training.environments import RunEnvironment, resolve_environment

__all__ = ["choose_learner"]


def choose_learner(args: Args, env: RunEnvironment | None = None) -> tuple[Args, str]:
    """``args`` with the trainer of ``--algo auto`` chosen, and why (one clause).

    ``args`` with a trainer already are returned as they are (and ``""``).

    Raises:
        ConfigError: no trainer fits the spaces, or the environment does not resolve.
    """
    if args.agent is not None:
        return args, ""
    env = resolve_environment(args) if env is None else env
    act, obs = env.action_space, env.observation_space
    if isinstance(act, spaces.Box):
        if "sac" in ALGORITHMS:
            return replace(args, agent=ALGORITHMS["sac"].config()), f"the actions {act} are a Box"
        raise ConfigError(
            f"expected discrete actions for --algo auto (no trainer for Box actions is "
            f"registered), actually: {act}"
        )
    if not isinstance(act, spaces.Discrete):
        raise ConfigError(
            f"expected Discrete or Box actions for --algo auto, actually: {act} (give --algo)"
        )
    if not isinstance(obs, spaces.Box | spaces.Discrete | spaces.MultiDiscrete):
        raise ConfigError(
            f"expected a Box, Discrete or MultiDiscrete observation for --algo auto, "
            f"actually: {obs} (wrap the environment, e.g. --env-wrapper "
            "minigrid.wrappers:ImgObsWrapper)"
        )
    if env.grid:
        why = f"the observation {obs} is a small discrete grid"
        if env.batched is not None:
            why += f" (the cells of the grid world {env.name})"
        return replace(args, agent=HRMConfig(), options="automaton"), why
    why = f"the observation {obs} is not a small discrete grid and the actions are discrete"
    return replace(args, agent=DQNConfig()), why
