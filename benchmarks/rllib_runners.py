"""RLlib PPO on the product MDP: env steps per second with 1 and 2 env runners.

Starts a local Ray instance, builds ``ldlf.rl.integrations.rllib.ppo_config`` for each runner count,
runs a warm-up iteration and then ``--iterations`` timed ones, and prints a table: sampled
env steps per wall second of the whole iteration (sampling + PPO update).  Wall time, not
CPU time: the runners are separate processes.  (RLlib's own ``env_runner_sampling_timer`` is
a smoothed mean that still holds the warm-up, so it is not used.)  Needs the ``ray`` extra.

    python benchmarks/rllib_runners.py --runners 1 2 --iterations 5
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

import ray  # noqa: E402
import torch  # noqa: E402

from ldlf.rl.integrations.rllib import ppo_config  # noqa: E402


def measure(runners: int, envs: int, batch: int, iterations: int) -> float:
    """Env steps per wall second over whole iterations with ``runners`` env runners."""
    config = ppo_config(
        num_env_runners=runners,
        num_envs_per_env_runner=envs,
        train_batch_size=batch,
        minibatch_size=min(512, batch),
        num_epochs=1,
    )
    algo = config.build_algo()
    algo.train()  # warm-up: actor start, first weights broadcast
    steps = wall = 0.0
    for _ in range(iterations):
        start = time.perf_counter()
        result = algo.train()
        wall += time.perf_counter() - start
        steps += result["env_runners"]["num_env_steps_sampled"]
    algo.stop()
    return steps / wall


def main() -> int:
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runners", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--envs-per-runner", type=int, default=8)
    parser.add_argument("--batch", type=int, default=4096)
    parser.add_argument("--iterations", type=int, default=5)
    args = parser.parse_args()
    torch.set_num_threads(1)
    ray.init(
        num_cpus=max(args.runners) + 1,
        include_dashboard=False,
        log_to_driver=False,
        runtime_env={"env_vars": {"OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}},
    )
    try:
        rows = [
            (n, measure(n, args.envs_per_runner, args.batch, args.iterations)) for n in args.runners
        ]
    finally:
        ray.shutdown()
    print(f"os.cpu_count() = {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
    print("| env runners | envs/runner | env steps/s (sampling + PPO update) |")
    print("|--:|--:|--:|")
    for n, rate in rows:
        print(f"| {n} | {args.envs_per_runner} | {rate:,.0f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
