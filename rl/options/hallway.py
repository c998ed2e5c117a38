"""Hallway options of Sutton, Precup & Singh (1999) for room-structured grid maps.

Each room has one option per adjacent hallway.  Its policy follows a shortest path (over
intended moves) to the target hallway; ``beta`` is 0 inside the room and 1 everywhere
else, in particular at the target hallway.  As in the paper, the initiation set is the
room plus the room's other hallways (so that options are also available in hallway
states); pass ``include_entry_hallways=False`` to restrict it to the room's cells.

Where several moves shorten the path equally, the paper takes the one "minimizing the
chance of stumbling into the other hallway" (tie-break ``"avoid_other_hallway"``, the
default): among the shortest-path moves of a cell, the one with the least probability of
the option ending in a hallway other than its target, under the slippery dynamics and the
option's own choices elsewhere (a fixed point, solved by value iteration over the
shortest-path moves only); remaining ties go to the lowest-numbered move.  The variant
``"lowest_action"`` takes the lowest-numbered shortest-path move (up, down, left, right)
everywhere: in four-rooms it differs from the paper's rule in 5-12 cells per option and
ends in the wrong hallway up to 2.6 times as often (room 0 to hallway (2, 6), mean over the
room: 0.0224 against 0.0086).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Collection
from typing import Literal, TypeAlias

import numpy as np

from ldlf.rl.envs.four_rooms import grid_transition_model
from ldlf.rl.envs.grid import GridLayout
from ldlf.rl.options.option import Option

__all__ = [
    "TIE_BREAKS",
    "TieBreak",
    "hallway_options",
    "shortest_path_policy",
    "stumble_probabilities",
]

#: how a hallway option chooses among equally short moves
TieBreak: TypeAlias = Literal["avoid_other_hallway", "lowest_action"]
TIE_BREAKS: tuple[TieBreak, ...] = ("avoid_other_hallway", "lowest_action")

# value iteration of the stumbling probability stops at this change (probabilities)
_STUMBLE_TOLERANCE = 1e-13
_STUMBLE_MAX_SWEEPS = 100_000


def _distances(table: np.ndarray, target: int, allowed: set[int]) -> dict[int, int]:
    """Shortest numbers of intended moves to ``target`` through ``allowed``."""
    reverse: dict[int, list[int]] = {}
    for s in allowed:
        for a in range(table.shape[1]):
            t = int(table[s, a])
            if t != s and t in allowed:
                reverse.setdefault(t, []).append(s)
    distance = {target: 0}
    queue = deque([target])
    while queue:
        x = queue.popleft()
        for y in reverse.get(x, []):
            if y not in distance:
                distance[y] = distance[x] + 1
                queue.append(y)
    return distance


def _shortest_moves(table: np.ndarray, distance: dict[int, int]) -> dict[int, list[int]]:
    """For every cell but the target, its moves that shorten the path by one (in order)."""
    moves = {}
    for s, d in distance.items():
        if d == 0:
            continue
        best = [a for a in range(table.shape[1]) if distance.get(int(table[s, a])) == d - 1]
        if not best:
            raise RuntimeError("shortest-path search is inconsistent")
        moves[s] = best
    return moves


def stumble_probabilities(
    transitions: np.ndarray,
    policy: np.ndarray,
    region: Collection[int],
    avoid: Collection[int],
) -> np.ndarray:
    """Probability that a policy run inside ``region`` leaves it into ``avoid``.

    The run starts in a state, follows ``policy`` while it is in ``region`` and stops on
    entering any state outside it (undiscounted absorption probabilities).

    Args:
        transitions: ``P[s, a, s']``.
        policy: ``pi[s, a]``.
        region: States where the run continues (``avoid`` states in it count as left).
        avoid: States whose entry is counted.

    Returns:
        ``W[s]``: for a start ``s`` in ``region``, the probability of stopping in ``avoid``
        (the first move is taken even when ``s`` is in ``avoid``); for other states, 1 in
        ``avoid`` and 0 elsewhere.
    """
    p_pi = np.einsum("sa,sat->st", np.asarray(policy, dtype=float), transitions)
    inside = np.zeros(p_pi.shape[0], dtype=bool)
    inside[list(region)] = True
    bad = np.zeros(p_pi.shape[0])
    bad[list(avoid)] = 1.0
    stop = np.where(inside, 0.0, 1.0)
    stop[list(avoid)] = 1.0
    # W = P_pi (stop * bad + (1 - stop) * W): a linear system over the region
    cont = p_pi * (1.0 - stop)[None, :]
    first = p_pi @ (stop * bad)
    idx = np.flatnonzero(inside)
    system = np.eye(idx.size) - cont[np.ix_(idx, idx)]
    out = bad.copy()
    out[idx] = np.linalg.solve(system, first[idx])
    return out


def _avoiding_choice(
    transitions: np.ndarray,
    moves: dict[int, list[int]],
    avoid: set[int],
) -> dict[int, int]:
    """Per cell, the shortest-path move least likely to end in ``avoid`` (then lowest)."""
    num_states = transitions.shape[0]
    cells = sorted(moves)
    stop_value = np.zeros(num_states)
    stop_value[list(avoid)] = 1.0
    acting = np.zeros(num_states, dtype=bool)
    acting[cells] = True
    acting[list(avoid)] = False
    w = stop_value.copy()
    for _ in range(_STUMBLE_MAX_SWEEPS):
        nxt = np.where(acting, 0.0, stop_value)
        for s in cells:
            if acting[s]:
                nxt[s] = min(float(transitions[s, a] @ w) for a in moves[s])
        change = float(np.abs(nxt - w).max())
        w = nxt
        if change < _STUMBLE_TOLERANCE:
            break
    choice = {}
    for s in cells:
        values = [float(transitions[s, a] @ w) for a in moves[s]]
        least = min(values)
        choice[s] = next(a for a, v in zip(moves[s], values, strict=True) if v <= least + 1e-12)
    return choice


def shortest_path_policy(
    layout: GridLayout,
    target: int,
    region: frozenset[int] | set[int],
    *,
    avoid: Collection[int] = (),
    transitions: np.ndarray | None = None,
) -> np.ndarray:
    """Deterministic policy moving along shortest paths to ``target`` inside ``region``.

    Args:
        layout: The grid.
        target: Target state.
        region: States the path may use (the target is added automatically).
        avoid: States to stay away from: among equally short moves, take the one least
            likely to end the run in one of them (entering one ends the run); ties, and
            every choice when ``avoid`` is empty, go to the lowest-numbered move.
        transitions: ``P[s, a, s']`` used to weigh the moves against ``avoid``; the
            slippery four-rooms dynamics (moves succeed w.p. 2/3) by default.

    Returns:
        A one-hot ``[S, A]`` policy; states that cannot reach the target inside the region
        get the uniform distribution.
    """
    table = layout.neighbour_table()
    allowed = set(region) | {target}
    moves = _shortest_moves(table, _distances(table, target, allowed))
    num_actions = table.shape[1]
    avoided = set(avoid) - {target}
    if avoided:
        p = grid_transition_model(layout, 2.0 / 3.0) if transitions is None else transitions
        expected = (layout.num_states, num_actions, layout.num_states)
        if p.shape != expected:
            raise ValueError(f"expected transitions of shape {expected}, actually: {p.shape}")
        choice = _avoiding_choice(p, moves, avoided)
    else:
        choice = {s: best[0] for s, best in moves.items()}
    policy = np.full((layout.num_states, num_actions), 1.0 / num_actions)
    for s, a in choice.items():
        policy[s] = 0.0
        policy[s, a] = 1.0
    return policy


def hallway_options(
    layout: GridLayout,
    *,
    include_entry_hallways: bool = True,
    tie_break: TieBreak = "avoid_other_hallway",
    transitions: np.ndarray | None = None,
) -> list[Option]:
    """The hallway options of every room (8 in the four-rooms map).

    Args:
        layout: A map whose rooms are separated by hallway cells.
        include_entry_hallways: Whether a room's non-target hallways belong to the
            initiation set (as in Sutton et al. 1999).
        tie_break: ``"avoid_other_hallway"`` (the paper's rule) or ``"lowest_action"``
            (see the module docstring).
        transitions: ``P[s, a, s']`` for the paper's rule; the slippery four-rooms
            dynamics (moves succeed w.p. 2/3) by default.

    Returns:
        Options ordered by room, then by target hallway state; named
        ``"room<i>->(<x>,<y>)"``.

    Raises:
        ValueError: If the map has no rooms with hallways, or ``tie_break`` is unknown.

    Example:
        >>> from ldlf.rl.envs.four_rooms import FOUR_ROOMS_MAP
        >>> from ldlf.rl.envs.grid import parse_grid
        >>> layout = parse_grid(FOUR_ROOMS_MAP)
        >>> paper = hallway_options(layout)
        >>> lowest = hallway_options(layout, tie_break="lowest_action")
        >>> s = layout.state_of((5, 1))  # room 0, heading for the hallway (2, 6)
        >>> int(paper[1].action_probabilities(s).argmax()), paper[1].name  # left, away
        (2, 'room0->(2,6)')
        >>> int(lowest[1].action_probabilities(s).argmax())  # down, along the other hallway
        1
    """
    if tie_break not in TIE_BREAKS:
        raise ValueError(f"expected tie_break one of {TIE_BREAKS}, actually: {tie_break!r}")
    options: list[Option] = []
    n = layout.num_states
    for i, room in enumerate(layout.rooms()):
        halls = layout.room_hallways(room)
        for target in halls:
            others = {h for h in halls if h != target}
            start = set(room)
            if include_entry_hallways:
                start |= others
            initiation = np.zeros(n, dtype=bool)
            initiation[list(start)] = True
            beta = np.ones(n)
            beta[list(room)] = 0.0
            avoid = others if tie_break == "avoid_other_hallway" else set()
            policy = shortest_path_policy(
                layout, target, start, avoid=avoid, transitions=transitions
            )
            cell = layout.cells[target]
            options.append(Option(initiation, policy, beta, name=f"room{i}->({cell[0]},{cell[1]})"))
    if not options:
        raise ValueError("expected a map with rooms joined by hallways, actually: no hallways")
    return options
