"""Train an agent on an environment with a temporal goal: run, curves, files.

A thin, typed layer over :mod:`ldlf.rl.agents` in cleanrl's style: the settings are one
:class:`~ldlf.rl.training.config.Args` (the run's fields, ``agent`` the trainer's config; the
command line
is generated from them), :func:`train` builds the product-MDP vector environment and the
agent of ``args.algo`` (the :class:`~ldlf.rl.training.config.Algorithm`'s ``build`` factory, e.g.
:func:`build_a2c`, :func:`build_ppo`), runs its ``learn``, and returns a
:class:`TrainResult` with the learning curve (one row per finished episode).  With
``args.out`` set, it writes ``episodes.csv`` (the curve), ``model.pt`` (the network's
``state_dict``), ``args.json``, ``learning_curve.png`` (when matplotlib is installed) and,
every ``args.checkpoint_every`` updates and at the end, ``checkpoint.pt``: the whole training
state, from which ``args.resume`` continues the run exactly (:mod:`ldlf.rl.training.resume`).

Nothing is printed here: pass ``callback(agent, stats)`` to report progress (the command
line and the example scripts do).

Example:
    >>> import torch; torch.set_num_threads(1)
    >>> from ldlf.rl.training.config import A2CConfig
    >>> res = train(Args(steps=256, num_envs=2, agent=A2CConfig(n_steps=8), seed=0))
    >>> res.steps >= 256, res.network.kind
    (True, 'shared')
"""

from __future__ import annotations

import contextlib
import csv
import importlib
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Protocol, TypeVar

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import VectorEnv
from torch import nn

from ldlf.automata import DFA
from ldlf.errors import ConfigError
from ldlf.rl.agents import (
    A2C,
    PPO,
    EpisodeRecord,
    RolloutAgent,
    network_for_spaces,
)
from ldlf.rl.agents.checkpoint import load_into
from ldlf.rl.agents.offpolicy import moving_mean
from ldlf.rl.agents.policy import Policy
from ldlf.rl.agents.shaping import AutomatonPotential
from ldlf.rl.agents.transfer import load_weights
from ldlf.rl.goals import Goals
from ldlf.rl.training.auto import choose_learner
from ldlf.rl.training.config import VECTOR_KINDS, Args, algorithm_of
from ldlf.rl.training.environments import resolve_environment
from ldlf.rl.training.evaluation import (
    EVAL_NAME,
    EvalRow,
    Evaluator,
    eval_seed,
    read_eval_csv,
)
from ldlf.rl.training.resume import (
    CHECKPOINT_NAME,
    check_resumable,
    read_checkpoint,
    restore,
    save_checkpoint,
    unsupported,
)
from ldlf.rl.training.runfiles import FinalWrites, RunLock, check_reuse, check_same_run
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper

__all__ = [
    "Args",
    "Agent",
    "AgentFactory",
    "TrainResult",
    "train",
    "build_a2c",
    "build_ppo",
    "build_dqn",
    "build_sac",
    "build_q",
    "build_hrm",
    "make_vector_env",
    "env_factory",
    "build_agent",
    "make_goals",
    "goals_of",
    "success_curve",
    "write_csv",
    "plot_curves",
    "VECTOR_KINDS",
]


class Agent(Protocol):
    """What :func:`train` needs of an agent (A2C, PPO, and any registered trainer).

    ``callback(agent, stats)``: ``stats`` has ``.update`` (the updates so far), ``.step`` and
    ``.progress()`` (the learner's part of a progress line), e.g.
    :class:`~ldlf.rl.agents.records.UpdateStats`.  Tabular learners' ``network`` is their tables
    as a :class:`~ldlf.rl.agents.tables.TableModule`.

    To be checkpointed and resumed (``--resume``) an agent also offers ``get_state() ->
    dict`` (tensors, numbers, strings, lists and dicts of them: what a weights-only
    ``torch.load`` reads) and ``set_state(dict)``, as :class:`~ldlf.rl.agents.rollout.RolloutAgent`
    does, on environments that offer the same pair (:func:`ldlf.rl.training.resume.unsupported` says
    which lack them).

    Every registered trainer's agent offers ``policy(greedy=True, seed=0) ->``
    :class:`~ldlf.rl.agents.policy.Policy`: how it acts on a batch of product observations
    without learning, on its live weights, with a generator of its own (acting must not move
    the training's draws).  ``ldlf evaluate``, the evaluations during training
    (``--eval-every``) and every learning figure use it; a saved run's ``model.pt`` (the
    ``network``'s ``state_dict``) and ``args.json`` must be enough to rebuild it.  An agent
    that calls back only every so many environment steps (the off-policy learners) has a
    ``report_every`` attribute, which :func:`train` lowers to the evaluation period.
    """

    #: every finished episode, in order
    episodes: list[EpisodeRecord]
    #: environment steps made
    global_step: int
    #: updates made
    num_updates: int

    @property
    def network(self) -> nn.Module:
        """The learned weights (saved as ``model.pt``)."""
        ...

    def learn(self, total_steps: int, callback: Any = None) -> object:
        """Train until ``total_steps`` environment steps; ``callback(agent, stats)``."""
        ...

    def policy(self, greedy: bool = True, seed: int = 0) -> Policy:
        """The agent's policy (greedy, or the behaviour policy of training)."""
        ...


