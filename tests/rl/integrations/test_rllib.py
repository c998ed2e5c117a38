"""Ray RLlib as a client: the multi-head RLModule, and PPO on a local Ray instance.

Skipped without the ``ray`` extra.  The module test runs without a Ray instance; the
training test starts one (two env runners, a few iterations) and shuts it down: it is
marked slow (starting the runner processes alone takes 20-90 s on a loaded 2-core machine).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

pytest.importorskip("ray.rllib", reason="ray[rllib] not installed (the ray extra)")
import ray  # noqa: E402
from ray.rllib.core.columns import Columns  # noqa: E402
from ray.rllib.core.rl_module.rl_module import RLModuleSpec  # noqa: E402

from ldlf.rl.integrations.rllib import (  # noqa: E402
    ENV_NAME,
    MultiHeadRLModule,
    make_product_env,
    ppo_config,
    register_product_env,
)

ROOT = Path(__file__).resolve().parents[3]


def _module(network: str) -> tuple[MultiHeadRLModule, object]:
    env = make_product_env({"max_episode_steps": 30})
    spec = RLModuleSpec(
        module_class=MultiHeadRLModule,
        observation_space=env.observation_space,
        action_space=env.action_space,
        model_config={"network": network, "seed": 0},
    )
    return spec.build(), env


@pytest.mark.parametrize("network", ["shared", "separate", "flat"])
def test_module_selects_the_head_of_each_automaton_state(network: str) -> None:
    torch.set_num_threads(1)
    module, env = _module(network)
    obs = torch.tensor(np.tile(env.reset(seed=0)[0]["obs"], (4, 1)))
    automata = torch.tensor([[0], [1], [2], [3]])
    batch = {Columns.OBS: {"obs": obs, "automata": automata}}
    out = module.forward_train(batch)
    logits, value = module.net(obs, automata)
    assert torch.equal(out[Columns.ACTION_DIST_INPUTS], logits)
    assert torch.equal(module.compute_values(batch), value)
    if network != "flat":  # same observation, another automaton state: another head
        assert not torch.allclose(logits[0], logits[1])
    assert module.forward_inference(batch)[Columns.ACTION_DIST_INPUTS].shape == (4, 5)


def test_module_and_env_config_reject_bad_input() -> None:
    with pytest.raises(ValueError, match="expected network in"):
        _module("cnn")
    with pytest.raises(ValueError, match="actually also: \\['colours'\\]"):
        make_product_env({"colours": ["red"]})
    assert register_product_env() == ENV_NAME


@pytest.mark.slow
def test_rllib_ppo_trains_on_a_local_ray_instance_with_two_env_runners() -> None:
    torch.set_num_threads(1)
    env_vars = {"OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    ray.init(
        num_cpus=3,
        include_dashboard=False,
        log_to_driver=False,
        runtime_env={"env_vars": env_vars},
    )
    try:
        config = ppo_config(
            num_env_runners=2,
            num_envs_per_env_runner=2,
            train_batch_size=400,
            minibatch_size=100,
            num_epochs=2,
            env_config={"max_episode_steps": 25},
        )
        algo = config.build_algo()
        before = {k: v.clone() for k, v in algo.get_module().net.state_dict().items()}
        results = [algo.train() for _ in range(3)]
        module = algo.get_module()
        assert isinstance(module, MultiHeadRLModule)
        after = module.net.state_dict()
        assert any(not torch.equal(before[k], after[k]) for k in before)  # PPO updated it
        assert results[-1]["num_env_steps_sampled_lifetime"] >= 3 * 400
        runners = results[-1]["env_runners"]
        assert runners["num_episodes_lifetime"] > 0 and runners["episode_len_max"] <= 25
        assert algo.env_runner_group.num_healthy_remote_workers() == 2
        algo.stop()
    finally:
        ray.shutdown()
