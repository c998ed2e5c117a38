"""Temporal formulas as GVF questions: exact product solutions and off-policy learning."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ldlf.errors import ConfigError, ParseError, SpecError
from ldlf.rl.envs.four_rooms import FourRoomsEnv
from ldlf.rl.gvf.formula_gvf import (
    FormulaHorde,
    FormulaQuestion,
    answer,
    exact_formula_values,
    formula_product_gvf,
    grid_labels,
    spec_questions,
)
from ldlf.rl.gvf.horde import Horde, behaviour_stream
from ldlf.rl.options.hallway import shortest_path_policy

TWO_ROOMS = """\
; two rooms joined by the hallway (3, 2)
---
#######
#..#..#
#.....#
#..#..#
#######
"""


@pytest.fixture(scope="module")
def two_rooms() -> FourRoomsEnv:
    return FourRoomsEnv(TWO_ROOMS, gamma=0.9)


def _target(env: FourRoomsEnv, cell: tuple[int, int], sharp: float = 0.6) -> np.ndarray:
    everywhere = set(range(env.layout.num_states))
    path = shortest_path_policy(env.layout, env.layout.state_of(cell), everywhere)
    return sharp * path + (1.0 - sharp) / 4


def _reference(
    env: FourRoomsEnv, question: FormulaQuestion, policy: np.ndarray, gamma: float, horizon: int
) -> np.ndarray:
    """Finite-horizon dynamic programming on (s, q) with dfa.step: no product matrix."""
    labels = grid_labels(env.layout)
    p = env.mdp.transitions
    n, nq = env.layout.num_states, question.num_states
    nxt = np.array([[question.dfa.step(q, labels[t]) for q in range(nq)] for t in range(n)])
    v = np.zeros((n, nq))
    for _ in range(horizon):
        arrival = np.where(
            question.accepting[nxt],
            gamma,
            np.where(question.decided[nxt], 0.0, gamma * v[np.arange(n)[:, None], nxt]),
        )  # [t, q]: the value of arriving in t from DFA state q
        v = np.einsum("sa,sat,tq->sq", policy, p, arrival) * ~question.decided[None, :]
    return v


def test_labels_name_rooms_hallways_and_cells(two_rooms: FourRoomsEnv) -> None:
    labels = grid_labels(two_rooms.layout)
    hall = two_rooms.layout.state_of((3, 2))
    assert labels[hall] == {"hall0", "hallway", "cell_3_2"}
    assert labels[two_rooms.layout.state_of((1, 1))] == {"room0", "cell_1_1"}
    assert labels[two_rooms.layout.state_of((5, 3))] == {"room1", "cell_5_3"}


@pytest.mark.parametrize(
    "formula", ["!hall0 U cell_1_3", "!room0 U cell_5_1", "F(room1 & F room0)"]
)
@pytest.mark.parametrize("gamma", [1.0, 0.9])
def test_exact_values_match_dynamic_programming_on_the_dfa(
    two_rooms: FourRoomsEnv, formula: str, gamma: float
) -> None:
    question = FormulaQuestion.of("q", formula)
    policy = _target(two_rooms, (5, 3))
    labels = grid_labels(two_rooms.layout)
    exact = exact_formula_values(two_rooms.mdp.transitions, labels, question, policy, gamma)
    reference = _reference(two_rooms, question, policy, gamma, 400 if gamma < 1 else 3000)
    np.testing.assert_allclose(exact, reference, atol=1e-4)
    assert exact.min() >= 0.0 and exact.max() <= 1.0 + 1e-9
    assert exact.max() > 0.1  # a question that some state can answer


def test_deterministic_corridor_answers_by_hand() -> None:
    corridor = "; a corridor\n---\n#######\n#.....#\n#######\n"
    env = FourRoomsEnv(corridor, success_probability=1.0, gamma=0.9)
    labels = grid_labels(env.layout)
    right = np.tile([0.0, 0.0, 0.0, 1.0], (env.layout.num_states, 1))
    question = FormulaQuestion.of("end", "F cell_5_1")
    v = exact_formula_values(env.mdp.transitions, labels, question, right, 0.5)
    starts = [answer(question, v, s, labels[s]) for s in range(5)]
    # from x = 1..5 the corridor's end is 4, 3, 2, 1, 0 steps away: gamma^T
    assert starts == pytest.approx([0.5**4, 0.5**3, 0.5**2, 0.5, 1.0])
    left = np.tile([0.0, 0.0, 1.0, 0.0], (env.layout.num_states, 1))
    never = exact_formula_values(env.mdp.transitions, labels, question, left, 1.0)
    assert answer(question, never, 0, labels[0]) == 0.0


@pytest.mark.parametrize(
    ("trace_decay", "max_error", "mean_error"), [(0.0, 0.25, 0.1), (0.8, 0.1, 0.03)]
)
def test_formula_horde_learns_every_formula_off_policy(
    two_rooms: FourRoomsEnv, trace_decay: float, max_error: float, mean_error: float
) -> None:
    questions = [
        FormulaQuestion.of(n, f)
        for n, f in (("a", "!hall0 U cell_1_3"), ("b", "!room0 U cell_5_1"))
    ]
    labels = grid_labels(two_rooms.layout)
    n = two_rooms.layout.num_states
    to_corner = _target(two_rooms, (5, 3), 0.7)
    to_home = _target(two_rooms, (1, 1), 0.7)
    horde = FormulaHorde(
        questions,
        n,
        4,
        policies={"a": to_home, "b": to_corner},
        gamma=0.9,
        exponent=0.6,
        trace_decay=trace_decay,
    )
    behaviour = np.full((n, 4), 0.25)
    for s, a, s2, prob, _ in behaviour_stream(two_rooms.mdp, behaviour, 40_000, seed=0):
        horde.update(s, a, labels[s2], s2, prob)
    p = two_rooms.mdp.transitions
    for question, policy in zip(questions, (to_home, to_corner), strict=True):
        learned = horde.table(question.name)
        for k, gamma in enumerate((1.0, 0.9)):
            exact = exact_formula_values(p, labels, question, policy, gamma)
            open_ = ~question.decided[None, :] & np.ones((n, 1), dtype=bool)
            error = np.abs(learned[k] - exact)[open_]
            own = exact_formula_values(p, labels, question, behaviour, gamma)
            if gamma < 1.0:
                assert error.max() < 0.1, (question.name, error.max())
                # the importance ratios matter: the behaviour's own answers are farther away
                assert np.abs(own - exact)[open_].mean() > 3 * error.mean()
            else:  # undiscounted: the answer propagates over long chains (traces help)
                assert error.max() < max_error, (question.name, error.max())
                assert error.mean() < mean_error, (question.name, error.mean())
    answers = horde.answers(
        two_rooms.layout.state_of((1, 3)), labels[two_rooms.layout.state_of((1, 3))]
    )
    assert answers["a"] == (1.0, 1.0)  # already satisfied by the reset letter
    horde.start()
    assert all(t is None or not t.any() for t in horde.traces)


def test_the_product_question_is_a_gvf_for_the_generic_horde(two_rooms: FourRoomsEnv) -> None:
    question = FormulaQuestion.of("b", "!room0 U cell_5_1")
    labels = grid_labels(two_rooms.layout)
    policy = _target(two_rooms, (5, 3))
    prod, gvf = formula_product_gvf(two_rooms.mdp.transitions, labels, question, policy, 0.9)
    assert prod.shape == (13 * question.num_states, 4, 13 * question.num_states)
    np.testing.assert_allclose(prod.sum(axis=2), 1.0)
    horde = Horde([gvf], np.eye(prod.shape[0]), algorithm="td", step_size=1.0)
    assert horde.num_demons == 1


def test_spec_file_questions(tmp_path: Path) -> None:
    spec = tmp_path / "q.ltlf"
    spec.write_text("# questions\nleft: F room0 @ 2\nF(room1 & F hall0)\n", encoding="utf-8")
    questions = spec_questions(spec)
    assert [q.name for q in questions] == ["left", "line3"]
    assert all(q.accepting.any() for q in questions)
    bad = tmp_path / "bad.ltlf"
    bad.write_text("ok: F a\nbroken: F (a &\n", encoding="utf-8")
    with pytest.raises((SpecError, ParseError)) as info:
        spec_questions(bad)
    assert info.value.line == 2


def test_formula_horde_rejects_bad_arguments(two_rooms: FourRoomsEnv) -> None:
    question = FormulaQuestion.of("a", "F room1")
    with pytest.raises(ConfigError, match="policies for the formulas"):
        FormulaHorde([question], 13, 4, policies={"zzz": np.full((13, 4), 0.25)})
    with pytest.raises(ConfigError, match="target policy of shape"):
        FormulaHorde([question], 13, 4, default_policy=np.full((12, 4), 0.25))
    horde = FormulaHorde([question], 13, 4)
    with pytest.raises(ConfigError, match="behaviour probability"):
        horde.update(0, 0, set(), 1, 0.0)
