"""``ldlf train --algo dqn|q [--options automaton]``: outputs, bad combinations, learning."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest
import torch

from ldlf.cli import main
from ldlf.errors import ConfigError
from ldlf.rl.training.config import Args, DQNConfig, HRMConfig, QConfig, algorithm

torch.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[3]
TWO = str(ROOT / "examples" / "maps" / "two_colors.txt")


def _train(tmp_path: Path, *argv: str) -> tuple[int, str, str]:
    proc = subprocess.run(
        [sys.executable, "-m", "ldlf", "train", *argv],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
    )
    return proc.returncode, proc.stdout, proc.stderr


@pytest.mark.parametrize(
    ("argv", "learner", "config"),
    [
        (["--algo", "q", "--counterfactual"], "q + crm", QConfig()),
        (["--algo", "q", "--no-counterfactual", "--epsilon", "0.2"], "q", None),
        (
            ["--algo", "dqn", "--learning-starts", "200", "--batch-size", "8"],
            "dqn shared + crm",
            None,
        ),
        (["--algo", "q", "--options", "automaton"], "q + hrm", HRMConfig()),
    ],
)
def test_tiny_runs_write_every_output(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    argv: list[str],
    learner: str,
    config: object,
) -> None:
    out = tmp_path / "run"
    status = main(
        ["train", *argv, "--map", TWO, "--steps", "1500", "--num-envs", "4", "--out", str(out)]
    )
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert f"trained {learner} for 15" in captured.out
    assert "step " in captured.err and "success@100" in captured.err  # the progress line
    for name in ("episodes.csv", "model.pt", "args.json", "learning_curve.png"):
        assert (out / name).stat().st_size > 0, name
    meta = json.loads((out / "args.json").read_text())
    args = Args.from_dict(meta)
    assert args.algo == argv[1] and args.learner == learner and meta["steps"] >= 1500
    if config is not None:
        assert args.agent == config
    with open(out / "episodes.csv") as fh:
        header = next(csv.reader(fh))
    assert header[:3] == ["step", "env", "return"]


def test_a_tabular_model_starts_a_new_run(tmp_path: Path) -> None:
    first, second = tmp_path / "a", tmp_path / "b"
    common = ["train", "--algo", "q", "--map", TWO, "--num-envs", "4", "--steps", "2000"]
    assert main([*common, "--out", str(first)]) == 0
    table = torch.load(first / "model.pt")["q"]
    assert table.shape == (630, 4, 5) and not torch.all(table == 2.0)  # learned, not q_init
    resumed = [*common, "--steps", "4", "--init-from", str(first / "model.pt")]
    assert main([*resumed, "--out", str(second)]) == 0
    after = torch.load(second / "model.pt")["q"]  # one vector step later: the same table
    assert float((after == table).double().mean()) > 0.99
    # a model of another learner is refused with one sentence
    assert main([*common, "--options", "automaton", "--init-from", str(first / "model.pt")]) == 1


@pytest.mark.parametrize(
    ("argv", "status", "message"),
    [
        (["--algo", "a2c", "--options", "automaton"], 2, "--options automaton with --algo q"),
        (["--algo", "dqn", "--options", "automaton"], 2, "actually: --algo dqn"),
        (["--algo", "dqn", "--epsilon", "0.1"], 2, "--epsilon: not a setting of --algo dqn"),
        (
            ["--algo", "q", "--options", "automaton", "--counterfactual"],
            2,
            "--counterfactual: not a setting of --algo q --options automaton",
        ),
        (["--algo", "q", "--vector", "sync"], 1, "expected --vector batched with --algo q"),
        (["--algo", "dqn", "--shaping", "1"], 1, "expected --shaping 0 with --algo dqn"),
        (["--algo", "q", "--learning-rate", "2"], 1, "learning_rate in (0, 1]"),
        (["--algo", "dqn", "--network", "flat", "--batch-size", "0"], 1, "--batch-size >= 1"),
    ],
)
def test_bad_combinations_exit_with_one_sentence(
    tmp_path: Path, argv: list[str], status: int, message: str
) -> None:
    code, out, err = _train(tmp_path, *argv, "--steps", "10")
    assert code == status and out == ""
    assert message in err and "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("ldlf train: ")


def test_args_refuse_a_config_of_other_options() -> None:
    with pytest.raises(ConfigError, match="options automaton"):
        Args(agent=QConfig(), options="automaton")
    with pytest.raises(ConfigError, match="actually: --algo dqn"):
        algorithm("dqn", "automaton")
    assert Args(agent=DQNConfig(), network="flat").learner == "dqn flat + crm"


@pytest.mark.slow
def test_q_with_counterfactual_experience_learns_two_colours(
    tmp_path: Path, seed_sweep: Callable[..., object]
) -> None:
    """Through the command line: the final moving success (100 episodes) of a 100k-step run
    is at least 0.9 on 4 of seeds 0-4 (benchmarks/results/slow_tests.json; ~4 CPU-s a run)."""
    budget = 100_000

    def run(seed: int) -> int | None:
        out = tmp_path / f"run{seed}"
        argv = ["train", "--algo", "q", "--counterfactual", "--map", TWO, "--num-envs", "16"]
        assert main([*argv, "--steps", str(budget), "--seed", str(seed), "--out", str(out)]) == 0
        meta = json.loads((out / "args.json").read_text())
        return int(meta["steps"]) if meta["final_success_rate"] >= 0.9 else None

    seed_sweep(run, seeds=5, need=4, budget=budget + 16, what="ldlf train --algo q, two colours")
