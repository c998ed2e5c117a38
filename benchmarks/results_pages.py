"""Write the results page (``docs/results.md``) and the README's headline table from data.

Every number on the page is read from the CSV/JSON files that the benchmark and example
scripts write (``benchmarks/results/``, ``examples/*/results/``, ``examples/train/``,
``examples/options/figures/``); nothing is copied by hand.  Each table says the command
that reproduces it and the hardware and clock, as recorded in the data file where it is
recorded.

    python benchmarks/results_pages.py          # rewrite docs/results.md and README.md
    python benchmarks/results_pages.py --check  # exit 1 if either is out of date

``tests/test_results_pages.py`` runs ``--check``.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import statistics
import sys
from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "results.md"
README = ROOT / "README.md"
BEGIN, END = "<!-- results:headline -->", "<!-- /results:headline -->"
HARDWARE_NOTE = (
    "Hardware: not recorded in the data file. These runs were taken on the project's "
    "machine (x86_64, 2 cores, shared with other jobs); times are CPU time of the process."
)
OPTIONS = ROOT / "examples" / "options" / "figures"


def _read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(encoding="utf-8", newline="") as f:
        return list(csv.DictReader(f))


def _json(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def table(head: Sequence[str], rows: Iterable[Sequence[object]]) -> str:
    """A markdown table."""
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def k(n: float) -> str:
    """Steps in thousands (``48k``, ``1.96M``)."""
    if n >= 1e6:
        return f"{n / 1e6:.2f}M"
    return f"{n / 1e3:.1f}k" if n < 1e5 else f"{n / 1e3:.0f}k"


def spread(values: Sequence[float], of: int) -> str:
    """``median (min–max), reached/of`` of steps; ``not reached`` when none did."""
    if not values:
        return f"not reached (0/{of})"
    m = statistics.median(values)
    if len(values) == 1:
        return f"{k(m)}, {len(values)}/{of}"
    return f"{k(m)} ({k(min(values))}–{k(max(values))}), {len(values)}/{of}"


def summary_cell(d: dict, of: int) -> str:
    """``median (min–max), reached/of`` from a summary ``{reached, median, min, max}``."""
    if not d["reached"]:
        return f"not reached (0/{of})"
    if d["reached"] == 1:
        return f"{k(d['median'])}, 1/{of}"
    return f"{k(d['median'])} ({k(d['min'])}–{k(d['max'])}), {d['reached']}/{of}"


def rel(path: Path) -> str:
    """A path relative to the repository root."""
    return path.relative_to(ROOT).as_posix()


def link(path: Path) -> str:
    """A link from ``docs/results.md`` to a repository file (GitHub-style relative)."""
    return f"[`{rel(path)}`](../{rel(path)})"


def block(lines: Iterable[str]) -> str:
    """Paragraphs joined by blank lines (empty ones left out)."""
    return "\n\n".join(line for line in lines if line)


# --- the compiler --------------------------------------------------------------------


def _largest(rows: list[dict[str, str]], tool: str) -> dict[str, str]:
    """Largest n solved within the timeout per family (``≥ n``: no timeout was reached)."""
    by: dict[str, list[tuple[int, str]]] = defaultdict(list)
    for r in rows:
        if r["tool"] == tool:
            by[r["family"]].append((int(r["n"]), r["status"]))
    out = {}
    for fam, runs in by.items():
        ok = [n for n, s in runs if s == "ok"]
        if all(s == "unsupported" for _, s in runs):
            out[fam] = "–"
        elif not ok:
            out[fam] = "none"
        else:
            failed = any(s != "ok" and n > max(ok) for n, s in runs)
            out[fam] = f"{max(ok)}" if failed else f"≥ {max(ok)}"
    return out


def compiler_section() -> str:
    """Largest n per family within the CPU-time limit, ldlf and its peers."""
    res = ROOT / "benchmarks" / "results"
    lydia_rows, peer_rows = _read_csv(res / "compile_lydia.csv"), _read_csv(res / "compile.csv")
    lydia_head, peer_head = _json(res / "compile_lydia.json"), _json(res / "compile.json")
    cols = {
        "ldlf": _largest(lydia_rows, "ldlf"),
        "Lydia": _largest(lydia_rows, "lydia"),
        "LTLf2DFA": _largest(peer_rows, "ltlf2dfa"),
        "FLLOAT": _largest(peer_rows, "flloat"),
    }
    families = sorted(set().union(*cols.values()))
    rows = [[f] + [cols[c].get(f, "not run") for c in cols] for f in families]
    return block(
        [
            "## The compiler against its peers",
            f"Largest n of each family compiled within {lydia_head['timeout']:g} s of "
            f"{lydia_head['clock'].upper()} time (tool-internal parse + construction; `≥ n`: "
            "every size tried was solved). ldlf and Lydia from one run, LTLf2DFA and FLLOAT "
            "from another; the two runs' records follow the table.",
            table(["family"] + list(cols), rows),
            f"**ldlf and Lydia** ({link(res / 'compile_lydia.csv')}): "
            + lydia_head["header"].replace("\n\n", " "),
            f"**LTLf2DFA and FLLOAT** ({link(res / 'compile.csv')}): "
            + peer_head["header"].replace("\n\n", " "),
            'Reproduce: `pip install ".[bench]"`, then `pip install --force-reinstall '
            '--no-deps "lark>=1.1,<2"` (FLLOAT pulls in `lark-parser`, which overwrites '
            "`lark`), `apt-get install -y mona`, and `python benchmarks/compile.py` (about "
            "15 minutes); `--lydia PATH` adds Lydia, built from source.",
            "![compile times](../benchmarks/results/compile_lydia.png)",
        ]
    )


def random_conjunctions_section() -> str:
    """Solved counts and the median CPU ratio on seeded random conjunctions."""
    path = ROOT / "benchmarks" / "results" / "random_conjunctions.csv"
    rows = _read_csv(path)
    by: dict[tuple[str, str], dict[str, dict[str, str]]] = defaultdict(dict)
    for r in rows:
        by[(r["size"], r["index"])][r["tool"]] = r
    tools = sorted({r["tool"] for r in rows})
    solved = {t: sum(1 for v in by.values() if v.get(t, {}).get("status") == "ok") for t in tools}
    both = [
        v for v in by.values() if all(v.get(t, {}).get("status") == "ok" for t in ("ldlf", "lydia"))
    ]
    ratio = statistics.median(
        float(v["ldlf"]["cpu_ms"]) / float(v["lydia"]["cpu_ms"]) for v in both
    )
    agree = all(v["ldlf"]["states"] == v["lydia"]["states"] for v in both)
    sizes = sorted({int(s) for s, _ in by})
    return block(
        [
            "## Random conjunctions of LTLf clauses",
            f"{len(by)} seeded instances, sizes {sizes[0]}–{sizes[-1]} "
            f"({link(path)}); CPU time, 10 s limit per instance.",
            table(["tool", "solved"], [[t, f"{solved[t]} of {len(by)}"] for t in tools]),
            f"Median CPU-time ratio ldlf / Lydia over the {len(both)} instances both solve: "
            f"{ratio:.2f}; state counts {'identical' if agree else 'DIFFER'} on all of them.",
            "Reproduce: `python benchmarks/random_conjunctions.py --lydia PATH`. " + HARDWARE_NOTE,
        ]
    )


# --- learning ------------------------------------------------------------------------


def tabular_runs() -> dict[tuple[str, str], list[float]]:
    """Steps to 0.9 per (map, variant) from the tabular Q runs' log and the five-colour CSV."""
    log = ROOT / "examples" / "train" / "offpolicy" / "tabular_runs.log"
    pattern = re.compile(r"^(\w+)\s+(\S+)\s+seed (\d+): 0\.9 at (\d+) steps")
    out: dict[tuple[str, str], list[float]] = defaultdict(list)
    for line in log.read_text(encoding="utf-8").splitlines():
        m = pattern.match(line)
        if m:
            out[(m.group(1), m.group(2))].append(float(m.group(4)))
    five = ROOT / "examples" / "train" / "offpolicy" / "five_colors_crm" / "summary.csv"
    for r in _read_csv(five):
        if r["steps_to_0.9"]:
            out[(r["map"], r["variant"])].append(float(r["steps_to_0.9"]))
    return out