AC = TypeVar("AC", bound=RolloutAgent)

#: ``build(envs, args) -> Agent``: what the ``build`` of an
#: :class:`~ldlf.rl.training.config.Algorithm` names
AgentFactory = Callable[[VectorEnv, Args], Agent]


@dataclass
class TrainResult:
    """The outcome of :func:`train`.

    Attributes:
        args: the arguments of the run.
        episodes: every finished episode (step, return, length, success).
        network: the trained network.
        steps: environment steps made.
        updates: the number of updates.
        wall_time: seconds spent in :func:`train`.
        goal_names: the goals of the product.
        files: the files written, by kind (``"csv"``, ``"model"``, ``"png"``, ``"args"``,
            ``"checkpoint"``).
        plot_skipped: why no PNG was written (e.g. matplotlib missing), or None.
        checkpoint_skipped: why no checkpoint was written though one was asked for, or None.
        resumed_at: the step count of the checkpoint a resumed run continued, or None.
        evaluations: the greedy evaluations made (``eval.csv``'s rows), the final one last.
        final_eval: the evaluation at the end of training (with ``args.out``, or when
            evaluations were asked for), or None.
        eval_seconds: the part of ``wall_time`` spent in the evaluations.
    """

    args: Args
    episodes: list[EpisodeRecord]
    network: nn.Module
    steps: int
    updates: int
    wall_time: float
    goal_names: tuple[str, ...]
    files: dict[str, Path] = field(default_factory=dict)
    plot_skipped: str | None = None
    checkpoint_skipped: str | None = None
    resumed_at: int | None = None
    evaluations: list[EvalRow] = field(default_factory=list)
    final_eval: EvalRow | None = None
    eval_seconds: float = 0.0

    def success_rate(self, last: int | None = None) -> float:
        """The success rate over the ``last`` episodes (default ``args.window``); nan if none."""
        n = self.args.window if last is None else int(last)
        eps = self.episodes[-n:]
        return float(np.mean([bool(e.success) for e in eps])) if eps else float("nan")

    def mean_return(self, last: int | None = None) -> float:
        """The mean undiscounted return over the ``last`` episodes; nan if none."""
        n = self.args.window if last is None else int(last)
        eps = self.episodes[-n:]
        return float(np.mean([e.ret for e in eps])) if eps else float("nan")


def make_goals(args: Args) -> tuple[Goals, tuple[str, ...]]:
    """The goals of a run and the environment's atoms (a Sapientino map's colour order).

    Raises:
        ldlf.LdlfError: unknown colours, a bad spec file, or spec atoms that the labeler
            can never produce (nothing could ever make them true).
    """
    env = resolve_environment(args)
    return env.goals, tuple(env.labeler_atoms or ())


def env_factory(args: Args, render_mode: str | None = None) -> Callable[[], gym.Env]:
    """``make() -> env``: one product-MDP environment of ``args`` (one sub-environment).

    Raises:
        ldlf.LdlfError: as :func:`make_goals`.
    """
    return resolve_environment(args).single(render_mode)


def make_vector_env(args: Args) -> VectorEnv:
    """The product-MDP vector environment of ``args`` (not reset yet).

    ``--vector batched``: one batched product (the numpy batch of a named environment, or a
    :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper` over gymnasium's
    ``SyncVectorEnv`` of a user's environment); ``sync``: a ``SyncVectorEnv`` of
    single-env products.  See :mod:`ldlf.rl.training.environments`.
    """
    return resolve_environment(args).vector(args.num_envs, args.vector)


