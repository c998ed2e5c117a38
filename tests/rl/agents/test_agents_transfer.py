"""rl/agents/transfer.py through ``ldlf train --init-from``: a shared model starts a separate
network as the same function (trunk copied into every expert); every other mismatch is one
sentence, never torch's key dump."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from ldlf.cli import main
from ldlf.rl.agents import make_network
from ldlf.rl.agents.checkpoint import CheckpointError
from ldlf.rl.agents.transfer import describe, load_weights

torch.set_num_threads(1)

ROOT = Path(__file__).resolve().parents[3]
MAPS = ROOT / "examples/maps"
# these runs are A2C's (the default trainer is chosen from the spaces: --algo auto)
TINY = [
    "--algo",
    "a2c",
    "--steps",
    "64",
    "--num-envs",
    "2",
    "--max-episode-steps",
    "20",
    "--log-every",
    "0",
]


def test_a_shared_model_starts_a_separate_network_as_the_same_function(tmp_path: Path) -> None:
    shared = make_network("shared", 4, 5, [2, 3], hidden=(8, 6), seed=0)
    with torch.no_grad():  # heads that differ per state, so the copy is visible
        shared.towers["policy"].out.weight.normal_(generator=torch.Generator().manual_seed(1))
    path = tmp_path / "model.pt"
    torch.save(shared.state_dict(), path)
    separate = make_network("separate", 4, 5, [2, 3], hidden=(8, 6), seed=7)
    assert load_weights(separate, path) == "copied the shared trunks into each of the 6 experts"
    obs = torch.randn(30, 4, generator=torch.Generator().manual_seed(2))
    automata = torch.stack([torch.arange(30) % 2, torch.arange(30) % 3], dim=1)
    (la, va), (lb, vb) = shared(obs, automata), separate(obs, automata)
    assert torch.allclose(la, lb, atol=1e-6) and torch.allclose(va, vb, atol=1e-6)
    assert describe(separate.state_dict()) == describe(shared.state_dict()).__class__(
        "separate", 4, (8, 6), 5, 6
    )


def test_cli_transfer_shared_to_separate_on_the_wall_map(tmp_path: Path) -> None:
    """The README's transfer example with a tiny budget."""
    assert main(["train", *TINY, "--network", "shared", "--out", str(tmp_path / "rg")]) == 0
    status = main(
        [
            "train",
            *TINY,
            "--map",
            str(MAPS / "two_colors_wall.txt"),
            "--network",
            "separate",
            "--init-from",
            str(tmp_path / "rg/model.pt"),
        ]
    )
    assert status == 0


@pytest.fixture(scope="module")
def models(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """model.pt of a shared, a separate and a flat run, and one of no network of ldlf."""
    tmp = tmp_path_factory.mktemp("models")
    for kind in ("shared", "separate", "flat"):
        assert main(["train", *TINY, "--network", kind, "--out", str(tmp / kind)]) == 0
    torch.save({"w": torch.zeros(3)}, tmp / "other.pt")
    return tmp


@pytest.mark.parametrize(
    "model,argv,message",
    [
        ("flat", ["--network", "separate"], "flat network (hidden 64,64), which cannot start a "),
        ("separate", ["--network", "shared"], "experts of a separate network cannot be merged"),
        ("shared", ["--network", "flat"], "which cannot start a flat network"),
        ("shared", ["--hidden", "32"], "does not fit --hidden 32 (it was trained with --hidden"),
        ("shared", ["--network", "separate", "--hidden", "8,8"], "does not fit --hidden 8,8"),
        (
            "separate",
            ["--network", "separate", "--map", str(MAPS / "three_colors.txt")],
            "does not fit goals with 5 automaton states (it has 4 heads",
        ),
        ("other.pt", [], "holds no actor-critic network of ldlf train"),
    ],
)
def test_cli_mismatches_are_one_sentence(
    models: Path,
    capsys: pytest.CaptureFixture[str],
    model: str,
    argv: list[str],
    message: str,
) -> None:
    path = models / model if model.endswith(".pt") else models / model / "model.pt"
    capsys.readouterr()
    assert main(["train", *TINY, *argv, "--init-from", str(path)]) == 1
    err = capsys.readouterr().err
    assert message in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "Missing key" not in err and "size mismatch" not in err and "state_dict" not in err


def test_same_kind_still_loads_as_it_is(tmp_path: Path) -> None:
    a = make_network("flat", 4, 5, [3], hidden=(8,), seed=0)
    torch.save(a.state_dict(), tmp_path / "m.pt")
    b = make_network("flat", 4, 5, [3], hidden=(8,), seed=1)
    assert load_weights(b, tmp_path / "m.pt") == "loaded"
    assert all(torch.equal(x, y) for x, y in zip(a.parameters(), b.parameters(), strict=True))
    with pytest.raises(CheckpointError, match="another observation or other goals"):
        load_weights(make_network("flat", 4, 5, [4], hidden=(8,)), tmp_path / "m.pt")
