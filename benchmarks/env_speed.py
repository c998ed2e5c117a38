"""Steps per second of the SapientinoCase environments and of the product-MDP wrappers.

Rows: the raw environment (both dynamics, one step per call, actions given as the
``np.int64`` an agent's sampler yields); the raw discrete environment under
:class:`ldlf.rl.TemporalGoalWrapper` with the map's order goal (full ``info``, and with
``goal_info=False``); a gymnasium ``SyncVectorEnv`` of 64 raw and of 64 wrapped
environments; and the batched NumPy :class:`ldlf.rl.envs.SapientinoVectorEnv` of 1,024
environments, raw and under :class:`ldlf.rl.VectorTemporalGoalWrapper`.  "env steps/s" counts
sub-environment steps (calls x batch size); "x raw" is the time of a wrapped step over the
time of the raw step it wraps, measured in the same run.

The single wrapped environment uses ``terminate_on="never"`` so that the loop measures steps
only (a random policy soon drives the order goal into its sink, where it stays: a memoised
transition like any other); the vector rows use the default termination and reset finished
episodes automatically (the raw rows never end an episode, so the wrapped rows also pay for
those resets; the batched wrapper is timed with ``terminate_on="never"`` too).  Actions are
uniform random from a seeded generator, drawn before the clock starts.  The clock is the
process's CPU time (``time.process_time``: the machine may be shared; on an idle machine it
equals wall time for these single-process loops), and every row is timed in ``--rounds``
interleaved rounds, best round reported, so that a raw row and its wrapped row see the same
machine load.

Usage::

    python benchmarks/env_speed.py [--map examples/maps/five_colors.txt] [--seconds 2]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
from gymnasium.vector import SyncVectorEnv

ROOT = Path(__file__).resolve().parents[1]

from ldlf.rl import IndexLabeler, TemporalGoalWrapper, VectorTemporalGoalWrapper  # noqa: E402
from ldlf.rl.envs import (  # noqa: E402
    SapientinoCase,
    SapientinoLabeler,
    SapientinoVectorEnv,
    order_formula,
)


def _time(
    step: Callable[[np.ndarray], object], actions: np.ndarray, seconds: float, batch: int
) -> float:
    """Run ``step`` over ``actions`` (cycling) for about ``seconds``; env steps per second."""
    for a in actions[:100]:  # warm-up
        step(a)
    calls, start = 0, time.process_time()
    while True:
        for a in actions:
            step(a)
        calls += len(actions)
        elapsed = time.process_time() - start
        if elapsed >= seconds:
            return calls * batch / elapsed


def _wrapped(map_file: Path, **kw: object) -> TemporalGoalWrapper:
    base = SapientinoCase(map_file)
    return TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler(), **kw)


def _vector_wrapped(n: int, map_file: Path, **kw: str) -> VectorTemporalGoalWrapper:
    base = SapientinoVectorEnv(n, map_file)
    return VectorTemporalGoalWrapper(
        base,
        [(order_formula(base.colors), 1.0)],
        IndexLabeler("beep_color_index", base.map_colors),
        **kw,
    )


def main() -> None:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--map", type=Path, default=ROOT / "examples/maps/five_colors.txt")
    parser.add_argument("--seconds", type=float, default=2.0, help="per row (all rounds)")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved timing rounds")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    # (name, envs, step, actions, index of the raw row it wraps or None)
    rows: list[tuple[str, int, Callable[[np.ndarray], object], np.ndarray, int | None]] = []
    envs: list[object] = []
    for dynamics in ("discrete", "continuous"):
        env = SapientinoCase(args.map, dynamics=dynamics)
        env.reset(seed=0)
        acts = rng.integers(env.action_space.n, size=20_000)
        rows.append((f"SapientinoCase ({dynamics}), raw", 1, env.step, acts, None))
    acts = rows[0][3]
    plain, labeler = SapientinoCase(args.map), SapientinoLabeler()
    plain.reset(seed=0)

    def labelled(a: np.ndarray) -> object:
        obs, _, _, _, info = plain.step(a)
        return labeler(obs, info)

    rows.append(("raw (discrete) + SapientinoLabeler call, no wrapper", 1, labelled, acts, 0))
    for label, kw in (("", {}), (", goal_info=False", {"goal_info": False})):
        wrapped = _wrapped(args.map, terminate_on="never", **kw)
        wrapped.reset(seed=0)
        rows.append((f"TemporalGoalWrapper (discrete){label}", 1, wrapped.step, acts, 0))
    acts64 = rng.integers(5, size=(500, 64))
    raw_sync = 0
    for name, make in (
        ("raw SapientinoCase", partial(SapientinoCase, args.map)),
        ("TemporalGoalWrapper", partial(_wrapped, args.map)),
        ("TemporalGoalWrapper(goal_info=False)", partial(_wrapped, args.map, goal_info=False)),
    ):
        sync = SyncVectorEnv([make] * 64)
        sync.reset(seed=0)
        envs.append(sync)
        if name.startswith("raw"):
            raw_sync = len(rows)
        rows.append(
            (
                f"SyncVectorEnv of {name}",
                64,
                sync.step,
                acts64,
                None if name.startswith("raw") else raw_sync,
            )
        )
    for dynamics in ("discrete", "continuous"):
        batch = SapientinoVectorEnv(1024, args.map, dynamics=dynamics)
        batch.reset(seed=0)
        acts = rng.integers(batch.single_action_space.n, size=(500, 1024))
        rows.append(
            (f"SapientinoVectorEnv ({dynamics}), batched NumPy", 1024, batch.step, acts, None)
        )
        if dynamics == "discrete":
            raw_batch = len(rows) - 1
            for label, kw in (("", {}), (", terminate_on=never", {"terminate_on": "never"})):
                vec = _vector_wrapped(1024, args.map, **kw)
                vec.reset(seed=0)
                rows.append(
                    (
                        f"VectorTemporalGoalWrapper (discrete){label}",
                        1024,
                        vec.step,
                        acts,
                        raw_batch,
                    )
                )
    best = [0.0] * len(rows)
    for _ in range(max(1, args.rounds)):
        for i, (_, n, step, acts, _) in enumerate(rows):
            best[i] = max(best[i], _time(step, acts, args.seconds / max(1, args.rounds), n))
    for e in envs:
        e.close()  # type: ignore[attr-defined]
    print(f"map: {args.map.relative_to(ROOT) if args.map.is_relative_to(ROOT) else args.map}")
    print(f"| {'environment':<56} | {'envs':>5} | {'env steps/s':>12} | {'x raw':>6} |")
    print(f"| {'-' * 56} | {'-' * 5}:| {'-' * 12}:| {'-' * 6}:|")
    for (name, n, _, _, raw), rate in zip(rows, best, strict=True):
        ratio = "" if raw is None else f"{best[raw] / rate:.2f}"
        print(f"| {name:<56} | {n:>5} | {rate:>12,.0f} | {ratio:>6} |")


if __name__ == "__main__":
    main()
