"""Tabular learners vectorised across independent runs, for many-run experiments.

Bacon, Harb & Precup (2017) average their four-rooms curves over 350 runs; one run at a
time in Python takes hours on two cores.  Here every learner holds its tables for ``R``
runs at once (``[R, S, ...]`` arrays) and updates all runs with one NumPy operation per
step: run ``i`` only ever touches row ``i``, so the runs stay independent, and each
update is exactly the one-run update of its tabular counterpart
(:class:`~ldlf.rl.option_critic.tabular.TabularOptionCritic`,
:class:`~ldlf.rl.option_critic.actor_critic.TabularActorCritic`; tests compare them).

* :class:`GoalGridRuns`: ``R`` episodes of one grid's dynamics ``P[s, a, s']``, each run
  with its own goal cell (+1 on entering it, episode over), starts uniform over the other
  cells, truncation after ``max_episode_steps``.
* :class:`BatchedSarsa`: SARSA(0) with a Boltzmann policy.
* :class:`BatchedActorCritic`: the primitive actor-critic (AC-PG).
* :class:`BatchedOptionCritic`: tabular option-critic (ε-greedy policy over options,
  Boltzmann intra-option policies, sigmoid terminations, deliberation cost).
* :class:`BatchedIntraOptionQ`: intra-option Q-learning of Markov options (deterministic
  consistency, :class:`~ldlf.rl.options.intra_option.IntraOptionQLearning`).
* :func:`run_goal_change`: the goal-change protocol, every run to ``episodes`` episodes.

Every random draw comes from one seeded :class:`numpy.random.Generator`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np

from ldlf.rl.option_critic.tabular import OptionCriticConfig, sigmoid, softmax
from ldlf.rl.tabular.sampling import greedy_with_ties

__all__ = [
    "BatchedActorCritic",
    "BatchedIntraOptionQ",
    "BatchedLearner",
    "BatchedOptionCritic",
    "BatchedSarsa",
    "GoalChangeResult",
    "GoalGridRuns",
    "RunSteps",
    "run_goal_change",
    "sample_rows",
]


def sample_rows(probabilities: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One categorical draw per row of ``probabilities [B, K]`` (one uniform number each).

    Example:
        >>> sample_rows(np.array([[0.0, 1.0], [1.0, 0.0]]), np.random.default_rng(0)).tolist()
        [1, 0]
    """
    cdf = np.cumsum(probabilities, axis=1)
    u = rng.random(probabilities.shape[0]) * cdf[:, -1]
    index = (cdf <= u[:, None]).sum(axis=1)
    return np.minimum(index, probabilities.shape[1] - 1)


def _check_positive(**values: float) -> None:
    for name, value in values.items():
        if not value > 0:
            raise ValueError(f"expected a positive {name}, actually: {value}")


def _check_gamma(gamma: float) -> None:
    if not 0.0 <= gamma <= 1.0:
        raise ValueError(f"expected gamma in [0, 1], actually: {gamma}")