def dqn_runs() -> dict[str, list[dict]]:
    """The DQN + CRM run records per map."""
    out: dict[str, list[dict]] = defaultdict(list)
    for path in sorted((ROOT / "examples" / "train" / "offpolicy" / "runs").glob("*.json")):
        d = _json(path)
        out[d["map"]].append(d)
    return out


def hrm_summary() -> dict[str, dict]:
    """HRM's summaries per task from the three figure files."""
    out: dict[str, dict] = {}
    for tag in ("two_three", "four_five", "office"):
        out.update(_json(OPTIONS / f"hrm_sapientino_{tag}.json")["summary"])
    return out


PG_TABLE = ROOT / "examples" / "train" / "policy_gradient" / "table.md"


def policy_gradient() -> dict[tuple[str, str], dict[str, str]]:
    """The rows of the table ``examples/train/policy_gradient.py`` writes, by (map, variant).

    The script keeps per-run steps to 0.9 in its output folder and commits only this table
    and the resampled ``curves.csv`` (a 5k-step grid, too coarse to recompute the steps).
    """
    lines = [ln for ln in PG_TABLE.read_text(encoding="utf-8").splitlines() if ln.startswith("|")]
    head = [c.strip() for c in lines[0].strip("|").split("|")]
    out = {}
    for ln in lines[2:]:
        row = dict(zip(head, (c.strip() for c in ln.strip("|").split("|")), strict=True))
        out[(row["map"], row["variant"])] = row
    return out


