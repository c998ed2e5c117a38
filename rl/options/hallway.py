"""Hallway options of Sutton, Precup & Singh (1999) for room-structured grid maps.

Each room has one option per adjacent hallway.  Its policy follows a shortest path (over
intended moves) to the target hallway; ``beta`` is 0 inside the room and 1 everywhere
else, in particular at the target hallway.  As in the paper, the initiation set is the
room plus the room's other hallways (so that options are also available in hallway
states); pass ``include_entry_hallways=False`` to restrict it to the room's cells.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from ldlf.rl.options.grid import GridLayout
from ldlf.rl.options.option import Option

__all__ = ["shortest_path_policy", "hallway_options"]


def shortest_path_policy(
    layout: GridLayout, target: int, region: frozenset[int] | set[int]
) -> np.ndarray:
    """Deterministic policy moving along shortest paths to ``target`` inside ``region``.

    Args:
        layout: The grid.
        target: Target state.
        region: States the path may use (the target is added automatically).

    Returns:
        A one-hot ``[S, A]`` policy; states that cannot reach the target inside the region
        get the uniform distribution.
    """
    table = layout.neighbour_table()
    allowed = set(region) | {target}
    distance = {target: 0}
    queue = deque([target])
    reverse: dict[int, list[int]] = {}
    for s in allowed:
        for a in range(table.shape[1]):
            t = int(table[s, a])
            if t != s and t in allowed:
                reverse.setdefault(t, []).append(s)
    while queue:
        x = queue.popleft()
        for y in reverse.get(x, []):
            if y not in distance:
                distance[y] = distance[x] + 1
                queue.append(y)
    num_actions = table.shape[1]
    policy = np.full((layout.num_states, num_actions), 1.0 / num_actions)
    for s, d in distance.items():
        if s == target:
            continue
        best = min(
            (a for a in range(num_actions) if int(table[s, a]) in distance),
            key=lambda a: (distance[int(table[s, a])], a),
        )
        if distance[int(table[s, best])] != d - 1:
            raise RuntimeError("shortest-path search is inconsistent")
        policy[s] = 0.0
        policy[s, best] = 1.0
    return policy


def hallway_options(layout: GridLayout, *, include_entry_hallways: bool = True) -> list[Option]:
    """The hallway options of every room (8 in the four-rooms map).

    Args:
        layout: A map whose rooms are separated by hallway cells.
        include_entry_hallways: Whether a room's non-target hallways belong to the
            initiation set (as in Sutton et al. 1999).

    Returns:
        Options ordered by room, then by target hallway state; named
        ``"room<i>->(<x>,<y>)"``.

    Raises:
        ValueError: If the map has no rooms with hallways.
    """
    options: list[Option] = []
    n = layout.num_states
    for i, room in enumerate(layout.rooms()):
        halls = layout.room_hallways(room)
        for target in halls:
            start = set(room)
            if include_entry_hallways:
                start |= {h for h in halls if h != target}
            initiation = np.zeros(n, dtype=bool)
            initiation[list(start)] = True
            beta = np.ones(n)
            beta[list(room)] = 0.0
            policy = shortest_path_policy(layout, target, start)
            cell = layout.cells[target]
            options.append(Option(initiation, policy, beta, name=f"room{i}->({cell[0]},{cell[1]})"))
    if not options:
        raise ValueError("expected a map with rooms joined by hallways, actually: no hallways")
    return options
