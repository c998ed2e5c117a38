"""``ldlf evaluate RUN --json`` for every trainer (a2c, ppo, dqn, q, HRM) on tiny runs: one JSON
object, the same figures as the library's evaluate, and the drawing of a tabular run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch

from ldlf.cli import main
from ldlf.rl.training.evaluate import evaluate, load_run

torch.set_num_threads(1)

TINY = ["--num-envs", "2", "--max-episode-steps", "20", "--hidden", "8", "--log-every", "0"]
TRAINERS = {
    "a2c": ["--algo", "a2c"],
    "ppo": ["--algo", "ppo", "--n-steps", "16"],
    "dqn": ["--algo", "dqn", "--learning-starts", "32", "--batch-size", "8"],
    "q": ["--algo", "q", "--counterfactual"],
    "hrm": ["--algo", "q", "--options", "automaton"],
}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("trainers")
    out = {}
    for name, flags in TRAINERS.items():
        out[name] = root / name
        argv = ["train", *flags, *TINY, "--steps", "200", "--eval-episodes", "2"]
        assert main([*argv, "--out", str(out[name])]) == 0
    return out


@pytest.mark.parametrize("name", list(TRAINERS))
def test_evaluate_json_for_every_trainer(
    runs: dict[str, Path], name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    assert main(["evaluate", str(runs[name]), "--json", "--episodes", "3", "--seed", "5"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert {"success_rate", "mean_return", "mean_length", "episodes"} <= set(record)
    args, agent = load_run(runs[name])
    ev = evaluate(args, agent, episodes=3, seed=5)
    assert record["episodes"] == 3 and record["greedy"] is True
    assert record["success_rate"] == ev.success_rate and record["mean_length"] == ev.mean_length
    assert 1 <= record["mean_length"] <= 20
    # the run's final greedy evaluation is in its args.json
    final = json.loads((runs[name] / "args.json").read_text())["final_eval"]
    assert final["episodes"] == 2 and final["step"] >= 200


def test_evaluate_text_names_the_learner_and_renders_a_tabular_run(
    runs: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    png = tmp_path / "q.png"
    assert main(["evaluate", str(runs["q"]), "--episodes", "2", "--render", str(png)]) == 0
    text = capsys.readouterr().out
    assert "(q + crm): 2 greedy episodes" in text and png.stat().st_size > 0
    assert main(["evaluate", str(runs["hrm"]), "--episodes", "2", "--sample"]) == 0
    assert "(q + hrm): 2 sampled episodes" in capsys.readouterr().out