class GoalGridRuns:
    """``R`` independent episodes of a grid with a goal cell per run.

    Args:
        transitions: ``P[s, a, s']`` of the grid without a goal (shared by all runs).
        goals: Goal state of every run, ``[R]``; ``-1`` for none (a continuing task that
            starts uniformly anywhere and never terminates).
        rng: The generator of starts and moves.
        max_episode_steps: Truncation horizon.

    Attributes:
        state: Current state of every run.
        elapsed: Steps taken in the current episode of every run.
    """

    def __init__(
        self,
        transitions: np.ndarray,
        goals: np.ndarray,
        rng: np.random.Generator,
        *,
        max_episode_steps: int = 1000,
    ) -> None:
        p = np.asarray(transitions, dtype=float)
        if p.ndim != 3 or p.shape[0] != p.shape[2]:
            raise ValueError(f"expected transitions of shape (S, A, S), actually: {p.shape}")
        if max_episode_steps < 1:
            raise ValueError(
                f"expected a positive max_episode_steps, actually: {max_episode_steps}"
            )
        self.num_states, self.num_actions = int(p.shape[0]), int(p.shape[1])
        # each (s, a) reaches a few states: keep its support and cumulative probabilities
        # ([S, A, K], padded with the last successor at probability 0) so that a step
        # compares K numbers per run, not S
        support = p > 0
        width = max(1, int(support.sum(axis=2).max()))
        order = np.argsort(~support, axis=2, kind="stable")[:, :, :width]
        probs = np.take_along_axis(p, order, axis=2)
        count = support.sum(axis=2, keepdims=True)
        last = np.take_along_axis(order, np.maximum(count - 1, 0), axis=2)
        self._successors = np.where(np.arange(width) < count, order, last)
        self._cdf = np.cumsum(np.where(np.arange(width) < count, probs, 0.0), axis=2)
        self.goals = np.array(goals, dtype=np.int64)
        self._check_goals(self.goals)
        self.rng = rng
        self.max_episode_steps = int(max_episode_steps)
        self.state = np.zeros(self.goals.size, dtype=np.int64)
        self.elapsed = np.zeros(self.goals.size, dtype=np.int64)
        self.reset(np.arange(self.goals.size))

    @property
    def num_runs(self) -> int:
        """Number of runs ``R``."""
        return int(self.goals.size)

    def _check_goals(self, goals: np.ndarray) -> None:
        if goals.ndim != 1 or np.any((goals < -1) | (goals >= self.num_states)):
            raise ValueError(
                f"expected goal states in [0, {self.num_states}) or -1, actually: "
                f"{goals.tolist()[:8]}"
            )

    def set_goals(self, runs: np.ndarray, goals: np.ndarray) -> None:
        """Moves the goal of ``runs`` (from their next step on; call :meth:`reset` to restart)."""
        goals = np.asarray(goals, dtype=np.int64)
        self._check_goals(goals)
        self.goals[runs] = goals

    def reset(self, runs: np.ndarray) -> np.ndarray:
        """Starts new episodes in ``runs``: uniform over the cells other than the run's goal."""
        goals = self.goals[runs]
        # a uniform draw over the non-goal cells: skip the goal by shifting past it
        draw = self.rng.integers(self.num_states - (goals >= 0))
        start = draw + ((goals >= 0) & (draw >= goals))
        self.state[runs] = start
        self.elapsed[runs] = 0
        return start

    def step(
        self, runs: np.ndarray, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """One move in every run of ``runs``.

        Returns:
            ``(next_state, reward, terminated, truncated)`` for those runs; the runs that
            ended are *not* reset (call :meth:`reset`).
        """
        here = self.state[runs]
        cdf = self._cdf[here, actions]
        u = self.rng.random(runs.size) * cdf[:, -1]
        pick = np.minimum((cdf <= u[:, None]).sum(axis=1), cdf.shape[1] - 1)
        nxt = self._successors[here, actions, pick]
        self.state[runs] = nxt
        self.elapsed[runs] += 1
        terminated = nxt == self.goals[runs]
        truncated = ~terminated & (self.elapsed[runs] >= self.max_episode_steps)
        return nxt, terminated.astype(float), terminated, truncated


class RunSteps(NamedTuple):
    """One transition in each run of ``runs`` (arrays of one length, run ``runs[i]`` at ``i``).

    ``terminated`` runs entered their goal (no bootstrap); ``truncated`` ones were cut off
    there (bootstrap, but the episode is over).
    """

    runs: np.ndarray
    states: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_states: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray


class BatchedLearner(Protocol):
    """What :func:`run_goal_change` needs from a batched learner."""

    def begin(self, runs: np.ndarray, states: np.ndarray) -> None:
        """Episodes start in ``runs`` at ``states``."""

    def act(self, runs: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Actions of ``runs`` in ``states``."""

    def learn(self, steps: RunSteps) -> None:
        """Learns from one transition per run and prepares the next step's choices."""


class BatchedSarsa:
    """SARSA(0) with a Boltzmann policy ``pi(a|s) ∝ exp(Q(s, a) / T)``, ``R`` runs at once.

    The next action is drawn when learning (on-policy): ``Q(s, a) += alpha (r + gamma
    Q(s', a') - Q(s, a))``, and ``a'`` is the action taken next.

    Args:
        num_runs: ``R``.
        num_states: Number of states.
        num_actions: Number of actions.
        rng: The generator of the action draws.
        gamma: Discount factor.
        step_size: ``alpha``.
        temperature: ``T``.
    """

    def __init__(
        self,
        num_runs: int,
        num_states: int,
        num_actions: int,
        rng: np.random.Generator,
        *,
        gamma: float = 0.99,
        step_size: float = 0.5,
        temperature: float = 0.001,
    ) -> None:
        _check_gamma(gamma)
        _check_positive(step_size=step_size, temperature=temperature)
        self.rng = rng
        self.gamma, self.step_size, self.temperature = float(gamma), step_size, temperature
        self.q = np.zeros((num_runs, num_states, num_actions))
        self._next = np.zeros(num_runs, dtype=np.int64)

    def _draw(self, runs: np.ndarray, states: np.ndarray) -> np.ndarray:
        return sample_rows(softmax(self.q[runs, states], self.temperature), self.rng)

    def begin(self, runs: np.ndarray, states: np.ndarray) -> None:
        """Draws the first action of new episodes."""
        self._next[runs] = self._draw(runs, states)

    def act(self, runs: np.ndarray, states: np.ndarray) -> np.ndarray:
        """The actions drawn for ``runs``."""
        return self._next[runs]

    def learn(self, steps: RunSteps) -> None:
        """The SARSA(0) update; draws ``a'`` in ``s'``."""
        runs, states, actions, rewards, next_states, terminated, _ = steps
        nxt = self._draw(runs, next_states)
        bootstrap = np.where(terminated, 0.0, self.q[runs, next_states, nxt])
        target = rewards + self.gamma * bootstrap
        self.q[runs, states, actions] += self.step_size * (target - self.q[runs, states, actions])
        self._next[runs] = nxt


class BatchedActorCritic:
    """:class:`~ldlf.rl.option_critic.actor_critic.TabularActorCritic` for ``R`` runs at once.

    Args:
        num_runs: ``R``.
        num_states: Number of states.
        num_actions: Number of actions.
        rng: The generator of the action draws.
        gamma: Discount factor.
        critic_lr: Step size of ``V`` and ``Q``.
        policy_lr: Step size of the policy logits.
        temperature: Softmax temperature.
        baseline: Whether to subtract ``V(s)`` in the policy gradient.
    """

    def __init__(
        self,
        num_runs: int,
        num_states: int,
        num_actions: int,
        rng: np.random.Generator,
        *,
        gamma: float = 0.99,
        critic_lr: float = 0.5,
        policy_lr: float = 0.25,
        temperature: float = 0.001,
        baseline: bool = True,
    ) -> None:
        _check_gamma(gamma)
        _check_positive(critic_lr=critic_lr, policy_lr=policy_lr, temperature=temperature)
        self.rng = rng
        self.gamma, self.critic_lr, self.policy_lr = float(gamma), critic_lr, policy_lr
        self.temperature, self.baseline = temperature, bool(baseline)
        self.theta = np.zeros((num_runs, num_states, num_actions))
        self.v = np.zeros((num_runs, num_states))
        self.q = np.zeros((num_runs, num_states, num_actions))

    def begin(self, runs: np.ndarray, states: np.ndarray) -> None:
        """Nothing to prepare."""

    def act(self, runs: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Samples ``a ~ pi(.|s)`` per run."""
        return sample_rows(softmax(self.theta[runs, states], self.temperature), self.rng)

    def learn(self, steps: RunSteps) -> None:
        """The actor-critic step of :meth:`TabularActorCritic.update`, per run."""
        r, s, a, rewards, s2, terminated, _ = steps
        target = rewards + self.gamma * np.where(terminated, 0.0, self.v[r, s2])
        self.v[r, s] += self.critic_lr * (target - self.v[r, s])
        self.q[r, s, a] += self.critic_lr * (target - self.q[r, s, a])
        grad = -softmax(self.theta[r, s], self.temperature)
        grad[np.arange(r.size), a] += 1.0
        advantage = self.q[r, s, a] - (self.v[r, s] if self.baseline else 0.0)
        self.theta[r, s] += self.policy_lr * advantage[:, None] * grad


class BatchedOptionCritic:
    """:class:`~ldlf.rl.option_critic.tabular.TabularOptionCritic` for ``R`` runs at once.

    Args:
        num_runs: ``R``.
        num_states: Number of states.
        num_actions: Number of actions.
        rng: The generator of option, action and termination draws.
        config: Hyper-parameters (as for the one-run learner).

    Attributes:
        option: The running option of every run.
        switches: Per run, how many times an option has terminated and a new one was
            picked within an episode (the first option of an episode is not counted).
    """

    def __init__(
        self,
        num_runs: int,
        num_states: int,
        num_actions: int,
        rng: np.random.Generator,
        config: OptionCriticConfig | None = None,
    ) -> None:
        self.config = config or OptionCriticConfig()
        num_options = self.config.num_options
        self.rng = rng
        self.theta = np.zeros((num_runs, num_states, num_options, num_actions))
        self.nu = np.zeros((num_runs, num_states, num_options))
        self.q_omega = np.zeros((num_runs, num_states, num_options))
        self.q_u = np.zeros((num_runs, num_states, num_options, num_actions))
        self.option = np.zeros(num_runs, dtype=np.int64)
        self.switches = np.zeros(num_runs, dtype=np.int64)

    def _select(self, runs: np.ndarray, states: np.ndarray) -> np.ndarray:
        return greedy_with_ties(self.q_omega[runs, states], None, self.config.epsilon, self.rng)

    def begin(self, runs: np.ndarray, states: np.ndarray) -> None:
        """Picks the first option of new episodes."""
        self.option[runs] = self._select(runs, states)

    def act(self, runs: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Samples ``a ~ pi(.|s, o)`` of every run's running option."""
        logits = self.theta[runs, states, self.option[runs]]
        return sample_rows(softmax(logits, self.config.temperature), self.rng)

    def update(self, steps: RunSteps) -> np.ndarray:
        """Critic, intra-option policy and termination updates (those of the one-run learner).

        Returns:
            The critic's TD errors on ``Q_Omega(s, o)``.
        """
        r, s, a, rewards, s2, terminated, _ = steps
        cfg = self.config
        o = self.option[r]
        live = ~np.asarray(terminated, dtype=bool)
        beta2 = np.asarray(sigmoid(self.nu[r, s2, o]))
        best = self.q_omega[r, s2].max(axis=1)
        bootstrap = (1.0 - beta2) * self.q_omega[r, s2, o] + beta2 * (best - cfg.deliberation_cost)
        target = rewards + cfg.gamma * np.where(live, bootstrap, 0.0)
        error = target - self.q_omega[r, s, o]
        self.q_omega[r, s, o] += cfg.critic_lr * error
        self.q_u[r, s, o, a] += cfg.critic_lr * (target - self.q_u[r, s, o, a])
        advantage = self.q_u[r, s, o, a] - (self.q_omega[r, s, o] if cfg.baseline else 0.0)
        grad = -softmax(self.theta[r, s, o], cfg.temperature)
        grad[np.arange(r.size), a] += 1.0
        self.theta[r, s, o] += cfg.policy_lr * advantage[:, None] * grad
        term_adv = (
            self.q_omega[r, s2, o]
            - self.q_omega[r, s2].max(axis=1)
            + cfg.termination_regulariser
            + cfg.deliberation_cost
        )
        step = cfg.termination_lr * beta2 * (1.0 - beta2) * term_adv
        self.nu[r, s2, o] -= np.where(live, step, 0.0)
        return error

    def learn(self, steps: RunSteps) -> None:
        """Updates, then samples termination in ``s'`` and picks new options where it stops."""
        runs, _, _, _, next_states, terminated, truncated = steps
        self.update(steps)
        beta = np.asarray(sigmoid(self.nu[runs, next_states, self.option[runs]]))
        going = ~(np.asarray(terminated, dtype=bool) | np.asarray(truncated, dtype=bool))
        stop = (self.rng.random(runs.size) < beta) & going
        if stop.any():
            switched, where = runs[stop], next_states[stop]
            self.switches[switched] += 1
            self.option[switched] = self._select(switched, where)


class BatchedIntraOptionQ:
    """:class:`~ldlf.rl.options.intra_option.IntraOptionQLearning` for ``R`` runs at once.

    Every primitive transition ``(s, a, r, s')`` of a run updates that run's ``Q(s, o)`` for
    each option whose policy takes ``a`` in ``s`` with probability one (primitive actions
    as one-step options included)::

        U(s', o) = (1 - beta_o(s')) Q(s', o) + beta_o(s') max_{o' in O_s'} Q(s', o')
        Q(s, o) += alpha [r + gamma U(s', o) - Q(s, o)]

    Args:
        num_runs: ``R``.
        pi: Option policies ``pi[o, s, a]`` (see
            :func:`~ldlf.rl.options.models.markov_option_arrays`).
        beta: Terminations ``beta[o, s]``.
        available: Initiation sets ``available[s, o]``.
        gamma: Discount factor.
        step_size: Constant step size, or ``None`` for ``1 / n(s, o)^exponent`` per run.
        exponent: Exponent of the visit-count schedule.
        initial_value: Initial ``Q`` entries.
    """

    def __init__(
        self,
        num_runs: int,
        pi: np.ndarray,
        beta: np.ndarray,
        available: np.ndarray,
        *,
        gamma: float,
        step_size: float | None = None,
        exponent: float = 0.8,
        initial_value: float = 0.0,
    ) -> None:
        _check_gamma(gamma)
        self.pi, self.beta = np.asarray(pi, dtype=float), np.asarray(beta, dtype=float)
        self.available = np.asarray(available, dtype=bool)
        num_options, num_states, _ = self.pi.shape
        if self.beta.shape != (num_options, num_states) or self.available.shape != (
            num_states,
            num_options,
        ):
            raise ValueError(
                f"expected beta {(num_options, num_states)} and available "
                f"{(num_states, num_options)}, actually: {self.beta.shape}, "
                f"{self.available.shape}"
            )
        if step_size is not None and not 0.0 < step_size <= 1.0:
            raise ValueError(f"expected a step size in (0, 1], actually: {step_size}")
        if not 0.5 < exponent <= 1.0:
            raise ValueError(f"expected an exponent in (0.5, 1], actually: {exponent}")
        self.gamma, self.step_size, self.exponent = float(gamma), step_size, float(exponent)
        self.q = np.full((num_runs, num_states, num_options), float(initial_value))
        self.counts = np.zeros((num_runs, num_states, num_options), dtype=np.int64)
        # consistent[s, a, o]: option o takes a in s with probability one
        self._consistent = self.pi.transpose(1, 2, 0) >= 1.0 - 1e-12

    def update(self, steps: RunSteps) -> None:
        """Updates every option consistent with each run's transition."""
        r, s, actions, rewards, s2, terminated, _ = steps
        consistent = self._consistent[s, actions]
        q_next = self.q[r, s2]
        allowed = self.available[s2]
        best = np.where(allowed, q_next, -np.inf).max(axis=1)
        best = np.where(allowed.any(axis=1), best, 0.0)
        beta2 = self.beta[:, s2].T
        u = (1.0 - beta2) * q_next + beta2 * best[:, None]
        live = ~np.asarray(terminated, dtype=bool)
        target = rewards[:, None] + self.gamma * np.where(live[:, None], u, 0.0)
        self.counts[r, s] += consistent
        if self.step_size is None:
            alpha = 1.0 / np.maximum(self.counts[r, s], 1) ** self.exponent
        else:
            alpha = np.full(consistent.shape, self.step_size)
        q = self.q[r, s]
        self.q[r, s] = np.where(consistent, q + np.minimum(alpha, 1.0) * (target - q), q)


@dataclass(frozen=True)
class GoalChangeResult:
    """Per-run curves of :func:`run_goal_change`.

    Attributes:
        steps: Steps of every episode, ``[R, episodes]``.
        decisions: Options started in every episode (1 per episode for learners without
            options), ``[R, episodes]``.
        goals: Goal state before and after the change, ``[R, 2]``.
    """

    steps: np.ndarray
    decisions: np.ndarray
    goals: np.ndarray


def run_goal_change(
    make_learner: Callable[[int, np.random.Generator], BatchedLearner],
    transitions: np.ndarray,
    first_goal: int,
    new_goals: np.ndarray,
    *,
    episodes: int,
    switch: int,
    seed: int,
    max_episode_steps: int = 1000,
) -> GoalChangeResult:
    """Every run plays ``episodes`` episodes; its goal moves after ``switch`` of them.

    Args:
        make_learner: ``(num_runs, rng) -> learner``.
        transitions: ``P[s, a, s']`` of the grid without a goal.
        first_goal: Goal state of every run before the change.
        new_goals: Goal state of each run after the change, ``[R]``.
        episodes: Episodes per run.
        switch: Episodes played with the first goal (``0 <= switch <= episodes``).
        seed: Seeds the one generator of the environment and the learner.
        max_episode_steps: Truncation horizon.

    Returns:
        The :class:`GoalChangeResult`.
    """
    if episodes < 1 or not 0 <= switch <= episodes:
        raise ValueError(
            f"expected episodes >= 1 and 0 <= switch <= episodes, actually: "
            f"episodes {episodes}, switch {switch}"
        )
    new_goals = np.asarray(new_goals, dtype=np.int64)
    num_runs = new_goals.size
    rng = np.random.default_rng(seed)
    first = np.full(num_runs, int(first_goal))
    env = GoalGridRuns(
        transitions,
        first if switch > 0 else new_goals,
        rng,
        max_episode_steps=max_episode_steps,
    )
    learner = make_learner(num_runs, rng)
    switches = getattr(learner, "switches", None)
    steps = np.zeros((num_runs, episodes), dtype=np.int64)
    decisions = np.ones((num_runs, episodes), dtype=np.int64)
    done = np.zeros(num_runs, dtype=np.int64)
    started = np.zeros(num_runs, dtype=np.int64) if switches is None else switches.copy()
    runs = np.arange(num_runs)
    learner.begin(runs, env.state[runs])
    while runs.size:
        states = env.state[runs].copy()
        actions = learner.act(runs, states)
        nxt, rewards, terminated, truncated = env.step(runs, actions)
        learner.learn(RunSteps(runs, states, actions, rewards, nxt, terminated, truncated))
        ended = terminated | truncated
        if ended.any():
            finished = runs[ended]
            steps[finished, done[finished]] = env.elapsed[finished]
            if switches is not None:
                decisions[finished, done[finished]] = 1 + switches[finished] - started[finished]
                started[finished] = switches[finished]
            done[finished] += 1
            moved = finished[done[finished] == switch]
            if moved.size:
                env.set_goals(moved, new_goals[moved])
            again = finished[done[finished] < episodes]
            if again.size:
                learner.begin(again, env.reset(again))
            runs = runs[done[runs] < episodes]
    return GoalChangeResult(steps, decisions, np.stack([first, new_goals], axis=1))
