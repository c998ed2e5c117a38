"""rl.training.results on hand-made curves: steps to 0.9 greedy success per run, median,
IQR, rliable's IQM with a bootstrap interval, runs that never reach it, the written tables."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

from ldlf.errors import ConfigError
from ldlf.rl.training.evaluation import EvalRow, write_eval_csv
from ldlf.rl.training.results import (
    TABLE_COLUMNS,
    read_runs,
    steps_to_success,
    summarise,
    summarise_groups,
    write_tables,
)

pytest.importorskip("rliable")


def curve(hit: int | None, last: int = 10) -> list[EvalRow]:
    """Evaluations every 1000 steps: 0.5 before step ``hit``, 0.95 from it (never if None)."""
    steps = range(1000, 1000 * last + 1, 1000)
    return [EvalRow(s, 0.95 if hit is not None and s >= hit else 0.5, 0.0, 10.0, 20) for s in steps]


def test_steps_to_success_is_the_first_evaluation_at_the_threshold() -> None:
    assert steps_to_success(curve(3000)) == 3000.0
    assert steps_to_success(curve(None)) == math.inf
    rows = [EvalRow(2000, 0.9, 0, 1, 20), EvalRow(1000, 0.89, 0, 1, 20)]
    assert steps_to_success(rows) == 2000.0 and steps_to_success(rows, 0.95) == math.inf


def test_median_iqr_and_iqm_of_hand_made_runs() -> None:
    runs = {f"seed{i}": curve(h) for i, h in enumerate([1000, 2000, 3000, 4000, 9000])}
    s = summarise(runs, reps=500, seed=0)
    assert s.steps["seed4"] == 9000.0 and s.reached == 5
    assert (s.median, s.q25, s.q75) == (3000.0, 2000.0, 4000.0)
    # IQM (scipy's 25% trimmed mean of 5 values drops one each side): mean of 2000..4000
    assert s.iqm == pytest.approx(3000.0)
    assert s.iqm_low <= s.iqm <= s.iqm_high and s.iqm_low >= 1000.0 and s.iqm_high <= 9000.0
    assert summarise(runs, reps=500, seed=0) == s  # seeded bootstrap


def test_runs_that_never_reach_the_threshold_count_as_infinite() -> None:
    mostly = {f"s{i}": curve(h) for i, h in enumerate([1000, None, None, 2000, None])}
    s = summarise(mostly, reps=200)
    assert s.reached == 2 and s.median == math.inf and s.iqm == math.inf
    assert s.iqm_high == math.inf and s.to_dict()["median"] is None
    one_fails = {f"s{i}": curve(h) for i, h in enumerate([1000, 2000, 3000, 4000, None])}
    t = summarise(one_fails, reps=200)
    assert t.median == 3000.0 and math.isfinite(t.iqm) and t.iqm_high == math.inf


def test_tables_from_run_folders(tmp_path: Path) -> None:
    groups = {}
    for learner, hits in {"fast": [1000, 2000, 2000], "slow": [5000, None, 8000]}.items():
        folders = []
        for i, h in enumerate(hits):
            run = tmp_path / f"{learner}{i}"
            run.mkdir()
            write_eval_csv(curve(h), run / "eval.csv")
            folders.append(run)
        groups[learner] = read_runs(folders)
    files = write_tables(summarise_groups(groups, reps=200), tmp_path / "out" / "table")
    assert [f.name for f in files] == ["table.csv", "table.json"]
    with open(files[0]) as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == TABLE_COLUMNS and [r["learner"] for r in rows] == ["fast", "slow"]
    assert rows[0]["median"] == "2000.0" and rows[1]["reached"] == "2"
    assert rows[1]["steps"] == "5000 inf 8000"
    table = json.loads(files[1].read_text())
    assert (
        table["slow"]["median"] == 8000.0
        and table["slow"]["steps"][f"{tmp_path.name}/slow1"] is None  # no machine folders
    )
    assert np.isclose(table["fast"]["q25"], 1500.0)


def test_a_folder_without_eval_csv_is_one_sentence(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="has no eval.csv"):
        read_runs([tmp_path])