def goals_of(envs: VectorEnv) -> tuple[tuple[str, ...], tuple[DFA, ...], tuple[float, ...]]:
    """Goal names, DFAs and rewards of a batched wrapper or a vector of wrappers."""
    if hasattr(envs, "dfas"):
        src: Any = envs
    else:
        src = envs.envs[0]  # type: ignore[attr-defined]
    return tuple(src.goal_names), tuple(src.dfas), tuple(src.goal_rewards)


def build_a2c(envs: VectorEnv, args: Args) -> A2C:
    """The :class:`~ldlf.rl.agents.A2C` agent of ``args`` on ``envs`` (``--algo a2c``)."""
    return _actor_critic(A2C, envs, args)


def build_ppo(envs: VectorEnv, args: Args) -> PPO:
    """The :class:`~ldlf.rl.agents.PPO` agent of ``args`` on ``envs`` (``--algo ppo``)."""
    return _actor_critic(PPO, envs, args)


def build_dqn(envs: VectorEnv, args: Args) -> Agent:
    """The :class:`~ldlf.rl.agents.dqn.DQN` of ``args`` on the batched product (``--algo dqn``)."""
    from ldlf.rl.agents.dqn import DQN

    wrapper = _batched(envs)
    space = wrapper.single_observation_space["obs"]  # type: ignore[index]
    if not isinstance(space, gym.spaces.Box):
        raise ConfigError(
            f"expected a Box observation for --algo dqn, actually: {space} (a small discrete "
            "grid: --algo q, or --algo auto)"
        )
    agent = DQN(
        wrapper,
        args.agent,
        network=args.network,
        hidden=args.hidden,
        seed=args.seed,
        start_letters=resolve_environment(args).start_letters,
    )
    return _initialised(agent, args)


def build_sac(envs: VectorEnv, args: Args) -> Agent:
    """The :class:`~ldlf.rl.agents.sac.SAC` of ``args`` on the batched product (``--algo sac``).

    Raises:
        ldlf.ConfigError: an environment without bounded Box actions.
    """
    from ldlf.rl.agents.sac import SAC

    agent = SAC(
        _batched(envs), args.agent, network=args.network, hidden=args.hidden, seed=args.seed
    )
    return _initialised(agent, args)


def build_q(envs: VectorEnv, args: Args) -> Agent:
    """The :class:`~ldlf.rl.agents.qlearning.TabularQ` of ``args`` (``--algo q``)."""
    from ldlf.rl.agents.qlearning import TabularQ

    start = resolve_environment(args).start_letters
    return _initialised(
        TabularQ(_batched(envs), args.agent, seed=args.seed, start_letters=start), args
    )


def build_hrm(envs: VectorEnv, args: Args) -> Agent:
    """The :class:`~ldlf.rl.agents.hrm.HRM` of ``args`` (``--algo q --options automaton``)."""
    from ldlf.rl.agents.hrm import HRM
    from ldlf.rl.agents.product_states import GridHeadingStates, StateIndex
    from ldlf.rl.agents.qlearning import RoundedIndex

    wrapper = _batched(envs)
    env = resolve_environment(args)
    states: StateIndex
    if env.batched is not None and env.name == "sapientino":
        states = GridHeadingStates.from_env(wrapper)  # cells and headings
    else:  # any small discrete grid: its cells numbered
        states = RoundedIndex.for_space(wrapper.single_observation_space["obs"])  # type: ignore[index]
    agent = HRM(wrapper, states, args.agent, seed=args.seed, start_letters=env.start_letters)
    return _initialised(agent, args)


def _batched(envs: VectorEnv) -> VectorTemporalGoalWrapper:
    if not isinstance(envs, VectorTemporalGoalWrapper):
        raise ConfigError(
            "expected the batched product (--vector batched) for an off-policy learner, "
            f"actually: {type(envs).__name__}"
        )
    return envs


def _initialised(agent: Agent, args: Args) -> Agent:
    """``agent`` with the weights of ``args.init_from``, if set."""
    if args.init_from is not None:
        load_into(agent.network, args.init_from)
    return agent


