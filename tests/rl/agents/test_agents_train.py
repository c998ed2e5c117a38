"""rl.training.train and ldlf.cli.train_command: smoke runs of every entry point with tiny
budgets, files,
curves, error handling (exit 1, no traceback), and the slow learning test."""

from __future__ import annotations

import argparse
import builtins
import csv
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch

from ldlf.cli.train_command import cmd_train, register
from ldlf.rl.agents import A2CConfig, EpisodeRecord
from ldlf.rl.training.train import Args, plot_curves, success_curve, train, write_csv

torch.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[3]
TWO = str(ROOT / "examples/maps/two_colors.txt")


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ldlf")
    register(p.add_subparsers(dest="command", required=True))
    return p


def _run(argv: list[str]) -> tuple[int, str, str]:
    ns = _parser().parse_args(argv)
    out, err = io.StringIO(), io.StringIO()
    status = ns.run(ns, out=out, err=err)
    return status, out.getvalue(), err.getvalue()


def test_train_smoke_writes_files(tmp_path: Path) -> None:
    args = Args(
        map=TWO,
        network="separate",
        steps=400,
        num_envs=4,
        agent=A2CConfig(n_steps=10),
        max_episode_steps=20,
        seed=1,
        out=str(tmp_path),
        window=5,
    )
    res = train(args)
    # reset calls of the NEXT_STEP autoreset are not steps: 10 updates and a bit more
    assert res.steps >= 400 and res.updates >= math.ceil(400 / 40)
    assert res.goal_names == ("goal0",)
    assert len(res.episodes) >= 400 // 20 - 4  # truncated at 20 steps, or ended earlier
    assert all(e.length <= 20 and e.success is not None for e in res.episodes)
    assert {"csv", "model", "args"} <= set(res.files)
    rows = list(csv.DictReader(res.files["csv"].read_text().splitlines()))
    assert len(rows) == len(res.episodes)
    assert rows[0].keys() >= {"step", "return", "length", "success", "success_rate_5"}
    meta = json.loads(res.files["args"].read_text())
    assert meta["network"] == "separate" and meta["steps"] == res.steps
    state = torch.load(res.files["model"], weights_only=True)
    assert set(state) == set(res.network.state_dict())
    assert ("png" in res.files) == (res.plot_skipped is None)


def test_train_same_seed_same_curve() -> None:
    kw: dict[str, Any] = dict(
        map=TWO, steps=600, num_envs=2, agent=A2CConfig(n_steps=10), max_episode_steps=30, seed=5
    )
    a, b = train(Args(**kw)), train(Args(**kw))
    assert a.episodes == b.episodes
    for x, y in zip(a.network.parameters(), b.network.parameters(), strict=True):
        assert torch.equal(x, y)


def test_batched_vector_env_trains_like_the_sync_vector() -> None:
    kw: dict[str, Any] = dict(
        map=TWO, steps=480, num_envs=3, agent=A2CConfig(n_steps=8), max_episode_steps=25, seed=2
    )
    sync, batched = train(Args(**kw, vector="sync")), train(Args(**kw, vector="batched"))
    assert batched.episodes == sync.episodes
    for x, y in zip(sync.network.parameters(), batched.network.parameters(), strict=True):
        torch.testing.assert_close(x, y)


def test_train_with_a_spec_file_and_transfer(tmp_path: Path) -> None:
    spec = tmp_path / "rg.ltlf"
    spec.write_text("first: F red @ 0.5\nboth: F(red & F green) @ 1.0\n")
    res = train(
        Args(
            map=TWO,
            spec=str(spec),
            steps=200,
            num_envs=2,
            agent=A2CConfig(n_steps=10),
            shaping=0.5,
            out=str(tmp_path / "a"),
        )
    )
    assert res.goal_names == ("first", "both")
    assert res.network.indexer.nvec == (2, 3)
    again = train(
        Args(
            map=TWO,
            spec=str(spec),
            steps=20,
            num_envs=2,
            agent=A2CConfig(n_steps=10),
            init_from=str(res.files["model"]),
        )
    )
    assert again.steps == 20


def test_success_curve_and_csv(tmp_path: Path) -> None:
    eps = [EpisodeRecord(10 * i, 0, float(i % 2), 5, bool(i % 2), True) for i in range(1, 7)]
    curve = success_curve(eps, [0, 10, 35, 60, 100], window=4)
    assert np.isnan(curve[0]) and curve[1:].tolist() == [1.0, 2 / 3, 0.5, 0.5]
    assert success_curve([], [1, 2]).tolist() != success_curve([], [1, 2]).tolist()  # nan
    write_csv(eps, tmp_path / "e.csv", window=4)
    rows = list(csv.reader((tmp_path / "e.csv").read_text().splitlines()))
    assert rows[0][-1] == "success_rate_4" and len(rows) == 7 and rows[-1][-1] == "0.5000"


