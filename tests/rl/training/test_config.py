"""ldlf.rl.training.config and the command line generated from it: every field a flag,
defaults equal,
per-trainer defaults, round trips through args.json."""

from __future__ import annotations

import argparse
import dataclasses

import pytest

from ldlf.cli.train_command import agent_fields, args_from_namespace, flag_of, register, run_fields
from ldlf.errors import ConfigError
from ldlf.rl.training.config import ALGORITHMS, A2CConfig, Args, PPOConfig, algorithm_of


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ldlf")
    register(p.add_subparsers(dest="command", required=True))
    return p


def _train_parser() -> argparse.ArgumentParser:
    sub = _parser()._subparsers._group_actions[0]  # type: ignore[union-attr]
    return sub.choices["train"]  # type: ignore[no-any-return]


def test_every_config_field_is_a_flag() -> None:
    flags = {s for a in _train_parser()._actions for s in a.option_strings}
    names = [f.name for f in run_fields()]
    for algo in ALGORITHMS.values():
        names += [f.name for f in dataclasses.fields(algo.config)]
    assert names and all(flag_of(n) in flags for n in names)
    assert {"--vf-coef", "--max-grad-norm", "--normalize-advantage", "--steps", "--out"} <= flags
    assert "--algo" in flags and "--agent" not in flags


@pytest.mark.parametrize("key", list(ALGORITHMS))
def test_defaults_of_the_command_are_those_of_the_configs(key: str) -> None:
    algo = ALGORITHMS[key]
    ns = _parser().parse_args(["train", "--algo", algo.name, "--options", algo.options])
    args = args_from_namespace(ns)
    assert args == Args(agent=algo.config(), options=algo.options)
    assert args.algo == algo.name and algorithm_of(args.agent) is algo


def test_flags_set_the_fields() -> None:
    ns = _parser().parse_args(
        [
            "train",
            "--algo",
            "ppo",
            "--steps",
            "7",
            "--out",
            "d",
            "--hidden",
            "8,4",
            "--colors",
            "red,green",
            "--clip-coef",
            "0.3",
            "--no-normalize-advantage",
            "--vf-coef",
            "0.25",
            "--max-grad-norm",
            "1.5",
            "--target-kl",
            "0.02",
        ]
    )
    args = args_from_namespace(ns)
    assert (args.steps, args.out, args.hidden, args.colors) == (7, "d", (8, 4), ("red", "green"))
    assert args.agent == PPOConfig(
        clip_coef=0.3, normalize_advantage=False, vf_coef=0.25, max_grad_norm=1.5, target_kl=0.02
    )


def test_shared_settings_have_per_trainer_defaults_in_the_help() -> None:
    text = _train_parser().format_help()
    a2c, ppo = A2CConfig(), PPOConfig()
    assert a2c.n_steps != ppo.n_steps
    assert f"a2c: {a2c.n_steps}, ppo: {ppo.n_steps}" in " ".join(text.split())
    shared = agent_fields()
    assert set(shared["gamma"]) == set(ALGORITHMS) and set(shared["clip_coef"]) == {"ppo"}


def test_configs_validate_with_config_errors() -> None:
    with pytest.raises(ConfigError, match="n_steps >= 1"):
        A2CConfig(n_steps=0)
    with pytest.raises(ConfigError, match="optimizer in"):
        PPOConfig(optimizer="sgd")
    with pytest.raises(ConfigError, match="clip_coef > 0"):
        PPOConfig(clip_coef=0.0)
    with pytest.raises(ConfigError, match="network in"):
        Args(network="lstm")
    with pytest.raises(ConfigError, match="agent config among"):
        Args(agent=object())
    assert isinstance(ConfigError("x"), ValueError)


def test_args_round_trip_through_a_dict() -> None:
    args = Args(agent=PPOConfig(update_epochs=2), hidden=(8,), colors=("red",), steps=10)
    assert Args.from_dict({**args.to_dict(), "steps_made": 3}) == args
    assert algorithm_of(args.agent).name == "ppo"
    with pytest.raises(ConfigError, match="algo in"):
        Args.from_dict({"algo": "sarsa"})
