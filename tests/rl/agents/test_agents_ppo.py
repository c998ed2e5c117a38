"""ldlf.rl.agents.ppo and the counterfactual critics: the PPO loss and the counterfactual
targets on hand-computed batches, seeded reproducibility, and slow learning tests."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch
from gymnasium import spaces

from ldlf import automata
from ldlf.rl.agents import (
    A2CConfig,
    ActorCritic,
    CounterfactualCritic,
    PPOConfig,
    Rollout,
    ppo_loss,
)
from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.product import GoalProduct
from ldlf.rl.training.train import Args, train

torch.set_num_threads(1)
ROOT = Path(__file__).resolve().parents[3]


def test_ppo_loss_by_hand() -> None:
    new = torch.log(torch.tensor([1.5, 0.5, 1.0]))
    old = torch.zeros(3)
    adv = torch.tensor([1.0, -1.0, 2.0])
    values, old_v, ret = torch.tensor([1.0, 0.0, 3.0]), torch.full((3,), 0.5), torch.ones(3)
    pg, vl, kl, frac = ppo_loss(new, old, adv, values, old_v, ret, 0.2, clip_vloss=True)
    # ratios 1.5, 0.5, 1: max(-A r, -A clip(r)) = max(-1.5, -1.2), max(0.5, 0.8), -2
    torch.testing.assert_close(pg, torch.tensor((-1.2 + 0.8 - 2.0) / 3))
    # clipped values 0.7, 0.3, 0.7: max of the squared errors (0, .09), (1, .49), (4, .09)
    torch.testing.assert_close(vl, torch.tensor((0.09 + 1.0 + 4.0) / 3))
    kl_by_hand = ((0.5 - math.log(1.5)) + (-0.5 - math.log(0.5)) + 0.0) / 3
    torch.testing.assert_close(kl, torch.tensor(kl_by_hand))
    torch.testing.assert_close(frac, torch.tensor(2 / 3))
    _, plain, _, _ = ppo_loss(new, old, adv, values, old_v, ret, 0.2, clip_vloss=False)
    torch.testing.assert_close(plain, torch.tensor(5.0 / 3))


class Linear(ActorCritic):
    """``V(x, q) = 10 x + q`` and a uniform policy over two actions."""

    def forward(
        self, obs: torch.Tensor, automata: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        value = 10.0 * obs[:, 0] + automata[:, 0].float() + 0.0 * self.w
        return torch.zeros(obs.shape[0], 2) + 0.0 * self.w, value

    def __init__(self) -> None:
        super().__init__(spaces.Box(-np.inf, np.inf, (1,)), spaces.Discrete(2), [3], kind="flat")
        self.w = torch.nn.Parameter(torch.zeros(()))


def test_counterfactual_targets_by_hand() -> None:
    # F(a & X F b): state 0 --a--> 1 --b--> 2 (accepting, reward 3, terminal); 0 --b--> 0
    dfa = automata.compile("F(a & X F b)")
    product = GoalProduct([dfa], [3.0])
    cf = CounterfactualCritic(Counterfactual(product), 0.5, None)
    assert cf.states.tolist() == [[0], [1]]
    # one vector step, two envs: env 0 in state 0 reads a (x 1 -> 2), env 1 in state 1
    # reads b (x 2 -> 3) and is accepted (terminated)
    T, N = 1, 2
    f = torch.zeros(T, N)
    rollout = Rollout(
        obs=torch.tensor([[[1.0], [2.0]]]),
        automata=torch.tensor([[[0], [1]]]),
        actions=torch.tensor([[0, 1]]),
        log_probs=torch.full((T, N), math.log(0.5)),
        rewards=f,
        values=f,
        next_values=f,
        terminated=torch.tensor([[False, True]]),
        dones=torch.tensor([[False, True]]),
        valid=torch.ones(T, N, dtype=torch.bool),
        next_obs=torch.tensor([[[2.0], [3.0]]]),
        next_automata=torch.tensor([[[1], [2]]]),
        base_rewards=torch.full((T, N), 0.25),
        letters=torch.tensor([[1, 2]]),
    )
    net = Linear()
    batch = cf.batch(net, rollout)
    # rows: (env 0, q 0), (env 0, q 1), (env 1, q 0), (env 1, q 1)
    # env 0, letter a: both states go to 1, nothing paid: 0.25 + 0.5 V(2, 1) = 10.75
    # env 1, letter b: q 0 stays (0.25 + 0.5 V(3, 0) = 15.25); q 1 is accepted: 0.25 + 3
    torch.testing.assert_close(batch.targets, torch.tensor([10.75, 10.75, 15.25, 3.25]))
    assert batch.mask.tolist() == [False, True, True, False]  # not the actual states
    assert batch.automata[:, 0].tolist() == [0, 1, 0, 1]
    # uniform policy: every importance ratio is 1; V(1, 1) = 11, V(2, 0) = 20
    loss = CounterfactualCritic.loss(net, batch)
    torch.testing.assert_close(loss, torch.tensor(((11 - 10.75) ** 2 + (20 - 15.25) ** 2) / 2))


def test_counterfactual_targets_include_the_shaping() -> None:
    from ldlf.rl.agents import AutomatonPotential

    dfa = automata.compile("F(a & X F b)")
    product = GoalProduct([dfa], [3.0])
    phi = AutomatonPotential([dfa], [3.0])  # Φ = 1, 2, 3 for d = 2, 1, 0
    cf = CounterfactualCritic(Counterfactual(product), 0.5, phi)
    f = torch.zeros(1, 1)
    rollout = Rollout(
        torch.tensor([[[1.0]]]),
        torch.tensor([[[0]]]),
        torch.tensor([[0]]),
        torch.full((1, 1), math.log(0.5)),
        f,
        f,
        f,
        torch.tensor([[False]]),
        torch.tensor([[False]]),
        torch.ones(1, 1, dtype=torch.bool),
        torch.tensor([[[2.0]]]),
        torch.tensor([[[0]]]),
        f,
        torch.tensor([[2]]),
    )  # letter b: state 0 stays, state 1 is accepted
    targets = cf.batch(Linear(), rollout).targets
    # q 0: 0.5 Φ(0) - Φ(0) + 0.5 V(2, 0) = -0.5 + 10; q 1: 3 + 0 - Φ(1) (terminal) = 1
    torch.testing.assert_close(targets, torch.tensor([9.5, 1.0]))


def test_counterfactual_critics_need_the_batched_env() -> None:
    with pytest.raises(ValueError, match="VectorTemporalGoalWrapper"):
        train(Args(vector="sync", num_envs=2, steps=10, agent=A2CConfig(counterfactual=True)))


@pytest.mark.parametrize("cf", [False, True])
def test_ppo_same_seed_same_run(cf: bool) -> None:
    kw = dict(
        map=str(ROOT / "examples/maps/two_colors.txt"), steps=512, num_envs=4, max_episode_steps=30
    )
    runs = [
        train(Args(**kw, seed=s, agent=PPOConfig(n_steps=16, counterfactual=cf)))  # type: ignore[arg-type]
        for s in (1, 1, 2)
    ]
    assert runs[0].episodes == runs[1].episodes
    same = [
        torch.equal(x, y) for x, y in zip(*(r.network.parameters() for r in runs[:2]), strict=True)
    ]
    other = [
        torch.equal(x, y) for x, y in zip(*(r.network.parameters() for r in runs[::2]), strict=True)
    ]
    assert all(same) and not all(other)


def _steps_to(level: float, args: Args, window: int = 100) -> tuple[float, int]:
    best = {"rate": 0.0, "step": -1}

    def stop(agent: object, stats: object) -> bool:
        eps = agent.episodes[-window:]  # type: ignore[attr-defined]
        if len(eps) == window:
            rate = float(np.mean([bool(e.success) for e in eps]))
            if rate > best["rate"]:
                best.update(rate=rate, step=stats.step)  # type: ignore[attr-defined]
        return best["rate"] < level

    train(args, stop)
    return best["rate"], int(best["step"])


def test_policy_gradient_example_smoke(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "policy_gradient_example", ROOT / "examples/train/policy_gradient.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    variants = ["a2c+cf+prog", "ppo"]
    if importlib.util.find_spec("stable_baselines3") is not None:
        variants.append("sb3-a2c")
    argv = ["--maps", "two_colors", "--variants", *variants, "--seeds", "0", "--budget", "1200"]
    assert mod.main([*argv, "--jobs", "1", "--out", str(tmp_path / "a")]) == 0
    table = (tmp_path / "a" / "table.md").read_text()
    assert all(f"| two_colors | {v} | 0/1 | > 1k |" in table for v in variants)
    assert (
        tmp_path / "a" / "two_colors.png"
    ).exists() or "matplotlib" not in capsys.readouterr().out
    assert mod.main(["--tables-from", str(tmp_path / "a"), "--out", str(tmp_path / "b")]) == 0
    assert (tmp_path / "b" / "table.md").read_text() == table
