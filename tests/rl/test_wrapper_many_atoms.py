"""Goals over many atoms: beyond DENSE_TABLE_ATOMS the product steps the DFA symbolically
(memoised per state and letter), so goals over 30-100 atoms work and agree with the DFA;
and ``step`` before ``reset`` is gymnasium's ResetNeeded."""

from __future__ import annotations

import random
from typing import Any

import gymnasium as gym
import pytest
from gymnasium.error import ResetNeeded

from ldlf import automata
from ldlf.rl import TemporalGoalWrapper
from ldlf.rl.product import DENSE_TABLE_ATOMS, GoalProduct


class _Blank(gym.Env[int, int]):
    observation_space = gym.spaces.Discrete(1)
    action_space = gym.spaces.Discrete(1)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        super().reset(seed=seed)
        return 0, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        return 0, 0.0, False, False, {}


def _chain(atoms: list[str]) -> str:
    return "F(" + " & F(".join(atoms) + ")" * len(atoms)


@pytest.mark.parametrize("k", [21, 30, 100])
def test_goals_over_many_atoms_follow_their_dfa(k: int) -> None:
    atoms = [f"a{i:03}" for i in range(k)]
    goals = [(_chain(atoms), 1.0), (f"G({atoms[0]} -> F {atoms[-1]})", -1.0)]
    rng = random.Random(k)
    trace: list[set[str]] = []

    def labeler(_obs: object, _info: object) -> set[str]:
        letter = {a for a in atoms if rng.random() < 0.3}
        trace.append(letter)
        return letter

    env = TemporalGoalWrapper(_Blank(), goals, labeler, terminate_on="never")
    assert env.product._tables[0] is None  # symbolic: no 2**k columns anywhere
    env.reset(seed=0)
    dfas = [automata.compile(f) for f, _ in goals]
    for _ in range(200):
        obs, _, _, _, info = env.step(0)
        want = [d.run(trace)[-1] for d in dfas]
        assert obs["automata"].tolist() == want
        assert info["satisfied"].tolist() == [
            q in d.accepting for q, d in zip(want, dfas, strict=True)
        ]


def test_symbolic_and_dense_steps_agree() -> None:
    dfa = automata.compile("G(a -> X(b U (c & !d))) & F e")
    assert len(dfa.atoms) <= DENSE_TABLE_ATOMS
    dense = GoalProduct([dfa], [1.0], terminate_on="never")
    symbolic = GoalProduct([dfa], [1.0], terminate_on="never", tables=[None])
    rng = random.Random(0)
    jd = js = 0
    for _ in range(500):
        mask = rng.randrange(1 << len(dfa.atoms))
        td, ts = dense.transition(jd, mask), symbolic.transition(js, mask)
        assert td[1].tolist() == ts[1].tolist() and td[2] == ts[2]
        jd, js = td[0], ts[0]


def test_tables_must_match_the_dfas() -> None:
    with pytest.raises(ValueError, match="one table"):
        GoalProduct([automata.compile("F a")], [1.0], tables=[])


def test_step_before_reset_is_reset_needed() -> None:
    env = TemporalGoalWrapper(_Blank(), [("F a", 1.0)], lambda o, i: {"a"})
    with pytest.raises(ResetNeeded):
        env.step(0)
    env.reset()
    env.step(0)
