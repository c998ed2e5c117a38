"""SapientinoCase as a product MDP: a scripted solution step by step, then a random policy.

The environment is wrapped with :class:`ldlf.rl.TemporalGoalWrapper` and two goals: the map's
order goal (:func:`ldlf.rl.envs.order_formula`, reward 1) and ``F <first colour>`` (reward 0.1),
which, under the default ``reward_on="accepting"``, pays 0.1 at every step after the first
colour's beep -- ``info["goal_rewards"]`` shows each goal's share.  The episode ends when both
goals are decided (accepting or lost).  The script prints

1. the scripted episode (breadth-first plan, as in ``render_map.py``): per step the action,
   the label, the automaton states, the per-goal rewards and the reward;
2. for ``--episodes`` seeded uniformly random episodes (400 steps at most): how many ended
   in the goal, in the sink, or by the step limit, and the mean return.

Usage::

    python examples/sapientino/wrapped_episode.py [--map examples/maps/two_colors.txt]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from gymnasium.wrappers import TimeLimit

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]

from render_map import BEEP, plan_to  # noqa: E402

from ldlf import to_str  # noqa: E402
from ldlf.rl import TemporalGoalWrapper  # noqa: E402
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler  # noqa: E402

NAMES = ["left", "right", "forward", "noop", "beep"]


def make(map_file: Path, limit: int | None = None) -> TemporalGoalWrapper:
    """The wrapped environment: the order goal (reward 1), and ``F first-colour`` (0.1)."""
    base = SapientinoCase(map_file)
    goals = [(base.goal_formula, 1.0), (f"F {base.colors[0]}", 0.1)]
    env = base if limit is None else TimeLimit(base, max_episode_steps=limit)
    return TemporalGoalWrapper(env, goals, SapientinoLabeler())


def scripted_episode(map_file: Path) -> None:
    """Plan on a copy of the raw env, replay the plan through the wrapper and print it."""
    planner = SapientinoCase(map_file)
    planner.reset(seed=0)
    actions: list[int] = []
    for color in planner.colors:
        index = planner.map.color_of(color)
        cells = {
            (int(c), int(r)) for r, c in zip(*np.nonzero(planner.map.cells == index), strict=True)
        }
        for a in [*plan_to(planner, cells), BEEP]:
            planner.step(a)
            actions.append(a)
    env = make(map_file)
    obs, info = env.reset(seed=0)
    for g in env.goals:
        print(f"goal {g.name} @ {g.reward}: {to_str(g.formula)}")
    print(f"automata: {env.observation_space['automata']}, after reset: {obs['automata'].tolist()}")
    print(f"{'t':>3} {'action':>8} {'label':>8} {'automata':>9} {'goal_rewards':>13} {'reward':>6}")
    total = 0.0
    for t, a in enumerate(actions, start=1):
        obs, reward, terminated, truncated, info = env.step(a)
        total += float(reward)
        label = info["beep_color"] or ""
        print(
            f"{t:>3} {NAMES[a]:>8} {label:>8} {str(obs['automata'].tolist()):>9} "
            f"{str(info['goal_rewards'].tolist()):>13} {float(reward):>6.2f}"
        )
        if terminated or truncated:
            break
    print(f"terminated={terminated} after {t} steps, return {total:.2f}\n")


def random_episodes(map_file: Path, episodes: int, seed: int) -> None:
    """Outcome counts and mean return of a seeded uniformly random policy."""
    env = make(map_file, limit=400)
    env.action_space.seed(seed)
    order = env.dfas[0]
    outcomes = {"goal": 0, "sink": 0, "step limit": 0}
    returns = []
    for e in range(episodes):
        env.reset(seed=seed + e)
        ret, done = 0.0, False
        while not done:
            _, r, terminated, truncated, _ = env.step(env.action_space.sample())
            ret += float(r)
            done = terminated or truncated
        q = env.automaton_states[0]
        outcomes[
            "goal" if q in order.accepting else "sink" if q in order.sinks else "step limit"
        ] += 1
        returns.append(ret)
    print(f"{episodes} random episodes: {outcomes}, mean return {np.mean(returns):.3f}")


def main() -> None:
    """Run both parts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", type=Path, default=ROOT / "examples/maps/two_colors.txt")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    scripted_episode(args.map)
    random_episodes(args.map, args.episodes, args.seed)


if __name__ == "__main__":
    main()
