"""Runs that cannot be lost or misread (ldlf.rl.training.runfiles through the command line).

Seeds out of range, damaged run folders for ``ldlf plot``/``evaluate``/``train --resume``,
checkpoints whose state does not fit, truncated files, and the run folder's ownership: a
lock, atomic files, ``args.json`` as the completion mark with the digests, refusal to reuse
a finished run, a checkpoint's algorithm against the run's.  Each bad input is one sentence
on standard error and exit status 1 (2 for usage errors), never a traceback.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from run_helpers import rewrite_checkpoint

from ldlf.cli import main
from ldlf.rl.training.config import SEED_MAX
from ldlf.rl.training.resume import CHECKPOINT_NAME, read_checkpoint

torch.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[3]
TINY = [
    "--algo",
    "a2c",
    "--num-envs",
    "2",
    "--max-episode-steps",
    "20",
    "--hidden",
    "8",
    "--log-every",
    "0",
]


def _one_sentence(capsys: pytest.CaptureFixture[str], status: int, expected: int = 1) -> str:
    err = capsys.readouterr().err
    assert status == expected, err
    assert "Traceback" not in err and err.count("\n") == 1, err
    return err


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished tiny A2C run with a checkpoint."""
    out = tmp_path_factory.mktemp("runfiles") / "run"
    assert main(["train", *TINY, "--steps", "64", "--out", str(out)]) == 0
    return out


@pytest.fixture
def copy(run: Path, tmp_path: Path) -> Path:
    target = tmp_path / "run"
    shutil.copytree(run, target)
    return target


# -- 1. seeds -------------------------------------------------------------------------------
ALGOS = [
    ["--algo", "a2c"],
    ["--algo", "ppo"],
    ["--algo", "dqn"],
    ["--algo", "q"],
    ["--algo", "q", "--options", "automaton"],
    ["--algo", "a2c", "--vector", "sync"],
]


@pytest.mark.parametrize("seed", ["-1", "99999999999999999999999", str(SEED_MAX + 1)])
@pytest.mark.parametrize("algo", ALGOS, ids=lambda a: "-".join(a).replace("--", ""))
def test_a_seed_out_of_range_is_one_sentence(
    capsys: pytest.CaptureFixture[str], algo: list[str], seed: str, tmp_path: Path
) -> None:
    status = main(["train", *TINY, *algo, "--steps", "64", "--seed", seed])
    err = _one_sentence(capsys, status)
    assert f"expected --seed an integer in [0, {SEED_MAX}], actually: {seed}" in err


def test_the_largest_seed_trains_and_evaluates(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "big"
    assert main(["train", *TINY, "--steps", "64", "--seed", str(SEED_MAX), "--out", str(out)]) == 0
    assert main(["evaluate", str(out), "--episodes", "2", "--seed", str(SEED_MAX)]) == 0
    capsys.readouterr()
    for seed in ("-1", str(SEED_MAX + 1)):
        err = _one_sentence(capsys, main(["evaluate", str(out), "--seed", seed]))
        assert f"expected --seed in [0, {SEED_MAX}], actually: {seed}" in err


# -- 2, 3. damaged run folders --------------------------------------------------------------
def _edit_args(run: Path, change: Callable[[dict[str, Any]], object]) -> None:
    meta = json.loads((run / "args.json").read_text())
    new = change(meta)
    (run / "args.json").write_text(json.dumps(meta if new is None else new))


def _no_digests(run: Path) -> None:
    """A run as written before the digests (plot and evaluate read its files unchecked)."""
    _edit_args(run, lambda m: m.pop("sha256"))


def _damage_csv(run: Path, how: str) -> None:
    path = run / "episodes.csv"
    lines = path.read_bytes().splitlines(keepends=True)
    if how == "0xff":
        lines[1] = lines[1][:3] + b"\xff" + lines[1][3:]
    elif how == "long field":
        lines.insert(1, b"1," + b"7" * 140_000 + b"\n")
    elif how == "huge step":
        lines.insert(1, b"1" + b"0" * 300 + b",0,0,5,0,0,0.0\n")
    elif how == "nul":
        lines.insert(1, b"1,0,\x00,5,0,0,0.0\n")
    path.write_bytes(b"".join(lines))


@pytest.mark.parametrize(
    "how,message",
    [
        ("0xff", "expected the UTF-8 text of ldlf train's episodes.csv, actually: byte 0xff"),
        ("long field", "expected the rows of ldlf train's episodes.csv, actually: field larger"),
        ("huge step", ":2: expected step, env, return, length, success, terminated numbers"),
        ("nul", ":2: expected step, env, return, length, success, terminated numbers"),
    ],
)
def test_plot_of_a_damaged_episodes_csv_names_the_file(
    copy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], how: str, message: str
) -> None:
    _damage_csv(copy, how)
    capsys.readouterr()
    err = _one_sentence(capsys, main(["plot", str(copy), "--out", str(tmp_path / "p.png")]))
    assert "does not match the SHA-256 digest its run stored in args.json" in err
    assert str(copy / "episodes.csv") in err
    _no_digests(copy)  # read as it is: the reader's own sentence
    err = _one_sentence(capsys, main(["plot", str(copy), "--out", str(tmp_path / "p.png")]))
    assert message in err and str(copy / "episodes.csv") in err and "\x00" not in err


