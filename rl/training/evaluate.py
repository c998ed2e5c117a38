"""Greedy (or sampled) episodes of a trained policy (``ldlf evaluate``), and drawings of them.

:func:`load_run` reads what :func:`rl.training.train.train` wrote: a run folder (its
``model.pt`` and
``args.json``) or a ``model.pt`` with the ``args.json`` beside it; the settings rebuild the
environment and the network, the file fills in the weights.  :func:`evaluate` runs
``episodes`` episodes on single product environments, acting greedily (the most probable
action of the policy head of the current automaton state), episode ``i`` reset with seed
``seed + i``; SapientinoCase is deterministic from its start cell, so the greedy episodes
differ only with ``random_start`` (a random empty start cell and heading, drawn from that
seed).  With ``sample`` the actions are drawn from the policy as in training (seeded too):
a policy can succeed by sampling and loop forever greedily (turning back and forth on a
cell), which the two figures side by side show.

:func:`draw_trajectory` draws an episode: a PNG of the map with the path and the beeps
drawn over it, or an animated GIF of every step (Pillow).

Only actor-critic runs (``a2c``, ``ppo``) have a policy network to act with; other runs are a
:class:`~ldlf.errors.ConfigError`.

Example:
    >>> import tempfile, torch; torch.set_num_threads(1)
    >>> from ldlf.rl.training.train import Args, train
    >>> out = tempfile.mkdtemp()
    >>> _ = train(Args(steps=64, num_envs=2, max_episode_steps=20, out=out))
    >>> args, net = load_run(out)
    >>> ev = evaluate(args, net, episodes=3)
    >>> len(ev.episodes), ev.mean_length <= 20
    (3, True)
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import torch

from ldlf.errors import ConfigError
from ldlf.rl.agents import ActorCritic, EpisodeRecord, network_for_spaces
from ldlf.rl.agents.checkpoint import load_into
from ldlf.rl.envs.drawing import frame_cell_pixels, map_image, render_rgb
from ldlf.rl.envs.sapientino import resolve_map
from ldlf.rl.render import write_gif, write_png
from ldlf.rl.training.config import ActorCriticConfig, Args
from ldlf.rl.training.train import env_factory, make_goals

__all__ = ["Evaluation", "Step", "load_run", "evaluate", "draw_trajectory"]


@dataclass(frozen=True)
class Step:
    """Where the robot was after a step: position, heading (image frame) and whether it beeped."""

    x: float
    y: float
    hx: float
    hy: float
    beep: bool


@dataclass(frozen=True)
class Evaluation:
    """The greedy episodes of :func:`evaluate`.

    Attributes:
        episodes: one record per episode (``step``: the steps made by its end, ``env``: its
            index).
        trajectory: the robot after the reset and after every step of the first episode.
    """

    episodes: tuple[EpisodeRecord, ...]
    trajectory: tuple[Step, ...]

    @property
    def success_rate(self) -> float:
        """The fraction of episodes that satisfied every goal."""
        return float(np.mean([bool(e.success) for e in self.episodes]))

    @property
    def mean_return(self) -> float:
        """The mean undiscounted return."""
        return float(np.mean([e.ret for e in self.episodes]))

    @property
    def mean_length(self) -> float:
        """The mean episode length in steps."""
        return float(np.mean([e.length for e in self.episodes]))


def load_run(path: str | Path) -> tuple[Args, ActorCritic]:
    """The settings and the trained network of a run folder or of its ``model.pt``.

    Raises:
        ConfigError: no ``args.json`` beside the model, or a run without a policy network.
        ldlf.rl.agents.checkpoint.CheckpointError: a ``model.pt`` that does not fit its
            ``args.json``, or is no checkpoint.
        OSError: a file cannot be read.
    """
    where = Path(path)
    if not where.exists():
        raise ConfigError(f"{where}: no such run folder or model file")
    model = where / "model.pt" if where.is_dir() else where
    meta = model.parent / "args.json"
    if not meta.is_file():
        raise ConfigError(
            f"{model.parent} has no args.json: expected a run folder of ldlf train --out (its "
            "settings rebuild the environment and the network)"
        )
    try:
        args = Args.from_dict(json.loads(meta.read_text(encoding="utf-8")))
    except (ValueError, TypeError, AttributeError) as e:
        raise ConfigError(f"{meta}: expected the args.json of ldlf train, actually: {e}") from None
    if not isinstance(args.agent, ActorCriticConfig):
        raise ConfigError(
            f"{where} is a {args.algo} run: ldlf evaluate acts with the policy network of an "
            "actor-critic run (a2c, ppo)"
        )
    env = env_factory(args)()
    net = network_for_spaces(
        args.network,
        env.observation_space,
        env.action_space,
        hidden=args.hidden,
        encoding=args.agent.encoding,
        normalize=args.agent.normalize_obs,
    )
    env.close()
    load_into(net, model)
    return args, net


def _robot(base: object) -> Step:
    motion = base.motion  # type: ignore[attr-defined]
    k = base.heading_index  # type: ignore[attr-defined]
    x, y = base.position  # type: ignore[attr-defined]
    y_sign = base.dynamics.y_sign  # type: ignore[attr-defined]
    return Step(float(x), float(y), float(motion.cos[k]), float(y_sign * motion.sin[k]), False)


def evaluate(
    args: Args,
    network: ActorCritic,
    *,
    episodes: int = 20,
    seed: int = 0,
    random_start: bool = False,
    max_episode_steps: int | None = None,
    sample: bool = False,
) -> Evaluation:
    """Run greedy episodes of ``network`` on the environment of ``args``.

    Args:
        args: the run's settings (map, goals, episode limit).
        network: the policy.
        episodes: how many (>= 1).
        seed: episode ``i`` is reset with ``seed + i``.
        random_start: start each episode on a random empty cell with a random heading.
        max_episode_steps: the episode limit (default: the run's).
        sample: sample the actions from the policy (a generator seeded with ``seed``), as
            in training, instead of acting greedily.

    Raises:
        ConfigError: ``episodes`` < 1.
    """
    if episodes < 1:
        raise ConfigError(f"expected episodes >= 1, actually: {episodes}")
    if max_episode_steps is not None:
        args = replace(args, max_episode_steps=max_episode_steps)
    env = env_factory(args)()
    base = env.unwrapped
    beep_action = int(base.dynamics.beep_action)  # type: ignore[attr-defined]
    records: list[EpisodeRecord] = []
    trajectory: list[Step] = []
    steps = 0
    network.eval()
    options = {"random_start": True} if random_start else None
    generator = torch.Generator().manual_seed(seed)
    try:
        for i in range(episodes):
            obs, info = env.reset(seed=seed + i, options=options)
            if i == 0:
                trajectory.append(_robot(base))
            ret, length, done = 0.0, 0, False
            terminated = False
            while not done:
                x = torch.as_tensor(np.asarray(obs["obs"], dtype=np.float32)).reshape(1, -1)
                q = torch.as_tensor(np.asarray(obs["automata"], dtype=np.int64)).reshape(1, -1)
                with torch.no_grad():
                    logits = network(x, q)[0]
                if sample:
                    probs = torch.softmax(logits, dim=1)
                    action = int(torch.multinomial(probs, 1, generator=generator).item())
                else:
                    action = int(logits.argmax(dim=1).item())
                obs, reward, terminated, truncated, info = env.step(action)
                ret, length, done = ret + float(reward), length + 1, terminated or truncated
                if i == 0:
                    trajectory.append(replace(_robot(base), beep=action == beep_action))
            steps += length
            success = bool(np.all(info["satisfied"])) if "satisfied" in info else None
            records.append(EpisodeRecord(steps, i, ret, length, success, bool(terminated)))
    finally:
        env.close()
    return Evaluation(tuple(records), tuple(trajectory))


def draw_trajectory(
    args: Args, trajectory: tuple[Step, ...], path: str | Path, *, cell_pixels: int = 24
) -> None:
    """Draw ``trajectory`` on the run's map: a ``.png`` still or an animated ``.gif``.

    The still shows the whole path and the beeps under the robot's last position; the GIF
    one frame per step, each with the path so far.

    Raises:
        ConfigError: another file extension, or an empty trajectory.
    """
    out = Path(path)
    kind = out.suffix.lower()
    if kind not in (".png", ".gif"):
        raise ConfigError(f"expected a .png or .gif file to render to, actually: {out.name}")
    if not trajectory:
        raise ConfigError("expected a trajectory of at least one position")
    make_goals(args)  # the same checks as training (the goal's colours are the map's)
    goals_map = resolve_map(args.map)
    p = frame_cell_pixels(goals_map, cell_pixels)
    background = map_image(goals_map, p)

    def frame(upto: int) -> np.ndarray:
        seen = trajectory[: upto + 1]
        now = seen[-1]
        return render_rgb(
            goals_map,
            now.x,
            now.y,
            now.hx,
            now.hy,
            p,
            trail=[(s.x, s.y) for s in seen],
            marks=[(s.x, s.y) for s in seen if s.beep],
            background=background,
        )

    if kind == ".png":
        write_png(out, frame(len(trajectory) - 1))
    else:
        write_gif(out, [frame(i) for i in range(len(trajectory))])
