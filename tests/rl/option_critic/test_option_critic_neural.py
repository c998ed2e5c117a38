"""Torch option-critic: autograd gradients of the losses against the analytic updates."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ldlf.rl.envs.four_rooms import FourRoomsEnv
from ldlf.rl.option_critic.neural import (
    OptionCriticNetwork,
    OptionCriticOutput,
    TorchOptionCritic,
    one_hot_encoder,
    option_critic_losses,
)
from ldlf.rl.tabular.mdp import TabularMDP, evaluate_policy

torch.set_num_threads(1)

SMALL_ROOM = """\
g = goal
---
######
#S...#
#....#
#...g#
######
"""


def linear_net(seed: int = 0, temperature: float = 0.5) -> OptionCriticNetwork:
    torch.manual_seed(seed)
    return OptionCriticNetwork(5, 3, 2, hidden=(), temperature=temperature)


def split(net: OptionCriticNetwork, s: int, s2: int):
    encode = one_hot_encoder(5)
    both = net(torch.cat([encode(s), encode(s2)]))
    first = OptionCriticOutput(both.q[:1], both.beta[:1], both.logits[:1])
    second = OptionCriticOutput(both.q[1:], both.beta[1:], both.logits[1:])
    return first, second


def test_network_shapes_and_ranges() -> None:
    torch.manual_seed(0)
    net = OptionCriticNetwork(7, 4, 3, hidden=(16, 8))
    out = net(torch.randn(5, 7))
    assert out.q.shape == (5, 3) and out.beta.shape == (5, 3) and out.logits.shape == (5, 3, 4)
    assert torch.all((out.beta > 0) & (out.beta < 1))
    with pytest.raises(ValueError, match="positive num_options"):
        OptionCriticNetwork(7, 4, 0)


def test_autograd_matches_analytic_gradients() -> None:
    gamma, xi, eta, temperature = 0.9, 0.02, 0.05, 0.5
    net = linear_net(temperature=temperature)
    s, s2, option, action, reward = 1, 3, 1, 2, 0.7
    current, following = split(net, s, s2)
    losses = option_critic_losses(
        current,
        following,
        option,
        action,
        reward,
        False,
        gamma=gamma,
        termination_regulariser=xi,
        deliberation_cost=eta,
    )
    losses.total.backward()
    with torch.no_grad():
        q2, beta2 = following.q[0], following.beta[0, option]
        target = reward + gamma * ((1 - beta2) * q2[option] + beta2 * (q2.max() - eta))
        delta = target - current.q[0, option]
        pi = torch.softmax(current.logits[0, option], -1)
        term_adv = q2[option] - q2.max() + xi + eta
    # Linear heads on one-hot features: the weight column of a state is its output's gradient.
    q_grad = net.q_head.weight.grad[:, s]
    assert q_grad[option].item() == pytest.approx(-delta.item(), rel=1e-5)
    assert q_grad[1 - option].item() == 0.0
    beta_grad = net.termination_head.weight.grad[option, s2]
    assert beta_grad.item() == pytest.approx((beta2 * (1 - beta2) * term_adv).item(), rel=1e-5)
    assert net.termination_head.weight.grad[option, s].item() == 0.0
    rows = net.policy_head.weight.grad[option * 3 : (option + 1) * 3, s]
    expected = -(torch.nn.functional.one_hot(torch.tensor(action), 3) - pi) * delta / temperature
    torch.testing.assert_close(rows, expected.float(), rtol=1e-5, atol=1e-7)


def test_terminal_transition_has_no_termination_loss_and_no_bootstrap() -> None:
    net = linear_net()
    current, following = split(net, 0, 4)
    losses = option_critic_losses(current, following, 0, 1, 2.0, True, gamma=0.9)
    assert losses.termination.item() == 0.0
    expected = 0.5 * (2.0 - current.q[0, 0].item()) ** 2
    assert losses.critic.item() == pytest.approx(expected, rel=1e-6)


def run(seed: int, episodes: int, every: int = 0) -> tuple[list[int], torch.Tensor, list[float]]:
    """Steps of each episode, the final weights, and every ``every`` episodes the policy's
    exact expected steps from the start (:func:`expected_steps`)."""
    env = FourRoomsEnv(SMALL_ROOM, gamma=0.99, max_episode_steps=200)
    n = env.layout.num_states
    agent = TorchOptionCritic(n, 4, 2, one_hot_encoder(n), hidden=(32,), lr=1e-2, seed=seed)
    steps, values = [], []
    for i in range(episodes):
        steps.append(agent.run_episode(env, seed=seed if i == 0 else None).steps)
        if every and (i + 1) % every == 0:
            values.append(expected_steps(agent.net, env))
    return steps, torch.cat([p.detach().flatten() for p in agent.net.parameters()]), values


def unit_cost_mdp(env: FourRoomsEnv) -> TabularMDP:
    """The room with a cost of 1 per step: values are expected steps to the goal."""
    mdp = env.mdp
    return TabularMDP(mdp.transitions, np.ones_like(mdp.rewards), 1 - 1e-9, mdp.terminal)


def expected_steps(net: OptionCriticNetwork, env: FourRoomsEnv) -> float:
    """Exact expected steps from the start of the learned policy, its option chosen greedily
    in every state: a function of the weights only, free of the sampling noise of episodes."""
    n = env.layout.num_states
    with torch.no_grad():
        out = net(torch.eye(n))
        logits = out.logits[torch.arange(n), out.q.argmax(dim=1)]
        pi = torch.softmax(logits.double(), dim=-1).numpy()
    values = evaluate_policy(unit_cost_mdp(env), pi / pi.sum(axis=1, keepdims=True))
    return float(values[env.layout.state_of(env.layout.start)])


def test_training_is_reproducible() -> None:
    first, params, _ = run(3, 40)
    again, params_again, _ = run(3, 40)
    assert first == again and torch.equal(params, params_again)


def test_training_learns_on_most_seeds() -> None:
    # One seed's trajectory is a test of the CPU: float kernels differ between CPUs (AVX2,
    # AVX-512), and so do the trajectories of a seed.  And this learner (RMSprop, lr 1e-2)
    # collapses now and then for ten or twenty episodes before it recovers.  So: per seed,
    # the best of the policy's exact expected steps at episodes 80, 90 and 100; the median
    # over seeds 0-4 must be under half the random walk's (42.1 steps, so 21.0).  Measured
    # (ATEN_CPU_CAPABILITY=default / avx2): per seed 48.0, 9.7, 10.4, 9.2, 10.9 / 12.8, 9.7,
    # 9.9, 9.2, 13.2, medians 10.4 / 9.9; the random walk stays at 42.1.
    env = FourRoomsEnv(SMALL_ROOM)
    random_walk = evaluate_policy(unit_cost_mdp(env), np.full((env.mdp.num_states, 4), 0.25))
    threshold = 0.5 * random_walk[env.layout.state_of(env.layout.start)]
    best = [min(run(seed, 100, every=10)[2][-3:]) for seed in range(5)]
    assert np.median(best) < threshold, (best, threshold)
