"""The four-rooms gridworld of Sutton, Precup & Singh (1999) as a gymnasium environment.

Moves succeed in the intended direction with probability ``success_probability`` (2/3 by
default) and otherwise go in one of the other three directions uniformly; moving into a
wall leaves the agent in place.  Bacon, Harb & Precup (2017) slip differently: a failed
move "transitions randomly to one of the empty adjacent cells" (``slip="empty_neighbour"``;
the intended cell is one of them when it is free).  Entering the goal gives
``goal_reward`` and ends the episode; every other transition gives ``step_reward``.  The
same dynamics are exposed as an exact :class:`~ldlf.rl.tabular.mdp.TabularMDP` for planning.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, TypeAlias

import numpy as np

from ldlf.rl.envs.grid import MOVES, Cell, GridLayout, parse_grid
from ldlf.rl.envs.maps import SapientinoMap
from ldlf.rl.tabular.env import TabularEnv
from ldlf.rl.tabular.mdp import TabularMDP

__all__ = [
    "FOUR_ROOMS_MAP",
    "SLIPS",
    "FourRoomsEnv",
    "Slip",
    "grid_transition_model",
    "FOUR_ROOMS_ATOMS",
    "four_rooms_atoms",
    "four_rooms_labeler",
]

#: where a failed move goes: one of the other three directions (Sutton et al. 1999), or a
#: uniformly random empty adjacent cell (Bacon et al. 2017)
Slip: TypeAlias = Literal["other_directions", "empty_neighbour"]
SLIPS: tuple[Slip, ...] = ("other_directions", "empty_neighbour")

#: The 13x13 four-rooms layout (104 free cells, 4 hallways), in the project's map format;
#: no goal and no start: pass ``goal=(x, y)`` (episodes then start uniformly at random).
FOUR_ROOMS_MAP = """\
; The four rooms of Sutton, Precup & Singh (1999, Fig. 2).
---
#############
#.....#.....#
#.....#.....#
#...........#
#.....#.....#
#.....#.....#
##.####.....#
#.....###.###
#.....#.....#
#.....#.....#
#...........#
#.....#.....#
#############
"""


def grid_transition_model(
    layout: GridLayout, success_probability: float, slip: Slip = "other_directions"
) -> np.ndarray:
    r"""Transition probabilities ``P[s, a, s']`` of the slippery grid.

    Args:
        layout: The parsed map.
        success_probability: Probability of moving in the intended direction (staying put
            if it is a wall).
        slip: Where the rest goes: split evenly over the other three directions (a wall
            leaves the agent in place), or over the cell's empty adjacent cells.

    Returns:
        The ``(S, 4, S)`` array.

    Example:
        >>> from ldlf.rl.envs.grid import parse_grid
        >>> layout = parse_grid("---\n...\n")  # a corridor of three cells
        >>> grid_transition_model(layout, 2 / 3, "empty_neighbour")[0, 3].round(3).tolist()
        [0.0, 1.0, 0.0]
        >>> grid_transition_model(layout, 2 / 3, "empty_neighbour")[1, 0].round(3).tolist()
        [0.167, 0.667, 0.167]
    """
    if not 0.0 <= success_probability <= 1.0:
        raise ValueError(f"expected success_probability in [0, 1], actually: {success_probability}")
    if slip not in SLIPS:
        raise ValueError(f"expected slip one of {SLIPS}, actually: {slip!r}")
    num_actions = len(MOVES)
    fail = 1.0 - success_probability
    table = layout.neighbour_table()
    p = np.zeros((layout.num_states, num_actions, layout.num_states))
    for s in range(layout.num_states):
        empty = sorted({int(t) for t in table[s] if int(t) != s})
        for a in range(num_actions):
            p[s, a, table[s, a]] += success_probability
            if slip == "other_directions":
                for d in range(num_actions):
                    if d != a:
                        p[s, a, table[s, d]] += fail / (num_actions - 1)
            elif empty:
                p[s, a, empty] += fail / len(empty)
            else:  # a free cell walled in on all sides cannot move at all
                p[s, a, s] += fail
    return p


class FourRoomsEnv(TabularEnv):
    """Slippery gridworld built from a text map (the four rooms by default).

    Observations are state indices (free cells in row-major order); actions are
    0 = up, 1 = down, 2 = left, 3 = right.

    Args:
        grid_map: A map in the project's format (:mod:`ldlf.rl.envs.grid`): the text, a
            :class:`~pathlib.Path` to a map file, or a parsed map.
        goal: Goal cell ``(x, y)``, overriding the map's ``goal`` cell; ``None`` keeps it.
        start: Start cell ``(x, y)``, overriding the map's start; if neither exists,
            episodes start uniformly at random in a non-goal cell.
        success_probability: Probability that a move goes where intended.
        slip: Where a failed move goes (see :func:`grid_transition_model`).
        goal_reward: Reward for entering the goal.
        step_reward: Reward of every other transition.
        gamma: Discount factor of the exposed model :attr:`mdp`.
        max_episode_steps: Truncation horizon (``None`` for none).
    """

    def __init__(
        self,
        grid_map: str | Path | SapientinoMap = FOUR_ROOMS_MAP,
        *,
        goal: Cell | None = None,
        start: Cell | None = None,
        success_probability: float = 2.0 / 3.0,
        slip: Slip = "other_directions",
        goal_reward: float = 1.0,
        step_reward: float = 0.0,
        gamma: float = 0.9,
        max_episode_steps: int | None = 1000,
    ) -> None:
        self.layout = parse_grid(grid_map)
        self.success_probability = float(success_probability)
        self.goal_reward = float(goal_reward)
        self.step_reward = float(step_reward)
        self._gamma = float(gamma)
        self.slip = slip
        self._p = grid_transition_model(self.layout, self.success_probability, slip)
        goal_cell = goal if goal is not None else self.layout.goal
        self.goal_state: int | None = None
        self.start_cell = start if start is not None else self.layout.start
        if self.start_cell is not None:
            self.layout.state_of(self.start_cell)
        mdp, start_dist = self._build(goal_cell)
        super().__init__(mdp, start_dist, max_episode_steps=max_episode_steps)

    def _build(self, goal_cell: Cell | None) -> tuple[TabularMDP, np.ndarray]:
        n = self.layout.num_states
        terminal = np.zeros(n, dtype=bool)
        rsas = np.full_like(self._p, self.step_reward)
        if goal_cell is not None:
            g = self.layout.state_of(goal_cell)
            terminal[g] = True
            rsas[:, :, g] = self.goal_reward
            self.goal_state = g
        else:
            self.goal_state = None
        mdp = TabularMDP.from_transition_rewards(self._p, rsas, self._gamma, terminal)
        if self.start_cell is not None:
            start = np.zeros(n)
            s0 = self.layout.state_of(self.start_cell)
            if terminal[s0]:
                raise ValueError(
                    f"expected a start cell other than the goal, actually: {goal_cell}"
                )
            start[s0] = 1.0
        else:
            start = (~terminal).astype(float)
        return mdp, start

    def set_goal(self, cell: Cell | None) -> None:
        """Moves the goal (takes effect from the next step; call ``reset`` to restart)."""
        mdp, start = self._build(cell)
        self._set_model(mdp, start)

    def model(self, gamma: float | None = None) -> TabularMDP:
        """The exact tabular model, optionally with another discount factor."""
        if gamma is None or gamma == self.mdp.gamma:
            return self.mdp
        return TabularMDP(
            self.mdp.transitions,
            self.mdp.rewards,
            gamma,
            self.mdp.terminal,
            self.mdp.transition_rewards,
        )

    def cell_of(self, state: int) -> Cell:
        """Grid cell ``(x, y)`` of a state index."""
        if not 0 <= int(state) < self.layout.num_states:
            raise ValueError(
                f"expected a state in [0, {self.layout.num_states}), actually: {state}"
            )
        return self.layout.cells[int(state)]


#: the atoms of :func:`four_rooms_labeler`: the four rooms by compass corner, and the hallways
FOUR_ROOMS_ATOMS: tuple[str, ...] = ("nw", "ne", "sw", "se", "hallway")
_HALLWAYS = frozenset({(6, 3), (2, 6), (9, 7), (6, 10)})


def four_rooms_atoms(cell: Cell) -> set[str]:
    """The atoms true on a cell ``(x, y)`` of :data:`FOUR_ROOMS_MAP` (``y`` the row from the top).

    Example:
        >>> four_rooms_atoms((1, 1)), four_rooms_atoms((6, 3)), four_rooms_atoms((9, 9))
        ({'nw'}, {'hallway'}, {'se'})
    """
    x, y = cell
    if (x, y) in _HALLWAYS:
        return {"hallway"}
    if x < 6:
        return {"nw"} if y < 6 else {"sw"}
    return {"ne"} if y < 7 else {"se"}


def four_rooms_labeler(obs: int, info: object, env: Any) -> set[str]:
    """The room (or hallway) of the agent: reads the cell of state ``obs`` from the env.

    A three-argument labeler (``ldlf.rl.labelers``): the observation is a state number,
    and only the environment knows its cell.
    """
    base = env.unwrapped
    if not isinstance(base, FourRoomsEnv):
        raise TypeError(f"expected a FourRoomsEnv, actually: {type(base).__name__}")
    return four_rooms_atoms(base.cell_of(int(obs)))


four_rooms_labeler.atoms = FOUR_ROOMS_ATOMS  # type: ignore[attr-defined]
