"""ldlf.rl.training.runs through ``ldlf plot``: episodes.csv read back exactly, the curves of
several
runs on one figure with the run names as legend; bad input is one sentence, exit 1."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from PIL import Image

from ldlf.cli import main
from ldlf.rl.training import runs as runs_module
from ldlf.rl.training.evaluation import read_eval_csv
from ldlf.rl.training.runs import read_episodes
from ldlf.rl.training.train import success_curve

torch.set_num_threads(1)

# these runs are A2C's (the default trainer is chosen from the spaces: --algo auto)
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


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("runs")
    for name, seed, steps in (("seed0", "0", "200"), ("seed1", "1", "300")):
        out = str(tmp / name)
        argv = ["train", *TINY, "--seed", seed, "--steps", steps, "--window", "5", "--out", out]
        assert main(argv) == 0
    return tmp


def test_episodes_csv_reads_back(folders: Path) -> None:
    eps = read_episodes(folders / "seed0" / "episodes.csv")
    assert eps and all(e.length <= 20 and e.success is not None for e in eps)
    assert [e.step for e in eps] == sorted(e.step for e in eps)


def test_cli_plot_overlays_the_runs_named_by_their_folders(
    folders: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    seen: dict[str, Any] = {}
    real = runs_module.plot_curves

    def spy(curves: dict[str, np.ndarray], grid: np.ndarray, path: Path, **kw: Any) -> Any:
        seen.update(curves=curves, grid=grid, points=kw.get("points"))
        return real(curves, grid, path, **kw)

    monkeypatch.setattr(runs_module, "plot_curves", spy)
    out = tmp_path / "curves.png"
    assert main(["plot", str(folders / "seed0"), str(folders / "seed1"), "--out", str(out)]) == 0
    assert Image.open(out).format == "PNG"
    # the runs evaluated greedily (by default with --out): both curves of each
    assert list(seen["curves"]) == ["seed0, training", "seed1, training"]
    assert list(seen["points"]) == ["seed0, greedy", "seed1, greedy"]
    last = read_episodes(folders / "seed1" / "episodes.csv")[-1].step
    evals = read_eval_csv(folders / "seed1" / "eval.csv")
    assert seen["grid"][-1] == max(last, evals[-1].step)  # the longest run's last figure
    steps, rates = seen["points"]["seed1, greedy"]
    assert steps.tolist() == [r.step for r in evals]
    assert rates.tolist() == [r.success_rate for r in evals]
    for label, curve in seen["curves"].items():
        eps = read_episodes(folders / label.split(",")[0] / "episodes.csv")
        assert np.array_equal(curve, success_curve(eps, seen["grid"], 5), equal_nan=True)


@pytest.mark.parametrize(
    "argv,message",
    [
        (["{tmp}/nowhere", "--out", "{tmp}/c.png"], "has no episodes.csv: expected a run folder"),
        (["{tmp}/seed0", "--out", "{tmp}/c.jpg"], "expected --out to end in .png, .svg, .pdf"),
        (["{tmp}/bad", "--out", "{tmp}/c.png"], "bad/episodes.csv:3: expected step, env, return"),
        (["{tmp}/seed0", "--out", "{tmp}/c.png", "--window", "0"], "expected window >= 1"),
    ],
)
def test_cli_plot_bad_input_is_one_sentence(
    folders: Path, capsys: pytest.CaptureFixture[str], argv: list[str], message: str
) -> None:
    bad = folders / "bad"
    bad.mkdir(exist_ok=True)
    lines = (folders / "seed0" / "episodes.csv").read_text().splitlines()
    (bad / "episodes.csv").write_text("\n".join([*lines[:2], "12,x,0,3,1,1,0.5"]) + "\n")
    capsys.readouterr()
    assert main(["plot", *(a.format(tmp=folders) for a in argv)]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.count("\n") == 1


def test_cli_plot_needs_a_run_and_out() -> None:
    assert main(["plot", "--out", "c.png"]) == 2
    assert main(["plot", "somewhere"]) == 2