NESTED = "[" * 100_000 + "]" * 100_000


@pytest.mark.parametrize(
    "text,message",
    [
        (json.dumps({"window": -5}), "expected window >= 1, actually: -5"),
        (NESTED, "(a JSON object), actually: values nested too deep"),
        ("[]", "expected the args.json of a run of ldlf train (a JSON object), actually: a JSON"),
        (json.dumps({"hidden": [1000000, 1000000]}), "expected hidden sizes in [1, 65536]"),
        (json.dumps({"hidden": [4096, 8192]}), "expected at most 16777216 weights between two"),
        (json.dumps({"seed": -1}), "expected --seed an integer in [0, 4294967295]"),
        (json.dumps({"agent": 5}), "expected the settings of a run of ldlf train, actually"),
        ("\xff", "expected the args.json of a run of ldlf train (a JSON object), actually: not"),
    ],
    ids=["window", "nested", "list", "hidden", "weights", "seed", "agent", "utf8"],
)
@pytest.mark.parametrize("command", ["plot", "evaluate", "resume"])
def test_a_damaged_args_json_is_one_sentence_naming_it(
    copy: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    command: str,
    text: str,
    message: str,
) -> None:
    meta = json.loads((copy / "args.json").read_text())
    try:
        change = json.loads(text)
        merged = {**meta, **change} if isinstance(change, dict) else change
        body = json.dumps(merged)
    except (ValueError, RecursionError):
        body = text
    if command == "resume":  # the same text as the checkpoint's args
        rewrite_checkpoint(copy, lambda state: state.update(args=body))
        argv = ["train", "--resume", str(copy)]
        where = copy / CHECKPOINT_NAME
    else:
        (copy / "args.json").write_bytes(body.encode("utf-8", "surrogateescape"))
        if text == "\xff":
            (copy / "args.json").write_bytes(b"\xff{}")
        argv = ["plot", str(copy), "--out", str(tmp_path / "p.png")]
        argv = argv if command == "plot" else ["evaluate", str(copy)]
        where = copy / "args.json"
    capsys.readouterr()
    err = _one_sentence(capsys, main(argv))
    resumed = {NESTED: "resumed: args nested too deep", "[]": "a JSON list", "\xff": "resumed:"}
    if command == "resume" and text in resumed:  # the checkpoint's reader, not args.json's
        message = resumed[text]
    assert str(where) in err and message in err, err


