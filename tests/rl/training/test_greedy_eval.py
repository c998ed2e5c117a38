"""Greedy evaluation during training (``--eval-every``): its own environments seeded apart
from the training ones, eval.csv, final_eval, a training that evaluating does not change,
the progress line and ``ldlf plot`` of eval.csv."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch

from ldlf.cli import main
from ldlf.rl.envs.sapientino import SapientinoCase
from ldlf.rl.envs.vector import SapientinoVectorEnv
from ldlf.rl.training.config import A2CConfig, Args, QConfig
from ldlf.rl.training.evaluation import EVAL_COLUMNS, eval_seed, read_eval_csv
from ldlf.rl.training.train import train

torch.set_num_threads(1)


@pytest.mark.parametrize("vector", ["sync", "batched"])
def test_evaluation_envs_are_seeded_apart_from_the_training_envs(
    vector: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    seen: list[tuple[int, int]] = []  # (id of the env, seed) of every seeded reset
    cls = SapientinoCase if vector == "sync" else SapientinoVectorEnv
    original = cls.reset

    def spy(self: object, *, seed: int | None = None, options: object = None) -> object:
        if seed is not None:
            seen.append((id(self), seed))
        return original(self, seed=seed, options=options)  # type: ignore[arg-type]

    monkeypatch.setattr(cls, "reset", spy)
    agent = A2CConfig(n_steps=4) if vector == "sync" else QConfig()
    args = Args(
        steps=64,
        num_envs=3,
        seed=7,
        max_episode_steps=10,
        vector=vector,
        agent=agent,
        eval_every=32,
        eval_episodes=5,
    )
    res = train(args)
    assert len(res.evaluations) >= 2
    first_env = seen[0][0]
    n_train = 3 if vector == "sync" else 1
    training = {s for _, s in seen[:n_train]}
    evaluation = {s for _, s in seen[n_train:]}
    assert first_env not in {e for e, _ in seen[n_train:]}  # other environment objects
    assert training == ({7, 8, 9} if vector == "sync" else {7})
    # the same episodes every evaluation: seeds from eval_seed, never a training seed
    start = eval_seed(7, 3)
    # 5 episodes on 3 envs: resets seeded start (episodes 0-2) and start + 3 (episodes 3-4;
    # its third sub-environment, seeded start + 5, runs no counted episode)
    expected = set(range(start, start + 6)) if vector == "sync" else {start, start + 3}
    assert evaluation == expected and not evaluation & set(range(7, 10))


def test_eval_csv_has_the_columns_and_a_row_per_period(tmp_path: Path) -> None:
    out = tmp_path / "run"
    args = Args(
        steps=3000,
        num_envs=4,
        max_episode_steps=30,
        agent=QConfig(),
        out=str(out),
        eval_every=1000,
        eval_episodes=3,
    )
    res = train(args)
    header = (out / "eval.csv").read_text().splitlines()[0].split(",")
    assert tuple(header) == EVAL_COLUMNS
    rows = read_eval_csv(out / "eval.csv")
    assert rows == res.evaluations and len(rows) == 3
    assert [r.step // 1000 for r in rows] == [1, 2, 3] and rows[-1].step == res.steps
    assert all(r.episodes == 3 and 1 <= r.mean_length <= 30 for r in rows)
    meta = json.loads((out / "args.json").read_text())
    assert meta["final_eval"] == rows[-1].to_dict() and meta["eval_every"] == 1000
    assert res.files["eval"] == out / "eval.csv"


def test_default_evaluates_every_tenth_with_out_and_never_without(tmp_path: Path) -> None:
    assert Args(steps=5000, out=str(tmp_path)).eval_period == 500
    assert Args(steps=5000).eval_period == 0
    assert Args(steps=5000, out=str(tmp_path), eval_episodes=0).eval_period == 0
    assert (
        train(Args(steps=200, num_envs=2, max_episode_steps=10, agent=QConfig())).evaluations == []
    )


@pytest.mark.parametrize("agent", [QConfig(), A2CConfig(n_steps=4)], ids=["q", "a2c"])
def test_evaluating_does_not_change_the_training(agent: object, tmp_path: Path) -> None:
    kw = dict(steps=600, num_envs=3, max_episode_steps=15, agent=agent, seed=2)
    plain = train(Args(**kw, eval_episodes=0))  # type: ignore[arg-type]
    evaluated = train(Args(**kw, eval_every=100, eval_episodes=4))  # type: ignore[arg-type]
    assert len(evaluated.evaluations) >= 4
    assert evaluated.episodes == plain.episodes
    for a, b in zip(
        plain.network.state_dict().values(), evaluated.network.state_dict().values(), strict=True
    ):
        assert torch.equal(a, b)


def test_progress_line_and_plot_show_the_greedy_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    argv = ["train", "--algo", "q", "--num-envs", "4", "--max-episode-steps", "20"]
    argv += ["--steps", "2000", "--eval-every", "500", "--eval-episodes", "2", "--log-every", "1"]
    assert main([*argv, "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "greedy 0.00@" in captured.err or "greedy 1.00@" in captured.err
    assert "greedy evaluation at step 2000 (2 episodes" in captured.out
    for curves in ("greedy", "both", "training"):
        png = tmp_path / f"{curves}.png"
        assert main(["plot", str(out), "--out", str(png), "--curves", curves]) == 0
        assert png.stat().st_size > 0
    (out / "eval.csv").unlink()
    capsys.readouterr()
    assert main(["plot", str(out), "--out", str(tmp_path / "x.png"), "--curves", "greedy"]) == 1
    assert "has no eval.csv" in capsys.readouterr().err


def test_negative_eval_settings_are_one_sentence(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["train", "--eval-every", "-5", "--steps", "10"]) == 1
    assert "expected eval_every >= 0, actually: -5" in capsys.readouterr().err
