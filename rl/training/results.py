"""Headline figures from runs' greedy evaluations: steps to 0.9 greedy success, over seeds.

The project's learning figure is *steps to 0.9 greedy evaluation success*: for each run
(seed), the first evaluation step of its ``eval.csv`` whose success rate reaches the
threshold (:func:`steps_to_success`); a run that never reaches it counts as infinitely many
steps, so a learner that fails on some seeds cannot look better for it.  Over the runs of
a learner, :func:`summarise` gives the median and interquartile range and the
interquartile mean (IQM, the mean of the middle half; Agarwal et al., "Deep RL at the Edge
of the Statistical Precipice", NeurIPS 2021) with a percentile bootstrap interval,
computed by the rliable package, the field's convention (``pip install 'ldlf[bench]'``;
rliable 1.2 resamples with numpy's global generator whatever ``random_state`` it is given,
so :func:`summarise_groups` seeds that generator for the call and restores its state).

Runs that never reach the threshold make some statistics infinite: the median once half of
the runs fail, the IQM once a failure is in the middle half, an interval bound once the
bootstrap resamples put failures there.  (Inside the computation such a run counts as
``1e300`` steps, since interpolating or averaging ``inf`` gives nan, and any statistic above
``1e200`` is reported as infinite.)  In the files infinite values are written as empty CSV
cells and JSON ``null``, next to ``reached`` (how many runs reached the threshold).

Example:
    >>> from ldlf.rl.training.evaluation import EvalRow
    >>> rows = [EvalRow(s, r, r, 10.0, 20) for s, r in [(1000, 0.2), (2000, 0.95), (3000, 0.8)]]
    >>> steps_to_success(rows), steps_to_success(rows, 0.99)
    (2000.0, inf)
"""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.training.evaluation import EVAL_NAME, EvalRow, read_eval_csv

__all__ = [
    "Summary",
    "steps_to_success",
    "read_runs",
    "summarise",
    "summarise_groups",
    "write_tables",
    "TABLE_COLUMNS",
]

#: the columns of the CSV table of :func:`write_tables`
TABLE_COLUMNS = (
    "learner",
    "runs",
    "reached",
    "threshold",
    "median",
    "q25",
    "q75",
    "iqm",
    "iqm_low",
    "iqm_high",
    "steps",
)


def steps_to_success(rows: Sequence[EvalRow], threshold: float = 0.9) -> float:
    """The first evaluation step with a greedy success rate >= ``threshold``; inf if none."""
    for r in sorted(rows, key=lambda r: r.step):
        if r.success_rate >= threshold - 1e-12:
            return float(r.step)
    return math.inf


def read_runs(runs: Sequence[str | os.PathLike[str]]) -> dict[str, list[EvalRow]]:
    """The ``eval.csv`` rows of each run folder, by the folder's path.

    Raises:
        ConfigError: a folder without ``eval.csv`` (or with a bad one).
    """
    out: dict[str, list[EvalRow]] = {}
    for run in runs:
        path = Path(run) / EVAL_NAME
        if not path.is_file():
            raise ConfigError(
                f"{run} has no {EVAL_NAME}: expected a run folder of ldlf train --out with "
                "greedy evaluations (--eval-every)"
            )
        out[str(run)] = read_eval_csv(path)
    return out


@dataclass(frozen=True)
class Summary:
    """Steps to the threshold over the runs of one learner (inf: not reached).

    Attributes:
        steps: each run's steps to the threshold, by run name.
        threshold: the greedy success rate to reach.
        median, q25, q75: the median and the quartiles.
        iqm: the interquartile mean; ``iqm_low``, ``iqm_high`` its bootstrap interval.
        confidence: the interval's level.
        reps: bootstrap resamples.
    """

    steps: dict[str, float]
    threshold: float
    median: float
    q25: float
    q75: float
    iqm: float
    iqm_low: float
    iqm_high: float
    confidence: float
    reps: int

    @property
    def reached(self) -> int:
        """How many runs reached the threshold."""
        return sum(math.isfinite(v) for v in self.steps.values())

    def to_dict(self) -> dict[str, object]:
        """Plain values; infinite ones as None (JSON ``null``)."""

        def finite(v: float) -> float | None:
            return v if math.isfinite(v) else None

        return {
            "runs": len(self.steps),
            "reached": self.reached,
            "threshold": self.threshold,
            "median": finite(self.median),
            "q25": finite(self.q25),
            "q75": finite(self.q75),
            "iqm": finite(self.iqm),
            "iqm_low": finite(self.iqm_low),
            "iqm_high": finite(self.iqm_high),
            "confidence": self.confidence,
            "bootstrap_reps": self.reps,
            "steps": {_portable(k): finite(v) for k, v in self.steps.items()},
        }


