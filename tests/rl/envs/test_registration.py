"""The gymnasium ids are known in a fresh interpreter, without importing ldlf first.

Gymnasium 1.x has no plugin entry points; the wheel ships ``_ldlf_gymnasium.pth``, which
``site`` processes at start-up.  ``site.addsitedir`` processes a folder's ``.pth`` files the
same way, so the checkout's own ``.pth`` line is tested in every environment; where the
package is installed as a wheel (CI), the plain ``import gymnasium; gymnasium.make(...)``
is run as well.
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
import sysconfig
from pathlib import Path

import gymnasium as gym
import pytest

from ldlf.rl.envs import ENV_ID, FOUR_ROOMS_ID, MAX_EPISODE_STEPS, OFFICE_ENV_ID, SapientinoCase

ROOT = Path(__file__).resolve().parents[3]
PTH = "_ldlf_gymnasium.pth"

MAKE_BOTH = (
    "import gymnasium, sys\n"
    "assert 'ldlf' not in sys.modules, 'imported before make'\n"
    "env = gymnasium.make('ldlf/SapientinoCase-v0')\n"
    "obs, _ = env.reset(seed=0)\n"
    "n = 0\n"
    "while True:\n"
    "    n += 1\n"
    "    _, _, terminated, truncated, _ = env.step(3)\n"
    "    if terminated or truncated: break\n"
    "assert n == 400 and truncated, n\n"
    "rooms = gymnasium.make('ldlf/FourRooms-v0')\n"
    "gymnasium.make('ldlf/OfficeWorld-v0').reset(seed=0)\n"
    "assert 0 <= rooms.reset(seed=0)[0] < 104\n"
    "print('ok', type(env.unwrapped).__name__, type(rooms.unwrapped).__name__)\n"
)


def _hook_module():
    spec = importlib.util.spec_from_file_location(
        "_ldlf_gymnasium_checkout", ROOT / "_ldlf_gymnasium.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _run(
    code: str, cwd: Path, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True, text=True, timeout=120
    )


def test_pth_line_registers_on_gymnasium_import_in_a_fresh_interpreter(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LDLF_NO_GYMNASIUM_HOOK")}
    code = f"import site; site.addsitedir({str(ROOT)!r})\n" + MAKE_BOTH
    done = _run(code, tmp_path, env)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["ok", "SapientinoCase", "FourRoomsEnv"]


def test_hook_can_be_switched_off(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["LDLF_NO_GYMNASIUM_HOOK"] = "1"
    code = (
        f"import sys; sys.path.insert(0, {str(ROOT)!r})\n"
        "import _ldlf_gymnasium; _ldlf_gymnasium.install()\n"
        "import gymnasium\n"
        "assert 'ldlf/SapientinoCase-v0' not in gymnasium.registry\n"
    )
    done = _run(code, tmp_path, env)
    assert done.returncode == 0, done.stderr


def test_installed_wheel_registers_without_any_ldlf_import(tmp_path: Path) -> None:
    site_dirs = {sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
    if not any((Path(d) / PTH).is_file() for d in site_dirs):
        pytest.skip(f"ldlf is not installed from a wheel here (no {PTH}: editable or checkout)")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "LDLF_NO_GYMNASIUM_HOOK")}
    done = _run(MAKE_BOTH, tmp_path, env)
    assert done.returncode == 0, done.stderr


def test_hook_table_agrees_with_the_package_registration() -> None:
    hook = _hook_module()
    assert set(hook.ENV_SPECS) == {ENV_ID, OFFICE_ENV_ID, FOUR_ROOMS_ID}
    for env_id, kwargs in hook.ENV_SPECS.items():
        spec = gym.spec(env_id)
        assert spec.entry_point == kwargs["entry_point"]
        assert spec.vector_entry_point == kwargs.get("vector_entry_point")
        assert spec.max_episode_steps == kwargs.get("max_episode_steps")
    hook.register_envs()  # idempotent: every id is known already


def test_shipped_pth_is_the_one_line_the_hook_documents() -> None:
    assert (ROOT / PTH).read_text() == "import _ldlf_gymnasium; _ldlf_gymnasium.install()\n"
    assert PTH in (ROOT / "MANIFEST.in").read_text()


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
