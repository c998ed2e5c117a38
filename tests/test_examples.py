"""Every example script runs, with a tiny budget, as a user runs it.

Each script is started in a fresh interpreter from an empty working directory, with the
checkout on ``PYTHONPATH`` as the installed package would be (the scripts import ``ldlf``
and nothing else of the repository: no ``sys.path`` edits).  :data:`SMOKE` gives each
script the arguments that make it quick; a script without an entry fails the test, so a new
example cannot go unexercised.  Outputs go to the temporary directory, never into the
tracked figures.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"

#: scripts of an optional extra: smoke-run where it is installed (CI has its own venv for Ray)
NEEDS = {"rllib/train_rllib.py": "ray", "pointmaze/pointmaze.py": "gymnasium_robotics"}
#: script (relative to examples/) -> arguments for a smoke run; "{out}" is a fresh folder
SMOKE: dict[str, list[str]] = {
    "continuous/sac_crm.py": [
        *("--task", "point", "--seeds", "0", "--budget", "1500", "--eval-every", "500"),
        *("--eval-envs", "4", "--learning-starts", "500", "--out", "{out}"),
    ],
    "golden/generate.py": ["{golden_source}", "{out}"],
    "office/past_goal.py": [],
    "office/train_offpolicy.py": ["--seeds", "1", "--steps", "2000", "--out", "{out}"],
    "options/deliberation_cost.py": [
        *("--costs", "0.0", "--seeds", "0", "--episodes", "4", "--last", "2"),
        *("--workers", "1", "--out", "{out}"),
    ],
    "options/formula_questions.py": [
        *("--steps", "2000", "--every", "1000", "--sapientino-steps", "2000"),
        *("--rollouts", "20", "--horizon", "200", "--out", "{out}"),
    ],
    "options/hrm_sapientino.py": [
        *("--maps", "two_colors", "--seeds", "0", "--steps", "2000", "--every", "500"),
        *("--num-envs", "4", "--out", "{out}"),
    ],
    "options/interruption_four_rooms.py": ["--out", "{out}"],
    "options/intra_option_four_rooms.py": [
        *("--steps", "2000", "--every", "1000", "--seeds", "0", "--out", "{out}"),
    ],
    "options/option_critic_four_rooms.py": [
        *("--seeds", "0", "--episodes", "200", "--switch", "100", "--agents", "OC-4"),
        *("--workers", "1", "--out", "{out}"),
    ],
    "options/intra_option_noisy_rewards.py": [
        *("--runs", "2", "--steps", "2000", "--every", "1000", "--out", "{out}"),
    ],
    "options/option_critic_goal_change.py": [
        *("--runs", "2", "--episodes", "6", "--switch", "3", "--max-episode-steps", "200"),
        *("--out", "{out}"),
    ],
    "options/option_critic_torch_four_rooms.py": [
        *("--episodes", "3", "--seeds", "0", "--out", "{out}"),
    ],
    "options/option_discovery.py": ["--seeds", "0", "--episodes", "3", "--out", "{out}"],
    "options/plan_four_rooms.py": ["--out", "{out}"],
    "options/smdp_q_four_rooms.py": ["--episodes", "3", "--seeds", "0", "--out", "{out}"],
    "options/termination_critic.py": [
        *("--seeds", "0", "--episodes", "4", "--every", "2", "--goals", "2", "--last", "2"),
        *("--workers", "1", "--out", "{out}"),
    ],
    "rllib/train_rllib.py": [
        *("--env-runners", "0", "--envs-per-runner", "2", "--iterations", "1", "--batch", "64"),
    ],
    "point/point.py": [],
    "pointmaze/pointmaze.py": [],
    "sapientino/render_map.py": [
        str(EXAMPLES / "maps" / "two_colors.txt"),
        *("--random", "0", "--steps", "20", "--out", "{out}"),
    ],
    "sapientino/wrapped_episode.py": ["--episodes", "2"],
    "sb3/train_sb3.py": ["--steps", "200", "--num-envs", "2", "--out", "{out}"],
    "train/compare_networks.py": [
        *("--kinds", "shared", "--seeds", "0", "--steps", "256", "--num-envs", "4"),
        *("--window", "2", "--jobs", "1", "--out", "{out}"),
    ],
    "train/policy_gradient.py": [
        *("--maps", "two_colors", "--variants", "a2c", "sb3-a2c", "--seeds", "0"),
        *("--budget", "512", "--jobs", "1", "--out", "{out}"),
    ],
    "train/offpolicy_dqn.py": [
        *("--maps", "one_color", "--seeds", "1", "--steps", "1000", "--jobs", "1"),
        *("--out", "{out}"),
    ],
    "train/offpolicy_sapientino.py": [
        *("--maps", "one_color", "--seeds", "1", "--envs", "2", "--steps", "1000"),
        *("--out", "{out}"),
    ],
    "minigrid/labelers.py": [],  # a module of labelers: importing it must work
    "options/recorded.py": [],  # a helper module of the options scripts
    "your_env/measure.py": [
        *("--tasks", "three_colors", "--seeds", "0", "--steps", "2000", "--eval-every", "1000"),
        *("--out", "{out}/defaults.csv"),
    ],
    "your_env/point_variants.py": [
        *("--variants", "default", "--seeds", "0", "--steps", "1500", "--eval-every", "1000"),
        *("--out", "{out}/point.csv"),
    ],
    "train/transfer.py": [
        *("--base-steps", "128", "--steps", "128", "--seeds", "0", "--num-envs", "2"),
        *("--window", "2", "--targets", str(EXAMPLES / "maps" / "two_colors_wall.txt")),
        *("--out", "{out}"),
    ],
}


def _scripts() -> list[str]:
    return sorted(str(p.relative_to(EXAMPLES)) for p in EXAMPLES.rglob("*.py"))


def _golden_source(folder: Path) -> Path:
    """Family files (``# n0=K`` header, one formula a line) made from the golden lists."""
    folder.mkdir()
    for golden in sorted((EXAMPLES / "golden").glob("*.txt")):
        lines = golden.read_text(encoding="utf-8").splitlines()
        header = next((ln for ln in lines if ln.startswith("# n0=")), None)
        if header is None:  # a hand-written list (misc.txt), not a family
            continue
        formulas = [ln.rsplit("  # ", 1)[0] for ln in lines if ln and not ln.startswith("#")]
        text = "\n".join([header.split(":")[0], *formulas]) + "\n"
        (folder / golden.name).write_text(text, encoding="utf-8")
    return folder


def test_every_script_has_a_smoke_run() -> None:
    missing = sorted(set(_scripts()) - set(SMOKE))
    assert not missing, f"add a quick command line for {missing} to SMOKE in {__file__}"
    assert not sorted(set(SMOKE) - set(_scripts())), "SMOKE names a script that is gone"


@pytest.mark.parametrize("script", _scripts())
def test_no_script_edits_the_import_path(script: str) -> None:
    tree = ast.parse((EXAMPLES / script).read_text(encoding="utf-8"))
    calls = [
        ast.unparse(n.func)
        for n in ast.walk(tree)
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)
    ]
    assert not [c for c in calls if c.startswith("sys.path.")], calls


@pytest.mark.parametrize("script", sorted(SMOKE))
def test_script_runs(script: str, tmp_path: Path) -> None:
    if script in NEEDS:
        pytest.importorskip(NEEDS[script])
    out = tmp_path / "out"
    work = tmp_path / "cwd"
    work.mkdir()
    fill = {"out": str(out), "golden_source": ""}
    if "{golden_source}" in SMOKE[script]:
        fill["golden_source"] = str(_golden_source(tmp_path / "families"))
    argv = [a.format(**fill) for a in SMOKE[script]]
    env = {
        **os.environ,
        "PYTHONPATH": str(ROOT),
        "MPLBACKEND": "Agg",
        "OMP_NUM_THREADS": "1",
        "OPENBLAS_NUM_THREADS": "1",
    }
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *argv],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-4000:]
    assert list(work.iterdir()) == [], "wrote into the working directory"
    if script == "golden/generate.py":  # the committed lists are what the script writes
        written = sorted(out.glob("*.txt"))
        assert len(written) >= 10
        for path in written:
            assert path.read_text() == (EXAMPLES / "golden" / path.name).read_text(), path.name
