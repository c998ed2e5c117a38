"""Draw SapientinoCase maps and a rolled-out trajectory on each, as PNG files.

For every map given (default: all of ``examples/maps/``) this writes, next to this script,
``<map>_map.png`` (the map and the robot at its start) and ``<map>_trajectory.png``: the
path of a scripted grid robot that beeps on the goal colours in order (a breadth-first
planner over cells x headings, the discrete 90° dynamics), or, with ``--random SEED``, the
path of a seeded uniformly random policy of ``--steps`` steps.  Beeps are marked with
rings.  The trace of labels is checked against the goal formula with
:func:`ldlf.evaluate`, and a one-line summary per map is printed.

Usage::

    python examples/sapientino/render_map.py [MAP ...] [--random SEED] [--steps 400]
"""

from __future__ import annotations

import argparse
from collections import deque
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]

import ldlf  # noqa: E402
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler  # noqa: E402
from ldlf.rl.envs.drawing import render_rgb  # noqa: E402
from ldlf.rl.render import write_png  # noqa: E402

OUT = Path(__file__).resolve().parent
LEFT, RIGHT, FORWARD, BEEP = 0, 1, 2, 4


def plan_to(env: SapientinoCase, targets: set[tuple[int, int]]) -> list[int]:
    """Shortest action sequence (left, right, forward) from the robot's state to a target
    cell, by breadth-first search over (cell, heading); empty if already there."""
    m = env.map
    start = (*env.cell, env.heading_index)
    parent: dict[tuple[int, int, int], tuple[tuple[int, int, int], int] | None] = {start: None}
    todo = deque([start])
    n = env.dynamics.num_headings
    cos, sin = env.dynamics.tables()
    while todo:
        state = todo.popleft()
        c, r, k = state
        if (c, r) in targets:
            actions = []
            while parent[state] is not None:
                state, a = parent[state]  # type: ignore[misc]
                actions.append(a)
            return actions[::-1]
        nc, nr = c + round(cos[k]), r + round(sin[k])
        moves = [((c, r, (k + 1) % n), LEFT), ((c, r, (k - 1) % n), RIGHT)]
        if 0 <= nc < m.width and 0 <= nr < m.height and m.cells[nr, nc] != -2:
            moves.append(((nc, nr, k), FORWARD))
        for nxt, a in moves:
            if nxt not in parent:
                parent[nxt] = (state, a)
                todo.append(nxt)
    raise ValueError(f"no path to {sorted(targets)} in {m.filename}")


def scripted(env: SapientinoCase) -> list[int]:
    """Actions that beep on the goal colours in order (the env is stepped along)."""
    actions: list[int] = []
    for color in env.colors:
        index = env.map.color_of(color)
        cells = {(int(c), int(r)) for r, c in zip(*np.nonzero(env.map.cells == index), strict=True)}
        for a in [*plan_to(env, cells), BEEP]:
            env.step(a)
            actions.append(a)
    return actions


def main() -> None:
    """Render the maps given on the command line."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "maps", nargs="*", type=Path, default=sorted((ROOT / "examples" / "maps").glob("*.txt"))
    )
    parser.add_argument(
        "--random",
        type=int,
        default=None,
        metavar="SEED",
        help="roll out a seeded random policy instead of the planner",
    )
    parser.add_argument("--steps", type=int, default=400, help="random rollout length")
    parser.add_argument("--cell-pixels", type=int, default=32)
    parser.add_argument("--out", type=Path, default=OUT, help=f"folder of the PNGs ({OUT})")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for path in args.maps:
        env = SapientinoCase(path, render_mode="rgb_array", cell_pixels=args.cell_pixels)
        env.reset(seed=0)
        write_png(args.out / f"{path.stem}_map.png", env.render())
        if args.random is None:
            actions = scripted(env)
        else:
            rng = np.random.default_rng(args.random)
            actions = rng.integers(env.action_space.n, size=args.steps).tolist()
        labeler = SapientinoLabeler(env.colors)
        obs, info = env.reset(seed=0)
        trail, beeps, trace = [env.position], [], [labeler(obs, info)]
        for a in actions:
            obs, _, _, _, info = env.step(a)
            trail.append(env.position)
            trace.append(labeler(obs, info))
            if a == BEEP:
                beeps.append(env.position)
        k, p = env.heading_index, args.cell_pixels
        cos, sin = env.dynamics.tables()
        hy = env.dynamics.y_sign * sin[k]
        img = render_rgb(env.map, *env.position, cos[k], hy, p, trail=trail, marks=beeps)
        write_png(args.out / f"{path.stem}_trajectory.png", img)
        ok = ldlf.evaluate(ldlf.parse(env.goal_formula), trace)
        print(
            f"{path.name}: {len(actions)} steps, beeped "
            f"{[next(iter(s)) for s in trace if s]}, goal satisfied: {ok}"
        )


if __name__ == "__main__":
    main()
