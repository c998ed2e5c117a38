"""ldlf.rl.training.resume through ``ldlf train --resume``: a run stopped and resumed equals the run
never stopped (episodes.csv and model parameters identical), checkpoints are replaced
atomically, bad resume input is one sentence and exit status 1."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from ldlf.cli import main
from ldlf.rl.training.resume import CHECKPOINT_NAME, read_checkpoint

torch.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[3]
# these runs are A2C's (the default trainer is chosen from the spaces: --algo auto)
TINY = [
    "--algo",
    "a2c",
    "--num-envs",
    "4",
    "--max-episode-steps",
    "40",
    "--hidden",
    "16",
    "--log-every",
    "0",
]


def _train(*argv: str) -> int:
    return main(["train", *TINY, *argv])


def _same_run(a: Path, b: Path) -> None:
    assert (a / "episodes.csv").read_text() == (b / "episodes.csv").read_text()
    wa = torch.load(a / "model.pt", weights_only=True)
    wb = torch.load(b / "model.pt", weights_only=True)
    assert wa.keys() == wb.keys() and all(torch.equal(wa[k], wb[k]) for k in wa)


def test_a_shorter_run_resumed_to_the_full_budget_equals_the_full_run(tmp_path: Path) -> None:
    run = ["--seed", "3", "--counterfactual", "--checkpoint-every", "5"]
    assert _train(*run, "--steps", "2048", "--out", str(tmp_path / "full")) == 0
    assert _train(*run, "--steps", "1024", "--out", str(tmp_path / "part")) == 0
    first = read_checkpoint(tmp_path / "part")
    assert first.steps >= 1024 and first.args.agent.counterfactual
    # the flags not given are the run's; --steps extends it
    assert main(["train", "--resume", str(tmp_path / "part"), "--steps", "2048"]) == 0
    _same_run(tmp_path / "full", tmp_path / "part")
    assert read_checkpoint(tmp_path / "part").steps == read_checkpoint(tmp_path / "full").steps
    leftovers = [p.name for p in (tmp_path / "part").iterdir() if p.name.startswith(".")]
    assert leftovers == []  # no temporary checkpoint left behind


def test_a_killed_run_resumed_equals_the_run_never_killed(tmp_path: Path) -> None:
    """SIGKILL between two checkpoints of an annealed PPO run, then ``--resume`` with ``--out``."""
    run = [
        *TINY,
        "--algo",
        "ppo",
        "--anneal-lr",
        "--update-epochs",
        "2",
        "--seed",
        "1",
        "--steps",
        "2000",
    ]
    killed = tmp_path / "killed"
    cmd = [sys.executable, "-m", "ldlf", "train", *run, "--checkpoint-every", "2"]
    proc = subprocess.Popen([*cmd, "--out", str(killed)], cwd=ROOT, stderr=subprocess.PIPE)
    try:
        while not (killed / CHECKPOINT_NAME).exists() and proc.poll() is None:
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL, proc.stderr.read() if proc.stderr else ""
    assert not (killed / "episodes.csv").exists()  # killed before the end
    stopped_at = read_checkpoint(killed).updates
    assert _train(*run[len(TINY) :], "--out", str(tmp_path / "whole")) == 0
    assert main(["train", "--resume", "--out", str(killed), "--log-every", "0"]) == 0
    assert read_checkpoint(killed).updates > stopped_at
    _same_run(tmp_path / "whole", killed)


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A finished run, and folders that are no runs to resume."""
    tmp = tmp_path_factory.mktemp("resume")
    assert main(["train", *TINY, "--steps", "64", "--out", str(tmp / "run")]) == 0
    (tmp / "empty").mkdir()
    (tmp / "damaged").mkdir()
    (tmp / "damaged" / CHECKPOINT_NAME).write_bytes(b"\x80\x02not a checkpoint")
    (tmp / "model").mkdir()
    (tmp / "model" / CHECKPOINT_NAME).write_bytes((tmp / "run/model.pt").read_bytes())
    return tmp