MAPS = ["two_colors", "three_colors", "four_colors", "five_colors"]


def headline() -> str:
    """Steps to 0.9 success on SapientinoCase, per learner and map (median, range, seeds)."""
    tab, dqn, hrm, pg = tabular_runs(), dqn_runs(), hrm_summary(), policy_gradient()
    rows = []

    def tab_cell(m: str, v: str) -> str:
        vals = tab.get((m, v), [])
        return spread(vals, len(vals)) if vals else "not run"  # the log lists finished seeds

    rows.append(["tabular Q + counterfactual (`--algo q`)"] + [tab_cell(m, "q+crm") for m in MAPS])
    rows.append(
        ["tabular product Q (`--algo q --no-counterfactual`)"] + [tab_cell(m, "q") for m in MAPS]
    )

    def hrm_cell(m: str) -> str:
        s = hrm.get(m)
        if s is None:
            return "not run"
        return summary_cell(s["greedy_steps_to_0.9"], s["seeds"]) + " greedy"

    rows.append(["HRM (`--algo q --options automaton`)"] + [hrm_cell(m) for m in MAPS])

    def dqn_cell(m: str) -> str:
        runs = dqn.get(m, [])
        if not runs:
            return "not run"
        vals = [float(r["steps_to_0.9"]) for r in runs if r.get("steps_to_0.9")]
        return spread(vals, len(runs))

    rows.append(["DQN + counterfactual (`--algo dqn`)"] + [dqn_cell(m) for m in MAPS])

    def pg_cell(m: str, v: str) -> str:
        if (m, v) not in pg:
            return "not run"
        r = pg[(m, v)]
        if r["range"] == "-":
            return f"not reached ({r['seeds reaching 0.9']})"
        return f"{r['median steps to 0.9']} ({r['range']}), {r['seeds reaching 0.9']}"

    rows.append(
        ["A2C + counterfactual critics + progress shaping"]
        + [pg_cell(m, "a2c+cf+prog") for m in MAPS]
    )
    rows.append(["A2C (`--algo a2c`)"] + [pg_cell(m, "a2c") for m in MAPS])
    head = ["learner"] + [m.replace("_", " ") for m in MAPS]
    return table(head, rows)


