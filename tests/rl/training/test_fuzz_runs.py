"""Fuzz target for run folders and ``args.json``: ``ldlf plot``, ``evaluate``, ``train --resume``.

A real tiny run folder (A2C, with its checkpoint) is damaged at random -- a file truncated,
a byte flipped, bytes inserted or replaced, a file removed, a key of ``args.json`` or of
the checkpoint's settings set to a random JSON value (big and negative integers, 1e300,
NaN, strings, deep nesting), a field of ``episodes.csv`` replaced -- with or without the
digests of ``args.json`` (without them the readers see the damage themselves).  Then one of
the three commands reads it.  The property: exit status 0, 1 or 2 only, never a traceback,
and a failure is one line on standard error (warnings aside).  ``FUZZ_EXAMPLES=2000``
runs a longer campaign.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from run_helpers import rewrite_checkpoint

from ldlf.cli import main

torch.set_num_threads(1)

EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "300"))
#: each example builds environments (evaluate, resume): a fifth of the text readers' budget
FUZZ = settings(max_examples=max(1, EXAMPLES // 5))
FILES = ("episodes.csv", "args.json", "model.pt", "checkpoint.pt")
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
def pristine(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("fuzzrun") / "run"
    assert main(["train", *TINY, "--steps", "64", "--out", str(out)]) == 0
    return out


json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(10**30), max_value=10**30)
    | st.sampled_from([2**32, 2**63, -1, 0, 10**6])
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from([1e300, -1e300])
    | st.text(max_size=20),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=12,
)
KEYS = [
    "window",
    "hidden",
    "seed",
    "num_envs",
    "max_episode_steps",
    "steps",
    "algo",
    "map",
    "network",
    "agent",
    "colors",
    "spec",
    "options",
    "vector",
    "complete",
    "sha256",
]


@st.composite
def damage(draw: st.DrawFn) -> dict[str, Any]:
    kind = draw(st.sampled_from(["bytes", "json", "csv", "nested", "checkpoint-args"]))
    return {
        "kind": kind,
        "file": draw(st.sampled_from(FILES)),
        "how": draw(st.sampled_from(["truncate", "flip", "insert", "replace", "remove"])),
        "at": draw(st.floats(0, 1)),
        "junk": draw(st.binary(min_size=1, max_size=64)),
        "key": draw(st.sampled_from(KEYS)),
        "value": draw(json_values),
        "depth": draw(st.integers(1, 200_000)),
        "field": draw(st.text(max_size=30)),
        "digests": draw(st.booleans()),
        "command": draw(st.sampled_from(["plot", "evaluate", "resume"])),
    }


def _apply(run: Path, d: dict[str, Any]) -> None:
    args = run / "args.json"
    if not d["digests"]:
        meta = json.loads(args.read_text())
        meta.pop("sha256", None)
        args.write_text(json.dumps(meta))
    if d["kind"] == "bytes":
        path = run / d["file"]
        data = bytearray(path.read_bytes())
        at = int(d["at"] * len(data))
        if d["how"] == "truncate":
            data = data[:at]
        elif d["how"] == "flip" and data:
            data[min(at, len(data) - 1)] ^= 1 << (at % 8)
        elif d["how"] == "insert":
            data[at:at] = d["junk"]
        elif d["how"] == "replace":
            data = bytearray(d["junk"])
        else:
            path.unlink()
            return
        path.write_bytes(bytes(data))
    elif d["kind"] == "json":
        meta = json.loads(args.read_text())
        meta[d["key"]] = d["value"]
        args.write_text(json.dumps(meta, allow_nan=True))
    elif d["kind"] == "nested":
        args.write_text("[" * d["depth"] + "]" * d["depth"])
    elif d["kind"] == "csv":
        path = run / "episodes.csv"
        lines = path.read_text().splitlines()
        row = min(len(lines) - 1, int(d["at"] * len(lines)))
        cells = lines[row].split(",")
        cells[int(d["at"] * 7) % len(cells)] = d["field"]
        lines[row] = ",".join(cells)
        path.write_text("\n".join(lines) + "\n", encoding="utf-8", errors="surrogateescape")
    else:  # the settings stored in the checkpoint

        def change(state: dict[str, Any]) -> None:
            saved = json.loads(state["args"])
            saved[d["key"]] = d["value"]
            state["args"] = json.dumps(saved, allow_nan=True)

        rewrite_checkpoint(run, change)


@FUZZ
@given(d=damage())
def test_fuzz_run_folders(pristine: Path, d: dict[str, Any]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        shutil.copytree(pristine, run)
        _apply(run, d)
        if d["command"] == "plot":
            argv = ["plot", str(run), "--out", str(Path(tmp) / "p.png")]
        elif d["command"] == "evaluate":
            argv = ["evaluate", str(run), "--episodes", "1"]
        else:
            argv = ["train", "--resume", str(run), "--steps", "64"]
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            status = main(argv)
    text = err.getvalue()
    assert status in (0, 1, 2), text
    assert "Traceback" not in text, text
    lines = [ln for ln in text.splitlines() if ln and "warning" not in ln.lower()]
    if status:
        assert len(lines) == 1, text
