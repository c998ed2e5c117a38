"""DQN over the product: the loss on a hand-computed batch, counterfactual minibatches,
the multi-head Q-networks, seeded runs and a short learning run (slow)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
import torch
from gymnasium import spaces

from ldlf.errors import ConfigError
from ldlf.rl.agents.dqn import DQN, DQNConfig, QBatch, dqn_loss
from ldlf.rl.agents.networks import QNetwork, build_network
from ldlf.rl.agents.offpolicy import steps_to_threshold
from ldlf.rl.envs import OFFICE_ATOMS, OfficeVectorEnv, SapientinoVectorEnv, order_formula
from ldlf.rl.labelers import IndexLabeler
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

torch.set_num_threads(1)


class TableQ(QNetwork):
    """Q(s, q, a) = table[q, a], whatever the observation (for hand computation)."""

    kind = "table"

    def __init__(self, table: list[list[float]]) -> None:
        t = torch.tensor(table)
        box = spaces.Box(-np.inf, np.inf, (1,))
        super().__init__(box, spaces.Discrete(t.shape[1]), t.shape[0], kind="flat", hidden=(1,))
        self.table = torch.nn.Parameter(t)

    def forward(self, obs: torch.Tensor, head: torch.Tensor) -> torch.Tensor:
        return self.table[head.long()]


def make_q_network(
    kind: str,
    obs_dim: int,
    num_actions: int,
    num_heads: int,
    *,
    obs_low: np.ndarray | None = None,
    obs_high: np.ndarray | None = None,
    encoding: str = "scale",
    hidden: tuple[int, ...] = (64, 64),
    seed: int | None = None,
) -> QNetwork:
    low = np.full(obs_dim, -np.inf) if obs_low is None else obs_low
    high = np.full(obs_dim, np.inf) if obs_high is None else obs_high
    box = spaces.Box(low.astype(np.float32), high.astype(np.float32))
    net = build_network(
        box,
        spaces.Discrete(num_actions),
        [num_heads],
        kind=kind,
        heads=("q",),
        hidden=hidden,
        encoding=encoding,
        seed=seed,
    )
    assert isinstance(net, QNetwork)
    return net


def hand_batch() -> QBatch:
    z = torch.zeros(2, 1)
    return QBatch(
        obs=z,
        next_obs=z,
        actions=torch.tensor([0, 1]),
        heads=torch.tensor([[0, 1], [1, 1]]),
        next_heads=torch.tensor([[1, 2], [2, 0]]),
        rewards=torch.tensor([[0.0, 1.0], [0.5, 0.0]]),
        terminated=torch.tensor([[False, True], [False, False]]),
    )


ONLINE = [[1.0, 2.0], [0.5, -1.0], [3.0, 0.0]]
TARGET = [[0.0, 4.0], [2.0, 1.0], [1.0, 5.0]]


def test_dqn_loss_by_hand() -> None:
    online, target = TableQ(ONLINE), TableQ(TARGET)
    loss, q = dqn_loss(online, target, hand_batch(), gamma=0.5, double=False)
    # Q(s, q_k, a): sample 0 action 0 in heads 0, 1; sample 1 action 1 in heads 1, 1
    assert q.tolist() == [[1.0, 0.5], [-1.0, -1.0]]
    # targets: r + 0.5 * max_b target[q', b] (none for the terminated one)
    y = [[0.0 + 0.5 * 2.0, 1.0], [0.5 + 0.5 * 5.0, 0.0 + 0.5 * 4.0]]
    flat_q = [v for row in q.tolist() for v in row]
    errors = [yy - qq for yy, qq in zip([v for row in y for v in row], flat_q, strict=True)]
    huber = [0.5 * e * e if abs(e) < 1 else abs(e) - 0.5 for e in errors]
    assert loss.item() == pytest.approx(sum(huber) / 4)


def test_double_dqn_loss_by_hand() -> None:
    online, target = TableQ(ONLINE), TableQ(TARGET)
    loss, _ = dqn_loss(online, target, hand_batch(), gamma=0.5, double=True)
    # the online network picks b at q' (head 1: action 0, head 2: action 0, head 0: action 1)
    y = [[0.0 + 0.5 * 2.0, 1.0], [0.5 + 0.5 * 1.0, 0.0 + 0.5 * 4.0]]
    q = [[1.0, 0.5], [-1.0, -1.0]]
    errors = [a - b for ya, qa in zip(y, q, strict=True) for a, b in zip(ya, qa, strict=True)]
    huber = [0.5 * e * e if abs(e) < 1 else abs(e) - 0.5 for e in errors]
    assert loss.item() == pytest.approx(sum(huber) / 4)


def test_loss_gradient_reaches_only_the_selected_entries() -> None:
    online, target = TableQ(ONLINE), TableQ(TARGET)
    loss, _ = dqn_loss(online, target, hand_batch(), gamma=0.5, double=False)
    loss.backward()
    g = online.table.grad
    assert g is not None
    assert g[2].abs().sum() == 0 and g[0, 1] == 0 and g[1, 0] != 0 and g[1, 1] != 0


@pytest.mark.parametrize("kind", ["shared", "separate", "flat"])
def test_values_of_several_heads_match_one_head_at_a_time(kind: str) -> None:
    net = make_q_network(kind, 3, 4, 5, hidden=(8, 8), seed=0)
    obs = torch.randn(6, 3, generator=torch.Generator().manual_seed(0))
    heads = torch.tensor([[0, 4, 2]] * 6)
    many = net.values(obs, heads)
    for k in range(3):
        one = net(obs, heads[:, k])
        assert torch.allclose(many[:, k], one, atol=1e-6)


def test_onehot_encoding_codes_each_coordinate_on_its_grid() -> None:
    # Sapientino on a 10 x 7 map: x 0..9, y 0..6, cos and sin -1..1 -> 10 + 7 + 3 + 3 inputs
    low, high = np.array([-0.5, -0.5, -1.0, -1.0]), np.array([9.5, 6.5, 1.0, 1.0])
    net = make_q_network("shared", 4, 5, 3, obs_low=low, obs_high=high, encoding="onehot")
    assert net.in_features == 23
    x = net.encoder(torch.tensor([[3.0, 2.0, 6e-17, 1.0], [0.0, 6.0, -1.0, 0.0]]))
    hot = [torch.nonzero(row).flatten().tolist() for row in x]
    assert hot == [[3, 10 + 2, 17 + 1, 20 + 2], [0, 10 + 6, 17 + 0, 20 + 1]]
    assert net(torch.zeros(2, 4), torch.tensor([0, 2])).shape == (2, 5)
    for kind in ("separate", "flat"):
        other = make_q_network(kind, 4, 5, 3, obs_low=low, obs_high=high, encoding="onehot")
        assert other(torch.zeros(2, 4), torch.tensor([0, 2])).shape == (2, 5)
    with pytest.raises(ValueError, match="expected finite observation bounds"):
        make_q_network("shared", 4, 5, 3, encoding="onehot")
    with pytest.raises(ValueError, match="expected an encoding"):
        make_q_network("shared", 4, 5, 3, obs_low=low, obs_high=high, encoding="bits")


def office(n: int = 2) -> VectorTemporalGoalWrapper:
    return VectorTemporalGoalWrapper(
        OfficeVectorEnv(n, max_episode_steps=1000),
        "examples/office/coffee.ltlf",
        IndexLabeler("object_index", OFFICE_ATOMS),
    )


def test_counterfactual_minibatch_replays_each_transition_in_every_acting_state() -> None:
    agent = DQN(office(), DQNConfig(learning_starts=10**9), seed=0)
    for _ in range(50):
        agent.step()
    idx = np.arange(agent.buffer.size)
    batch = agent.batch(idx)
    table, acting = agent.product.table, agent.product.acting
    assert batch.heads.shape == (len(idx), len(acting))
    cols = agent.buffer.columns[idx]
    np.testing.assert_array_equal(
        batch.next_heads.numpy(), table.next[acting[None, :], cols[:, None]]
    )
    # the actual transition is one of the counterfactual ones, with the same outcome
    for i in idx.tolist():
        k = int(np.flatnonzero(acting == agent.buffer.heads[i])[0])
        assert int(batch.next_heads[i, k]) == agent.buffer.next_heads[i]
        assert float(batch.rewards[i, k]) == pytest.approx(agent.buffer.rewards[i])
        assert bool(batch.terminated[i, k]) == agent.buffer.terminated[i]
    plain = DQN(office(), DQNConfig(learning_starts=10**9, counterfactual=False), seed=0)
    for _ in range(5):
        plain.step()
    assert plain.batch(np.arange(4)).heads.shape == (4, 1)


def test_crm_double_dqn_target_from_the_tables_by_hand() -> None:
    """The loss of a counterfactual minibatch equals the double-DQN target built by hand.

    Every stored transition is replayed in every acting state k: target
    ``r_goal(k, l) + r_base + γ (1 - term(k, l)) Q_target(δ(k, l), argmax_b Q_online(δ(k, l), b))``.
    """
    agent = DQN(office(), DQNConfig(learning_starts=10**9), seed=0)
    for _ in range(60):
        agent.step()
    n, a = agent.product.num_states, agent.product.num_actions
    g = np.random.default_rng(3)
    on, tg = g.normal(size=(n, a)), g.normal(size=(n, a))
    idx = np.arange(agent.buffer.size)
    batch = agent.batch(idx)
    gamma = 0.9
    loss, q = dqn_loss(TableQ(on.tolist()), TableQ(tg.tolist()), batch, gamma, double=True)
    table, acting, buf = agent.product.table, agent.product.acting, agent.buffer
    errors = []
    for i in idx.tolist():
        col = buf.columns[i]
        for kk, k in enumerate(acting.tolist()):
            k2 = table.next[k, col]
            done = table.terminated[k, col] or buf.base_terminated[i]
            boot = 0.0 if done else tg[k2, int(np.argmax(on[k2]))]
            y = table.rewards[k, col] + buf.base_rewards[i] + gamma * boot
            assert float(q.detach()[i, kk]) == pytest.approx(on[k, buf.actions[i]], abs=1e-6)
            errors.append(y - on[k, buf.actions[i]])
    # the batch holds counterfactual terminations (the sink, decorations) and bootstraps
    assert batch.terminated.any() and not batch.terminated.all()
    e = np.abs(np.array(errors))
    huber = np.where(e < 1.0, 0.5 * e * e, e - 0.5)
    assert loss.item() == pytest.approx(huber.mean(), rel=1e-5)


@pytest.mark.parametrize(("num_envs", "train_freq", "updates"), [(4, 2, 6), (4, 8, 1), (2, 8, 0)])
def test_gradient_steps_per_environment_step(num_envs: int, train_freq: int, updates: int) -> None:
    """One gradient step per ``train_freq`` environment steps over all sub-environments."""
    cfg = DQNConfig(learning_starts=0, batch_size=4, train_freq=train_freq)
    agent = DQN(office(num_envs), cfg, seed=0)
    agent.step()  # the first row of every sub-environment is a transition: owed num_envs
    agent.step()
    agent.step()
    assert agent.num_updates == updates


def test_epsilon_decays_linearly() -> None:
    agent = DQN(office(), DQNConfig(exploration_steps=500, epsilon_end=0.1), seed=0)
    agent.global_step = 250
    assert agent.epsilon == pytest.approx(1.0 - 0.5 * 0.9)
    agent.global_step = 900
    assert agent.epsilon == pytest.approx(0.1)


def test_seeded_runs_repeat() -> None:
    def run() -> tuple[list[int], list[torch.Tensor]]:
        agent = DQN(office(), DQNConfig(learning_starts=100, batch_size=8), seed=1)
        agent.learn(600)
        return [e.step for e in agent.episodes], list(agent.network.parameters())

    (e1, p1), (e2, p2) = run(), run()
    assert e1 == e2 and all(torch.equal(a, b) for a, b in zip(p1, p2, strict=True))


def test_bad_config() -> None:
    with pytest.raises(ConfigError, match="expected batch_size >= 1"):
        DQNConfig(batch_size=0)
    with pytest.raises(ConfigError, match="expected a network kind"):
        DQN(office(), DQNConfig(), network="wide")


def dqn_steps_to_0_9(seed: int, budget: int) -> int | None:
    """Two colours, DQN + counterfactual experience (tuned defaults, 8 envs): the step at
    which the moving training success over 100 episodes first reaches 0.9 (the run stops
    there), None if not within ``budget``."""
    torch.set_num_threads(1)
    base = SapientinoVectorEnv(8, "examples/maps/two_colors.txt", max_episode_steps=400)
    env = VectorTemporalGoalWrapper(
        base,
        [(order_formula(base.colors), 1.0)],
        IndexLabeler("beep_color_index", base.map_colors),
    )
    agent = DQN(env, DQNConfig(), seed=seed)

    def hit(a: DQN) -> int | None:
        return steps_to_threshold(a.episodes, np.array([e.success for e in a.episodes]), 0.9)

    agent.learn(budget, lambda a, _: hit(a) is None, log_every=5_000)
    return hit(agent)


#: about twice the median of seeds 0-4 (benchmarks/results/slow_tests.json)
DQN_BUDGET = 90_000


@pytest.mark.slow
def test_dqn_with_counterfactual_experience_learns_two_colours(
    seed_sweep: Callable[..., object],
) -> None:
    """At least 3 of seeds 0-4 reach 0.9 within the budget; it fails if learning breaks
    (e.g. with the raw scaled input it never gets there; γ = 0.99 also reaches 0.9 first and
    collapses later, which this budget does not see)."""
    seed_sweep(
        lambda seed: dqn_steps_to_0_9(seed, DQN_BUDGET),
        seeds=5,
        need=3,
        budget=DQN_BUDGET,
        what="DQN + counterfactual experience, two colours",
    )


def test_docstring_examples() -> None:
    import doctest

    import ldlf.rl.agents.dqn as dqn
    import ldlf.rl.agents.networks as networks

    for module in (dqn, networks):
        result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
        assert result.attempted > 0 and result.failed == 0
