"""Cost per step of rl.TemporalGoalWrapper for goals over many atoms (dense vs symbolic).

A goal over at most ``DENSE_TABLE_ATOMS`` (12) atoms steps in a dense ``2**atoms`` table; a
goal over more steps its DFA symbolically (a walk of its decision diagram, memoised per
state and letter; the product memoises per joint state and letter as well).  Goals: the
sequence ``F(a0 & F(a1 & … F a{k-1}))`` (k+1 states) and ``G(a0 -> F a{k-1})``.  The base
environment does nothing, so the figures are the wrapper's own cost.  Labels are random
subsets (each atom true with probability 0.3) drawn from a seeded generator before the
clock starts, in two regimes:

* ``fresh`` -- every step a new random letter: (almost) every step misses the memo, the
  worst case (the letters of a real environment repeat);
* ``repeat`` -- letters drawn from a pool of 16, as an environment's labels would be.

Columns: atoms k, how the goal steps, µs per step (CPU time, ``time.process_time``; best of
``--rounds``), the same for the ``repeat`` regime, and the memoised transitions after the run.

Usage::

    python benchmarks/wrapper_atoms.py [--steps 20000] [--rounds 3]
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout without installing the package
    sys.path.insert(0, str(ROOT))

from ldlf.rl import TemporalGoalWrapper  # noqa: E402
from ldlf.rl.product import DENSE_TABLE_ATOMS  # noqa: E402


class Blank(gym.Env[int, int]):
    """An environment that does nothing (one observation, one action)."""

    observation_space = gym.spaces.Discrete(1)
    action_space = gym.spaces.Discrete(1)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[int, dict[str, Any]]:
        """Start an episode."""
        super().reset(seed=seed)
        return 0, {}

    def step(self, action: int) -> tuple[int, float, bool, bool, dict[str, Any]]:
        """Nothing happens."""
        return 0, 0.0, False, False, {}


def run(k: int, steps: int, rounds: int, pool: int | None, seed: int = 0) -> tuple[float, int]:
    """Best µs per step over ``rounds`` fresh wrappers, and the transitions memoised."""
    atoms = [f"a{i}" for i in range(k)]
    goals = [
        ("F(" + " & F(".join(atoms) + ")" * k, 1.0),
        (f"G({atoms[0]} -> F {atoms[-1]})", -1.0),
    ]
    rng = random.Random(seed)

    def draw() -> frozenset[str]:
        return frozenset(a for a in atoms if rng.random() < 0.3)

    letters = [draw() for _ in range(pool)] if pool else None
    labels = [letters[rng.randrange(pool)] if letters and pool else draw() for _ in range(steps)]
    best, memo = float("inf"), 0
    for _ in range(rounds):
        labeler = iter(labels).__next__
        env = TemporalGoalWrapper(
            Blank(), goals, lambda _o, _i, f=labeler: f(), terminate_on="never"
        )
        env.reset(seed=seed)
        start = time.process_time()
        for _ in range(steps - 1):
            env.step(0)
        best = min(best, (time.process_time() - start) / (steps - 1) * 1e6)
        memo = sum(len(s) for s in env.product.succ)
    return best, memo


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--atoms", default="4,8,12,13,20,30,50,100")
    args = ap.parse_args()
    print("| atoms | steps via | µs/step fresh | µs/step repeat | memoised transitions |")
    print("|---:|---|---:|---:|---:|")
    for k in (int(x) for x in args.atoms.split(",")):
        fresh, memo = run(k, args.steps, args.rounds, None)
        repeat, _ = run(k, args.steps, args.rounds, 16)
        how = "dense table" if k <= DENSE_TABLE_ATOMS else "symbolic"
        print(f"| {k} | {how} | {fresh:.1f} | {repeat:.1f} | {memo} |", flush=True)


if __name__ == "__main__":
    main()
