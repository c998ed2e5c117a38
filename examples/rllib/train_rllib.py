"""RLlib PPO with the multi-head actor-critic on the product MDP, on one machine or a cluster.

One machine (a local Ray instance is started and stopped)::

    pip install ".[ray]"
    python examples/rllib/train_rllib.py --env-runners 2 --iterations 50

A Ray cluster: start Ray on the head machine, join the others, then run the same script on
any of them with ``--address auto`` (or the head's ``HOST:6379``); RLlib places the env
runners on the cluster's CPUs.  Every machine needs this package installed (``pip install
".[ray]"``) and the map file at the same path::

    head$    ray start --head --port 6379
    worker$  ray start --address HEAD_HOST:6379
    any$     python examples/rllib/train_rllib.py --address auto --env-runners 16
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

import ray  # noqa: E402
import torch  # noqa: E402

from ldlf.rl.integrations.rllib import ppo_config  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    """Train and print one line per iteration: steps, return, episode length, steps/s."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--address", default=None, help="Ray cluster address (default: local)")
    parser.add_argument("--env-runners", type=int, default=2)
    parser.add_argument("--envs-per-runner", type=int, default=8)
    parser.add_argument("--iterations", type=int, default=50)
    parser.add_argument("--batch", type=int, default=4096, help="env steps per iteration")
    parser.add_argument("--network", choices=["shared", "separate", "flat"], default="shared")
    parser.add_argument("--map", default=None, help="map file (default: built-in two colours)")
    parser.add_argument("--max-episode-steps", type=int, default=400)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    local = args.address is None
    env_vars = {"OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}
    ray.init(
        address=args.address,
        num_cpus=args.env_runners + 1 if local else None,
        include_dashboard=False,
        runtime_env={"env_vars": env_vars} if local else None,
    )
    try:
        env_config = {"max_episode_steps": args.max_episode_steps}
        if args.map is not None:
            env_config["map_file"] = str(Path(args.map).resolve())
        config = ppo_config(
            num_env_runners=args.env_runners,
            num_envs_per_env_runner=args.envs_per_runner,
            network=args.network,
            seed=args.seed,
            env_config=env_config,
            train_batch_size=args.batch,
            minibatch_size=min(512, args.batch),
        )
        algo = config.build_algo()
        print("iter  env_steps  return_mean  len_mean  steps/s")
        for i in range(1, args.iterations + 1):
            start = time.perf_counter()
            result = algo.train()
            wall = time.perf_counter() - start
            runners = result["env_runners"]
            steps = runners.get("num_env_steps_sampled", 0)
            print(
                f"{i:4d}  {int(result['num_env_steps_sampled_lifetime']):9d}  "
                f"{runners.get('episode_return_mean', float('nan')):11.3f}  "
                f"{runners.get('episode_len_mean', float('nan')):8.1f}  {steps / wall:7.0f}"
            )
        algo.stop()
    finally:
        ray.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