def _actor_critic(cls: type[AC], envs: VectorEnv, args: Args) -> AC:
    """An actor-critic agent of class ``cls``.

    The network of ``args.network`` (seeded by ``args.seed``, weights from
    ``args.init_from`` if set, see :func:`~ldlf.rl.agents.transfer.load_weights`) and the
    shaping of ``args.shaping`` / ``args.shaping_kind``.
    """
    net = network_for_spaces(
        args.network,
        envs.single_observation_space,
        envs.single_action_space,
        hidden=args.hidden,
        encoding=args.agent.encoding,
        normalize=args.agent.normalize_obs,
        seed=args.seed,
    )
    if args.init_from is not None:
        load_weights(net, args.init_from)  # a shared model's trunks go into separate experts
    _, dfas, rewards = goals_of(envs)
    potential = (
        AutomatonPotential(dfas, rewards, args.shaping, kind=args.shaping_kind)
        if args.shaping
        else None
    )
    return cls(envs, net, args.agent, seed=args.seed, potential=potential)


def _factory(args: Args) -> AgentFactory:
    module, _, name = algorithm_of(args.agent).build.partition(":")
    factory: AgentFactory = getattr(importlib.import_module(module), name)
    return factory


def build_agent(args: Args) -> tuple[Agent, VectorEnv]:
    """The agent of ``args`` (its trainer's factory) on a new vector env of ``args``.

    Returns:
        The agent and its environments (the caller closes them).
    """
    envs = make_vector_env(args)
    try:
        return _factory(args)(envs, args), envs
    except BaseException:
        envs.close()
        raise


def _evaluator(args: Args, resumed_at: int | None) -> Evaluator | None:
    """The greedy evaluations of the run, or None if it makes none.

    On evaluation environments of their own (``make_vector_env`` with at most
    ``eval_episodes`` sub-environments), episodes seeded from :func:`eval_seed`; a resumed
    run keeps the rows of its ``eval.csv`` up to its checkpoint.
    """
    period, final = args.eval_period, args.eval_episodes > 0 and args.out is not None
    if args.eval_episodes == 0 or (period == 0 and not final):
        return None
    path = None if args.out is None else Path(args.out) / EVAL_NAME
    rows: list[EvalRow] = []
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        if resumed_at is not None and path.is_file():
            rows = [r for r in read_eval_csv(path) if r.step <= resumed_at]
    n = min(args.eval_episodes, args.num_envs)
    eval_args = replace(args, num_envs=n)
    return Evaluator(
        lambda: make_vector_env(eval_args),
        args.eval_episodes,
        eval_seed(args.seed, args.num_envs),
        args.max_episode_steps,
        period,
        path,
        rows,
    )


def _checkpointer(args: Args, agent: Agent, envs: VectorEnv) -> Callable[[], None] | None:
    """Saves ``out/checkpoint.pt`` when the run has an ``out`` folder and can be saved."""
    if args.out is None or args.checkpoint_every == 0 or unsupported(agent, envs) is not None:
        return None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    return lambda: save_checkpoint(out / CHECKPOINT_NAME, agent, envs, args)


def train(
    args: Args,
    callback: Callable[[Any, Any], bool | None] | None = None,
    *,
    on_eval: Callable[[EvalRow], None] | None = None,
    overwrite: bool = False,
) -> TrainResult:
    """Run one training (see the module docstring).

    With ``args.out`` the run owns the folder while it runs (:mod:`ldlf.rl.training.runfiles`: a
    lock, atomic files, ``args.json`` written last as the completion mark).

    Args:
        args: the settings.
        callback: ``callback(agent, stats)`` after every update (progress, early stop).
        on_eval: ``on_eval(row)`` after every greedy evaluation (before ``callback``).
        overwrite: replace the run already in ``args.out`` (else such a folder is refused,
            unless the run is resumed).

    Returns:
        The :class:`TrainResult`; its ``files`` lists what was written to ``args.out``.

    Raises:
        ldlf.LdlfError: bad settings or files; ``--tensorboard`` without the tensorboard
            package.
        rl.training.runfiles.RunError: ``args.out`` is in use by another run, holds
            another run (without ``overwrite``), or is not the run of ``args.resume``'s
            checkpoint.
    """
    if args.out is None:
        return _train(args, callback, on_eval)
    with RunLock(args.out):
        check_reuse(args.out, args, overwrite=overwrite)
        return _train(args, callback, on_eval)


