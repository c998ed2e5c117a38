"""Bad constructor arguments and goal lists raise the project's ConfigError (a ValueError)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from ldlf import ConfigError, LdlfError, RewardSpec, parse
from ldlf.rl import TemporalGoalWrapper, VectorTemporalGoalWrapper
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler, SapientinoVectorEnv
from ldlf.rl.goals import resolve_goals
from ldlf.rl.labelers import IndexLabeler
from ldlf.rl.product import check_rules

ROOT = Path(__file__).resolve().parents[3]


def _spec(name: str) -> RewardSpec:
    return RewardSpec(name, parse("F a"), 1.0, 1)


CASES: dict[str, Callable[[], object]] = {
    "no goals": lambda: resolve_goals([]),
    "duplicate goal names": lambda: resolve_goals([_spec("g"), _spec("g")]),
    "infinite reward": lambda: resolve_goals([("F a", float("inf"))]),
    "reward rule": lambda: check_rules("accept", "never"),
    "termination rule": lambda: TemporalGoalWrapper(
        SapientinoCase(), [("F red", 1.0)], SapientinoLabeler(), terminate_on="always"
    ),
    "vector reward rule": lambda: VectorTemporalGoalWrapper(
        SapientinoVectorEnv(2), [("F red", 1.0)], IndexLabeler("i", ("red",)), reward_on="x"
    ),
    "no colours": lambda: SapientinoCase(colors=[]),
    "dynamics": lambda: SapientinoCase(dynamics="hovering"),
    "render mode": lambda: SapientinoCase(render_mode="pdf"),
    "num_envs": lambda: SapientinoVectorEnv(0),
    "labeler atoms": lambda: IndexLabeler("i", ("a", "a")),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_config_error(case: str) -> None:
    with pytest.raises(ConfigError) as info:
        CASES[case]()
    assert isinstance(info.value, LdlfError) and isinstance(info.value, ValueError)
    assert str(info.value).startswith("expected ")
