"""The office world: map, moves, labels, the batched version and the papers' tasks."""

from __future__ import annotations

from collections import deque

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from ldlf.rl import TemporalGoalWrapper, VectorTemporalGoalWrapper
from ldlf.rl.envs import (
    OFFICE_ATOMS,
    OFFICE_ENV_ID,
    OfficeLabeler,
    OfficeVectorEnv,
    OfficeWorld,
)
from ldlf.rl.envs.office import OFFICE_OBJECTS, office_moves
from ldlf.rl.labelers import IndexLabeler

TASKS = ["coffee", "mail", "coffee_and_mail", "patrol"]
UP, RIGHT, DOWN, LEFT = range(4)


def cell(x: int, y: int) -> int:
    return y * 12 + x


def test_walls_and_doors() -> None:
    t = office_moves()
    assert t[cell(2, 1), RIGHT] == cell(3, 1)  # door between the two bottom-left rooms
    assert t[cell(2, 0), RIGHT] == cell(2, 0)  # wall beside it
    assert t[cell(1, 2), UP] == cell(1, 3)  # door up from room a
    assert t[cell(4, 2), UP] == cell(4, 2)  # no door up from the bottom middle room
    assert t[cell(4, 5), UP] == cell(4, 6)  # the upper row of doors
    assert t[cell(0, 0), LEFT] == cell(0, 0) and t[cell(11, 8), UP] == cell(11, 8)
    # every move is reversible: the walls are symmetric
    for c in range(108):
        for a, back in ((UP, DOWN), (RIGHT, LEFT)):
            d = t[c, a]
            assert d == c or t[d, back] == c


def test_every_cell_is_reachable_and_labelled_cells_are_the_papers() -> None:
    t = office_moves()
    seen, todo = {cell(2, 1)}, deque([cell(2, 1)])
    while todo:
        c = todo.popleft()
        for d in t[c]:
            if int(d) not in seen:
                seen.add(int(d))
                todo.append(int(d))
    assert len(seen) == 108
    assert sorted(OFFICE_OBJECTS.values()).count("decoration") == 6
    assert sorted(OFFICE_OBJECTS.values()).count("coffee") == 2


def test_single_env_api_and_registration() -> None:
    check_env(OfficeWorld(), skip_render_check=True)
    env = gym.make(OFFICE_ENV_ID, disable_env_checker=True)
    obs, info = env.reset(seed=0)
    assert obs.tolist() == [2.0, 1.0] and info == {"object": None}
    for _ in range(999):
        *_, trunc, _ = env.step(UP)
        assert not trunc
    assert env.step(UP)[3]  # the 1000-step limit
    with pytest.raises(ValueError, match="expected an action in 0..3"):
        OfficeWorld().step(4)


def test_vector_env_matches_the_single_env() -> None:
    rng = np.random.default_rng(0)
    n = 5
    venv = OfficeVectorEnv(n, max_episode_steps=30)
    singles = [gym.make(OFFICE_ENV_ID, max_episode_steps=30) for _ in range(n)]
    venv.reset(seed=0)
    for e in singles:
        e.reset(seed=0)
    pending = np.zeros(n, dtype=bool)
    for _ in range(100):
        acts = rng.integers(0, 4, size=n)
        vobs, _, _, vtrunc, vinfo = venv.step(acts)
        for i, e in enumerate(singles):
            if pending[i]:
                o, inf = e.reset()
                tr = False
            else:
                o, _, _, tr, inf = e.step(int(acts[i]))
            assert vobs[i].tolist() == o.tolist()
            k = int(vinfo["object_index"][i])
            assert (None if k < 0 else OFFICE_ATOMS[k]) == inf["object"]
            assert bool(vtrunc[i]) == tr
        pending = vtrunc


def run(env: TemporalGoalWrapper, actions: list[int]) -> tuple[float, bool, bool]:
    env.reset(seed=0)
    total, term, trunc = 0.0, False, False
    for a in actions:
        _, r, term, trunc, info = env.step(a)
        total += float(r)
        if term or trunc:
            break
    return total, term, bool(info["satisfied"].all())


def shortest_solution(goal_file: str) -> list[int]:
    """Breadth-first search over (cell, automaton state) in the wrapper's own product."""
    from ldlf.rl.counterfactual import Counterfactual

    venv = VectorTemporalGoalWrapper(
        OfficeVectorEnv(1), goal_file, IndexLabeler("object_index", OFFICE_ATOMS)
    )
    cf = Counterfactual.for_wrapper(venv)
    t = office_moves()
    index = np.full(108, len(OFFICE_ATOMS), dtype=np.int64)  # the "none" column
    for (x, y), atom in OFFICE_OBJECTS.items():
        index[cell(x, y)] = OFFICE_ATOMS.index(atom)
    start = (cell(2, 1), int(cf.next[0, len(OFFICE_ATOMS)]))
    parent: dict[tuple[int, int], tuple[tuple[int, int], int] | None] = {start: None}
    todo = deque([start])
    while todo:
        node = todo.popleft()
        c, q = node
        for a, d in enumerate(t[c].tolist()):
            col = index[d]
            if cf.terminated[q, col]:
                if cf.rewards[q, col] > 0:
                    actions = [a]
                    while parent[node] is not None:
                        node, act = parent[node]  # type: ignore[misc]
                        actions.append(act)
                    return actions[::-1]
                continue
            nxt = (d, int(cf.next[q, col]))
            if nxt not in parent:
                parent[nxt] = (node, a)
                todo.append(nxt)
    raise AssertionError("no solution")


@pytest.mark.parametrize("task", TASKS)
def test_every_task_is_solved_by_its_shortest_plan_through_the_wrapper(task: str) -> None:
    goal_file = f"examples/office/{task}.ltlf"
    plan = shortest_solution(goal_file)
    env = TemporalGoalWrapper(OfficeWorld(), goal_file, OfficeLabeler())
    ret, term, ok = run(env, plan)
    assert (ret, term, ok) == (1.0, True, True)
    assert run(env, plan[:-1]) == (0.0, False, False)  # the last step completes it
    assert 5 < len(plan) < 60


def test_decorations_end_every_task_without_reward() -> None:
    for task in TASKS:
        env = TemporalGoalWrapper(OfficeWorld(), f"examples/office/{task}.ltlf", OfficeLabeler())
        assert run(env, [RIGHT, RIGHT]) == (0.0, True, False)  # (4, 1) is a decoration


def test_coffee_before_the_office_is_required() -> None:
    env = TemporalGoalWrapper(OfficeWorld(), "examples/office/coffee.ltlf", OfficeLabeler())
    mail_plan = shortest_solution("examples/office/mail.ltlf")  # mail, then the office
    ret, term, ok = run(env, mail_plan)
    assert (ret, ok) == (0.0, False)


def test_docstring_examples() -> None:
    import doctest

    import ldlf.rl.envs.office as module

    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