def test_plot_without_matplotlib_says_so(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    real_import = builtins.__import__

    def no_matplotlib(name: str, *args: Any, **kwargs: Any) -> Any:
        if name.startswith("matplotlib"):
            raise ImportError("no matplotlib here")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    why = plot_curves({"x": np.zeros(3)}, np.arange(3), tmp_path / "c.png")
    assert why is not None and "CSV only" in why and not (tmp_path / "c.png").exists()


def test_cli_train_smoke(tmp_path: Path) -> None:
    status, out, err = _run(
        [
            "train",
            "--algo",
            "a2c",
            "--map",
            TWO,
            "--colors",
            "red,green",
            "--network",
            "flat",
            "--steps",
            "300",
            "--num-envs",
            "3",
            "--n-steps",
            "10",
            "--max-episode-steps",
            "40",
            "--seed",
            "0",
            "--log-every",
            "5",
            "--shaping",
            "1",
            "--vector",
            "sync",
            "--out",
            str(tmp_path),
        ]
    )
    assert status == 0, err
    assert "success rate over the last" in out and "trained a2c flat for 3" in out
    assert err.count("step ") == 2  # 10 or 11 updates, a progress line every 5
    assert (tmp_path / "episodes.csv").exists() and (tmp_path / "model.pt").exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--map", "no/such/map.txt"], "no/such/map.txt: No such file"),
        (["--colors", "red,blue"], "actually: 'blue'"),
        (["--steps", "0"], "steps >= 1"),
        (["--algo", "a2c", "--n-steps", "0"], "--n-steps >= 1"),
        (["--spec", "no/such.ltlf"], "no/such.ltlf"),
        (["--init-from", "no/such/model.pt"], "no/such/model.pt"),
        (["--threads", "0"], "--threads >= 1"),
    ],
)
def test_cli_train_bad_input_exits_1_with_a_message(argv: list[str], message: str) -> None:
    status, out, err = _run(["train", "--map", TWO, "--steps", "10", *argv])
    assert status == 1 and out == ""
    assert err.startswith("ldlf train: ") and message in err
    assert "Traceback" not in err and err.count("\n") == 1


def test_cli_train_rejects_spec_atoms_that_are_not_colours(tmp_path: Path) -> None:
    spec = tmp_path / "bad.ltlf"
    spec.write_text("G !lava\n")
    status, _, err = _run(["train", "--map", TWO, "--spec", str(spec), "--steps", "10"])
    assert status == 1 and "['lava']" in err
    spec.write_text("F(red &\n")
    status, _, err = _run(["train", "--map", TWO, "--spec", str(spec), "--steps", "10"])
    assert status == 1 and str(spec) in err and "Traceback" not in err


def test_cli_usage_errors_are_argparse_errors() -> None:
    with pytest.raises(SystemExit) as e:
        _parser().parse_args(["train", "--network", "lstm"])
    assert e.value.code == 2
    with pytest.raises(SystemExit):
        _parser().parse_args(["train", "--hidden", "64,x"])


def test_cmd_train_is_the_registered_command() -> None:
    assert _parser().parse_args(["train"]).run is cmd_train


def test_compare_networks_example_smoke(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    import importlib.util

    path = ROOT / "examples/train/compare_networks.py"
    spec = importlib.util.spec_from_file_location("compare_networks", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    status = mod.main(
        [
            "--map",
            TWO,
            "--kinds",
            "shared",
            "flat",
            "--seeds",
            "0",
            "--steps",
            "200",
            "--num-envs",
            "2",
            "--n-steps",
            "10",
            "--jobs",
            "1",
            "--max-episode-steps",
            "30",
            "--window",
            "3",
            "--vector",
            "sync",
            "--keep-runs",
            "--out",
            str(tmp_path),
        ]
    )
    assert status == 0
    out = capsys.readouterr().out
    assert "shared: final success" in out and "flat: final success" in out
    rows = list(csv.reader((tmp_path / "summary.csv").read_text().splitlines()))
    assert [r[0] for r in rows] == ["kind", "shared", "flat"]
    assert (tmp_path / "curves.csv").exists() and (tmp_path / "runs/flat_seed0.csv").exists()


def test_cli_train_ppo_with_counterfactual_critics(tmp_path: Path) -> None:
    status, out, err = _run(
        [
            "train",
            "--algo",
            "ppo",
            "--counterfactual",
            "--n-steps",
            "8",
            "--num-envs",
            "4",
            "--steps",
            "256",
            "--log-every",
            "2",
            "--out",
            str(tmp_path),
        ]
    )
    assert status == 0, err
    assert "trained ppo shared for 256 steps (8 updates" in out
    assert "cf_value_loss" in err and "kl" in err
    meta = json.loads((tmp_path / "args.json").read_text())
    assert meta["algo"] == "ppo" and meta["agent"]["counterfactual"] is True
    assert Args.from_dict(meta).agent.counterfactual is True


def test_cli_flag_of_another_trainer_is_a_usage_error() -> None:
    with pytest.raises(SystemExit) as e:
        _run(["train", "--algo", "a2c", "--clip-coef", "0.1"])
    assert e.value.code == 2


def test_building_the_parser_does_not_import_torch() -> None:
    import subprocess
    import sys

    code = (
        "import argparse, sys; from ldlf.cli.train_command import register; "
        "register(argparse.ArgumentParser().add_subparsers()); "
        "print('torch' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
        env={"PYTHONPATH": str(ROOT)},
    )
    assert out.stdout.strip() == "False"


def test_transfer_example_smoke(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "transfer_example", ROOT / "examples/train/transfer.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    status = mod.main(
        [
            "--base-steps",
            "100",
            "--steps",
            "100",
            "--seeds",
            "0",
            "--num-envs",
            "2",
            "--window",
            "2",
            "--vector",
            "sync",
            "--targets",
            str(ROOT / "examples/maps/two_colors_wall.txt"),
            "--out",
            str(tmp_path),
        ]
    )
    assert status == 0 and "transfer seed 0" in capsys.readouterr().out
    rows = list(csv.reader((tmp_path / "transfer_summary.csv").read_text().splitlines()))
    assert [r[1] for r in rows[1:]] == ["scratch", "transfer"]
    assert (tmp_path / "base_model.pt").exists()
