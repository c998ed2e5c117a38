"""Loading checkpoints (rl/agents/checkpoint.py): bad files give one sentence, never torch's
advice to turn the safe loader off, and a malicious file never runs."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest
import torch

from ldlf.cli import main
from ldlf.rl.agents import make_network
from ldlf.rl.agents.checkpoint import CheckpointError, load_into, load_state

ROOT = Path(__file__).resolve().parents[3]
TWO = str(ROOT / "examples/maps/two_colors.txt")


class Malicious:
    """Unpickling this would create the file named by ``marker``."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[object, tuple[str, str]]:
        return (open, (str(self.marker), "w"))


def _bad_files(tmp_path: Path) -> dict[str, tuple[Path, str]]:
    good = tmp_path / "good.pt"
    torch.save({"w": torch.zeros(3)}, good)
    data = good.read_bytes()
    files = {
        "malicious": (b"", "objects other than tensors"),
        "plain pickle": (pickle.dumps({"w": [1, 2]}), "objects other than tensors"),
        "text": (b"hello world", "not a torch file"),
        "empty": (b"", "empty or truncated"),
        "truncated": (data[: len(data) // 2], "it is truncated or not a torch file"),
    }
    out = {}
    for name, (content, reason) in files.items():
        p = tmp_path / f"{name.replace(' ', '_')}.pt"
        if name == "malicious":
            torch.save({"w": Malicious(tmp_path / "pwned")}, p)
        else:
            p.write_bytes(content)
        out[name] = (p, reason)
    listed = tmp_path / "list.pt"
    torch.save([torch.zeros(1)], listed)
    out["a list"] = (listed, "holds a list, not a state dict")
    return out


def test_bad_checkpoints_are_one_sentence(tmp_path: Path) -> None:
    for name, (path, reason) in _bad_files(tmp_path).items():
        with pytest.raises(CheckpointError) as e:
            load_state(path)
        message = str(e.value)
        assert message.startswith(f"{path} is not a checkpoint that can be loaded: "), name
        assert reason in message, (name, message)
        assert "weights_only" not in message and "\n" not in message, name
    assert not (tmp_path / "pwned").exists()  # the malicious file never ran


def test_missing_checkpoint_is_an_os_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError):
        load_state(tmp_path / "nope.pt")


def test_load_into_a_network_round_trip_and_mismatch(tmp_path: Path) -> None:
    torch.manual_seed(0)
    net = make_network("shared", obs_dim=4, num_actions=5, nvec=[3], seed=0)
    path = tmp_path / "model.pt"
    torch.save(net.state_dict(), path)
    other = make_network("shared", obs_dim=4, num_actions=5, nvec=[3], seed=1)
    load_into(other, path)
    for k, v in net.state_dict().items():
        assert torch.equal(other.state_dict()[k], v)
    wider = make_network("shared", obs_dim=4, num_actions=5, nvec=[3], hidden=(7,), seed=0)
    with pytest.raises(CheckpointError, match="saved from a different network") as e:
        load_into(wider, path)
    assert "\n" not in str(e.value)


def test_cli_train_with_a_malicious_checkpoint(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    torch.set_num_threads(1)
    path, _ = _bad_files(tmp_path)["malicious"]
    status = main(["train", "--map", TWO, "--steps", "10", "--init-from", str(path)])
    err = capsys.readouterr().err
    assert status == 1
    assert err.startswith(f"ldlf train: {path} is not a checkpoint that can be loaded")
    assert err.count("\n") == 1 and "weights_only" not in err and "Traceback" not in err
    assert not (tmp_path / "pwned").exists()
