"""The episode loop of the one-run learners: options chosen, run, terminated, learned from.

:class:`~ldlf.rl.option_critic.tabular.TabularOptionCritic`, its neural variant
:class:`~ldlf.rl.option_critic.neural.TorchOptionCritic` and the primitive
:class:`~ldlf.rl.option_critic.actor_critic.TabularActorCritic` (one option that never
stops) all play an episode the same way; they differ only in how they pick options and
actions, learn from a transition and read the running option's termination.
"""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np

from ldlf.rl.tabular.records import TabularEpisode

__all__ = ["play_episode"]

#: ``(s, o, a, r, s', terminated) -> beta_o(s')`` after learning from the transition, or
#: ``None`` for a learner whose option never stops
Transition = Callable[[int, int, int, float, int, bool], "float | None"]


def play_episode(
    env: gym.Env,
    rng: np.random.Generator,
    gamma: float,
    *,
    first_option: Callable[[int], int],
    act: Callable[[int, int], int],
    transition: Transition,
    next_option: Callable[[int], int],
    seed: int | None = None,
    max_steps: int = 100_000,
) -> TabularEpisode:
    """Plays one episode with call-and-return options, learning online.

    After every step the running option ``o`` stops in ``s'`` with the probability
    ``transition`` returns (one uniform draw of ``rng``; none when it returns ``None``),
    unless the episode is over; then ``next_option(s')`` picks the next one.

    Args:
        env: Gymnasium env with integer observations (e.g. ``FourRoomsEnv``).
        rng: The learner's generator (termination draws).
        gamma: Discount of the reported return.
        first_option: The option of the first state.
        act: ``(s, o) -> a``.
        transition: Learns from ``(s, o, a, r, s', terminated)``; see :data:`Transition`.
        next_option: The option after a termination in ``s'``.
        seed: Passed to ``env.reset``.
        max_steps: Hard cap on primitive steps (the env may truncate earlier).

    Returns:
        The :class:`~ldlf.rl.tabular.records.TabularEpisode`.

    Example:
        >>> from ldlf.rl.envs import FourRoomsEnv
        >>> env = FourRoomsEnv(max_episode_steps=5)
        >>> rng = np.random.default_rng(0)
        >>> episode = play_episode(
        ...     env, rng, 0.9, first_option=lambda s: 0, act=lambda s, o: 0,
        ...     transition=lambda s, o, a, r, s2, t: None, next_option=lambda s: 0, seed=0,
        ... )
        >>> episode.steps, episode.durations
        (5, (5,))
    """
    state, _ = env.reset(seed=seed)
    state = int(state)
    option = first_option(state)
    durations: list[int] = []
    length = steps = 0
    total, ret, discount = 0.0, 0.0, 1.0
    terminated = False
    while steps < max_steps:
        action = act(state, option)
        nxt, reward, terminated, truncated, _ = env.step(action)
        nxt = int(nxt)
        stop = transition(state, option, action, float(reward), nxt, bool(terminated))
        steps += 1
        length += 1
        total += float(reward)
        ret += discount * float(reward)
        discount *= gamma
        if terminated or truncated:
            break
        if stop is not None and rng.random() < stop:
            durations.append(length)
            length = 0
            option = next_option(nxt)
        state = nxt
    durations.append(length)
    return TabularEpisode(steps, total, ret, bool(terminated), tuple(durations))
