"""rl.agents.a2c: GAE/returns by hand (truncation bootstrap, termination, autoreset steps),
rollout semantics in both autoreset modes, episode records, seeded reproducibility."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.wrappers import TimeLimit

from ldlf import rl
from ldlf.rl.agents import A2C, A2CConfig, compute_gae, make_network, product_spaces
from ldlf.rl.envs import SapientinoLabeler, order_formula

torch.set_num_threads(1)


class Chain(gym.Env[np.ndarray, np.int64]):
    """Observation ``[t]``, reward 1 per step whatever the action; terminates at ``end``."""

    observation_space = spaces.Box(0.0, 10.0, (1,), dtype=np.float32)
    action_space = spaces.Discrete(2)

    def __init__(self, end: int | None = None) -> None:
        self.end, self.t = end, 0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.t = 0
        return np.array([0.0], dtype=np.float32), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        self.t += 1
        return (
            np.array([self.t], dtype=np.float32),
            1.0,
            self.end is not None and self.t >= self.end,
            False,
            {},
        )


def _bools(*xs: int) -> torch.Tensor:
    return torch.tensor(xs, dtype=torch.bool)[:, None]


def test_gae_by_hand_with_truncation_termination_and_an_autoreset_step() -> None:
    # step 0 ordinary, step 1 truncated (bootstrap on the final state's value 0.9),
    # step 2 the autoreset call (not a transition), step 3 terminated (no bootstrap)
    rewards = torch.tensor([[1.0], [2.0], [5.0], [4.0]])
    values = torch.tensor([[0.5], [0.4], [0.3], [0.2]])
    next_values = torch.tensor([[0.4], [0.9], [0.2], [0.7]])
    terminated, dones, valid = _bools(0, 0, 0, 1), _bools(0, 1, 0, 1), _bools(1, 1, 0, 1)
    adv, ret = compute_gae(
        rewards, values, next_values, terminated, dones, valid, gamma=0.9, gae_lambda=0.8
    )
    a3 = 4.0 - 0.2  # terminated: r - V
    a1 = 2.0 + 0.9 * 0.9 - 0.4  # truncated: r + γ V(final) - V, chain cut
    a0 = (1.0 + 0.9 * 0.4 - 0.5) + 0.9 * 0.8 * a1
    torch.testing.assert_close(adv[:, 0], torch.tensor([a0, a1, 0.0, a3]))
    torch.testing.assert_close(ret, adv + values)


def test_lambda_one_gives_n_step_returns() -> None:
    g = torch.Generator().manual_seed(0)
    values = torch.rand(3, 2, generator=g)
    next_values = torch.cat([values[1:], torch.tensor([[10.0, 10.0]])])
    no = torch.zeros(3, 2, dtype=torch.bool)
    _, ret = compute_gae(
        torch.ones(3, 2), values, next_values, no, no, ~no, gamma=0.5, gae_lambda=1.0
    )
    # R2 = 1 + 0.5 * 10, R1 = 1 + 0.5 R2, R0 = 1 + 0.5 R1: the values in between cancel
    torch.testing.assert_close(ret, torch.tensor([[3.0, 3.0], [4.0, 4.0], [6.0, 6.0]]))
    # one-step TD when λ = 0
    adv, _ = compute_gae(
        torch.ones(3, 2), values, next_values, no, no, ~no, gamma=0.5, gae_lambda=0.0
    )
    torch.testing.assert_close(adv, 1.0 + 0.5 * next_values - values)


def _chain_agent(mode: AutoresetMode, n_steps: int = 8) -> A2C:
    envs = SyncVectorEnv([lambda: TimeLimit(Chain(), 3)], autoreset_mode=mode)
    net = make_network(
        "flat", 1, 2, [1], hidden=(8,), obs_low=np.zeros(1), obs_high=np.full(1, 10.0), seed=0
    )
    return A2C(envs, net, A2CConfig(n_steps=n_steps, gamma=0.9, gae_lambda=1.0), seed=0)


def test_rollout_next_step_mode_masks_the_reset_call_and_bootstraps_truncation() -> None:
    agent = _chain_agent(AutoresetMode.NEXT_STEP)
    r = agent.collect()
    assert r.obs[:, 0, 0].tolist() == [0, 1, 2, 3, 0, 1, 2, 3]
    assert r.valid[:, 0].tolist() == [True] * 3 + [False] + [True] * 3 + [False]
    assert r.dones[:, 0].tolist() == [False, False, True, False] * 2
    assert not r.terminated.any()
    assert r.rewards[:, 0].tolist() == [1, 1, 1, 0] * 2
    v_final = agent.network.get_value(torch.tensor([[3.0]]), torch.zeros(1, 1, dtype=torch.long))
    torch.testing.assert_close(r.next_values[2, 0], v_final.detach()[0])
    assert agent.global_step == 6
    assert [(e.length, e.ret, e.terminated, e.success) for e in agent.episodes] == [
        (3, 3.0, False, None)
    ] * 2
    # the truncated step's target: r + γ V(final state)
    _, ret = compute_gae(
        r.rewards,
        r.values,
        r.next_values,
        r.terminated,
        r.dones,
        r.valid,
        0.9,
        1.0,
    )
    torch.testing.assert_close(ret[2, 0], 1.0 + 0.9 * v_final.detach()[0])


def test_rollout_same_step_mode_reads_final_obs() -> None:
    agent = _chain_agent(AutoresetMode.SAME_STEP)
    r = agent.collect()
    assert r.obs[:, 0, 0].tolist() == [0, 1, 2, 0, 1, 2, 0, 1]
    assert r.valid.all()
    assert r.dones[:, 0].tolist() == [False, False, True] * 2 + [False, False]
    v_final = agent.network.get_value(torch.tensor([[3.0]]), torch.zeros(1, 1, dtype=torch.long))
    torch.testing.assert_close(r.next_values[2, 0], v_final.detach()[0])
    torch.testing.assert_close(r.next_values[5, 0], v_final.detach()[0])
    assert agent.global_step == 8
    assert [(e.length, e.ret) for e in agent.episodes] == [(3, 3.0)] * 2


def test_both_autoreset_modes_give_the_same_targets() -> None:
    nxt, same = _chain_agent(AutoresetMode.NEXT_STEP, 8), _chain_agent(AutoresetMode.SAME_STEP, 6)
    rets = []
    for agent in (nxt, same):
        r = agent.collect()
        _, ret = agent.advantages(r)
        rets.append(ret[r.valid])
    # the last two targets bootstrap at the rollout's end; the first episode's are exact
    torch.testing.assert_close(rets[0][:3], rets[1][:3])


def test_termination_success_and_goal_reward_are_recorded() -> None:
    def make() -> gym.Env:
        lab = rl.FunctionLabeler(lambda obs, info: {"a"} if obs[0] == 2 else set())
        return rl.TemporalGoalWrapper(TimeLimit(Chain(), 5), [("F a", 10.0)], lab)

    envs = SyncVectorEnv([make, make])
    obs_dim, nvec, low, high = product_spaces(envs.single_observation_space)
    assert (obs_dim, nvec.tolist()) == (1, [2])
    net = make_network(
        "separate", obs_dim, 2, nvec, hidden=(8,), obs_low=low, obs_high=high, seed=0
    )
    agent = A2C(envs, net, A2CConfig(n_steps=6), seed=0)
    r = agent.collect()
    assert r.terminated[:, 0].tolist() == [False, True, False, False, True, False]
    assert r.rewards[1, 0] == 11.0  # base reward 1 + goal reward 10
    assert r.automata[:, 0, 0].tolist() == [0, 0, 1, 0, 0, 1]  # the final obs is accepting
    assert {(e.length, e.ret, e.terminated, e.success) for e in agent.episodes} == {
        (2, 12.0, True, True)
    }
    assert len(agent.episodes) == 4


def _sapientino_agent(seed: int, kind: str = "shared") -> A2C:
    def make() -> gym.Env:
        base = gym.make("ldlf/SapientinoCase-v0", disable_env_checker=True)
        return rl.TemporalGoalWrapper(
            base, [(order_formula(["red", "green"]), 1.0)], SapientinoLabeler()
        )

    net = make_network(kind, 4, 5, [4], hidden=(16, 16), seed=seed)
    return A2C(SyncVectorEnv([make, make]), net, A2CConfig(n_steps=8), seed=seed)


@pytest.mark.parametrize("kind", ["shared", "separate"])
def test_same_seed_same_losses(kind: str) -> None:
    runs = []
    for seed in (3, 3, 4):
        agent = _sapientino_agent(seed, kind)
        runs.append([(s.loss, s.policy_loss, s.value_loss, s.entropy) for s in agent.learn(80)])
    assert len(runs[0]) == 5
    assert runs[0] == runs[1]
    assert runs[0] != runs[2]


def test_learn_reports_to_the_callback_and_can_stop() -> None:
    agent = _sapientino_agent(0)
    seen: list[int] = []

    def callback(a: A2C, stats: Any) -> bool:
        seen.append(stats.update)
        return stats.update < 2

    out = agent.learn(10_000, callback)
    assert seen == [1, 2] and len(out) == 2 and agent.global_step == 32


def test_rejects_mismatched_networks_and_spaces() -> None:
    envs = SyncVectorEnv([lambda: Chain()])
    with pytest.raises(ValueError, match="expected a network for obs_dim 1"):
        A2C(envs, make_network("flat", 4, 2, [1]))
    disabled = SyncVectorEnv([lambda: Chain()], autoreset_mode=AutoresetMode.DISABLED)
    with pytest.raises(ValueError, match="DISABLED"):
        A2C(disabled, make_network("flat", 1, 2, [1]))
    with pytest.raises(ValueError, match="n_steps"):
        A2CConfig(n_steps=0)
    with pytest.raises(ValueError, match="optimizer"):
        A2CConfig(optimizer="sgd")
    with pytest.raises(ValueError, match="expected an observation space of Box, Discrete"):
        product_spaces(spaces.Tuple((spaces.Discrete(3),)))
