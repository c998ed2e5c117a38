"""ldlf.rl.training.evaluate through ``ldlf evaluate``: greedy episodes of a run, success rate and
means, seeded, rendered to PNG/GIF; bad input is one sentence and exit status 1."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from gymnasium import spaces
from PIL import Image

from ldlf.cli import main
from ldlf.rl.agents.networks import ActorCritic
from ldlf.rl.training.config import Args
from ldlf.rl.training.evaluate import draw_trajectory, evaluate, load_run

torch.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[3]
TWO = str(ROOT / "examples/maps/two_colors.txt")
# these runs are A2C's (the default trainer is chosen from the spaces: --algo auto)
TINY = [
    "--algo",
    "a2c",
    "--num-envs",
    "2",
    "--max-episode-steps",
    "30",
    "--hidden",
    "8",
    "--log-every",
    "0",
]
# two_colors.txt from the start (1, 1) facing east: to red (2, 5), beep, to green (6, 3), beep
# (actions: 0 turn clockwise on screen, 1 anticlockwise, 2 forward, 3 no-op, 4 beep)
SOLUTION = [2, 0, 2, 2, 2, 2, 4, 1, 2, 2, 2, 2, 1, 2, 2, 4]


class Scripted(ActorCritic):
    """Plays ``SOLUTION`` (one action per call, from the start of each episode)."""

    def __init__(self) -> None:
        box = spaces.Box(-np.inf, np.inf, (4,))
        super().__init__(box, spaces.Discrete(5), [4], kind="flat", hidden=(2,))
        self.t = 0

    def forward(self, obs: torch.Tensor, automata: torch.Tensor) -> tuple[torch.Tensor, ...]:
        if automata.sum() == 0 and self.t >= len(SOLUTION):
            self.t = 0  # a new episode
        logits = torch.zeros(1, 5)
        logits[0, SOLUTION[min(self.t, len(SOLUTION) - 1)]] = 1.0
        self.t += 1
        return logits, torch.zeros(1)


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("evaluate") / "run"
    assert main(["train", *TINY, "--map", TWO, "--steps", "120", "--out", str(out)]) == 0
    return out


def test_a_policy_that_solves_the_map_succeeds_every_episode(tmp_path: Path) -> None:
    args = Args(map=TWO, max_episode_steps=30)
    ev = evaluate(args, Scripted(), episodes=3, seed=4)
    assert ev.success_rate == 1.0 and ev.mean_return == 1.0
    assert [e.length for e in ev.episodes] == [len(SOLUTION)] * 3
    assert all(e.terminated for e in ev.episodes)
    steps = ev.trajectory
    assert len(steps) == len(SOLUTION) + 1
    assert (steps[0].x, steps[0].y) == (1.0, 1.0) and (steps[-1].x, steps[-1].y) == (6.0, 3.0)
    assert [(s.x, s.y) for s in steps if s.beep] == [(2.0, 5.0), (6.0, 3.0)]
    draw_trajectory(args, steps, tmp_path / "path.png")
    still = np.asarray(Image.open(tmp_path / "path.png").convert("RGB"))
    plain = np.asarray(Image.open(_plain_map(tmp_path)).convert("RGB"))
    changed = np.argwhere((still != plain).any(axis=2))
    # the path is drawn from the start cell's centre down to red and over to green
    assert changed[:, 1].min() <= 1.5 * 24 and changed[:, 0].max() >= 5 * 24


def _plain_map(tmp_path: Path) -> Path:
    from ldlf.rl.envs.drawing import map_image
    from ldlf.rl.envs.sapientino import resolve_map
    from ldlf.rl.render import write_png

    write_png(tmp_path / "plain.png", map_image(resolve_map(TWO), 24))
    return tmp_path / "plain.png"


def test_cli_evaluate_prints_the_rates_of_the_library(
    run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    assert main(["evaluate", str(run), "--episodes", "4", "--seed", "2"]) == 0
    text = capsys.readouterr().out
    args, net = load_run(run)
    ev = evaluate(args, net, episodes=4, seed=2)
    assert "4 greedy episodes, seeds 2..5, the map's start" in text
    assert (
        f"success rate {ev.success_rate:.3f}; mean return {ev.mean_return:.3f}; mean length "
        f"{ev.mean_length:.1f}"
    ) in text
    assert all(e.length <= 30 for e in ev.episodes)


def test_cli_evaluate_is_seeded_and_random_starts_differ(
    run: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args, net = load_run(run)
    a = evaluate(args, net, episodes=3, seed=0, random_start=True)
    b = evaluate(args, net, episodes=3, seed=0, random_start=True)
    c = evaluate(args, net, episodes=3, seed=1, random_start=True)
    assert a == b and a.trajectory[0] != c.trajectory[0]
    short = evaluate(args, net, episodes=2, max_episode_steps=5)
    assert all(e.length <= 5 for e in short.episodes)
    # sampled like in training, from the map's start: seeded, and the episodes differ
    s1 = evaluate(args, net, episodes=3, seed=0, sample=True)
    assert s1 == evaluate(args, net, episodes=3, seed=0, sample=True)
    greedy = evaluate(args, net, episodes=3, seed=0)
    assert len(set(greedy.episodes[i].length for i in range(3))) == 1  # deterministic
    assert s1.trajectory != greedy.trajectory
    capsys.readouterr()
    assert main(["evaluate", str(run), "--episodes", "2", "--sample"]) == 0
    assert "2 sampled episodes" in capsys.readouterr().out


@pytest.mark.parametrize("kind", ["png", "gif"])
def test_cli_evaluate_renders(run: Path, tmp_path: Path, kind: str) -> None:
    path = tmp_path / f"episode.{kind}"
    assert main(["evaluate", str(run / "model.pt"), "--episodes", "1", "--render", str(path)]) == 0
    image = Image.open(path)
    assert image.size == (10 * 24, 7 * 24)
    if kind == "gif":
        assert getattr(image, "n_frames", 1) >= 2


@pytest.mark.parametrize(
    "case,message",
    [
        ("missing", "no such run folder or model file"),
        ("no args", "has no args.json: expected a run folder of ldlf train --out"),
        ("damaged model", "does not match the SHA-256 digest its run stored in args.json"),
        ("other network", "was saved from a different network"),
        ("bad render", "expected --render FILE.png or FILE.gif"),
        ("no episodes", "expected --episodes >= 1, actually: 0"),
    ],
)
def test_cli_evaluate_bad_input_is_one_sentence(
    run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, message: str
) -> None:
    target, extra = tmp_path / "run", []
    shutil.copytree(run, target)
    if case == "missing":
        target = tmp_path / "nowhere"
    elif case == "no args":
        (target / "args.json").unlink()
        (target / "checkpoint.pt").unlink()
    elif case == "damaged model":
        (target / "model.pt").write_bytes(b"garbage")
    elif case == "other network":
        meta = json.loads((target / "args.json").read_text())
        (target / "args.json").write_text(json.dumps({**meta, "hidden": [4]}))
    elif case == "bad render":
        extra = ["--render", str(tmp_path / "x.jpg")]
    else:
        extra = ["--episodes", "0"]
    capsys.readouterr()
    assert main(["evaluate", str(target), *extra]) == 1
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and err.count("\n") == 1