def _portable(run: str) -> str:
    """A run's name as recorded, naming no machine's folders.

    A relative path is kept as given, an absolute one cut to its last two parts.
    """
    path = Path(run)
    return run if not path.is_absolute() else str(Path(*path.parts[-2:]))


#: what a run that never reaches the threshold counts as inside the statistics: a finite
#: stand-in for infinity (interpolations and means of inf give nan), so large that any
#: statistic that gives such a run a weight is above :data:`_INFINITE`, and is reported inf
_NEVER = 1e300
_INFINITE = 1e200


def _finite_or_inf(value: float) -> float:
    return math.inf if value > _INFINITE else float(value)


def _quantile(values: np.ndarray, q: float) -> float:
    return _finite_or_inf(float(np.quantile(values, q)))


def _rliable() -> tuple[object, object]:
    try:
        from rliable import library, metrics
    except ImportError as e:
        raise ConfigError(
            f"the IQM and its bootstrap interval need the rliable package ({e}): "
            "pip install 'ldlf[bench]'"
        ) from None
    return library, metrics


def summarise_groups(
    groups: Mapping[str, Mapping[str, Sequence[EvalRow]]],
    *,
    threshold: float = 0.9,
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> dict[str, Summary]:
    """:func:`summarise` of several learners: ``groups[learner][run] = eval rows``.

    Raises:
        ConfigError: a learner without runs, or rliable missing.
    """
    library, metrics = _rliable()
    steps: dict[str, dict[str, float]] = {}
    for name, runs in groups.items():
        if not runs:
            raise ConfigError(f"expected at least one run of {name!r}, actually: none")
        steps[name] = {run: steps_to_success(rows, threshold) for run, rows in runs.items()}
    scores = {
        name: np.minimum(np.array(list(s.values()), dtype=np.float64), _NEVER)[:, None]
        for name, s in steps.items()
    }
    # rliable 1.2 draws its resamples from numpy's global generator (its random_state is
    # not used by StratifiedBootstrap.update_indices): seed it for the call, then put back
    # the state it had, so that the figures are reproducible and nothing else moves
    saved = np.random.get_state()
    np.random.seed(int(seed))
    try:
        points, intervals = library.get_interval_estimates(  # type: ignore[attr-defined]
            scores,
            lambda x: np.array([metrics.aggregate_iqm(x)]),  # type: ignore[attr-defined]
            reps=int(reps),
            confidence_interval_size=float(confidence),
        )
    finally:
        np.random.set_state(saved)
    out = {}
    for name, s in steps.items():
        v = scores[name][:, 0]
        low, high = (float(x) for x in np.asarray(intervals[name])[:, 0])
        iqm = float(np.asarray(points[name])[0])
        out[name] = Summary(
            s,
            float(threshold),
            _quantile(v, 0.5),
            _quantile(v, 0.25),
            _quantile(v, 0.75),
            _finite_or_inf(iqm),
            _finite_or_inf(low),
            _finite_or_inf(high),
            float(confidence),
            int(reps),
        )
    return out


def summarise(
    runs: Mapping[str, Sequence[EvalRow]],
    *,
    threshold: float = 0.9,
    reps: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> Summary:
    """Steps to ``threshold`` greedy success of each run, median, IQR and IQM (see the module).

    Args:
        runs: each run's ``eval.csv`` rows, by run name (e.g. :func:`read_runs`).
        threshold: the greedy success rate to reach.
        reps: bootstrap resamples of the IQM's interval.
        confidence: the interval's level.
        seed: seeds the bootstrap.

    Raises:
        ConfigError: no runs, or rliable missing.
    """
    groups = {"runs": runs}
    return summarise_groups(
        groups, threshold=threshold, reps=reps, confidence=confidence, seed=seed
    )["runs"]


def write_tables(summaries: Mapping[str, Summary], prefix: str | os.PathLike[str]) -> list[Path]:
    """Write ``PREFIX.csv`` (:data:`TABLE_COLUMNS`, one row per learner) and ``PREFIX.json``.

    Returns:
        The two files.
    """
    base = Path(prefix)
    base.parent.mkdir(parents=True, exist_ok=True)
    csv_path, json_path = base.with_suffix(".csv"), base.with_suffix(".json")
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(TABLE_COLUMNS)
        for name, s in summaries.items():
            d = s.to_dict()
            cells = [d[c] for c in TABLE_COLUMNS[1:-1]]
            per_run = " ".join("inf" if math.isinf(v) else f"{v:.0f}" for v in s.steps.values())
            w.writerow([name, *("" if c is None else c for c in cells), per_run])
    json_path.write_text(
        json.dumps({k: s.to_dict() for k, s in summaries.items()}, indent=2) + "\n",
        encoding="utf-8",
    )
    return [csv_path, json_path]
