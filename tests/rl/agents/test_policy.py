"""agent.policy(greedy, seed) of every trainer: the greedy action on hand-set weights and
tables, seeded ties and sampling, and acting that leaves the training's draws alone."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ldlf.rl.agents.policy import Policy, random_argmax
from ldlf.rl.training.config import A2CConfig, Args, DQNConfig, HRMConfig, PPOConfig, QConfig
from ldlf.rl.training.train import build_agent

torch.set_num_threads(1)

# SapientinoCase two colours: the start observation, and the goal automaton's states 0..3
START = np.array([[1.0, 1.0, 1.0, 0.0]], dtype=np.float32)


def _obs(state: int, rows: int = 1) -> dict[str, np.ndarray]:
    return {
        "obs": np.repeat(START, rows, axis=0),
        "automata": np.full((rows, 1), state, dtype=np.int64),
    }


def _agent(agent: object, **kw: object) -> object:
    built, envs = build_agent(Args(num_envs=2, max_episode_steps=20, agent=agent, **kw))
    envs.close()
    return built


def _set_head_bias(net: torch.nn.Module, suffix: str, best: dict[int, int]) -> None:
    """Every weight 0, the output bias of head h one-hot on action best[h]."""
    with torch.no_grad():
        for p in net.parameters():
            p.zero_()
        bias = dict(net.named_parameters())[suffix]
        for head, action in best.items():
            bias[head, action] = 1.0


@pytest.mark.parametrize("config", [A2CConfig(), PPOConfig()], ids=["a2c", "ppo"])
def test_actor_critic_acts_on_the_head_of_the_automaton_state(config: object) -> None:
    agent = _agent(config)
    _set_head_bias(agent.network, "towers.policy.out.bias", {0: 3, 1: 4, 2: 1, 3: 2})
    pi = agent.policy(greedy=True, seed=0)
    assert isinstance(pi, Policy)
    for state, action in {0: 3, 1: 4, 2: 1, 3: 2}.items():
        assert pi.act(_obs(state, 3), np.ones(3, bool)).tolist() == [action] * 3
    # sampled: seeded, and not always the most probable action (bias 1 of 5 actions)
    a = agent.policy(greedy=False, seed=1).act(_obs(0, 200), np.ones(200, bool))
    b = agent.policy(greedy=False, seed=1).act(_obs(0, 200), np.ones(200, bool))
    assert (a == b).all() and 0.2 < (a == 3).mean() < 0.7 and len(set(a.tolist())) == 5


def test_dqn_acts_on_the_largest_q_of_the_acting_head() -> None:
    agent = _agent(DQNConfig(), network="shared")
    _set_head_bias(agent.network, "towers.q.out.bias", {0: 2, 1: 0, 2: 4, 3: 1})
    pi = agent.policy()
    for state, action in {0: 2, 1: 0}.items():  # the acting states of the two colours
        assert pi.act(_obs(state, 2), np.ones(2, bool)).tolist() == [action] * 2
    eps = agent.policy(greedy=False, seed=0).act(_obs(0, 400), np.ones(400, bool))
    assert 0.9 < (eps == 2).mean() < 1.0  # epsilon_end 0.05 of random actions


def test_tabular_q_acts_on_the_largest_entry_and_breaks_ties_by_its_seed() -> None:
    agent = _agent(QConfig())
    s = int(agent.observe(START)[0])
    agent.q[s, 1, 3] = 9.0  # state 1: action 3; state 0: all tied at q_init
    pi = agent.policy(seed=0)
    assert pi.act(_obs(1, 5), np.ones(5, bool)).tolist() == [3] * 5
    ties = [agent.policy(seed=k).act(_obs(0, 50), np.ones(50, bool)) for k in (0, 0, 1)]
    assert (ties[0] == ties[1]).all() and (ties[0] != ties[2]).any()
    assert set(ties[0].tolist()) == set(range(5))


def test_random_argmax_picks_only_best_entries() -> None:
    rng = np.random.default_rng(0)
    picks = random_argmax(np.tile([[1.0, 3.0, 3.0, 0.0]], (100, 1)), rng)
    assert set(picks.tolist()) == {1, 2}


def test_hrm_runs_the_greedy_option_until_the_automaton_state_changes() -> None:
    agent = _agent(HRMConfig(), options="automaton")
    s = int(agent.env_states(START)[0])
    first = [o for o in agent.options if o.source == 0]
    assert first, "two colours: an option from the initial state"
    o = first[0].index
    agent.q_high[0, s, :] = -1.0
    agent.q_high[0, s, o] = 5.0
    agent.q_options[o, s, :] = 0.0
    agent.q_options[o, s, 4] = 1.0  # the option's greedy action: beep
    pi = agent.policy(seed=0)
    assert pi.act(_obs(0, 2), np.ones(2, bool)).tolist() == [4, 4]
    # the running option is kept while the automaton state stays (no new choice)
    agent.q_options[o, s, 4], agent.q_options[o, s, 2] = 0.0, 1.0
    agent.q_high[0, s, o] = -5.0
    assert pi.act(_obs(0, 2), np.zeros(2, bool)).tolist() == [2, 2]
    # a new episode chooses again: another option than o (its value is the lowest now)
    pi.act(_obs(0, 2), np.ones(2, bool))
    assert (pi._option != o).all() or len(first) == 1


@pytest.mark.parametrize(
    "config,kw",
    [
        (A2CConfig(), {}),
        (DQNConfig(), {}),
        (QConfig(), {}),
        (HRMConfig(), {"options": "automaton"}),
    ],
    ids=["a2c", "dqn", "q", "hrm"],
)
def test_acting_does_not_move_the_training_draws(config: object, kw: dict[str, object]) -> None:
    agent = _agent(config, **kw)

    def draws() -> object:
        if hasattr(agent, "generator"):
            return agent.generator.get_state().tolist()
        return agent.rng.bit_generator.state

    before = draws()
    for greedy in (True, False):
        agent.policy(greedy=greedy, seed=3).act(_obs(0, 4), np.ones(4, bool))
    assert draws() == before