def test_network_sizes_are_bounded_on_the_command_line(capsys: pytest.CaptureFixture[str]) -> None:
    err = _one_sentence(capsys, main(["train", *TINY, "--hidden", "1000000,1000000"]))
    assert "expected hidden sizes in [1, 65536], actually: [1000000, 1000000]" in err


# -- 4. checkpoint state out of range -------------------------------------------------------
def _set(*keys: str, value: Callable[[Any], Any]) -> Callable[[dict[str, Any]], None]:
    def change(state: dict[str, Any]) -> None:
        d = state
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value(d[keys[-1]])

    return change


@pytest.mark.parametrize(
    "change,message",
    [
        (_set("agent", "obs", value=lambda t: t[:, :2]), "expected obs of shape (2, 4)"),
        (_set("agent", "automata", value=lambda t: t * 0 + 99), "expected automaton states below"),
        (_set("envs", "automata", value=lambda t: t * 0 + 99), "expected automaton states below"),
        (_set("envs", "base", "cell", value=lambda t: t * 0 + 10**6), "expected cell in [0, "),
        (_set("envs", "base", "k", value=lambda t: t * 0 - 7), "expected k in [0, "),
        (_set("envs", "base", "x", value=lambda t: t * float("nan")), "expected x in [-0.5, "),
        (_set("envs", "base", "y", value=lambda t: t * 0 + 1e6), "expected y in [-0.5, "),
        (_set("envs", "base", "t", value=lambda t: t * 0 - 1), "expected t in [0, "),
        (_set("agent", "global_step", value=lambda v: -5), "expected global_step a count >= 0"),
        (_set("agent", "obs", value=lambda t: t * float("inf")), "expected finite observations"),
    ],
    ids=["obs", "agent-automata", "env-automata", "cell", "k", "x", "y", "t", "step", "inf"],
)
def test_a_checkpoint_state_out_of_range_is_refused_naming_it(
    copy: Path, capsys: pytest.CaptureFixture[str], change: Any, message: str
) -> None:
    rewrite_checkpoint(copy, change)
    capsys.readouterr()
    err = _one_sentence(capsys, main(["train", "--resume", str(copy), "--steps", "128"]))
    assert f"{copy / CHECKPOINT_NAME} does not fit the run it names" in err and message in err