def headline_section() -> str:
    """The headline table with its provenance."""
    return block(
        [
            "## Steps to 0.9 success on SapientinoCase",
            "Median (range), seeds that reached 0.9 of seeds run. Training success is the "
            "moving rate over the last 100 finished training episodes, except HRM's cells, "
            "which are the greedy policy on 50 fresh episodes evaluated every 15k steps "
            "(40k for four and five colours).",
            headline(),
            "Data and commands: tabular Q "
            f"{link(ROOT / 'examples/train/offpolicy/tabular_runs.log')} and "
            f"{link(ROOT / 'examples/train/offpolicy/five_colors_crm/summary.csv')} "
            "(`python examples/train/offpolicy_sapientino.py`, 16 envs); HRM "
            f"{link(OPTIONS / 'hrm_sapientino_two_three.json')} and "
            f"{link(OPTIONS / 'hrm_sapientino_four_five.json')} "
            "(`python examples/options/hrm_sapientino.py`); DQN "
            f"`examples/train/offpolicy/runs/*.json` (`python examples/train/offpolicy_dqn.py`, "
            "8 envs); A2C "
            f"{link(ROOT / 'examples/train/policy_gradient/curves.csv')} "
            "(`python examples/train/policy_gradient.py`, 128 envs). " + HARDWARE_NOTE,
        ]
    )


def _greedy_rows(path: Path) -> list[list[str]]:
    """One row per learner of a ``rl.training.results`` table (steps to 0.9 greedy success)."""
    rows = []
    for r in _read_csv(path):
        if not r["median"]:
            rows.append([r["learner"], f"{r['reached']}/{r['runs']}", "not reached", "–", "–"])
            continue
        rows.append(
            [
                r["learner"],
                f"{r['reached']}/{r['runs']}",
                k(float(r["median"])),
                f"{k(float(r['q25']))}–{k(float(r['q75']))}",
                f"{k(float(r['iqm']))} [{k(float(r['iqm_low']))}, {k(float(r['iqm_high']))}]",
            ]
        )
    return rows


def greedy_section() -> str:
    """Steps to 0.9 *greedy evaluation* success on the default two-colour map."""
    res = ROOT / "benchmarks" / "results"
    head = ["learner", "reached 0.9", "median steps", "IQR", "IQM [95 % bootstrap CI]"]
    parts = [
        "## Steps to 0.9 greedy evaluation success",
        "`ldlf train`'s settings (128 envs, the built-in two-colour map), greedy "
        "evaluations on separate environments during training (`eval.csv`); steps to the "
        "first evaluation at or above 0.9, over seeds: median, interquartile range, and "
        "rliable's interquartile mean with a bootstrap interval (`ldlf.rl.training.results`).",
    ]
    for name, what in (
        ("greedy_vs_training_tabular_5seeds", "tabular learners, 5 seeds"),
        ("greedy_vs_training", "every off-policy learner, seed 0"),
        ("greedy_vs_training_a2c", "A2C (`--algo a2c`), seed 0"),
    ):
        path = res / f"{name}.csv"
        if path.exists():
            parts += [
                f"**{what[0].upper() + what[1:]}** ({link(path)}):",
                table(head, _greedy_rows(path)),
            ]
    runs = res / "greedy_vs_training_runs.csv"
    if runs.exists():
        rows = [
            [
                r["learner"],
                r["seed"],
                k(float(r["train_steps_to_0.9"])) if r["train_steps_to_0.9"] else "not reached",
                k(float(r["greedy_steps_to_0.9"])) if r["greedy_steps_to_0.9"] else "not reached",
                r["final_train_success"],
                r["final_greedy_success"],
                f"{r['wall_s']} ({r['eval_wall_s']} evaluating)",
            ]
            for r in _read_csv(runs)
        ]
        parts += [
            "The training rate against the greedy figure, per run "
            f"({link(runs)}): the moving training success can stay below 0.9 while the "
            "greedy policy is already perfect (ε-greedy exploration ends episodes early).",
            table(
                [
                    "learner",
                    "seed",
                    "training rate 0.9 at",
                    "greedy 0.9 at",
                    "final training",
                    "final greedy",
                    "wall s",
                ],
                rows,
            ),
        ]
    parts.append(
        "Reproduce: `python benchmarks/greedy_vs_training.py --steps 100000 --seeds 0 1 2 3 4 "
        "--out DIR` (`--learners a2c` for the A2C row). "
        + HARDWARE_NOTE.replace("times are CPU time of the process", "times are wall time")
    )
    return block(parts)


