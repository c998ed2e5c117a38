"""A pure-past reward in the office world: pay on every office visit with fresh coffee.

The goal ``office & Y(!office S coffee)`` (``examples/office/past_coffee.ltlf``) is PPLTL:
it is read at the current step, so the product-MDP wrapper with ``reward_on="accepting"``
pays on every step where it holds.  A scripted agent walks coffee -> office -> out and back
in -> the other coffee -> office along shortest paths (avoiding decorations); the script prints
the steps that paid and checks each step's reward against ``ldlf.evaluate`` on the labels
seen so far.  The episode never ends on the goal (``terminate_on="never"``): a past goal
has no "done" state.

Run: ``python examples/office/past_goal.py``.
"""

from __future__ import annotations

from collections import deque
from pathlib import Path

import ldlf
from ldlf.rl import TemporalGoalWrapper
from ldlf.rl.envs import OfficeLabeler, OfficeWorld
from ldlf.rl.envs.office import OFFICE_OBJECTS, WIDTH, office_moves

GOALS = Path(__file__).with_name("past_coffee.ltlf")
#: coffee, office (paid), one step out and back in (no coffee since: not paid), the other
#: coffee machine, office (paid)
ROUTE = [(3, 6), (4, 4), (4, 3), (4, 4), (8, 2), (4, 4)]


def shortest_path(start: tuple[int, int], goal: tuple[int, int]) -> list[int]:
    """Actions of a shortest walk that steps on no decoration (breadth-first)."""
    moves = office_moves()
    blocked = {y * WIDTH + x for (x, y), atom in OFFICE_OBJECTS.items() if atom == "decoration"}
    s, g = start[1] * WIDTH + start[0], goal[1] * WIDTH + goal[0]
    parent: dict[int, tuple[int, int] | None] = {s: None}
    todo = deque([s])
    while todo:
        c = todo.popleft()
        if c == g:
            actions: list[int] = []
            while parent[c] is not None:
                c, a = parent[c]  # type: ignore[misc]
                actions.append(a)
            return actions[::-1]
        for a in range(4):
            n = int(moves[c, a])
            if n not in parent and n not in blocked:
                parent[n] = (c, a)
                todo.append(n)
    raise ValueError(f"no path from {start} to {goal}")


def run() -> list[tuple[int, tuple[int, int], float]]:
    """Walk the route; return (step, cell, reward) for every step, checked against evaluate."""
    base = OfficeWorld()
    env = TemporalGoalWrapper(
        base, str(GOALS), OfficeLabeler(), reward_on="accepting", terminate_on="never"
    )
    goal = ldlf.load_spec(GOALS)[0].formula
    _, info = env.reset(seed=0)
    labels = [OfficeLabeler()(None, {"object": None})]  # the start cell has no object
    out = []
    cell, step = base.cell, 0
    for target in ROUTE:
        for a in shortest_path(cell, target):
            _, reward, terminated, truncated, info = env.step(a)
            step += 1
            cell = base.cell
            atom = OFFICE_OBJECTS.get(cell)
            labels.append(set() if atom is None else {atom})
            expected = 1.0 if ldlf.evaluate(goal, labels) else 0.0
            if reward != expected or terminated or truncated:
                raise AssertionError(f"step {step}: reward {reward}, evaluate says {expected}")
            out.append((step, cell, reward))
    return out


def main() -> None:
    """Print the steps that paid."""
    steps = run()
    office_visits = [s for s in steps if OFFICE_OBJECTS.get(s[1]) == "office"]
    print(f"{len(steps)} steps, {len(office_visits)} steps on the office cell")
    for step, cell, reward in office_visits:
        print(f"  step {step:3d} at {cell}: reward {reward}")
    print(f"total reward {sum(r for *_, r in steps)} (every step agreed with ldlf.evaluate)")


if __name__ == "__main__":
    main()
