"""Run folders written by :func:`ldlf.rl.training.train.train`, read back: episodes, curves.

:func:`read_episodes` is the inverse of :func:`ldlf.rl.training.train.write_csv`;
:func:`plot_runs` draws
the learning curves of several runs on one figure (``ldlf plot``): the success rate of the
last ``window`` episodes (each run's own ``--window`` unless given) against environment
steps, one line per run, labelled with the run's folder name.

Example:
    >>> import tempfile, torch; torch.set_num_threads(1)
    >>> from pathlib import Path
    >>> from ldlf.rl.training.train import Args, train
    >>> out = Path(tempfile.mkdtemp())
    >>> res = train(Args(steps=64, num_envs=2, max_episode_steps=20, out=str(out / "a")))
    >>> read_episodes(out / "a" / "episodes.csv") == res.episodes
    True
    >>> plot_runs([out / "a"], out / "curves.png")
    >>> (out / "curves.png").stat().st_size > 0
    True
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.agents import EpisodeRecord
from ldlf.rl.training.train import plot_curves, success_curve

__all__ = ["read_episodes", "plot_runs", "PLOT_FORMATS"]

#: the file kinds ``ldlf plot --out`` writes (by matplotlib)
PLOT_FORMATS = (".png", ".svg", ".pdf")
_COLUMNS = ["step", "env", "return", "length", "success", "terminated"]


def read_episodes(path: str | Path) -> list[EpisodeRecord]:
    """The episodes of an ``episodes.csv`` written by :func:`ldlf.rl.training.train.write_csv`.

    Raises:
        ConfigError: not such a file (``FILE:LINE: expected ..., actually ...``).
        OSError: the file cannot be read.
    """
    name = Path(path)
    with open(name, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows or rows[0][: len(_COLUMNS)] != _COLUMNS:
        found = rows[0] if rows else "an empty file"
        raise ConfigError(
            f"{name}:1: expected the header of ldlf train's episodes.csv "
            f"({','.join(_COLUMNS)},...), actually: {found}"
        )
    out: list[EpisodeRecord] = []
    for line, row in enumerate(rows[1:], start=2):
        try:
            step, env, ret, length, success, terminated = row[:6]
            out.append(
                EpisodeRecord(
                    int(step),
                    int(env),
                    float(ret),
                    int(length),
                    None if success == "" else bool(int(success)),
                    bool(int(terminated)),
                )
            )
        except ValueError:
            raise ConfigError(
                f"{name}:{line}: expected step, env, return, length, success, terminated "
                f"numbers, actually: {','.join(row)}"
            ) from None
    return out


def _window_of(run: Path) -> int:
    try:
        return int(json.loads((run / "args.json").read_text(encoding="utf-8"))["window"])
    except (OSError, ValueError, KeyError, TypeError):
        return 100


def plot_runs(
    runs: Sequence[str | Path],
    out: str | Path,
    *,
    window: int | None = None,
    labels: Sequence[str] | None = None,
) -> None:
    """Draw the learning curves of the run folders ``runs`` into the image ``out``.

    Args:
        runs: run folders (each with the ``episodes.csv`` of ``ldlf train --out``).
        out: a ``.png``, ``.svg`` or ``.pdf`` file.
        window: episodes in the moving success rate (default: each run's ``--window``).
        labels: the legend (default: each folder's name, or its path where names repeat).

    Raises:
        ConfigError: no runs, a folder without ``episodes.csv``, another image kind, or
            matplotlib missing.
        OSError: a file cannot be read or written.
    """
    target = Path(out)
    if target.suffix.lower() not in PLOT_FORMATS:
        raise ConfigError(
            f"expected --out to end in {', '.join(PLOT_FORMATS)}, actually: {target.name}"
        )
    if not runs:
        raise ConfigError("expected at least one run folder")
    if window is not None and window < 1:
        raise ConfigError(f"expected window >= 1, actually: {window}")
    folders = [Path(r) for r in runs]
    names = [f.resolve().name or str(f) for f in folders]
    if labels is None:
        labels = names if len(set(names)) == len(names) else [str(f) for f in folders]
    episodes = []
    for f in folders:
        csv_file = f / "episodes.csv"
        if not csv_file.is_file():
            raise ConfigError(
                f"{f} has no episodes.csv: expected a run folder written by ldlf train --out"
            )
        episodes.append(read_episodes(csv_file))
    last = max((e[-1].step for e in episodes if e), default=1)
    grid = np.linspace(0, last, 201)
    curves: dict[str, np.ndarray] = {}
    for f, label, eps in zip(folders, labels, episodes, strict=True):
        w = _window_of(f) if window is None else window
        curves[label] = success_curve(eps, grid, w)
    shown = f"last {window} episodes" if window is not None else "each run's --window"
    why = plot_curves(curves, grid, target, title=f"success rate over the {shown}")
    if why is not None:  # matplotlib missing
        raise ConfigError(f"cannot plot: {why.partition(';')[0]}")