def _train(
    args: Args,
    callback: Callable[[Any, Any], bool | None] | None,
    on_eval: Callable[[EvalRow], None] | None,
) -> TrainResult:
    start = time.perf_counter()
    args = choose_learner(args)[0]  # --algo auto: the trainer of the spaces
    saved = None
    if args.resume is not None:
        saved = read_checkpoint(args.resume)
        check_resumable(saved.args, args)
        check_same_run(saved.path.parent, saved.args)  # a checkpoint copied from another run
    board = None
    if args.tensorboard is not None:
        from ldlf.rl.training.tensorboard import TensorBoardLog

        board = TensorBoardLog.for_run(args)
    envs = make_vector_env(args)
    evaluator = _evaluator(args, None if saved is None else saved.steps)
    try:
        # a resumed run's weights come from its checkpoint, not from --init-from again
        agent = _factory(args)(envs, args if saved is None else replace(args, init_from=None))
        if saved is not None:
            restore(agent, envs, saved)
        if evaluator is not None and evaluator.period and hasattr(agent, "report_every"):
            agent.report_every = min(int(agent.report_every), evaluator.period)
        names = goals_of(envs)[0]
        checkpoint = _checkpointer(args, agent, envs)
        every = max(1, args.checkpoint_every)
        done: list[int] = []  # multiples of K passed, as of the last report

        def evaluated(agent: Any) -> None:
            assert evaluator is not None
            row = evaluator.evaluate(agent)
            if board is not None:
                board.evaluation(row)
            if on_eval is not None:
                on_eval(row)

        def step(agent: Any, stats: Any) -> bool | None:
            # at the report that crosses a multiple of K updates (tabular Q reports every
            # few thousand steps; its "update" is a vector step)
            k = int(stats.update) // every
            if not done:
                done.append((int(stats.update) - 1) // every)
            if evaluator is not None and evaluator.due(int(agent.global_step)):
                evaluated(agent)
            if board is not None:
                board.progress(agent, stats, args.window)
            if checkpoint is not None and k > done[0]:
                done[0] = k
                checkpoint()
            return None if callback is None else callback(agent, stats)

        agent.learn(args.steps, step)
        if checkpoint is not None:
            checkpoint()
        final = None
        if evaluator is not None:
            rows = evaluator.rows
            if not rows or rows[-1].step != agent.global_step:
                evaluated(agent)
            final = evaluator.rows[-1]
    finally:
        envs.close()
        if evaluator is not None:
            evaluator.close()
        if board is not None:
            board.close()
    result = TrainResult(
        args,
        list(agent.episodes),
        agent.network,
        agent.global_step,
        agent.num_updates,
        time.perf_counter() - start,
        names,
        resumed_at=None if saved is None else saved.steps,
        evaluations=[] if evaluator is None else list(evaluator.rows),
        final_eval=final,
        eval_seconds=0.0 if evaluator is None else evaluator.seconds,
    )
    if board is not None:
        result.files["tensorboard"] = board.path
    if args.out is not None:
        _write_outputs(result, Path(args.out))
        if checkpoint is not None:
            result.files["checkpoint"] = Path(args.out) / CHECKPOINT_NAME
        elif args.checkpoint_every:
            result.checkpoint_skipped = f"no checkpoint: {unsupported(agent, envs)}"
    return result


def success_curve(
    episodes: Sequence[EpisodeRecord], grid: np.ndarray | Sequence[int], window: int = 100
) -> np.ndarray:
    """The success rate of the last ``window`` episodes ended by each step of ``grid``.

    nan where no episode has ended yet.

    Example:
        >>> eps = [EpisodeRecord(s, 0, 0.0, 1, ok, True) for s, ok in
        ...        [(10, False), (20, True), (30, True)]]
        >>> success_curve(eps, [5, 20, 40], window=2).tolist()
        [nan, 0.5, 1.0]
    """
    ok = np.array([bool(e.success) for e in episodes], dtype=np.float64)
    return moving_mean(episodes, ok, grid, window)


def write_csv(episodes: Sequence[EpisodeRecord], path: Path, window: int = 100) -> None:
    """One row per episode: step, env, return, length, success, terminated, moving success."""
    rate: np.ndarray | list[float] = (
        success_curve(episodes, [e.step for e in episodes], window) if episodes else []
    )
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["step", "env", "return", "length", "success", "terminated", f"success_rate_{window}"]
        )
        for e, r in zip(episodes, rate, strict=True):
            w.writerow(
                [
                    e.step,
                    e.env,
                    f"{e.ret:.6g}",
                    e.length,
                    "" if e.success is None else int(e.success),
                    int(e.terminated),
                    f"{r:.4f}",
                ]
            )