@pytest.mark.parametrize(
    "argv,message",
    [
        (["--resume", "{tmp}/nowhere"], "no such run folder to resume"),
        (["--resume", "{tmp}/run", "--num-envs", "8"], "trained with --num-envs 4, not 8"),
        (["--resume", "{tmp}/run", "--algo", "ppo"], "trained with --algo a2c, not ppo"),
        (["--resume", "{tmp}/run", "--learning-rate", "0.5"], "--learning-rate 0.01, not 0.5"),
        (["--resume", "{tmp}/run", "--map", "{root}/examples/maps/two_colors_wall.txt"], "--map"),
        (["--resume"], "expected --resume RUN, or --resume with --out RUN"),
        (["--resume", "{tmp}/empty"], "has no checkpoint.pt to resume from"),
        (["--resume", "{tmp}/damaged"], "is not a checkpoint that can be loaded"),
        (["--resume", "{tmp}/model"], "is not a checkpoint that can be resumed"),
    ],
)
def test_bad_resume_input_is_one_sentence_and_exit_1(
    folders: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    argv = [a.format(tmp=folders, root=ROOT) for a in argv]
    assert main(["train", *argv]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_a_sync_vector_run_says_it_wrote_no_checkpoint(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _train("--steps", "64", "--vector", "sync", "--out", str(tmp_path)) == 0
    assert "note: no checkpoint: a SyncVectorEnv cannot save" in capsys.readouterr().out
    assert not (tmp_path / CHECKPOINT_NAME).exists()
    assert main(["train", "--resume", str(tmp_path)]) == 1
    assert "has no checkpoint.pt" in capsys.readouterr().err


def test_a_failed_checkpoint_write_keeps_the_old_one(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert _train("--steps", "64", "--out", str(tmp_path)) == 0
    before = (tmp_path / CHECKPOINT_NAME).read_bytes()

    def broken_disk(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", broken_disk)
    assert main(["train", "--resume", str(tmp_path), "--steps", "128"]) == 1
    assert (tmp_path / CHECKPOINT_NAME).read_bytes() == before
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_a_tabular_q_run_resumed_equals_the_run_never_stopped(tmp_path: Path) -> None:
    run = ["--algo", "q", "--num-envs", "4", "--seed", "2", "--log-every", "0"]
    run += ["--checkpoint-every", "100", "--eval-every", "1000", "--eval-episodes", "3"]
    assert main(["train", *run, "--steps", "12000", "--out", str(tmp_path / "full")]) == 0
    assert main(["train", *run, "--steps", "5000", "--out", str(tmp_path / "part")]) == 0
    assert main(["train", "--resume", str(tmp_path / "part"), "--steps", "12000"]) == 0
    _same_run(tmp_path / "full", tmp_path / "part")
    # the greedy evaluations too: the rows up to the checkpoint kept, the later ones added
    full = (tmp_path / "full" / "eval.csv").read_text()
    assert (tmp_path / "part" / "eval.csv").read_text() == full and len(full.splitlines()) == 13


def test_a_dqn_run_says_it_cannot_be_resumed_and_a_q_run_is_evaluated(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = ["train", "--steps", "200", "--num-envs", "2", "--log-every", "0"]
    assert main([*run, "--algo", "dqn", "--out", str(tmp_path / "dqn")]) == 0
    assert "note: no checkpoint: a DQN agent cannot save its training state" in (
        capsys.readouterr().out
    )
    assert main(["train", "--resume", str(tmp_path / "dqn")]) == 1
    assert "has no checkpoint.pt to resume from" in capsys.readouterr().err
    assert main([*run, "--algo", "q", "--out", str(tmp_path / "q")]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(tmp_path / "q")]) == 0
    assert "greedy episodes" in capsys.readouterr().out


def test_ctrl_c_names_the_resume_command(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import ldlf.rl.training.train as train_module

    real = train_module.save_checkpoint
    saved: list[int] = []

    def save_then_interrupt(*a: object, **kw: object) -> None:
        real(*a, **kw)  # type: ignore[arg-type]
        saved.append(1)
        if len(saved) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(train_module, "save_checkpoint", save_then_interrupt)
    argv = [*TINY, "--steps", "2048", "--checkpoint-every", "2", "--out", str(tmp_path)]
    assert main(["train", *argv]) == 130
    err = capsys.readouterr().err
    assert err.endswith(
        f"ldlf train: interrupted; continue from the last checkpoint with: "
        f"ldlf train --resume {tmp_path}\n"
    )
    assert read_checkpoint(tmp_path).updates == 4


def test_the_library_names_the_field_and_the_command_line_its_flag() -> None:
    from ldlf.cli.reporting import error_message
    from ldlf.errors import ConfigError
    from ldlf.rl.training.config import A2CConfig, Args
    from ldlf.rl.training.resume import check_resumable

    saved = Args(num_envs=4, out="run", agent=A2CConfig())
    again = Args(num_envs=8, resume="run", agent=A2CConfig())
    with pytest.raises(ConfigError) as caught:
        check_resumable(saved, again)
    assert "trained with num_envs 4, not 8" in str(caught.value)
    assert "--" not in str(caught.value) and caught.value.fields == ("num_envs",)
    assert "trained with --num-envs 4, not 8" in error_message(caught.value)
    assert "(leave --num-envs out to keep it)" in error_message(caught.value)
