"""Slow: A2C learns the SapientinoCase colour orders, asserted over seeds with a margin.

A run stops as soon as the moving success rate over its last 100 training episodes reaches
0.9; a case passes when at least 3 of seeds 0-4 get there within its budget (``seed_sweep``
of ``tests/rl/conftest.py``: a single seed's trajectory depends on the CPU's float kernels).
The budgets are about twice the median of seeds 0-4 measured with A2C's defaults (one-hot
grid input, ``encoding auto``) by ``benchmarks/slow_tests.py`` (figures in
``benchmarks/results/slow_tests.json``), so the test fails when learning breaks and not when
the kernels change.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import torch

from ldlf.rl.agents import A2C, A2CConfig, UpdateStats
from ldlf.rl.training.train import Args, train

ROOT = Path(__file__).resolve().parents[3]
LEVEL, WINDOW = 0.9, 100


def steps_to_level(map_name: str, seed: int, budget: int, **settings: Any) -> int | None:
    """The step at which A2C's moving success first reaches ``LEVEL`` (None: not in budget)."""
    torch.set_num_threads(1)
    hist: list[bool] = []
    reached: list[int] = []

    def stop(agent: A2C, stats: UpdateStats) -> bool:
        for e in stats.episodes:
            hist.append(bool(e.success))
            if not reached and len(hist) >= WINDOW and sum(hist[-WINDOW:]) >= LEVEL * WINDOW:
                reached.append(e.step)
        return not reached

    settings.setdefault("agent", A2CConfig())
    res = train(
        Args(map=str(ROOT / f"examples/maps/{map_name}.txt"), steps=budget, seed=seed, **settings),
        stop,
    )
    assert res.steps <= budget + 128 * 8  # the stop is honoured within one rollout
    return reached[0] if reached else None


#: the cases: (map, budget, settings); the figures are in benchmarks/results/slow_tests.json
SHARED_HEADS = ("two_colors", 1_000_000, {"network": "shared"})
COUNTERFACTUAL = {"agent": A2CConfig(counterfactual=True), "shaping": 1.0}
CF_PROGRESS_TWO = ("two_colors", 400_000, {**COUNTERFACTUAL, "shaping_kind": "progress"})
CF_PROGRESS_THREE = ("three_colors", 1_000_000, {**COUNTERFACTUAL, "shaping_kind": "progress"})


@pytest.mark.slow
@pytest.mark.parametrize(
    ("case", "what"),
    [
        (SHARED_HEADS, "A2C shared heads, two colours"),
        (CF_PROGRESS_TWO, "A2C + counterfactual critics + progress shaping, two colours"),
        (CF_PROGRESS_THREE, "A2C + counterfactual critics + progress shaping, three colours"),
    ],
)
def test_a2c_learns_the_colour_order_on_most_seeds(
    case: tuple[str, int, dict[str, Any]], what: str, seed_sweep: Callable[..., object]
) -> None:
    map_name, budget, settings = case
    seed_sweep(
        lambda seed: steps_to_level(map_name, seed, budget, **settings),
        seeds=5,
        need=3,
        budget=budget,
        what=what,
    )
