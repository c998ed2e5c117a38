"""Slow: the shared-head A2C agent learns the two-colour SapientinoCase task.

Threshold from examples/train/two_colors (A2C defaults of ``rl.training.train.Args``: 128 envs,
8-step rollouts, RMSprop 1e-2, GAE 0.95): the moving success rate over 100 episodes of the
shared network reached 0.9 at 0.88M, 0.89M and 1.00M steps on seeds 0, 1 and 2.  The test
asks for 0.9 within 1.5M steps on seed 0 and stops as soon as it gets there.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from ldlf.rl.agents import A2C, A2CConfig, UpdateStats
from ldlf.rl.training.train import Args, train

ROOT = Path(__file__).resolve().parents[3]
STEPS, LEVEL, WINDOW = 1_500_000, 0.9, 100


@pytest.mark.slow
def test_shared_heads_learn_the_two_colour_order() -> None:
    torch.set_num_threads(1)
    best = {"rate": 0.0, "step": -1}

    def stop_when_learned(agent: A2C, stats: UpdateStats) -> bool:
        eps = agent.episodes[-WINDOW:]
        if len(eps) == WINDOW:
            rate = sum(bool(e.success) for e in eps) / WINDOW
            if rate > best["rate"]:
                best.update(rate=rate, step=stats.step)
        return best["rate"] < LEVEL

    res = train(
        Args(
            map=str(ROOT / "examples/maps/two_colors.txt"),
            network="shared",
            steps=STEPS,
            seed=0,
            agent=A2CConfig(),  # A2C's defaults (the default trainer is chosen from the spaces)
        ),
        stop_when_learned,
    )
    assert best["rate"] >= LEVEL, (
        f"success rate over {WINDOW} episodes peaked at {best['rate']:.2f} (step "
        f"{best['step']}) within {res.steps} steps"
    )
    assert res.steps <= STEPS + 128 * 8


@pytest.mark.slow
@pytest.mark.parametrize(
    ("map_name", "budget"),
    # measured by examples/train/policy_gradient.py (seed 0): 0.9 at 362,709 and 963,793 steps
    [("two_colors", 400_000), ("three_colors", 1_000_000)],
)
def test_counterfactual_critics_with_progress_shaping_learn(map_name: str, budget: int) -> None:

    torch.set_num_threads(1)
    hist: list[bool] = []
    reached: list[int] = []

    def stop(agent: A2C, stats: UpdateStats) -> bool:
        for e in stats.episodes:
            hist.append(bool(e.success))
            if not reached and len(hist) >= WINDOW and sum(hist[-WINDOW:]) >= round(LEVEL * WINDOW):
                reached.append(e.step)
        return not reached

    res = train(
        Args(
            map=str(ROOT / f"examples/maps/{map_name}.txt"),
            steps=budget,
            seed=0,
            agent=A2CConfig(counterfactual=True),
            shaping=1.0,
            shaping_kind="progress",
        ),
        stop,
    )
    assert reached, f"moving success {sum(hist[-WINDOW:]) / WINDOW:.2f} after {res.steps} steps"
