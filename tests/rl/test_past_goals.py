"""Pure-past goals in the product-MDP wrapper: with ``reward_on="accepting"`` a PPLTL goal
pays on every step where it holds at that step (``ldlf.evaluate`` on the labels so far)."""

from __future__ import annotations

import os
import subprocess
import sys
from collections import deque
from pathlib import Path

import numpy as np
import pytest

import ldlf
from ldlf.rl import TemporalGoalWrapper
from ldlf.rl.envs import OfficeLabeler, OfficeWorld
from ldlf.rl.envs.office import OFFICE_OBJECTS, OFFICE_START, WIDTH, office_moves

ROOT = Path(__file__).resolve().parents[2]
PAST_GOALS = [
    ("office & Y(!office S coffee)", 1.0),
    ("coffee & !Y O coffee", 0.5),  # the first coffee only
    ("H !decoration & O mail", 0.25),  # mail fetched, never a decoration so far
]


def walk(rng: np.random.Generator, visits: int) -> list[int]:
    """Actions of shortest walks to ``visits`` random cells of interest, from the start."""
    moves = office_moves()
    # the office twice as likely, and a decoration (the walks also cross others)
    targets = [(3, 6), (8, 2), (4, 4), (4, 4), (7, 4), (4, 3), (4, 1)]
    cells = [y * WIDTH + x for (x, y) in targets]
    here, actions = OFFICE_START[1] * WIDTH + OFFICE_START[0], []
    for _ in range(visits):
        goal = cells[int(rng.integers(len(cells)))]
        parent: dict[int, tuple[int, int] | None] = {here: None}
        todo = deque([here])
        while goal not in parent:
            c = todo.popleft()
            for a in range(4):
                n = int(moves[c, a])
                if n not in parent:
                    parent[n] = (c, a)
                    todo.append(n)
        path, c = [], goal
        while parent[c] is not None:
            c, a = parent[c]  # type: ignore[misc]
            path.append(a)
        actions += path[::-1]
        here = goal
    return actions


@pytest.mark.parametrize("reward_on", ["accepting", "enter"])
def test_past_goal_rewards_follow_evaluate_on_a_random_walk(reward_on: str) -> None:
    rng = np.random.default_rng(7)
    base = OfficeWorld()
    env = TemporalGoalWrapper(
        base, PAST_GOALS, OfficeLabeler(), reward_on=reward_on, terminate_on="never"
    )
    env.reset(seed=7)
    labels: list[set[str]] = [set()]  # the start cell has no object
    previous = [False] * len(PAST_GOALS)
    paid_steps = 0
    for action in walk(rng, 24):
        _, _, terminated, truncated, info = env.step(action)
        assert not terminated and not truncated
        atom = OFFICE_OBJECTS.get(base.cell)
        labels.append(set() if atom is None else {atom})
        for i, (text, r) in enumerate(PAST_GOALS):
            now = ldlf.evaluate(text, labels)
            pays = now if reward_on == "accepting" else now and not previous[i]
            assert info["goal_rewards"][i] == (r if pays else 0.0), (text, len(labels))
            assert bool(info["satisfied"][i]) is now
            previous[i] = now
            paid_steps += pays
    assert paid_steps >= 3  # the walk meets the goals


def test_example_script_runs() -> None:
    out = subprocess.run(
        [sys.executable, "examples/office/past_goal.py"],
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    ).stdout
    assert "step  15 at (4, 4): reward 1.0" in out
    assert "step  17 at (4, 4): reward 0.0" in out
    assert "total reward 2.0 (every step agreed with ldlf.evaluate)" in out
