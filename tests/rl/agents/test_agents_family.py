"""The one network family: every trunk kind x head kinds, head selection, and the learners
(DQN, A2C, PPO) running a few updates on Box, image and Dict observations."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces

from ldlf.errors import ConfigError
from ldlf.rl.agents import A2C, PPO, A2CConfig, PPOConfig, build_network, network_for_spaces
from ldlf.rl.agents.dqn import DQN, DQNConfig
from ldlf.rl.agents.networks import ActorCritic, ProductNetwork, QNetwork
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

torch.set_num_threads(1)
ROOT = Path(__file__).resolve().parents[3]
KINDS = ["shared", "separate", "flat"]
OBS = spaces.Box(0, 1, (3,))
NVEC = [4]


def _batch(n: int = 6) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(0)
    return torch.rand(n, 3, generator=g), torch.randint(4, (n, 1), generator=g)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize(
    ("actions", "heads", "shapes"),
    [
        (spaces.Discrete(5), ("policy", "value"), {"policy": (6, 5), "value": (6, 1)}),
        (spaces.Discrete(5), ("q",), {"q": (6, 5)}),
        (spaces.Box(-1, 1, (2,)), ("policy",), {"policy": (6, 4)}),
        (spaces.Box(-1, 1, (2,)), ("q",), {"q": (6, 1)}),
        (
            spaces.Box(-1, 1, (2,)),
            ("policy", "value", "q"),
            {"policy": (6, 4), "value": (6, 1), "q": (6, 1)},
        ),
    ],
)
def test_every_trunk_and_head_combination(
    kind: str,
    actions: spaces.Space[Any],
    heads: tuple[str, ...],
    shapes: dict[str, tuple[int, int]],
) -> None:
    nvec = [6] if heads == ("q",) and isinstance(actions, spaces.Discrete) else NVEC
    net = build_network(OBS, actions, nvec, kind=kind, heads=heads, hidden=(8, 8), seed=0)
    obs, q = _batch()
    a = torch.zeros(6, 2) if not isinstance(actions, spaces.Discrete) else None
    if isinstance(net, ActorCritic):
        logits, value = net(obs, q)
        out = {"policy": logits, "value": value.unsqueeze(-1)}
    elif isinstance(net, QNetwork):
        out = {"q": net(obs, q[:, 0])}
    else:
        out = net(obs, q, a) if "q" in heads else net(obs, q)
    assert {k: tuple(v.shape) for k, v in out.items()} == shapes
    assert set(net.towers) == set(heads) and net.kind == kind


@pytest.mark.parametrize("kind", ["shared", "separate"])
@pytest.mark.parametrize("heads", [("policy", "value"), ("q",)])
def test_head_selection_by_automaton_state(kind: str, heads: tuple[str, ...]) -> None:
    """Same observation, other automaton state: another head; gradient only into it."""
    net = build_network(OBS, spaces.Discrete(5), [4], kind=kind, heads=heads, hidden=(8,), seed=0)
    obs = torch.rand(1, 3).repeat(4, 1)
    q = torch.arange(4).reshape(4, 1)
    out = net(obs, q)[0] if isinstance(net, ActorCritic) else net(obs, q[:, 0])
    assert len({tuple(r.tolist()) for r in out}) == 4
    net.zero_grad()
    one = net(obs[:1], q[2:3])[0] if isinstance(net, ActorCritic) else net(obs[:1], q[2:3, 0])
    one.sum().backward()
    w = net.towers[heads[0]].out.weight.grad
    assert w is not None and torch.count_nonzero(w[2]) > 0
    assert torch.count_nonzero(w[[0, 1, 3]]) == 0


def test_builder_returns_the_interface_and_refuses_bad_arguments() -> None:
    d = spaces.Discrete(5)
    assert type(build_network(OBS, d, NVEC)) is ActorCritic
    assert type(build_network(OBS, d, [3], heads=("q",))) is QNetwork
    assert type(build_network(OBS, d, NVEC, heads=("value",))) is ProductNetwork
    assert build_network(OBS, d, NVEC).towers["policy"].activation == "tanh"
    assert build_network(OBS, d, [3], heads=("q",)).towers["q"].activation == "relu"
    with pytest.raises(ConfigError, match="distinct heads"):
        build_network(OBS, d, NVEC, heads=("policy", "policy"))
    with pytest.raises(ConfigError, match="distinct heads"):
        build_network(OBS, d, NVEC, heads=("mean",))
    with pytest.raises(ConfigError, match="network kind"):
        build_network(OBS, d, NVEC, kind="lstm")
    with pytest.raises(ConfigError, match="Discrete or a one-dimensional Box"):
        build_network(OBS, spaces.MultiDiscrete([2, 2]), NVEC)
    with pytest.raises(ConfigError, match="nvec"):
        build_network(OBS, d, [2, 2], heads=("q",))
    box = build_network(OBS, spaces.Box(-1, 1, (2,)), NVEC, heads=("q",))
    with pytest.raises(ConfigError, match="expected the action"):
        box(*_batch())


# -- learners on other observation spaces --------------------------------------------------
class _AtomLabeler:
    """A batched labeler: atom ``a`` where ``info["a"]`` says so."""

    atoms = ("a",)

    def __call__(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
        return np.asarray(info["a"], dtype=bool).reshape(-1, 1)


class _Fake(gym.Env[Any, int]):
    """Observations of ``space`` drawn at random (seeded); ``a`` holds after action 1."""

    def __init__(self, space: spaces.Space[Any]) -> None:
        self.observation_space, self.action_space = space, spaces.Discrete(3)
        self._t = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        super().reset(seed=seed)
        self.observation_space.seed(int(self.np_random.integers(1 << 30)))
        self._t = 0
        return self.observation_space.sample(), {"a": False}

    def step(self, action: int) -> Any:
        self._t += 1
        info = {"a": bool(action == 1 and self._t >= 3)}
        return self.observation_space.sample(), 0.0, False, self._t >= 8, info


def _point_labeler() -> Any:
    sys.path.insert(0, str(ROOT / "examples" / "point"))
    try:
        import point
    finally:
        sys.path.pop(0)

    class Regions:
        atoms = tuple(point.REGIONS)

        def __call__(self, obs: Any, info: dict[str, Any]) -> np.ndarray:
            return np.array(
                [[name in point.labeler(o, {}) for name in self.atoms] for o in obs], dtype=bool
            )

    return point.PointRegions, Regions()


def _task(kind: str) -> VectorTemporalGoalWrapper:
    if kind == "point":
        make, labeler = _point_labeler()
        base = gym.vector.SyncVectorEnv([lambda: gym.wrappers.TimeLimit(make(), 30)] * 2)
        return VectorTemporalGoalWrapper(base, [("F(a & F b)", 1.0)], labeler)
    space: spaces.Space[Any] = (
        spaces.Box(0, 255, (7, 7, 3), np.uint8)
        if kind == "image"
        else spaces.Dict({"pos": spaces.Discrete(5), "v": spaces.Box(-1, 1, (2,))})
    )
    base = gym.vector.SyncVectorEnv([lambda: _Fake(space)] * 2)
    return VectorTemporalGoalWrapper(base, [("F a", 1.0)], _AtomLabeler())


ENCODED = {
    "point": "scale(2)",
    "image": "cnn-minigrid(7x7x3)",
    "dict": "dict(pos: onehot(5), v: scale(2))",
}


@pytest.mark.parametrize("obs", sorted(ENCODED))
def test_dqn_runs_updates_on_box_image_and_dict_observations(obs: str) -> None:
    agent = DQN(_task(obs), DQNConfig(learning_starts=16, batch_size=8, train_freq=2), seed=0)
    assert agent.network.encoder.describe() == ENCODED[obs]
    before = [p.detach().clone() for p in agent.network.parameters()]
    agent.learn(80, log_every=40)
    assert agent.num_updates >= 20 and agent.buffer.size == agent.global_step >= 80
    assert any(
        not torch.equal(b, p) for b, p in zip(before, agent.network.parameters(), strict=True)
    )


@pytest.mark.parametrize("obs", sorted(ENCODED))
@pytest.mark.parametrize("algo", ["a2c", "ppo"])
def test_actor_critics_run_updates_on_box_image_and_dict_observations(obs: str, algo: str) -> None:
    envs = _task(obs)
    net = network_for_spaces(
        "shared", envs.single_observation_space, envs.single_action_space, seed=0
    )
    assert net.encoder.describe() == ENCODED[obs]
    cls, cfg = (A2C, A2CConfig(n_steps=4)) if algo == "a2c" else (PPO, PPOConfig(n_steps=4))
    before = [p.detach().clone() for p in net.parameters()]
    stats = cls(envs, net, cfg, seed=0).learn(24)
    assert len(stats) >= 3 and stats[-1].step >= 24  # autoreset calls are no steps
    assert all(np.isfinite(s.loss) for s in stats)
    assert any(not torch.equal(b, p) for b, p in zip(before, net.parameters(), strict=True))


def test_running_normalisation_follows_the_observations_acted_on() -> None:
    envs = _task("point")
    net = network_for_spaces(
        "shared", envs.single_observation_space, envs.single_action_space, normalize=True, seed=0
    )
    A2C(envs, net, A2CConfig(n_steps=4), seed=0).learn(16)
    norm = net.encoder.norm
    assert norm is not None and norm.count.item() == 16  # 4 steps x 2 envs x 2 updates
    agent = DQN(_task("point"), DQNConfig(learning_starts=8, normalize_obs=True), seed=0)
    agent.learn(20, log_every=20)
    assert agent.network.encoder.norm.count.item() == 20


def test_ldlf_train_takes_the_encoding_and_evaluates_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from ldlf.cli import main

    tiny = ["--algo", "a2c", "--map", str(ROOT / "examples/maps/two_colors.txt")]
    tiny += ["--num-envs", "2"]
    tiny += ["--max-episode-steps", "20", "--hidden", "8", "--log-every", "0", "--steps", "32"]
    for encoding, inputs in (("auto", 23), ("scale", 4)):
        out = tmp_path / encoding
        assert main(["train", *tiny, "--encoding", encoding, "--out", str(out)]) == 0
        state = torch.load(out / "model.pt", weights_only=True)
        assert state["towers.policy.hidden.0.weight"].shape == (8, inputs)
        assert main(["evaluate", str(out), "--episodes", "2"]) == 0
    capsys.readouterr()
    assert main(["train", *tiny, "--encoding", "cnn", "--out", str(tmp_path / "cnn")]) == 1
    err = capsys.readouterr().err
    assert "expected an image shape" in err and "Traceback" not in err
    assert not (tmp_path / "cnn" / "model.pt").exists()