def plot_curves(
    curves: dict[str, np.ndarray],
    grid: np.ndarray,
    path: Path,
    *,
    title: str = "",
    ylabel: str = "success rate",
    center: str = "mean",
    threshold: float | None = None,
    log_x: bool = False,
    points: dict[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> str | None:
    """A PNG of one curve per label; ``curves[label]`` is ``[runs, len(grid)]`` or 1-D.

    Several runs are drawn as their ``center`` (``"mean"`` or ``"median"``) with a band from
    the minimum to the maximum.

    Args:
        curves: the curves by label.
        grid: their x values (environment steps).
        path: the PNG to write.
        title: the plot's title.
        ylabel: the y axis' label.
        center: what line stands for several runs.
        threshold: a dotted horizontal line at this level (e.g. 0.9), if set.
        log_x: a logarithmic step axis.
        points: curves on x values of their own, ``label -> (steps, values)`` (e.g. the
            greedy evaluations of ``eval.csv``), drawn as lines with markers.

    Returns:
        None when written, else why not (matplotlib missing).
    """
    if center not in ("mean", "median"):
        raise ValueError(f"expected center 'mean' or 'median', actually: {center!r}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        return f"matplotlib not available ({e}); wrote the CSV only"
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=110)
    for label, ys in curves.items():
        y = np.atleast_2d(np.asarray(ys, dtype=np.float64))
        with warnings.catch_warnings():  # all-nan columns: "mean of empty slice"
            warnings.simplefilter("ignore", category=RuntimeWarning)
            mid = np.nanmean(y, axis=0) if center == "mean" else np.nanmedian(y, axis=0)
            lo, hi = np.nanmin(y, axis=0), np.nanmax(y, axis=0)
        n = y.shape[0]
        shown = f"{label} (n={n})" if center == "mean" else f"{label} (median of {n})"
        (line,) = ax.plot(grid, mid, label=shown if n > 1 else label)
        if n > 1:
            ax.fill_between(grid, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
    for label, (xs, ys) in (points or {}).items():
        ax.plot(xs, ys, marker="o", markersize=3, label=label)
    if threshold is not None:
        ax.axhline(threshold, color="grey", linestyle=":", linewidth=1)
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel("environment steps")
    ax.set_ylabel(ylabel)
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left")
    if title:
        ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return None


def _write_outputs(result: TrainResult, out: Path) -> None:
    # each file atomically, args.json last: the run is complete once it is there
    final = FinalWrites(out)
    a = result.args
    files = result.files
    files["csv"] = final.put("episodes.csv", lambda p: write_csv(result.episodes, p, a.window))
    files["model"] = final.put("model.pt", lambda p: torch.save(result.network.state_dict(), p))
    if result.evaluations:
        files["eval"] = out / EVAL_NAME
    grid = np.linspace(0, result.steps, 101)
    curve = success_curve(result.episodes, grid, a.window)
    where = Path(a.map).name if a.map else (a.env or "two colours")
    greedy = {
        f"{a.learner}, greedy evaluation": (
            np.array([r.step for r in result.evaluations], dtype=np.float64),
            np.array([r.success_rate for r in result.evaluations]),
        )
    }
    why: list[str | None] = [None]

    def draw(p: Path) -> None:
        why[0] = plot_curves(
            {f"{a.learner}, training episodes (moving {a.window})": curve},
            grid,
            p,
            title=f"{a.learner} on {where}, seed {a.seed}",
            points=greedy if result.evaluations else None,
        )
        if why[0] is not None:  # no matplotlib: nothing to rename
            raise _NoPlot

    with contextlib.suppress(_NoPlot):
        files["png"] = final.put("learning_curve.png", draw)
    result.plot_skipped = why[0]
    if not a.checkpoint_every:  # a resumed run's old checkpoint would lie beside newer files
        (out / CHECKPOINT_NAME).unlink(missing_ok=True)
    meta = {
        **a.to_dict(),
        "steps": result.steps,
        "updates": result.updates,
        "wall_time_s": round(result.wall_time, 2),
        "eval_wall_time_s": round(result.eval_seconds, 2),
        "goal_names": list(result.goal_names),
        "episodes": len(result.episodes),
        "final_success_rate": result.success_rate(),
        "final_eval": None if result.final_eval is None else result.final_eval.to_dict(),
    }
    files["args"] = final.finish(meta)


class _NoPlot(Exception):
    """No PNG was drawn (matplotlib missing)."""
