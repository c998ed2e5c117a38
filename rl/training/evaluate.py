"""Greedy (or sampled) episodes of a trained policy (``ldlf evaluate``), and drawings of them.

:func:`load_run` reads what :func:`ldlf.rl.training.train.train` wrote: a run folder (its
``model.pt`` and ``args.json``) or a ``model.pt`` with the ``args.json`` beside it; the
settings rebuild the environment and the learner of the run's trainer (any registered one:
a2c, ppo, dqn, q, HRM...), the file fills in its weights or tables.  :func:`evaluate` runs
``episodes`` episodes of the learner's policy (``agent.policy``, :mod:`ldlf.rl.agents.policy`) on
single product environments, episode ``i`` reset with seed ``seed + i``
(:func:`~ldlf.rl.training.evaluation.run_episodes`), acting greedily: the most probable action
of the policy head of the current automaton state (A2C, PPO), the largest Q of the acting
head (DQN, tabular Q), the greedy option and its greedy action (HRM).  SapientinoCase is
deterministic from its start cell, so the greedy episodes differ only with ``random_start``
(a random empty start cell and heading, drawn from that seed) or where a table breaks ties.
With ``sample`` the agent acts as in training (seeded too): sampled from the policy, or
ε-greedy for the Q-learners.  A policy can succeed by sampling and loop forever greedily
(turning back and forth on a cell), which the two figures side by side show.

:func:`draw_trajectory` draws an episode of a SapientinoCase run: a PNG of the map with the
path and the beeps drawn over it, or an animated GIF of every step (Pillow).

Example:
    >>> import tempfile, torch; torch.set_num_threads(1)
    >>> from ldlf.rl.training.train import Args, train
    >>> out = tempfile.mkdtemp()
    >>> _ = train(Args(steps=64, num_envs=2, max_episode_steps=20, out=out))
    >>> args, agent = load_run(out)
    >>> ev = evaluate(args, agent, episodes=3)
    >>> len(ev.episodes), ev.mean_length <= 20
    (3, True)
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium.vector import SyncVectorEnv, VectorEnv
from torch import nn

from ldlf.errors import ConfigError
from ldlf.rl.agents import ActorCritic
from ldlf.rl.agents.checkpoint import load_into
from ldlf.rl.agents.encoders import flatten
from ldlf.rl.agents.policy import ActorCriticPolicy, Policy
from ldlf.rl.envs.drawing import frame_cell_pixels, map_image, render_rgb
from ldlf.rl.envs.sapientino import resolve_map
from ldlf.rl.render import write_gif, write_png
from ldlf.rl.training.config import Args, check_seed
from ldlf.rl.training.evaluation import Evaluation, run_episodes
from ldlf.rl.training.runfiles import ARGS_NAME, RunError, incomplete, run_args, verify_file
from ldlf.rl.training.train import build_agent, env_factory, make_goals

__all__ = ["Evaluation", "Step", "load_run", "evaluate", "draw_trajectory", "policy_of"]


@dataclass(frozen=True)
class Step:
    """Where the robot was after a step: position, heading (image frame) and whether it beeped."""

    x: float
    y: float
    hx: float
    hy: float
    beep: bool


def load_run(path: str | Path) -> tuple[Args, Any]:
    """The settings and the trained learner of a run folder or of its ``model.pt``.

    The learner is rebuilt by its trainer's factory on one environment and given the
    weights (or tables) of ``model.pt``; its ``policy(greedy, seed)`` acts.

    Raises:
        ConfigError: no ``args.json`` beside the model, or a trainer without a policy.
        ldlf.rl.agents.checkpoint.CheckpointError: a ``model.pt`` that does not fit its
            ``args.json``, or is no checkpoint.
        OSError: a file cannot be read.
    """
    where = Path(path)
    if not where.exists():
        raise ConfigError(f"{where}: no such run folder or model file")
    model = where / "model.pt" if where.is_dir() else where
    if not (model.parent / ARGS_NAME).is_file() and not (model.parent / "checkpoint.pt").is_file():
        raise ConfigError(
            f"{model.parent} has no args.json: expected a run folder of ldlf train --out (its "
            "settings rebuild the environment and the network)"
        )
    why = incomplete(model.parent)
    if why is not None:
        raise RunError(f"{why}; expected a finished run (ldlf train --resume finishes it)")
    args, meta = run_args(model.parent)
    if model.name == "model.pt" and model.is_file():
        verify_file(model.parent, model.name, meta)
    agent, envs = build_agent(replace(args, num_envs=1, init_from=None, resume=None, out=None))
    envs.close()  # the policy reads observations given to it, never these environments
    if not callable(getattr(agent, "policy", None)):
        raise ConfigError(
            f"{where} is a {args.algo} run, whose learner has no policy(greedy, seed) to act "
            "with (every registered trainer must offer one)"
        )
    load_into(agent.network, model)
    return args, agent


def policy_of(acting: Any, *, greedy: bool = True, seed: int = 0) -> Policy:
    """The policy of a learner (its ``policy(greedy, seed)``) or of an actor-critic network."""
    if isinstance(acting, ActorCritic):

        def tensors(obs: Any) -> Any:
            import torch

            x = flatten(acting.obs_space, obs["obs"])
            q = np.asarray(obs["automata"], dtype=np.int64)
            return torch.from_numpy(x), torch.from_numpy(q)

        return ActorCriticPolicy(acting, tensors, greedy=greedy, seed=seed)
    if isinstance(acting, nn.Module) or not callable(getattr(acting, "policy", None)):
        raise ConfigError(
            f"expected a learner with a policy(greedy, seed) or an ActorCritic network, "
            f"actually: {type(acting).__name__}"
        )
    policy: Policy = acting.policy(greedy=greedy, seed=seed)
    return policy


def _robot(base: object) -> Step:
    motion = base.motion  # type: ignore[attr-defined]
    k = base.heading_index  # type: ignore[attr-defined]
    x, y = base.position  # type: ignore[attr-defined]
    y_sign = base.dynamics.y_sign  # type: ignore[attr-defined]
    return Step(float(x), float(y), float(motion.cos[k]), float(y_sign * motion.sin[k]), False)


def evaluate(
    args: Args,
    acting: Any,
    *,
    episodes: int = 20,
    seed: int = 0,
    random_start: bool = False,
    max_episode_steps: int | None = None,
    sample: bool = False,
) -> Evaluation:
    """Run greedy episodes of a learner (or an actor-critic network) on the env of ``args``.

    Args:
        args: the run's settings (environment, goals, episode limit).
        acting: the learner of :func:`load_run` (anything with ``policy(greedy, seed)``) or
            an :class:`~ldlf.rl.agents.networks.ActorCritic`.
        episodes: how many (>= 1).
        seed: episode ``i`` is reset with ``seed + i``.
        random_start: start each episode on a random empty cell with a random heading.
        max_episode_steps: the episode limit (default: the run's).
        sample: act as in training (sampled, or ε-greedy), seeded with ``seed``, instead of
            greedily.

    Raises:
        ConfigError: ``episodes`` < 1, or a seed out of ``[0, SEED_MAX]``.
    """
    if episodes < 1:
        raise ConfigError(f"expected episodes >= 1, actually: {episodes}")
    check_seed(seed)
    if max_episode_steps is not None:
        args = replace(args, max_episode_steps=max_episode_steps)
    policy = policy_of(acting, greedy=not sample, seed=seed)
    envs = SyncVectorEnv([env_factory(args)])
    base = envs.envs[0].unwrapped
    drawn = all(hasattr(base, a) for a in ("motion", "heading_index", "position", "dynamics"))
    trajectory: list[Step] = []

    def watch(first: int, _: VectorEnv, actions: np.ndarray | None) -> None:
        if first != 0 or not drawn:
            return
        step = _robot(base)
        if actions is not None:
            beep = int(base.dynamics.beep_action)  # type: ignore[attr-defined]
            step = replace(step, beep=int(actions[0]) == beep)
        trajectory.append(step)

    options = {"random_start": True} if random_start else None
    try:
        ev = run_episodes(
            policy,
            envs,
            episodes,
            seed=seed,
            max_steps=args.max_episode_steps,
            options=options,
            watch=watch,
        )
    finally:
        envs.close()
    # the watcher saw the steps of the first chunk, which is the first episode alone
    return Evaluation(ev.episodes, tuple(trajectory[: ev.episodes[0].length + 1]))


def draw_trajectory(
    args: Args, trajectory: tuple[Step, ...], path: str | Path, *, cell_pixels: int = 24
) -> None:
    """Draw ``trajectory`` on the run's map: a ``.png`` still or an animated ``.gif``.

    The still shows the whole path and the beeps under the robot's last position; the GIF
    one frame per step, each with the path so far.

    Raises:
        ConfigError: another file extension, or an empty trajectory.
    """
    out = Path(path)
    kind = out.suffix.lower()
    if kind not in (".png", ".gif"):
        raise ConfigError(f"expected a .png or .gif file to render to, actually: {out.name}")
    if not trajectory:
        raise ConfigError("expected a trajectory of at least one position")
    make_goals(args)  # the same checks as training (the goal's colours are the map's)
    goals_map = resolve_map(args.map)
    p = frame_cell_pixels(goals_map, cell_pixels)
    background = map_image(goals_map, p)

    def frame(upto: int) -> np.ndarray:
        seen = trajectory[: upto + 1]
        now = seen[-1]
        return render_rgb(
            goals_map,
            now.x,
            now.y,
            now.hx,
            now.hy,
            p,
            trail=[(s.x, s.y) for s in seen],
            marks=[(s.x, s.y) for s in seen if s.beep],
            background=background,
        )

    if kind == ".png":
        write_png(out, frame(len(trajectory) - 1))
    else:
        write_gif(out, [frame(i) for i in range(len(trajectory))])