def your_env_section() -> str:
    """``ldlf train`` with its defaults (and ``--algo q``) on maps and an env never tuned on."""
    folder = ROOT / "examples" / "your_env" / "results"
    parts = [
        "## `ldlf train` with its defaults, on tasks it was never tuned on",
        "Steps to the first greedy evaluation at or above 0.9 success (20 greedy episodes "
        "every 10k steps on separate environments), per run; a run stops there or at its "
        "budget. `three_colors_walls` and `three_colors_far` are maps written for the "
        "measurement, the point task a plain gymnasium env (`examples/point/`).",
    ]
    summary = []
    for name in ("defaults_5seeds", "defaults_more_colors"):
        path = folder / f"{name}.csv"
        if not path.exists():
            continue
        by_task: dict[tuple[str, str], list[str]] = {}
        for r in _read_csv(path):
            by_task.setdefault((r["task"], r["learner"]), []).append(r["greedy_steps_to_0.9"])
        for (task, learner), cells in by_task.items():
            hit = [float(c) for c in cells if c]
            if len(hit) == len(cells):
                q25, med, q75 = (
                    statistics.quantiles(hit, n=4, method="inclusive") if len(hit) > 1 else hit * 3
                )
                figure = f"{k(med)} ({k(q25)}–{k(q75)})"
            else:
                figure = "not reached by every seed"
            summary.append([task, learner, f"{len(hit)}/{len(cells)}", figure, link(path)])
    if summary:
        parts += [
            "**`ldlf train --map MAP` with nothing else, over seeds 0-4**: steps to 0.9 greedy "
            "success, median (interquartile range):",
            table(
                ["task", "learner chosen", "seeds reaching 0.9", "median (IQR)", "data"], summary
            ),
        ]
    head = [
        "task",
        "learner",
        "seed",
        "greedy 0.9 at",
        "final greedy",
        "training rate 0.9 at",
        "budget",
    ]
    for name, what in (("defaults", "`--algo auto` (the default)"), ("q_crm", "`--algo q`")):
        path = folder / f"{name}.csv"
        if not path.exists():
            continue
        rows = [
            [
                r["task"],
                r["learner"],
                r["seed"],
                k(float(r["greedy_steps_to_0.9"])) if r["greedy_steps_to_0.9"] else "not reached",
                r["final_greedy_success"] or "–",
                k(float(r["training_steps_to_0.9"]))
                if r["training_steps_to_0.9"]
                else "not reached",
                k(float(r["budget"])),
            ]
            for r in _read_csv(path)
        ]
        parts += [f"**{what}** ({link(path)}):", table(head, rows)]
    parts.append(
        "Reproduce: `python examples/your_env/measure.py --seeds 0 1` (and `--algo q --tasks "
        "three_colors three_colors_walls three_colors_far --out "
        "examples/your_env/results/q_crm.csv`). " + HARDWARE_NOTE
    )
    return block(parts) if len(parts) > 3 else ""


