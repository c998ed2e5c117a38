"""The count bonus of DQN's ``exploration="count"``: its values on a hand-made sequence,
the bonus of counterfactual samples, and that the default leaves DQN unchanged."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from gymnasium import spaces

from ldlf.cli import main
from ldlf.errors import ConfigError
from ldlf.rl.agents.dqn import DQN, DQNConfig
from ldlf.rl.agents.exploration import CountBonus
from ldlf.rl.envs import SapientinoVectorEnv, order_formula
from ldlf.rl.labelers import IndexLabeler
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

torch.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[3]


def test_bonus_on_a_hand_made_sequence() -> None:
    b = CountBonus(3, [-0.5, -0.5], [3.5, 2.5], beta=0.5)
    assert b.shape == (5, 4)
    # state 1 visits cell (1, 2) three times, state 0 visits (0, 0) once
    b.update(np.array([1, 1, 0]), np.array([[1.0, 2.0], [1.2, 1.9], [0.0, 0.0]]))
    b.update(np.array([1]), np.array([[0.6, 2.4]]))
    assert b.counts.sum() == 4
    states = np.array([[1, 0, 2], [0, 1, 2]])
    obs = np.array([[1.0, 2.0], [0.0, 0.0]])
    done = np.array([[False, False, False], [False, False, True]])
    got = b.bonus(states, obs, done)
    np.testing.assert_allclose(got, [[0.5 / np.sqrt(3), 0.5, 0.5], [0.5, 0.5, 0.0]], rtol=1e-6)
    # positions outside the bounds go to the border cells
    assert b.cells(np.array([[-9.0, 99.0]])).tolist() == [b.cells(np.array([[0.0, 3.0]]))[0]]


def test_bad_bonus_settings() -> None:
    with pytest.raises(ConfigError, match="expected bonus_beta >= 0"):
        DQNConfig(exploration="count", bonus_beta=-1.0)
    with pytest.raises(ConfigError, match="expected finite bounds"):
        CountBonus(2, [0.0, -np.inf], [1.0, 1.0], beta=1.0)
    with pytest.raises(ConfigError, match="expected a Box observation space"):
        CountBonus.for_space(spaces.Discrete(3), 2, beta=1.0)


def sapientino(n: int = 2) -> VectorTemporalGoalWrapper:
    base = SapientinoVectorEnv(n, max_episode_steps=60)
    return VectorTemporalGoalWrapper(
        base, [(order_formula(base.colors), 1.0)], IndexLabeler("beep_color_index", base.map_colors)
    )


def test_counterfactual_samples_get_the_bonus_of_their_own_automaton_state() -> None:
    cfg = DQNConfig(learning_starts=10**9, exploration="count", bonus_beta=0.3)
    agent = DQN(sapientino(), cfg, seed=0)
    plain = DQN(sapientino(), DQNConfig(learning_starts=10**9), seed=0)
    for _ in range(300):
        agent.step()
        plain.step()
    bonus = agent.bonus
    assert bonus is not None
    # every stored transition counted once, under its actual next joint state
    assert bonus.counts.sum() == agent.buffer.size
    idx = np.arange(agent.buffer.size)
    batch, base = agent.batch(idx), plain.batch(idx)
    nxt, term = batch.next_heads.numpy(), batch.terminated.numpy()
    cells = bonus.cells(agent.buffer.next_obs[idx])
    want = np.where(term, 0.0, 0.3 / np.sqrt(np.maximum(bonus.counts[nxt, cells[:, None]], 1)))
    np.testing.assert_allclose(batch.rewards.numpy() - base.rewards.numpy(), want, atol=1e-6)
    # the relabelled states differ in their counts: the actual one is visited, others are not
    assert len(np.unique(want[~term].round(6))) > 1


def test_default_exploration_leaves_dqn_unchanged() -> None:
    """``exploration="count"`` with ``beta=0`` makes the same updates as the default."""

    def run(cfg: DQNConfig) -> tuple[list[float], list[torch.Tensor]]:
        agent = DQN(sapientino(), cfg, seed=3)
        losses = []
        while agent.num_updates < 40:
            before = agent.num_updates
            agent.step()
            if agent.num_updates > before:
                losses.append(agent._losses[-1])
        return losses, [p.detach().clone() for p in agent.network.parameters()]

    common = {"learning_starts": 50, "batch_size": 8, "train_freq": 2}
    default = DQNConfig(**common)  # type: ignore[arg-type]
    assert default.exploration == "epsilon" and DQN(sapientino(), default).bonus is None
    l1, p1 = run(default)
    l2, p2 = run(DQNConfig(exploration="count", bonus_beta=0.0, **common))  # type: ignore[arg-type]
    l3, _ = run(DQNConfig(exploration="count", bonus_beta=0.2, **common))  # type: ignore[arg-type]
    assert l1 == l2 and all(torch.equal(a, b) for a, b in zip(p1, p2, strict=True))
    assert l1 != l3


def test_ldlf_train_with_the_count_bonus(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    argv = ["train", "--algo", "dqn", "--exploration", "count", "--bonus-beta", "0.1"]
    argv += ["--map", str(ROOT / "examples" / "maps" / "two_colors.txt"), "--steps", "600"]
    argv += ["--num-envs", "2", "--learning-starts", "100", "--batch-size", "8", "--out", str(out)]
    assert main(argv) == 0, capsys.readouterr().err
    agent = json.loads((out / "args.json").read_text())["agent"]
    assert agent["exploration"] == "count" and agent["bonus_beta"] == 0.1
    assert main([*argv[:4], "--exploration", "visits", *argv[4:]]) == 2
    assert "count" in capsys.readouterr().err
