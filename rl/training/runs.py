"""Run folders written by :func:`ldlf.rl.training.train.train`, read back: episodes, curves.

:func:`read_episodes` is the inverse of :func:`ldlf.rl.training.train.write_csv`;
:func:`plot_runs` draws
the learning curves of several runs on one figure (``ldlf plot``): the success rate of the
last ``window`` training episodes (each run's own ``--window`` unless given) against
environment steps, one line per run, labelled with the run's folder name, and the greedy
evaluation success of the runs' ``eval.csv`` (``curves``: ``"both"``, ``"training"`` or
``"greedy"``).

Example:
    >>> import tempfile, torch; torch.set_num_threads(1)
    >>> from pathlib import Path
    >>> from ldlf.rl.training.train import Args, train
    >>> out = Path(tempfile.mkdtemp())
    >>> res = train(Args(steps=64, num_envs=2, max_episode_steps=20, out=str(out / "a")))
    >>> read_episodes(out / "a" / "episodes.csv") == res.episodes
    True
    >>> plot_runs([out / "a"], out / "curves.png")
    []
    >>> (out / "curves.png").stat().st_size > 0
    True
"""

from __future__ import annotations

import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.agents import EpisodeRecord
from ldlf.rl.training.evaluation import EVAL_NAME, read_eval_csv
from ldlf.rl.training.runfiles import (
    ARGS_NAME,
    args_from_json,
    incomplete,
    read_args_json,
    verify_file,
)
from ldlf.rl.training.train import plot_curves, success_curve

__all__ = ["read_episodes", "plot_runs", "PLOT_FORMATS", "CURVES"]

#: what ``ldlf plot --curves`` draws: training episodes and greedy evaluations, or one of them
CURVES = ("both", "training", "greedy")

#: the file kinds ``ldlf plot --out`` writes (by matplotlib)
PLOT_FORMATS = (".png", ".svg", ".pdf")
_COLUMNS = ["step", "env", "return", "length", "success", "terminated"]
#: the largest step, env index and length a row may hold (beyond any run, and exact in a float)
_MAX_COUNT = 2**53