def sb3_section() -> str:
    """SB3 DQN with and without the counterfactual replay buffer."""
    res = ROOT / "benchmarks" / "results"
    path = res / "sb3_counterfactual.csv"
    if not path.exists():
        return ""
    meta = _json(res / "sb3_counterfactual.json")
    rows = [
        [
            r["task"],
            r["arm"],
            f"{r['reached']}/{r['seeds']}",
            ("> " if r["median_is_lower_bound"] == "True" else "") + k(float(r["median_steps"])),
            r["cpu_seconds"],
            r["target_2x"],
        ]
        for r in _read_csv(path)
    ]
    return block(
        [
            "## Stable-Baselines3 DQN with the counterfactual replay buffer",
            f"Steps to 0.9 greedy evaluation success, budget {k(meta['budget'])} steps, "
            f"counterfactual ratio {meta['ratio']}, policy `{meta['policy']}`; `plain` is SB3's "
            "`DictReplayBuffer`, `crm` `ldlf.rl.integrations.sb3.CounterfactualReplayBuffer`; "
            "the target is ≥ 2× fewer steps with the buffer.",
            table(["task", "arm", "reached 0.9", "median steps", "CPU s", "target 2×"], rows),
            f"Data: {link(path)}. Reproduce: `python benchmarks/sb3_counterfactual.py`. "
            + HARDWARE_NOTE,
        ]
    )


def policy_gradient_section() -> str:
    """Every policy-gradient variant's steps to 0.9."""
    path = ROOT / "examples" / "train" / "policy_gradient" / "curves.csv"
    return block(
        [
            "## Policy gradient and Stable-Baselines3",
            "Steps to 0.9 moving training success (100 episodes). Variants: `+cf` "
            "`--counterfactual`; `+prog` / `+pot` `--shaping 1` of the progress / potential "
            "kind; `sb3-*` stock Stable-Baselines3 with its defaults on 16 wrapped envs. "
            "Budgets 400k steps (two colours), 1M (three colours).",
            PG_TABLE.read_text(encoding="utf-8").strip(),
            f"Data: `{rel(PG_TABLE)}` (written by the script), curves {link(path)}. "
            "Reproduce: `python examples/train/policy_gradient.py`. " + HARDWARE_NOTE,
            "![two colours](../examples/train/policy_gradient/two_colors.png)",
            "![three colours](../examples/train/policy_gradient/three_colors.png)",
        ]
    )


def dqn_section() -> str:
    """DQN + CRM per map with CPU time and final success."""
    rows = []
    for m in MAPS:
        runs = dqn_runs().get(m, [])
        if not runs:
            continue
        vals = [float(r["steps_to_0.9"]) for r in runs if r.get("steps_to_0.9")]
        cpu = [float(r["cpu_s_to_0.9"]) for r in runs if r.get("cpu_s_to_0.9")]
        final = [float(r["final_success"]) for r in runs]
        rows.append(
            [
                m.replace("_", " "),
                spread(vals, len(runs)),
                f"{statistics.median(cpu):.0f} (max {max(cpu):.0f})" if cpu else "–",
                f"{statistics.median(final):.2f}",
                f"{k(max(float(r['steps']) for r in runs))}, "
                f"{max(float(r['cpu_s']) for r in runs):.0f} CPU s max",
            ]
        )
    return block(
        [
            "## DQN with counterfactual experience",
            "A run stops at its budget, at 15 CPU-minutes, or 25 % after it first reached "
            "0.9 (so a collapse would show in the final success).",
            table(
                ["map", "steps to 0.9", "CPU s to 0.9, median", "final success", "budget"],
                rows,
            ),
            "Data: `examples/train/offpolicy/runs/*.json`. Reproduce: "
            "`python examples/train/offpolicy_dqn.py`. " + HARDWARE_NOTE,
            "![DQN, three colours](../examples/train/offpolicy/dqn_three_colors.png)",
        ]
    )


