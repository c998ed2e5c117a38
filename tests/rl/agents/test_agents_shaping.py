"""ldlf.rl.agents.shaping: acceptance distances, potentials, and the shaped rollout rewards."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import SyncVectorEnv
from gymnasium.wrappers import TimeLimit

from ldlf import automata, rl
from ldlf.rl.agents import A2C, A2CConfig, AutomatonPotential, acceptance_distances, make_network
from ldlf.rl.envs import order_formula

torch.set_num_threads(1)


def test_distances_of_the_order_goal_and_unreachable_states() -> None:
    for n in (1, 2, 3):
        cols = ["red", "green", "blue"][:n]
        dfa = automata.compile(order_formula(cols))
        d = acceptance_distances(dfa)
        assert d[dfa.initial] == n
        assert sorted(d.tolist()) == [-1, *range(n + 1)]  # one sink, one state per prefix
        for q in dfa.states:  # one letter moves at most one step closer
            for _, q2 in dfa.transitions(q):
                if d[q] > 0:
                    assert d[q2] == -1 or d[q2] >= d[q] - 1
    assert acceptance_distances(automata.compile("G a")).tolist() == [0, -1]


def test_potential_of_joint_states_sums_the_goals() -> None:
    rg, safe = automata.compile(order_formula(["red", "green"])), automata.compile("G !lava")
    phi = AutomatonPotential([rg, safe], [1.0, -2.0], scale=0.5)
    q = torch.tensor([[0, 0], [1, 0], [3, 1]])
    # rg: d = 2, 1, 0 -> (1 - d/3); G !lava: state 0 accepting (pays -2), 1 a sink
    expected = 0.5 * (torch.tensor([1 / 3, 2 / 3, 1.0]) + torch.tensor([-2.0, -2.0, 0.0]))
    torch.testing.assert_close(phi(q), expected)


class Line(gym.Env):
    """Observation ``[t]``; the labeler says ``a`` at t = 1 and ``b`` at t = 2."""

    observation_space = gym.spaces.Box(0.0, 10.0, (1,), dtype=np.float32)
    action_space = gym.spaces.Discrete(2)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.t = 0
        return np.zeros(1, dtype=np.float32), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        self.t += 1
        return np.array([self.t], dtype=np.float32), 0.0, False, False, {}


def test_shaped_rewards_in_a_rollout() -> None:
    def labels(obs: np.ndarray, info: Any) -> set[str]:
        return {"a"} if obs[0] == 1 else {"b"} if obs[0] == 2 else set()

    def make() -> gym.Env:
        return rl.TemporalGoalWrapper(
            TimeLimit(Line(), 5), [("F(a & X F b)", 3.0)], rl.FunctionLabeler(labels)
        )

    envs = SyncVectorEnv([make])
    dfa = envs.envs[0].dfas[0]
    phi = AutomatonPotential([dfa], [3.0])
    net = make_network("flat", 1, 2, [dfa.num_states], hidden=(4,), seed=0)
    agent = A2C(envs, net, A2CConfig(n_steps=4, gamma=0.5), seed=0, potential=phi)
    r = agent.collect()
    # potentials: d = 2, 1, 0 -> 1, 2, 3 (r = 3, far = 3); the trace reaches acceptance at
    # t = 2, a terminal step: Φ(q') counts 0 there
    assert r.automata[:3, 0, 0].tolist() == [0, 1, 2]
    expected = [0.5 * 2.0 - 1.0, 3.0 + 0.0 - 2.0, 0.0]  # the third step is the reset call
    torch.testing.assert_close(r.rewards[:3, 0], torch.tensor(expected))
    assert [e.ret for e in agent.episodes] == [3.0]  # the environment's return


def test_potential_shaping_takes_progress_back_at_the_sink_and_progress_shaping_does_not() -> None:
    # two colours: 0 (d 2) -red-> 1 (d 1) -green-> 3 (accepting); a wrong beep -> 2 (sink)
    dfa = automata.compile(order_formula(["red", "green"]))
    q, q2 = torch.tensor([[0], [1], [1], [0]]), torch.tensor([[1], [2], [3], [0]])
    ends = torch.tensor([False, True, True, False])
    pot = AutomatonPotential([dfa], [1.0], kind="potential")
    # Φ = 1/3, 2/3, 0, 1 and 0 after a terminal step
    torch.testing.assert_close(
        pot.shaping(q, q2, ends, 0.9),
        torch.tensor([0.9 * 2 / 3 - 1 / 3, -2 / 3, -2 / 3, 0.9 / 3 - 1 / 3]),
    )
    prog = AutomatonPotential([dfa], [1.0], kind="progress")
    # each stage paid once, when entered; the sink and standing still pay nothing
    torch.testing.assert_close(
        prog.shaping(q, q2, ends, 0.9), torch.tensor([1 / 3, 0.0, 1 / 3, 0.0])
    )
    # over an episode "red, then a wrong beep": progress shaping keeps the 1/3 it paid; the
    # potential nets -Φ(q0) = -1/3 (undiscounted), as it does whatever progress was made
    assert float(prog.shaping(q[:2], q2[:2], ends[:2], 1.0).sum()) > 0
    torch.testing.assert_close(
        pot.shaping(q[:2], q2[:2], ends[:2], 1.0).sum(), torch.tensor(-1 / 3)
    )


def test_distances_use_the_successors_not_the_guard_text() -> None:
    # a parity-like goal: long guards, a small diagram
    dfa = automata.compile("F(a0 & a1 & a2 & a3 & a4 & a5)")
    assert acceptance_distances(dfa).tolist() == [1, 0]
    import pytest

    with pytest.raises(ValueError, match="kind in"):
        AutomatonPotential([dfa], [1.0], kind="stage")