def read_episodes(path: str | Path) -> list[EpisodeRecord]:
    """The episodes of an ``episodes.csv`` written by :func:`ldlf.rl.training.train.write_csv`.

    Raises:
        ConfigError: not such a file (``FILE:LINE: expected ..., actually ...``).
        OSError: the file cannot be read.
    """
    name = Path(path)
    try:
        with open(name, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except UnicodeDecodeError as e:
        raise ConfigError(
            f"{name}: expected the UTF-8 text of ldlf train's episodes.csv, actually: byte "
            f"0x{e.object[e.start]:02x} at offset {e.start}"
        ) from None
    except csv.Error as e:  # a field over the csv module's limit, a NUL byte
        raise ConfigError(
            f"{name}: expected the rows of ldlf train's episodes.csv, actually: {e}"
        ) from None
    if not rows or rows[0][: len(_COLUMNS)] != _COLUMNS:
        found = _shown(",".join(rows[0])) if rows else "an empty file"
        raise ConfigError(
            f"{name}:1: expected the header of ldlf train's episodes.csv "
            f"({','.join(_COLUMNS)},...), actually: {found}"
        )
    out: list[EpisodeRecord] = []
    for line, row in enumerate(rows[1:], start=2):
        try:
            step, env, ret, length, success, terminated = row[:6]
            record = EpisodeRecord(
                int(step),
                int(env),
                float(ret),
                int(length),
                None if success == "" else bool(int(success)),
                bool(int(terminated)),
            )
            if not (0 <= record.step <= _MAX_COUNT and 0 <= record.env <= _MAX_COUNT):
                raise ValueError("out of range")
            if not (0 <= record.length <= _MAX_COUNT and np.isfinite(record.ret)):
                raise ValueError("out of range")
            out.append(record)
        except ValueError:
            raise ConfigError(
                f"{name}:{line}: expected step, env, return, length, success, terminated "
                f"numbers (counts in [0, {_MAX_COUNT}]), actually: {_shown(','.join(row))}"
            ) from None
    return out


def _shown(text: str) -> str:
    """``text`` cut to 80 characters, unprintable ones (a NUL) escaped: for messages."""
    cut = text if len(text) <= 80 else text[:77] + "..."
    return cut if cut.isprintable() else cut.encode("unicode_escape").decode("ascii")


def _window_of(run: Path, meta: dict[str, object] | None) -> int:
    """The run's ``--window`` (100 for a folder without ``args.json``)."""
    if meta is None:
        return 100
    return args_from_json(meta, run / ARGS_NAME).window


def _meta_of(run: Path) -> dict[str, object] | None:
    """The ``args.json`` object of a run folder, None without one."""
    path = run / ARGS_NAME
    return read_args_json(path) if path.is_file() else None


def plot_runs(
    runs: Sequence[str | Path],
    out: str | Path,
    *,
    window: int | None = None,
    labels: Sequence[str] | None = None,
    curves: str = "both",
) -> list[str]:
    """Draw the learning curves of the run folders ``runs`` into the image ``out``.

    Args:
        runs: run folders (each with the ``episodes.csv`` of ``ldlf train --out``).
        out: a ``.png``, ``.svg`` or ``.pdf`` file.
        window: episodes in the moving success rate (default: each run's ``--window``).
        labels: the legend (default: each folder's name, or its path where names repeat).
        curves: ``"training"`` (the moving success of the training episodes), ``"greedy"``
            (the greedy evaluations of ``eval.csv``) or ``"both"`` (the greedy ones of the
            runs that have an ``eval.csv``).

    Returns:
        Notes for the user: one per incomplete run (no ``args.json`` marking it complete:
        killed, or still running), plotted as far as it got.

    Raises:
        ConfigError: no runs, a folder without ``episodes.csv`` (or without ``eval.csv``
            for ``curves="greedy"``), a damaged ``episodes.csv``, ``eval.csv`` or
            ``args.json`` (one sentence naming the file; a file that no longer matches its
            digest included), another image kind, or matplotlib missing.
        OSError: a file cannot be read or written.
    """
    target = Path(out)
    if target.suffix.lower() not in PLOT_FORMATS:
        raise ConfigError(
            f"expected --out to end in {', '.join(PLOT_FORMATS)}, actually: {target.name}"
        )
    if not runs:
        raise ConfigError("expected at least one run folder")
    if curves not in CURVES:
        raise ConfigError(f"expected curves in {CURVES}, actually: {curves!r}")
    if window is not None and window < 1:
        raise ConfigError(f"expected window >= 1, actually: {window}")
    folders = [Path(r) for r in runs]
    names = [f.resolve().name or str(f) for f in folders]
    if labels is None:
        labels = names if len(set(names)) == len(names) else [str(f) for f in folders]
    episodes, windows, notes = [], [], []
    greedy: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for f, label in zip(folders, labels, strict=True):
        csv_file = f / "episodes.csv"
        if not csv_file.is_file():
            raise ConfigError(
                f"{f} has no episodes.csv: expected a run folder written by ldlf train --out"
            )
        meta = _meta_of(f)
        why = incomplete(f)
        if why is not None:
            notes.append(f"{why}; its curve is what it wrote so far")
        elif meta is not None:
            verify_file(f, "episodes.csv", meta)
        windows.append(_window_of(f, meta) if window is None else window)
        episodes.append(read_episodes(csv_file))
        evals = f / EVAL_NAME
        if curves == "greedy" and not evals.is_file():
            raise ConfigError(
                f"{f} has no {EVAL_NAME}: expected a run of ldlf train --out with greedy "
                "evaluations (--eval-every) for --curves greedy"
            )
        if curves != "training" and evals.is_file():
            if why is None and meta is not None:
                verify_file(f, EVAL_NAME, meta)
            rows = read_eval_csv(evals)
            greedy[f"{label}, greedy" if curves == "both" else label] = (
                np.array([r.step for r in rows], dtype=np.float64),
                np.array([r.success_rate for r in rows]),
            )
    last = max((e[-1].step for e in episodes if e), default=1)
    last = max([last, *(int(xs[-1]) for xs, _ in greedy.values() if len(xs))])
    grid = np.linspace(0, last, 201)
    lines: dict[str, np.ndarray] = {}
    if curves != "greedy":
        for label, eps, w in zip(labels, episodes, windows, strict=True):
            lines[f"{label}, training" if greedy else label] = success_curve(eps, grid, w)
    shown = f"last {window} episodes" if window is not None else "each run's --window"
    title = f"success rate over the {shown}" + (", greedy evaluations" if greedy else "")
    if curves == "greedy":
        title = "greedy evaluation success rate"
    why = plot_curves(lines, grid, target, title=title, points=greedy or None)
    if why is not None:  # matplotlib missing
        raise ConfigError(f"cannot plot: {why.partition(';')[0]}")
    return notes
