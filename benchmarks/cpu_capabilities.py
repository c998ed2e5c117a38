"""The torch option-critic learning test's statistic under several torch CPU kernels.

``ATEN_CPU_CAPABILITY`` (default, avx2, avx512) makes torch pick other float kernels, as
another CPU would: the same seed then gives another trajectory.  For seeds 0-4 this trains
the learner of ``tests/rl/option_critic/test_option_critic_neural.py`` (small room, two
options, 100 episodes) and records, every 10 episodes, the exact expected steps from the
start of the learned policy; the test asserts the median over seeds of the best of episodes
80/90/100 is under half the random walk's.  One child process per capability (the variable
is read when torch loads).

    python benchmarks/cpu_capabilities.py --caps default avx2
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEEDS = range(5)


def measure() -> dict[str, object]:
    """One capability's figures (run in a child process)."""
    import numpy as np
    import torch

    torch.set_num_threads(1)
    sys.path.insert(0, str(ROOT / "tests" / "rl" / "option_critic"))
    from test_option_critic_neural import SMALL_ROOM, run, unit_cost_mdp

    from ldlf.rl.envs.four_rooms import FourRoomsEnv
    from ldlf.rl.tabular.mdp import evaluate_policy

    env = FourRoomsEnv(SMALL_ROOM)
    walk = evaluate_policy(unit_cost_mdp(env), np.full((env.mdp.num_states, 4), 0.25))
    threshold = 0.5 * float(walk[env.layout.state_of(env.layout.start)])
    per_seed = {}
    for seed in SEEDS:
        steps, _, values = run(seed, 100, every=10)
        per_seed[seed] = {
            "expected_steps_every_10": [round(v, 2) for v in values],
            "best_of_80_90_100": round(min(values[-3:]), 2),
            "env_steps": sum(steps),
        }
    best = [v["best_of_80_90_100"] for v in per_seed.values()]
    return {
        "capability": torch.backends.cpu.get_cpu_capability(),
        "threshold": round(threshold, 2),
        "median": float(np.median(best)),
        "passes": bool(np.median(best) < threshold),
        "seeds": per_seed,
    }


def main(argv: list[str] | None = None) -> int:
    """Measure each capability in a child process; write the JSON."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--caps", nargs="+", default=["default", "avx2"])
    p.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/cpu_capabilities.json")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ns = p.parse_args(argv)
    if ns.child:
        print(json.dumps(measure()))
        return 0
    results = {}
    for cap in ns.caps:
        env = {**os.environ, "ATEN_CPU_CAPABILITY": cap}
        done = subprocess.run(
            [sys.executable, __file__, "--child"], env=env, capture_output=True, text=True
        )
        if done.returncode:
            print(done.stderr, file=sys.stderr)
            return 1
        results[cap] = json.loads(done.stdout)
        print(f"{cap}: median {results[cap]['median']} < {results[cap]['threshold']}")
    with open("/proc/cpuinfo") as fh:
        flags = next((ln for ln in fh if ln.startswith("flags")), "")
    cpu = {"avx2": " avx2" in flags, "avx512f": " avx512f" in flags}
    ns.out.write_text(json.dumps({"cpu": cpu, "results": results}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
