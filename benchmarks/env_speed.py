"""Steps per second of the SapientinoCase environments, single process.

Rows: the raw environment (both dynamics, one step per call, actions given as the
``np.int64`` an agent's sampler yields), a gymnasium ``SyncVectorEnv`` of 64 raw
environments, and the batched NumPy :class:`rl.envs.SapientinoVectorEnv` of 1,024
environments.  "env steps/s" counts sub-environment steps (calls x batch size).  Actions are
uniform random from a seeded generator, drawn before the clock starts.

Usage::

    python benchmarks/env_speed.py [--map examples/maps/five_colors.txt] [--seconds 2]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
from gymnasium.vector import SyncVectorEnv

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run from a checkout without installing the package
    sys.path.insert(0, str(ROOT))

from rl.envs import SapientinoCase, SapientinoVectorEnv  # noqa: E402


def _time(step: Callable[[np.ndarray], object], actions: np.ndarray, seconds: float,
          batch: int) -> float:
    """Run ``step`` over ``actions`` (cycling) for about ``seconds``; env steps per second."""
    for a in actions[:100]:  # warm-up
        step(a)
    calls, start = 0, time.perf_counter()
    while True:
        for a in actions:
            step(a)
        calls += len(actions)
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return calls * batch / elapsed


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", type=Path, default=ROOT / "examples/maps/five_colors.txt")
    parser.add_argument("--seconds", type=float, default=2.0, help="per row")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    rows: list[tuple[str, int, float]] = []
    for dynamics in ("discrete", "continuous"):
        env = SapientinoCase(args.map, dynamics=dynamics)
        env.reset(seed=0)
        acts = rng.integers(env.action_space.n, size=20_000)
        rows.append((f"SapientinoCase ({dynamics}), raw", 1,
                     _time(env.step, acts, args.seconds, 1)))
    sync = SyncVectorEnv([partial(SapientinoCase, args.map)] * 64)
    sync.reset(seed=0)
    acts = rng.integers(5, size=(500, 64))
    rows.append(("SyncVectorEnv of raw SapientinoCase (discrete)", 64,
                 _time(sync.step, acts, args.seconds, 64)))
    sync.close()
    for dynamics in ("discrete", "continuous"):
        batch = SapientinoVectorEnv(1024, args.map, dynamics=dynamics)
        batch.reset(seed=0)
        acts = rng.integers(batch.single_action_space.n, size=(500, 1024))
        rows.append((f"SapientinoVectorEnv ({dynamics}), batched NumPy", 1024,
                     _time(batch.step, acts, args.seconds, 1024)))
    print(f"map: {args.map.relative_to(ROOT) if args.map.is_relative_to(ROOT) else args.map}")
    print(f"| {'environment':<52} | {'envs':>5} | {'env steps/s':>12} |")
    print(f"| {'-' * 52} | {'-' * 5}:| {'-' * 12}:|")
    for name, n, rate in rows:
        print(f"| {name:<52} | {n:>5} | {rate:>12,.0f} |")


if __name__ == "__main__":
    main()
