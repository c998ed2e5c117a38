"""SAC over the product: the losses on a hand-computed batch, actions inside the Box bounds,
counterfactual minibatches, a few updates on the Box-action point task, ``--algo sac``."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from ldlf.cli import main
from ldlf.errors import ConfigError
from ldlf.rl.agents.offpolicy import greedy_success, relabel
from ldlf.rl.agents.sac import (
    SAC,
    SACConfig,
    actor_loss,
    critic_loss,
    critic_target,
    squashed_sample,
    temperature_loss,
    to_bounds,
)
from ldlf.rl.training.config import Args
from ldlf.rl.training.train import build_sac, train
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

torch.set_num_threads(1)

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"
SPEC = str(EXAMPLES / "point" / "abc.ltlf")


def _example(relative: str) -> Any:
    spec = importlib.util.spec_from_file_location(Path(relative).stem, EXAMPLES / relative)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


#: the benchmark script (its batched point task) and the user's point environment
bench = _example("continuous/sac_crm.py")
point = _example("point/point.py")


def point_task(n: int = 2, low: float | None = None, high: float | None = None) -> Any:
    """The point task; with ``low``/``high``, its velocity Box rescaled to those bounds."""
    if low is None:
        return bench.make_point_task(n, max_episode_steps=30)

    def make() -> gym.Env[Any, Any]:
        env = point.PointRegions(continuous=True)
        lo, hi = np.full(2, low, np.float32), np.full(2, high, np.float32)
        return gym.wrappers.TimeLimit(gym.wrappers.RescaleAction(env, lo, hi), 30)

    base = gym.vector.SyncVectorEnv([make] * n)
    return VectorTemporalGoalWrapper(base, SPEC, bench.PointLabeler(point.REGIONS))


# --- the losses, by hand ----------------------------------------------------------------


def test_squashed_sample_by_hand() -> None:
    mean, log_std, noise = (
        torch.tensor([[0.5]]),
        torch.tensor([[math.log(2.0)]]),
        torch.tensor([[1.0]]),
    )
    a, logp = squashed_sample(mean, log_std, noise)
    u = 0.5 + 2.0 * 1.0
    gauss = -0.5 * 1.0**2 - math.log(2.0) - 0.5 * math.log(2 * math.pi)
    assert a.item() == pytest.approx(math.tanh(u))
    assert logp.item() == pytest.approx(gauss - math.log(1 - math.tanh(u) ** 2), rel=1e-5)


def test_squashed_sample_matches_torch_tanh_normal() -> None:
    g = torch.Generator().manual_seed(0)
    mean, log_std = torch.randn(6, 3, generator=g), torch.randn(6, 3, generator=g) * 0.5
    noise = torch.randn(6, 3, generator=g)
    a, logp = squashed_sample(mean, log_std, noise)
    dist = torch.distributions.TransformedDistribution(
        torch.distributions.Normal(mean, log_std.exp()),
        [torch.distributions.TanhTransform()],
    )
    assert torch.allclose(logp, dist.log_prob(a).sum(-1), atol=1e-3)


def test_critic_target_by_hand() -> None:
    r = torch.tensor([[1.0, 0.0], [0.5, 2.0]])
    term = torch.tensor([[False, True], [False, False]])
    q1 = torch.tensor([[2.0, 9.0], [1.0, 4.0]])
    q2 = torch.tensor([[3.0, 9.0], [0.0, 5.0]])
    logp = torch.tensor([[-1.0, 7.0], [2.0, 0.0]])
    y = critic_target(r, term, q1, q2, logp, gamma=0.5, alpha=0.1)
    # r + 0.5 (min(q1, q2) - 0.1 logp), nothing after a termination
    expected = [[1.0 + 0.5 * (2.0 + 0.1), 0.0], [0.5 + 0.5 * (0.0 - 0.2), 2.0 + 0.5 * 4.0]]
    assert torch.allclose(y, torch.tensor(expected))


def test_critic_actor_and_temperature_losses_by_hand() -> None:
    q1, q2 = torch.tensor([1.0, 2.0]), torch.tensor([0.0, 3.0])
    y = torch.tensor([0.5, 1.0])
    assert critic_loss(q1, q2, y).item() == pytest.approx(
        ((0.5**2 + 1.0**2) + (0.5**2 + 2.0**2)) / 2
    )
    logp = torch.tensor([-1.0, 1.0])
    # mean of alpha logp - min(q1, q2) = mean(-0.2 - 0, 0.2 - 2)
    assert actor_loss(q1, q2, logp, 0.2).item() == pytest.approx((-0.2 + 0.2 - 2.0) / 2)
    log_alpha = torch.tensor(math.log(0.2), requires_grad=True)
    loss = temperature_loss(log_alpha, logp, target_entropy=-2.0)
    assert loss.item() == pytest.approx(-math.log(0.2) * ((-1 - 2) + (1 - 2)) / 2)
    loss.backward()
    assert log_alpha.grad is not None
    # entropy -logp (mean 0) above the target (-2): the gradient step lowers alpha
    assert log_alpha.grad.item() == pytest.approx(2.0)


def test_agent_critic_loss_with_gamma_zero_is_the_error_to_the_rewards() -> None:
    agent = SAC(point_task(), SACConfig(gamma=0.0, learning_starts=10), hidden=(8,), seed=0)
    agent.learn(40)
    b = agent.batch(np.arange(6))
    net = agent.network
    k = b.heads.shape[1]
    obs = b.obs.repeat_interleave(k, 0)
    act = b.actions.repeat_interleave(k, 0)
    heads = b.heads.reshape(-1)
    q = [net.value(c, obs, act, heads).view(-1, k) for c in net.critics]
    expected = sum(((qi - b.rewards) ** 2).mean() for qi in q)
    assert agent.critic_losses(b).detach().item() == pytest.approx(
        float(expected.detach()), rel=1e-6
    )


# --- actions inside the bounds ------------------------------------------------------------


@settings(max_examples=20, deadline=None)
@given(
    st.floats(-5, 5).flatmap(lambda lo: st.tuples(st.just(lo), st.floats(lo + 0.01, lo + 10))),
    st.lists(st.floats(-1, 1), min_size=2, max_size=2),
)
def test_to_bounds_stays_inside_any_box(bounds: tuple[float, float], unit: list[float]) -> None:
    lo, hi = np.float32(bounds[0]), np.float32(bounds[1])
    out = to_bounds(np.array([unit, [-1, -1], [1, 1]]), np.full(2, lo), np.full(2, hi))
    assert (out >= lo).all() and (out <= hi).all()
    assert out[1].tolist() == [lo, lo] and out[2].tolist() == [hi, hi]


@settings(max_examples=8, deadline=None)
@given(
    st.floats(-3, 3).flatmap(lambda lo: st.tuples(st.just(lo), st.floats(lo + 0.01, lo + 5))),
    st.integers(0, 3),
)
def test_actions_inside_the_box_bounds(bounds: tuple[float, float], seed: int) -> None:
    lo, hi = bounds
    env = point_task(3, lo, hi)
    agent = SAC(env, SACConfig(learning_starts=0), hidden=(8,), seed=seed)
    box = env.single_action_space
    with torch.no_grad():  # saturate the policy: the squashed means sit on the bounds
        for p in agent.network.actor.parameters():
            p.mul_(50.0)
    x = np.random.default_rng(seed).uniform(0, 1, (64, 2)).astype(np.float32)
    h = np.zeros(64, dtype=np.int64)
    for deterministic in (True, False):
        a = agent.act(x, h, deterministic)
        assert a.shape == (64, 2) and a.dtype == np.float32
        assert all(box.contains(row) for row in a), (box, a.min(), a.max())
    agent.learn(12)  # the actions the agent steps with, through the env's bounds check
    assert (np.abs(agent.buffer.actions[: agent.buffer.size]) <= 1.0).all()


def test_unbounded_or_discrete_action_spaces_are_refused() -> None:
    with pytest.raises(ConfigError, match="expected tasks with the same Box action space"):
        SAC(bench.make_point_task(2, continuous=False))

    class Unbounded(gym.ActionWrapper[Any, Any, Any]):
        def __init__(self, env: gym.Env[Any, Any]) -> None:
            super().__init__(env)
            self.action_space = gym.spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)

        def action(self, action: Any) -> Any:
            return action

    def make() -> gym.Env[Any, Any]:
        return Unbounded(point.PointRegions(continuous=True))

    env = VectorTemporalGoalWrapper(
        gym.vector.SyncVectorEnv([make] * 2), SPEC, bench.PointLabeler(point.REGIONS)
    )
    with pytest.raises(ConfigError, match="expected a Box action space with finite bounds"):
        SAC(env)


# --- counterfactual batches ----------------------------------------------------------------


def test_counterfactual_batch_replays_every_acting_state() -> None:
    agent = SAC(point_task(4), SACConfig(learning_starts=10_000), hidden=(8,), seed=1)
    agent.learn(400)
    buf, prod = agent.buffer, agent.product
    idx = np.arange(buf.size)
    crm = agent.batch(idx)
    k = len(prod.acting)
    assert crm.heads.shape == (buf.size, k) and (crm.heads == torch.from_numpy(prod.acting)).all()
    table = prod.table
    cols = buf.columns[idx]
    assert (crm.next_heads.numpy() == table.next[prod.acting[None], cols[:, None]]).all()
    # in its actual state, a transition's relabelling is the transition the wrapper made
    for i in range(buf.size):
        j = int(np.flatnonzero(prod.acting == buf.heads[i])[0])
        assert crm.next_heads[i, j] == buf.next_heads[i]
        assert crm.rewards[i, j].item() == pytest.approx(float(buf.rewards[i]))
        assert bool(crm.terminated[i, j]) == bool(buf.terminated[i])
    plain = relabel(prod, buf, idx, counterfactual=False)
    assert plain.heads.shape == (buf.size, 1) and (plain.heads[:, 0] == buf.heads[idx]).all()


def test_counterfactual_rewards_come_from_the_automaton() -> None:
    # a stored step into region c: only the state that has seen a then b is paid (episodes
    # start outside the regions: the acting states are "none yet", "a", "a then b")
    agent = SAC(
        point_task(2), SACConfig(learning_starts=10_000), hidden=(8,), seed=0, start_letters=[0]
    )
    assert len(agent.product.acting) == 3
    atoms = agent.product.tasks[0].product.atoms
    c_col = agent.product.table.column(1 << atoms.index("c"))
    agent.buffer.add(
        obs=np.zeros((1, 2)), next_obs=np.zeros((1, 2)), actions=np.zeros((1, 2)),
        heads=np.zeros(1), next_heads=np.zeros(1), rewards=np.zeros(1),
        terminated=np.zeros(1, bool), base_rewards=np.zeros(1),
        base_terminated=np.zeros(1, bool), columns=np.array([c_col]),
    )  # fmt: skip
    b = agent.batch(np.array([0]))
    paid = b.rewards[0].numpy()
    assert sorted(paid.tolist()) == [0.0] * (len(paid) - 1) + [1.0]
    j = int(np.argmax(paid))
    assert bool(b.terminated[0, j])  # the goal is accepted: the episode ends
    assert agent.product.table.satisfied[int(b.next_heads[0, j])].all()


# --- runs -----------------------------------------------------------------------------------


def _weights(agent: SAC) -> list[torch.Tensor]:
    return [p.detach().clone() for p in agent.network.parameters()]


def test_a_few_updates_on_the_point_task_are_seeded_and_finite() -> None:
    cfg = SACConfig(learning_starts=100, batch_size=16, train_freq=2)
    runs = []
    for _ in range(2):
        agent = SAC(point_task(4), cfg, hidden=(16, 16), seed=3)
        before = _weights(agent)
        progress = agent.learn(400, log_every=200)
        runs.append((agent, progress))
    (a, pa), (b, pb) = runs
    # one update per 2 sub-environment steps from step 100 on (autoreset steps count too)
    assert (400 - 100) // 2 <= a.num_updates <= (400 - 100) // 2 * 1.2
    assert all(math.isfinite(p.critic_loss) and math.isfinite(p.actor_loss) for p in pa)
    assert any(not torch.equal(x, y) for x, y in zip(before, _weights(a), strict=True))
    assert all(torch.equal(x, y) for x, y in zip(_weights(a), _weights(b), strict=True))
    assert [p.critic_loss for p in pa] == [p.critic_loss for p in pb]
    assert a.alpha != SACConfig().init_alpha  # the temperature is tuned
    rate = greedy_success(
        lambda x, h: a.act(x, h, deterministic=True), a.product, point_task(3), seed=0
    )
    assert 0.0 <= rate <= 1.0


def test_build_sac_from_args_runs_on_a_box_action_env() -> None:
    # ldlf train builds SapientinoCase (discrete) envs; a Box env goes through the factory
    args = Args(agent=SACConfig(learning_starts=50, batch_size=8), hidden=(8,), seed=0)
    assert args.algo == "sac" and args.learner == "sac shared + crm"
    agent = build_sac(point_task(2), args)
    assert isinstance(agent, SAC)
    agent.learn(120)
    assert agent.global_step >= 120 and agent.num_updates > 0
    assert set(agent.network.state_dict()) >= {
        "actor.towers.q.out.weight",
        "critic1.towers.q.out.weight",
    }


def test_train_with_sac_on_a_discrete_env_says_why_not(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(ConfigError, match="Box action space"):
        train(Args(agent=SACConfig(), steps=10, num_envs=2))
    assert main(["train", "--algo", "sac", "--steps", "10", "--num-envs", "2"]) == 1
    err = capsys.readouterr().err
    assert "expected tasks with the same Box action space" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_sac_config_is_validated() -> None:
    with pytest.raises(ConfigError, match="expected tau in"):
        SACConfig(tau=1.5)
    with pytest.raises(ConfigError, match="init_alpha > 0"):
        SACConfig(init_alpha=0.0)
    with pytest.raises(ConfigError, match="expected vector batched with algo sac"):
        Args(agent=SACConfig(), vector="sync")


def test_pointmaze_task_labels_its_regions_and_trains() -> None:
    pytest.importorskip("gymnasium_robotics")
    pytest.importorskip("mujoco")
    maze = _example("pointmaze/pointmaze.py")
    xy = np.array([[1.0, -1.0, 0, 0], [-1.0, 1.0, 0, 0], [-1.0, -1.0, 0, 0], [0.0, -1.0, 0, 0]])
    rows = maze.RegionLabeler()(xy, {})
    assert [set(np.array(maze.RegionLabeler.atoms)[r]) for r in rows] == [
        {"a"},
        {"b"},
        {"c"},
        set(),
    ]
    assert [maze.labeler(o, {}) for o in xy] == [{"a"}, {"b"}, {"c"}, set()]
    env = maze.make_task(2, max_episode_steps=20)
    obs, _ = env.reset(seed=0)
    assert obs["obs"].shape == (2, 4) and not maze.RegionLabeler()(obs["obs"], {}).any()
    agent = SAC(env, SACConfig(learning_starts=20, batch_size=8), hidden=(8,), start_letters=[0])
    agent.learn(60)
    assert agent.num_updates > 0 and len(agent.episodes) >= 2  # 20-step episodes
    assert len(agent.product.acting) == 2  # "a not yet", "a seen, b not yet"


def test_policy_is_the_greedy_actor_and_leaves_training_draws_alone() -> None:
    agent = SAC(point_task(3, -2.0, 3.0), SACConfig(learning_starts=10), hidden=(8,), seed=0)
    agent.learn(30)
    obs = {
        "obs": np.random.default_rng(0).uniform(0, 1, (5, 2)).astype(np.float32),
        "automata": np.zeros((5, 1), dtype=np.int64),
    }
    start = np.ones(5, dtype=bool)
    greedy = agent.policy(greedy=True).act(obs, start)
    heads = agent.product.global_ids(0, obs["automata"])
    assert np.array_equal(greedy, agent.act(obs["obs"], heads, deterministic=True))
    state = agent.generator.get_state()
    sampled = agent.policy(greedy=False, seed=1).act(obs, start)
    assert torch.equal(state, agent.generator.get_state())
    assert sampled.shape == (5, 2) and ((sampled >= -2.0) & (sampled <= 3.0)).all()
    assert not np.array_equal(sampled, greedy)
    again = agent.policy(greedy=False, seed=1).act(obs, start)
    assert np.array_equal(sampled, again)