# -- 5. truncated files ---------------------------------------------------------------------
def test_a_truncated_checkpoint_or_model_names_the_file(
    copy: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    whole = (copy / CHECKPOINT_NAME).read_bytes()
    for n in (0, 100, 5000, len(whole) // 2, len(whole) - 30):
        (copy / CHECKPOINT_NAME).write_bytes(whole[:n])
        capsys.readouterr()
        err = _one_sentence(capsys, main(["train", "--resume", str(copy), "--steps", "128"]))
        assert f"{copy / CHECKPOINT_NAME} is not a checkpoint that can be loaded: it is" in err
        assert "truncated" in err and "Invalid argument" not in err
    model = (copy / "model.pt").read_bytes()
    (copy / "model.pt").write_bytes(model[:3000])
    err = _one_sentence(capsys, main(["evaluate", str(copy)]))
    assert f"{copy / 'model.pt'} does not match the SHA-256 digest" in err
    _no_digests(copy)
    for n in (3000, len(model) // 2):
        (copy / "model.pt").write_bytes(model[:n])
        err = _one_sentence(capsys, main(["evaluate", str(copy)]))
        assert f"{copy / 'model.pt'} is not a checkpoint that can be loaded: it is" in err
        assert "truncated" in err


# -- 6. runs that cannot be lost ------------------------------------------------------------
def test_a_finished_run_is_marked_complete_with_digests_and_no_temporary_file(run: Path) -> None:
    meta = json.loads((run / "args.json").read_text())
    assert meta["complete"] is True
    for name in ("episodes.csv", "model.pt", "learning_curve.png"):
        assert meta["sha256"][name] == hashlib.sha256((run / name).read_bytes()).hexdigest()
    assert sorted(p.name for p in run.iterdir() if p.name.startswith(".")) == []


def test_a_finished_run_is_not_replaced_unless_overwrite(
    copy: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    before = (copy / "episodes.csv").read_bytes()
    capsys.readouterr()
    err = _one_sentence(capsys, main(["train", *TINY, "--steps", "64", "--out", str(copy)]))
    assert f"{copy} already holds a finished run (episodes.csv" in err and "--overwrite" in err
    assert (copy / "episodes.csv").read_bytes() == before
    argv = ["train", *TINY, "--steps", "96", "--seed", "5", "--out", str(copy), "--overwrite"]
    assert main(argv) == 0
    assert json.loads((copy / "args.json").read_text())["seed"] == 5


def test_a_checkpoint_of_another_algorithm_is_refused(
    copy: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    ppo = tmp_path / "ppo"
    assert main(["train", *TINY, "--algo", "ppo", "--steps", "64", "--out", str(ppo)]) == 0
    shutil.copy(ppo / CHECKPOINT_NAME, copy / CHECKPOINT_NAME)
    before = (copy / "episodes.csv").read_bytes()
    capsys.readouterr()
    err = _one_sentence(capsys, main(["train", "--resume", str(copy), "--steps", "128"]))
    assert f"{copy / 'args.json'} is a run of --algo a2c, but the checkpoint" in err
    assert (copy / "episodes.csv").read_bytes() == before


def test_a_flipped_bit_in_the_checkpoint_is_refused(
    copy: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = bytearray((copy / CHECKPOINT_NAME).read_bytes())
    outer = torch.load(copy / CHECKPOINT_NAME, weights_only=True)
    payload = outer["payload"].numpy().tobytes()
    at = data.find(payload[: 1 << 12])
    assert at > 0
    for offset in (100, len(payload) // 2, len(payload) - 10):
        flipped = bytearray(data)
        flipped[at + offset] ^= 0x10
        (copy / CHECKPOINT_NAME).write_bytes(bytes(flipped))
        capsys.readouterr()
        err = _one_sentence(capsys, main(["train", "--resume", str(copy), "--steps", "128"]))
        assert "does not match the SHA-256 digest stored with it" in err


def test_checkpoint_every_0_on_a_resume_removes_the_stale_checkpoint(copy: Path) -> None:
    assert (copy / CHECKPOINT_NAME).is_file()
    argv = ["train", "--resume", str(copy), "--steps", "128", "--checkpoint-every", "0"]
    assert main(argv) == 0
    assert not (copy / CHECKPOINT_NAME).exists()
    assert json.loads((copy / "args.json").read_text())["steps"] >= 128


def _start(out: Path, *extra: str) -> subprocess.Popen[bytes]:
    cmd = [sys.executable, "-m", "ldlf", "train", *TINY, "--steps", "200000", *extra]
    return subprocess.Popen([*cmd, "--out", str(out)], cwd=ROOT, stderr=subprocess.PIPE)


def _wait_for(path: Path, proc: subprocess.Popen[bytes], timeout: float = 120) -> None:
    end = time.monotonic() + timeout
    while not path.exists() and proc.poll() is None and time.monotonic() < end:
        time.sleep(0.02)
    assert path.exists(), proc.stderr.read() if proc.stderr and proc.poll() is not None else ""


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL], ids=["SIGTERM", "SIGKILL"])
def test_a_folder_is_owned_by_one_run_and_a_killed_run_is_incomplete(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], sig: signal.Signals
) -> None:
    out = tmp_path / "s"
    proc = _start(out, "--checkpoint-every", "2")
    try:
        _wait_for(out / CHECKPOINT_NAME, proc)
        capsys.readouterr()
        err = _one_sentence(capsys, main(["train", *TINY, "--steps", "64", "--out", str(out)]))
        assert f"{out} is in use by another ldlf train (process {proc.pid})" in err
        err = _one_sentence(capsys, main(["train", "--resume", str(out), "--steps", "64"]))
        assert "is in use by another ldlf train" in err
        proc.send_signal(sig)
    finally:
        proc.wait()
    assert proc.returncode == -sig
    assert not (out / "args.json").exists()  # not complete
    # plot draws what there is, with a warning; evaluate refuses
    capsys.readouterr()
    err = _one_sentence(capsys, main(["evaluate", str(out)]))
    assert f"{out} is an incomplete run: it has no args.json" in err
    # the lock died with the process: the run resumes to its end
    stopped_at = read_checkpoint(out).steps
    assert main(["train", "--resume", str(out), "--steps", str(stopped_at + 64)]) == 0
    assert json.loads((out / "args.json").read_text())["complete"] is True


def test_plot_warns_about_an_incomplete_run(copy: Path, tmp_path: Path) -> None:
    (copy / "args.json").unlink()
    cmd = [sys.executable, "-m", "ldlf", "plot", str(copy), "--out", str(tmp_path / "p.png")]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    assert done.stderr == (
        f"ldlf plot: warning: {copy} is an incomplete run: it has no args.json, which a run "
        "writes last (killed, or still running; its checkpoint.pt can be resumed); its curve "
        "is what it wrote so far\n"
    )
    assert (tmp_path / "p.png").stat().st_size > 0


# -- 7. actions and steps after the end -----------------------------------------------------
BAD_ACTIONS = [2.5, "2", True, np.float64(1.0), np.array([1]), None, -1, 5]


@pytest.mark.parametrize("action", BAD_ACTIONS, ids=repr)
def test_an_action_outside_the_action_space_is_refused(action: Any) -> None:
    import gymnasium as gym

    from ldlf.rl.envs import ENV_ID
    from ldlf.rl.envs.office import OfficeWorld

    env = gym.make(ENV_ID, disable_env_checker=True)
    env.reset(seed=0)
    assert not env.action_space.contains(action) or isinstance(action, bool)
    with pytest.raises(ValueError, match="an integer of the action space|expected an action in"):
        env.step(action)
    office = OfficeWorld()
    office.reset(seed=0)
    with pytest.raises(ValueError, match="expected an action in 0..3"):
        office.step(action)
    env.step(np.int64(2))  # NumPy integers and 0-d integer arrays are actions
    env.step(np.array(4))


def test_vector_envs_refuse_float_and_bool_actions() -> None:
    from ldlf.rl.envs.vector import SapientinoVectorEnv

    envs = SapientinoVectorEnv(2)
    envs.reset(seed=0)
    for actions in (np.array([2.5, 1.0]), np.array([True, False]), np.array(["2", "1"])):
        with pytest.raises(ValueError, match="expected integer actions"):
            envs.step(actions)
    envs.step(np.array([2, 4]))


def test_stepping_after_termination_warns_once_and_pays_nothing() -> None:
    import warnings

    import gymnasium as gym

    from ldlf.rl.envs import ENV_ID
    from ldlf.rl.wrapper import TemporalGoalWrapper

    base = gym.make(ENV_ID, disable_env_checker=True)
    env = TemporalGoalWrapper(base, [("tt", 1.0)], lambda o, i: set())
    env.reset(seed=0)
    _, reward, terminated, _, _ = env.step(0)
    assert terminated and reward == 1.0
    with pytest.warns(UserWarning, match="already returned terminated = True") as seen:
        for _ in range(3):
            _, reward, terminated, _, info = env.step(0)
            assert reward == 0.0 and terminated and not info["goal_rewards"].any()
    assert len(seen) == 1  # once per episode
    env.reset(seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert env.step(0)[1] == 1.0  # a new episode pays again, without a warning


def test_a_resume_into_another_finished_run_is_refused(
    copy: Path, run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    other = tmp_path / "other"
    shutil.copytree(run, other)
    capsys.readouterr()
    argv = ["train", "--resume", str(copy), "--out", str(other), "--steps", "128"]
    err = _one_sentence(capsys, main(argv))
    assert f"{other} already holds a finished run" in err
