"""One registry of gymnasium ids, registered on import of ``ldlf.rl.envs``.

Gymnasium's documented conventions: ``import ldlf.rl.envs`` then ``gymnasium.make(id)``, or
``gymnasium.make("ldlf.rl.envs:" + id)`` in a fresh interpreter (gymnasium imports the
module named before the colon).  ldlf installs no start-up hook: a plain ``import
gymnasium`` knows none of its ids.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

from ldlf.rl.envs import (
    ENV_ID,
    FOUR_ROOMS_ID,
    MAX_EPISODE_STEPS,
    OFFICE_ENV_ID,
    SapientinoCase,
    register_envs,
)
from ldlf.rl.envs.registration import ENV_SPECS

MAKE_ALL = (
    "import gymnasium, sys\n"
    "assert 'ldlf' not in sys.modules, 'imported before make'\n"
    "env = gymnasium.make('ldlf.rl.envs:ldlf/SapientinoCase-v0')\n"
    "obs, _ = env.reset(seed=0)\n"
    "n = 0\n"
    "while True:\n"
    "    n += 1\n"
    "    _, _, terminated, truncated, _ = env.step(3)\n"
    "    if terminated or truncated: break\n"
    "assert n == 400 and truncated, n\n"
    "rooms = gymnasium.make('ldlf.rl.envs:ldlf/FourRooms-v0')\n"
    "gymnasium.make('ldlf/OfficeWorld-v0').reset(seed=0)\n"
    "assert 0 <= rooms.reset(seed=0)[0] < 104\n"
    "print('ok', type(env.unwrapped).__name__, type(rooms.unwrapped).__name__)\n"
)


def _run(code: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True, text=True, timeout=120
    )


def test_module_prefixed_id_makes_the_env_in_a_fresh_interpreter(tmp_path: Path) -> None:
    done = _run(MAKE_ALL, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["ok", "SapientinoCase", "FourRoomsEnv"]


def test_plain_gymnasium_import_registers_nothing_of_ldlf(tmp_path: Path) -> None:
    done = _run("import gymnasium; print('ldlf/SapientinoCase-v0' in gymnasium.registry)", tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["False"]


def test_import_registers_every_id_of_the_one_registry() -> None:
    assert register_envs() == (ENV_ID, OFFICE_ENV_ID, FOUR_ROOMS_ID) == tuple(ENV_SPECS)
    for env_id, kwargs in ENV_SPECS.items():
        spec = gym.spec(env_id)
        assert spec.entry_point == kwargs["entry_point"]
        assert spec.vector_entry_point == kwargs.get("vector_entry_point")
        assert spec.max_episode_steps == kwargs.get("max_episode_steps")
    assert ENV_SPECS[ENV_ID]["max_episode_steps"] == MAX_EPISODE_STEPS


def test_direct_construction_is_bounded_like_the_registered_id() -> None:
    env = SapientinoCase()
    assert env.max_episode_steps == MAX_EPISODE_STEPS == gym.spec(ENV_ID).max_episode_steps
    env.reset(seed=0)
    flags = [env.step(3)[3] for _ in range(MAX_EPISODE_STEPS)]
    assert flags == [False] * (MAX_EPISODE_STEPS - 1) + [True]
    env.reset()
    assert env.step(3)[3] is False  # the count restarts on reset


def test_made_env_has_one_limit_owned_by_time_limit() -> None:
    env = gym.make(ENV_ID, max_episode_steps=MAX_EPISODE_STEPS + 100)
    assert env.unwrapped.max_episode_steps is None  # the TimeLimit, not the env, truncates
    env.reset(seed=0)
    steps = 0
    while True:
        steps += 1
        if env.step(3)[3]:
            break
    assert steps == MAX_EPISODE_STEPS + 100


def test_vector_entry_point_gets_the_registered_limit() -> None:
    envs = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
    assert envs.unwrapped.max_episode_steps == MAX_EPISODE_STEPS
    envs.close()


@pytest.mark.parametrize("bad", [0, -3, 2.5, True, "400"])
def test_max_episode_steps_is_validated(bad: object) -> None:
    with pytest.raises(ValueError, match="expected max_episode_steps >= 1 or None, actually"):
        SapientinoCase(max_episode_steps=bad)  # type: ignore[arg-type]
