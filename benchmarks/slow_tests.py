"""Per-seed figures of the slow learning tests, under several torch CPU kernels.

Every slow learning test asserts that at least ``need`` of seeds 0-4 reach its target within
its budget (``seed_sweep`` of ``tests/rl/conftest.py``).  This runs the very functions those
tests run, for every seed and without the early decision, and records for each seed the step
at which the run reached the target (the run stops there; None: not within the budget) and
its CPU seconds.  ``ATEN_CPU_CAPABILITY`` (default, avx2, avx512) makes torch pick other float
kernels, as another CPU would; one child process per capability (the variable is read when
torch loads).  The tabular cases use no torch kernel: they are measured once.

    python benchmarks/slow_tests.py --caps default avx2 --cases dqn a2c_cf_two

``--out`` accumulates (a case measured again replaces its entry), so cases may be measured by
several processes into several files.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEEDS = range(5)
TORCH_CASES = ("dqn", "a2c_cf_two", "a2c_cf_three", "a2c_shared")
TABULAR_CASES = ("q_three", "q_coffee", "hrm")


def _cases() -> dict[str, tuple[Callable[[int], int | None], int]]:
    """Each case's ``run(seed)`` and budget, imported from its test module."""
    sys.path.insert(0, str(ROOT / "tests" / "rl" / "agents"))
    import test_agents_dqn as dqn
    import test_agents_hrm as hrm
    import test_agents_learning as a2c
    import test_agents_qlearning as q

    def a2c_case(case: tuple[str, int, dict[str, object]]) -> tuple[Callable, int]:
        name, budget, settings = case
        return (lambda seed: a2c.steps_to_level(name, seed, budget, **settings)), budget

    return {
        "dqn": ((lambda seed: dqn.dqn_steps_to_0_9(seed, dqn.DQN_BUDGET)), dqn.DQN_BUDGET),
        "a2c_cf_two": a2c_case(a2c.CF_PROGRESS_TWO),
        "a2c_cf_three": a2c_case(a2c.CF_PROGRESS_THREE),
        "a2c_shared": a2c_case(a2c.SHARED_HEADS),
        "q_three": (
            (lambda seed: q.three_colours_steps_to_0_9(seed, q.THREE_COLOURS_BUDGET)),
            q.THREE_COLOURS_BUDGET,
        ),
        "q_coffee": (
            (lambda seed: q.coffee_steps_to_0_8(seed, q.COFFEE_BUDGET)),
            q.COFFEE_BUDGET,
        ),
        "hrm": ((lambda seed: hrm.hrm_steps_to_0_9(seed, hrm.HRM_BUDGET)), hrm.HRM_BUDGET),
    }


def measure(names: list[str]) -> dict[str, object]:
    """The figures of ``names`` under this process's torch capability."""
    import torch

    torch.set_num_threads(1)
    os.chdir(ROOT)  # the DQN case names its map relative to the repository
    cases = _cases()
    out: dict[str, object] = {"capability": torch.backends.cpu.get_cpu_capability()}
    for name in names:
        run, budget = cases[name]
        seeds = []
        for seed in SEEDS:
            start = time.process_time()
            step = run(seed)
            cpu = round(time.process_time() - start, 1)
            seeds.append({"seed": seed, "steps_to_target": step, "cpu_s": cpu})
            print(f"{out['capability']} {name} seed {seed}: {step}", file=sys.stderr, flush=True)
        reached = sum(s["steps_to_target"] is not None for s in seeds)
        out[name] = {"budget": budget, "reached": reached, "seeds": seeds}
    return out


def main(argv: list[str] | None = None) -> int:
    """Measure in one child process per capability; write ``--out`` (JSON)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--caps", nargs="+", default=["default", "avx2"])
    parser.add_argument("--cases", nargs="+", default=[*TORCH_CASES, *TABULAR_CASES])
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/slow_tests.json")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print(json.dumps(measure(args.cases)))
        return 0
    results = json.loads(args.out.read_text()) if args.out.exists() else {}
    torch_names = [c for c in args.cases if c in TORCH_CASES]
    tabular_names = [c for c in args.cases if c in TABULAR_CASES]
    # one child per case (the file is rewritten after each): torch cases under every capability
    jobs = [(cap, name) for name in torch_names for cap in args.caps]
    jobs += [("default", name) for name in tabular_names]
    for cap, name in jobs:
        env = {**os.environ, "ATEN_CPU_CAPABILITY": cap}
        cmd = [sys.executable, __file__, "--child", "--cases", name]
        proc = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, text=True, check=True)
        got = json.loads(proc.stdout.strip().splitlines()[-1])
        key = got["capability"] if name in TORCH_CASES else "tabular"
        results.setdefault(key, {}).update(got)
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