def hrm_section() -> str:
    """HRM per task: training and greedy steps to 0.9."""
    rows = []
    for task, s in hrm_summary().items():
        t, g = s["steps_to_0.9"], s["greedy_steps_to_0.9"]
        rows.append(
            [
                task.replace("office:", "office, ").replace("_", " "),
                summary_cell(t, s["seeds"]),
                summary_cell(g, s["seeds"]),
                f"{s['final_success_median']:.2f}",
                f"{s['cpu_seconds_median']:.1f}",
            ]
        )
    return block(
        [
            "## HRM: options from the automaton's edges",
            "Training: moving rate of the last 100 ε-greedy episodes; greedy: the greedy "
            "policies on 50 fresh episodes, evaluated every 15k steps (40k for four and five "
            "colours), so its figures are multiples of that.",
            table(
                [
                    "task",
                    "steps to 0.9, training",
                    "steps to 0.9, greedy",
                    "final training success",
                    "CPU s / run",
                ],
                rows,
            ),
            "Data: "
            + ", ".join(
                link(OPTIONS / f"hrm_sapientino_{t}.json")
                for t in ("two_three", "four_five", "office")
            )
            + ". Reproduce: `python examples/options/hrm_sapientino.py`. "
            + HARDWARE_NOTE,
            "![HRM](../examples/options/figures/hrm_sapientino_two_three.png)",
        ]
    )


def office_section() -> str:
    """Office world multi-task: steps to 0.9 normalised reward."""
    path = ROOT / "examples" / "office" / "results" / "summary.csv"
    by: dict[str, list[dict[str, str]]] = defaultdict(list)
    for r in _read_csv(path):
        by[r["variant"]].append(r)
    rows = []
    for v, runs in by.items():
        vals = [float(r["steps_to_0.9"]) for r in runs if r["steps_to_0.9"]]
        final = statistics.median(float(r["final_normalised_reward"]) for r in runs)
        rows.append([v, spread(vals, len(runs)), f"{final:.2f}"])
    return block(
        [
            "## Office world, four tasks round-robin",
            "Tabular Q over the product, 100k steps; normalised reward = reward per step over "
            "that of the task's optimal policy run with the same ε, last 400 episodes.",
            table(["variant", "steps to 0.9 normalised reward", "at 100k steps (median)"], rows),
            f"Data: {link(path)}. Reproduce: `python examples/office/train_offpolicy.py`. "
            + HARDWARE_NOTE,
            "![office](../examples/office/results/multi-task.png)",
        ]
    )


def options_section() -> str:
    """The options, GVF and termination-critic experiments' summaries."""
    tc = _json(OPTIONS / "termination_critic.json")["summary"]
    tc_rows = [
        [
            a,
            f"{s['predictability']['mean']:.2f} ± {s['predictability']['std']:.2f}",
            f"{s['option duration']['mean']:.2f} ± {s['option duration']['std']:.2f}",
            f"{s['planning value']['mean']:.3f}",
            f"{s['steps per episode']['mean']:.1f} ± {s['steps per episode']['std']:.1f}",
        ]
        for a, s in tc.items()
    ]
    oc = _json(OPTIONS / "option_critic_goal_change.json")["summary"]
    oc_rows = [
        [
            a,
            f"{s['before the change (last 100)']['mean']:.1f} ± "
            f"{s['before the change (last 100)']['ci95']:.1f}",
            f"{s['after the change (first 500)']['mean']:.1f} ± "
            f"{s['after the change (first 500)']['ci95']:.1f}",
            f"{s['end (last 100)']['mean']:.1f}",
            f"{s['CPU seconds']:.0f}",
        ]
        for a, s in oc.items()
    ]
    dc = _json(OPTIONS / "deliberation_cost.json")["summary"]
    dc_rows = [
        [eta, f"{s['option duration']['mean']:.2f}", f"{s['steps per episode']['mean']:.1f}"]
        for eta, s in dc.items()
    ]
    od = _json(OPTIONS / "option_discovery.json")
    od_rows = [
        [name, f"{s['total steps']['mean']:.0f} ± {s['total steps']['std']:.0f}"]
        for name, s in od["learning"].items()
    ]
    sweeps = [
        [goal] + [str(v["sweeps to 0.0001 everywhere"]) for v in sets.values()]
        for goal, sets in od["planning"].items()
    ]
    sets = list(next(iter(od["planning"].values())))
    it = _json(OPTIONS / "interruption_four_rooms.json")
    after = "mean V^mu'"
    it_rows = [
        [p, f"{s['mean V^mu']:.3f}", f"{s[after]:.3f}", str(s["states improved (>1e-9)"])]
        for p, s in it.items()
    ]
    return block(
        [
            "## Options, option-critic and the termination critic",
            "### Option-critic after the goal moves (Bacon, Harb & Precup 2017)",
            "Steps per episode, mean over runs ± 95 % CI "
            f"({link(OPTIONS / 'option_critic_goal_change.json')}, "
            "`python examples/options/option_critic_goal_change.py`).",
            table(["agent", "last 100 before", "first 500 after", "last 100", "CPU s"], oc_rows),
            "![option-critic](../examples/options/figures/option_critic_goal_change.png)",
            "### Termination critic (Harutyunyan et al. 2019)",
            f"Mean ± std over seeds ({link(OPTIONS / 'termination_critic.json')}, "
            "`python examples/options/termination_critic.py`); predictability is −H of the "
            "termination distribution in nats.",
            table(
                [
                    "agent",
                    "predictability",
                    "option duration",
                    "planning value",
                    "steps per episode",
                ],
                tc_rows,
            ),
            "![termination critic](../examples/options/figures/termination_critic.png)",
            "### Deliberation cost",
            f"{link(OPTIONS / 'deliberation_cost.json')}, "
            "`python examples/options/deliberation_cost.py`.",
            table(["η", "option duration", "steps per episode"], dc_rows),
            "### Option discovery from bottlenecks",
            f"{link(OPTIONS / 'option_discovery.json')}, "
            "`python examples/options/option_discovery.py`. Hallways found exactly: "
            f"partition {od['partition']['hallways found exactly']}/4, betweenness "
            f"{od['betweenness']['hallways found exactly']}/4. A: primitives, H: hallway "
            "options, B: betweenness options, P: partition options.",
            table(["goal"] + [f"sweeps to 1e-4, {s}" for s in sets], sweeps),
            table(["action set", "SMDP Q-learning total steps"], od_rows),
            "### Interruption",
            f"{link(OPTIONS / 'interruption_four_rooms.json')}, "
            "`python examples/options/interruption_four_rooms.py`.",
            table(
                ["policy over options", "mean V", "mean V interrupted", "states improved"], it_rows
            ),
            HARDWARE_NOTE,
        ]
    )


