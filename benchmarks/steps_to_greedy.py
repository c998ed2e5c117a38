"""Steps to 0.9 greedy success from run folders' eval.csv: per run, median, IQR, IQM.

A plain script over rl.training.results (no ldlf command): give each learner's run folders
(the --out folders of ldlf train, one per seed) as LABEL=RUN[,RUN...] or LABEL=GLOB; it
writes PREFIX.csv (one row per learner) and PREFIX.json (with every run's figure).

    python benchmarks/steps_to_greedy.py "q + crm=runs/q_*" "dqn=runs/dqn_*" \
        --out benchmarks/results/steps_to_greedy
"""

from __future__ import annotations

import argparse
import glob
import sys

from ldlf.errors import LdlfError
from ldlf.rl.training.results import read_runs, summarise_groups, write_tables


def folders(spec: str) -> list[str]:
    out: list[str] = []
    for part in spec.split(","):
        out += sorted(glob.glob(part)) or [part]
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("groups", nargs="+", metavar="LABEL=RUNS")
    p.add_argument("--out", required=True, metavar="PREFIX")
    p.add_argument("--threshold", type=float, default=0.9)
    p.add_argument("--reps", type=int, default=2000, help="bootstrap resamples")
    p.add_argument("--seed", type=int, default=0, help="seeds the bootstrap")
    a = p.parse_args()
    groups = {}
    for g in a.groups:
        label, sep, runs = g.partition("=")
        if not sep or not label or not runs:
            p.error(f"expected LABEL=RUN[,RUN...], actually: {g!r}")
        groups[label] = folders(runs)
    try:
        summaries = summarise_groups(
            {k: read_runs(v) for k, v in groups.items()},
            threshold=a.threshold,
            reps=a.reps,
            seed=a.seed,
        )
        files = write_tables(summaries, a.out)
    except (LdlfError, OSError) as e:
        print(f"steps_to_greedy: {e}", file=sys.stderr)
        return 1
    for label, s in summaries.items():
        print(
            f"{label}: {s.reached}/{len(s.steps)} runs reached {a.threshold}; median "
            f"{s.median:.0f} (IQR {s.q25:.0f}-{s.q75:.0f}); IQM {s.iqm:.0f} "
            f"[{s.iqm_low:.0f}, {s.iqm_high:.0f}]"
        )
    print("wrote " + ", ".join(map(str, files)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
