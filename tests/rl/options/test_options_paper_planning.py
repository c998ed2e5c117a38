"""Hallway options and planning as Sutton, Precup & Singh (1999) ran them.

Two fidelity points: the hallway options' tie-break (shortest path "while minimizing the
chance of stumbling into the other hallway") and, for a goal inside a room, hallway-option
models computed "assuming there is no goal state".  The expected figures were computed
independently of this code (issue 11) or follow by hand from the map.
"""

from __future__ import annotations

import numpy as np
import pytest

from ldlf.rl.envs import FourRoomsEnv
from ldlf.rl.options import (
    OptionModels,
    concatenate_option_models,
    exact_option_models,
    hallway_options,
    primitive_options,
    smdp_value_iteration,
    stumble_probabilities,
)
from ldlf.rl.tabular import sweeps_to_tolerance, value_iteration

GOAL = (9, 9)  # inside the lower-right room


def wrong_hallway_means(tie_break: str) -> list[float]:
    """Per option, the mean over its room of P(the option ends in the other hallway)."""
    env = FourRoomsEnv(goal=None)
    layout = env.layout
    options = hallway_options(layout, tie_break=tie_break)  # type: ignore[arg-type]
    # gamma -> 1: the discounted model's mass at a hallway is the absorption probability
    models = exact_option_models(env.model(1.0 - 1e-12), options)
    out = []
    for k in range(8):
        room = sorted(layout.rooms()[k // 2])
        halls = layout.room_hallways(layout.rooms()[k // 2])
        other = halls[1 - k % 2]
        out.append(float(models.transition[k, room, other].mean()))
    return out


def test_paper_tie_break_stumbles_less_into_the_other_hallway() -> None:
    paper = wrong_hallway_means("avoid_other_hallway")
    lowest = wrong_hallway_means("lowest_action")
    # room 0 -> hallway (2, 6): 0.0086 with the paper's rule, 0.0224 with the lowest move
    assert paper[1] == pytest.approx(0.0086, abs=5e-5)
    assert lowest[1] == pytest.approx(0.0224, abs=5e-5)
    assert max(b / a for a, b in zip(paper, lowest, strict=True)) == pytest.approx(2.6, abs=0.05)
    assert all(a <= b + 1e-12 for a, b in zip(paper, lowest, strict=True))


def test_tie_break_changes_five_to_twelve_cells_per_option() -> None:
    layout = FourRoomsEnv(goal=None).layout
    paper = hallway_options(layout)
    lowest = hallway_options(layout, tie_break="lowest_action")
    differ = []
    for a, b in zip(paper, lowest, strict=True):
        start = np.flatnonzero(a.initiation_vector(104))
        moves_a = a.policy_matrix(104).argmax(axis=1)[start]
        moves_b = b.policy_matrix(104).argmax(axis=1)[start]
        differ.append(int((moves_a != moves_b).sum()))
    assert differ == [12, 11, 9, 6, 9, 7, 5, 5]


def test_paper_tie_break_moves_away_from_the_other_hallway_by_hand() -> None:
    layout = FourRoomsEnv(goal=None).layout
    paper = hallway_options(layout)[1]  # room 0 -> (2, 6); the other hallway is (6, 3)
    lowest = hallway_options(layout, tie_break="lowest_action")[1]
    left, down = 2, 1
    # (5, 1): down and left both shorten the path; down runs along column 5, whose cell
    # (5, 3) is next to the other hallway (a 1/9 slip right), left moves away from it
    s = layout.state_of((5, 1))
    assert paper.action_probabilities(s).argmax() == left
    assert lowest.action_probabilities(s).argmax() == down
    # from (5, 3) itself both moves leave the hallway's side: the paper's rule goes left
    s = layout.state_of((5, 3))
    assert paper.action_probabilities(s).argmax() == left


def test_stumble_probabilities_by_hand_on_a_corridor() -> None:
    # corridor x = 0..3; a run inside {1, 2} stops at 0 (avoided) or 3; moves succeed
    # w.p. 2/3 else go the other way: W(1) = 1/3 + 2/3 W(2), W(2) = 1/3 W(1)
    p = np.zeros((4, 2, 4))
    for s in range(4):
        p[s, 0, max(s - 1, 0)] += 1 / 3
        p[s, 0, min(s + 1, 3)] += 2 / 3
        p[s, 1, max(s - 1, 0)] += 2 / 3
        p[s, 1, min(s + 1, 3)] += 1 / 3
    right = np.tile([1.0, 0.0], (4, 1))
    w = stumble_probabilities(p, right, {1, 2}, {0})
    assert w[1] == pytest.approx(3 / 7) and w[2] == pytest.approx(1 / 7)
    assert (w[0], w[3]) == (1.0, 0.0)


@pytest.mark.parametrize(
    ("tie_break", "sweeps", "v_h_start"),
    [("avoid_other_hallway", 28, 0.083824), ("lowest_action", 26, 0.079309)],
)
def test_hallway_goal_sweeps_per_tie_break(tie_break: str, sweeps: int, v_h_start: float) -> None:
    env = FourRoomsEnv(goal=(9, 7), gamma=0.9)
    hallway = hallway_options(env.layout, tie_break=tie_break)  # type: ignore[arg-type]
    both = exact_option_models(env.mdp, primitive_options(4) + hallway)
    final = smdp_value_iteration(both, tolerance=1e-14).values
    history = smdp_value_iteration(both, tolerance=1e-14, max_sweeps=400).history
    assert sweeps_to_tolerance(history, final, 1e-4) == sweeps
    v_h = smdp_value_iteration(exact_option_models(env.mdp, hallway), tolerance=1e-14).values
    assert v_h[env.layout.state_of((1, 1))] == pytest.approx(v_h_start, abs=1e-6)


def test_tie_breaks_change_v_star_h_by_up_to_0_041() -> None:
    env = FourRoomsEnv(goal=(9, 7), gamma=0.9)
    values = [
        smdp_value_iteration(
            exact_option_models(env.mdp, hallway_options(env.layout, tie_break=t)),
            tolerance=1e-14,
        ).values
        for t in ("avoid_other_hallway", "lowest_action")
    ]
    assert float(np.abs(values[0] - values[1]).max()) == pytest.approx(0.0414, abs=1e-4)


def room_goal_history(models_kind: str) -> tuple[np.ndarray, object]:
    env = FourRoomsEnv(goal=GOAL, gamma=0.9)
    source = env.mdp if models_kind == "goal-stopping" else FourRoomsEnv(goal=None).mdp
    h = exact_option_models(source, hallway_options(env.layout))
    h = OptionModels(h.reward, h.transition, h.available, env.mdp.terminal.copy())
    a = exact_option_models(env.mdp, primitive_options(4))
    both = concatenate_option_models([a, h], env.mdp.terminal)
    return smdp_value_iteration(both, tolerance=1e-14, max_sweeps=400).history, env.layout


def valued_cells(history: np.ndarray, sweep: int, layout: object) -> set[tuple[int, int]]:
    return {layout.cells[s] for s in np.flatnonzero(history[sweep] > 0)}  # type: ignore[attr-defined]


def test_goal_free_models_reproduce_the_papers_sweeps_by_hand() -> None:
    history, layout = room_goal_history("goal-free")
    gx, gy = GOAL
    free = {c for c in layout.cells if c != GOAL}  # type: ignore[attr-defined]

    def at(d: int) -> set[tuple[int, int]]:
        return {c for c in free if abs(c[0] - gx) + abs(c[1] - gy) == d}

    # sweeps 1-2 are primitive planning: the 4 cells next to the goal, then the 8 at
    # distance 2 (one of them the hallway (9, 7))
    assert valued_cells(history, 1, layout) == at(1) and len(at(1)) == 4
    assert valued_cells(history, 2, layout) == at(1) | at(2) and len(at(1) | at(2)) == 12
    # sweep 3: room to room through the valued hallway (9, 7): the whole upper-right room
    # and its other hallway, the whole goal room (its far corners, 4 moves away, valued a
    # sweep before primitive planning would) and the goal room's west hallway
    rooms = layout.rooms()  # type: ignore[attr-defined]
    cells = layout.cells  # type: ignore[attr-defined]
    upper_right = {cells[s] for s in rooms[1]}
    goal_room = {cells[s] for s in rooms[3]} - {GOAL}
    expected = upper_right | goal_room | {(9, 7), (6, 3), (6, 10)}
    assert valued_cells(history, 3, layout) == expected and len(expected) == 52
    assert {(7, 11), (11, 11)} <= valued_cells(history, 3, layout) - valued_cells(
        history, 2, layout
    )
    assert len(valued_cells(history, 4, layout)) == 103
    # the variant's models stop at the goal and collect its reward: 21 states at sweep 1
    variant, _ = room_goal_history("goal-stopping")
    assert [int((h > 0).sum()) for h in variant[1:4]] == [21, 78, 103]


def test_goal_free_models_plan_to_the_optimal_values() -> None:
    env = FourRoomsEnv(goal=GOAL, gamma=0.9)
    v_star = value_iteration(env.mdp, tolerance=1e-14).values
    for kind, sweeps in (("goal-free", 40), ("goal-stopping", 37)):
        history, _ = room_goal_history(kind)
        assert np.abs(history[-1] - v_star).max() < 1e-12
        assert sweeps_to_tolerance(history, history[-1], 1e-4) == sweeps