def figures_section() -> str:
    """Every figure of the option experiments, linked."""
    pngs = sorted(OPTIONS.glob("*.png"))
    return block(
        [
            "## All option figures",
            "\n".join(f"- [{p.stem}](../{rel(p)})" for p in pngs),
        ]
    )


def page() -> str:
    """The whole results page."""
    return (
        block(
            [
                "# Results",
                "<!-- generated by `python benchmarks/results_pages.py`: do not edit by hand -->",
                "Every table on this page is computed from the data files named under it by "
                "`python benchmarks/results_pages.py`; a test regenerates the page and fails "
                "if it differs. Figures measured before the data files existed are on "
                "[Historical figures](historical.md).",
                headline_section(),
                greedy_section(),
                your_env_section(),
                compiler_section(),
                random_conjunctions_section(),
                hrm_section(),
                dqn_section(),
                policy_gradient_section(),
                sb3_section(),
                office_section(),
                options_section(),
                figures_section(),
            ]
        )
        + "\n"
    )


def readme(text: str) -> str:
    """``text`` with the headline table between the markers replaced."""
    start, end = text.index(BEGIN) + len(BEGIN), text.index(END)
    return text[:start] + "\n" + headline() + "\n" + text[end:]


def main(argv: Sequence[str] | None = None) -> int:
    """Write (or ``--check``) the results page and the README's headline table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if out of date")
    args = parser.parse_args(argv)
    want = {PAGE: page(), README: readme(README.read_text(encoding="utf-8"))}
    stale = [p for p, t in want.items() if not p.exists() or p.read_text(encoding="utf-8") != t]
    if args.check:
        for p in stale:
            print(
                f"{rel(p) if p.is_relative_to(ROOT) else p} is out of date: "
                "run python benchmarks/results_pages.py",
                file=sys.stderr,
            )
        return 1 if stale else 0
    for p in stale:
        p.write_text(want[p], encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
