"""The termination critic (Harutyunyan et al. 2019, ACTC), exact tabular version.

Terminations are optimised for *predictability*, independently of the policy inside the
option: an option should end in few, "funnelling" states.  For option ``o`` with policy
``pi`` and termination ``beta``, the termination distribution ``P^o(x_f | x_s)`` is the
probability of stopping in ``x_f`` when started in ``x_s`` (call-and-return: act first,
then the termination decision on arrival)::

    P^o = (I - P_pi (I - B))^-1 P_pi B,    B = diag(beta)

The objective is the entropy of the marginal termination distribution ``p = mu^T P^o``
over the option's start distribution ``mu``, ``H(X_f | o) = -sum_f p_f log p_f``; its
negative is the *predictability* that the seed's Figure 5 plots.  Its gradient is exact
here (the paper's estimator learns ``P^o`` with a critic; we solve for it)::

    dP^o(x_s, x_f) / dbeta_j = d(j | x_s) (1[j = x_f] - P^o(j, x_f)),
    d = (I - P_pi (I - B))^-1 P_pi
    dH / dbeta_j = d_mu(j) (sum_f P^o(j, f) log p_f - log p_j)

(``d_mu = mu^T d``, the expected number of termination decisions taken in ``j``), and for
sigmoid terminations ``dbeta / dnu = beta (1 - beta)``.

:class:`ActorTerminationCritic` is tabular option-critic (:mod:`~ldlf.rl.option_critic.tabular`)
whose termination step is replaced by a descent step on ``H`` for every option after each
episode, with ``mu`` the option's observed start states.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ldlf.errors import ConfigError
from ldlf.rl.option_critic.tabular import OptionCriticConfig, TabularOptionCritic, sigmoid
from ldlf.rl.tabular.mdp import TabularMDP
from ldlf.rl.tabular.records import TabularEpisode

__all__ = [
    "ActorTerminationCritic",
    "predictability",
    "termination_distribution",
    "termination_entropy_gradient",
]


def _check(mdp: TabularMDP, policy: np.ndarray, beta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pi = np.asarray(policy, dtype=float)
    b = np.asarray(beta, dtype=float)
    if pi.shape != (mdp.num_states, mdp.num_actions):
        raise ConfigError(
            f"expected a policy of shape {(mdp.num_states, mdp.num_actions)}, actually: {pi.shape}"
        )
    if b.shape != (mdp.num_states,) or np.any((b < 0) | (b > 1)):
        raise ConfigError(
            f"expected terminations of shape {(mdp.num_states,)} in [0, 1], actually: {b.shape}"
        )
    # an episode's end ends the option too
    return pi, np.where(mdp.terminal, 1.0, b)


def _solve(mdp: TabularMDP, pi: np.ndarray, beta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    p_pi = np.einsum("sa,sat->st", pi, mdp.transitions)
    a = np.eye(mdp.num_states) - p_pi * (1.0 - beta)[None, :]
    try:
        visits = np.linalg.solve(a, p_pi)
    except np.linalg.LinAlgError as err:
        raise ConfigError(
            "expected an option that terminates with probability 1, actually: it can run forever"
        ) from err
    return visits * beta[None, :], visits


def termination_distribution(mdp: TabularMDP, policy: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """``P^o[x_s, x_f]``: where the option stops when started in ``x_s`` (rows sum to 1).

    Args:
        mdp: The MDP (its discount is not used: the distribution is undiscounted).
        policy: ``pi[S, A]`` of the option.
        beta: ``beta[S]`` (forced to 1 at terminal states).

    Raises:
        ConfigError: Bad shapes, or an option that may never terminate.

    Example:
        >>> p = np.zeros((3, 1, 3)); p[0, 0, 1] = p[1, 0, 2] = p[2, 0, 2] = 1.0
        >>> mdp = TabularMDP(p, np.zeros((3, 1)), 0.9)
        >>> termination_distribution(mdp, np.ones((3, 1)), np.array([0.0, 0.5, 1.0]))[0].tolist()
        [0.0, 0.5, 0.5]
    """
    pi, b = _check(mdp, policy, beta)
    return _solve(mdp, pi, b)[0]


def _marginal(distribution: np.ndarray, start: np.ndarray) -> np.ndarray:
    mu = np.asarray(start, dtype=float)
    if mu.shape != (distribution.shape[0],) or np.any(mu < 0) or mu.sum() <= 0:
        raise ConfigError(
            f"expected a non-negative start distribution over {distribution.shape[0]} states, "
            f"actually: shape {mu.shape}"
        )
    return (mu / mu.sum()) @ distribution


def predictability(distribution: np.ndarray, start: np.ndarray) -> float:
    """``-H(mu^T P^o)`` in nats: 0 when the option always stops in the same state.

    Example:
        >>> predictability(np.array([[0.5, 0.5], [0.0, 1.0]]), np.array([1.0, 1.0]))
        -0.5623351446188083
    """
    p = _marginal(distribution, start)
    nz = p[p > 0]
    return float((nz * np.log(nz)).sum())


def termination_entropy_gradient(
    mdp: TabularMDP, policy: np.ndarray, logits: np.ndarray, start: np.ndarray
) -> np.ndarray:
    """Exact ``dH / dnu[S]`` for sigmoid terminations ``beta = sigmoid(nu)``.

    Args:
        mdp: The MDP.
        policy: ``pi[S, A]``.
        logits: ``nu[S]``.
        start: Start distribution ``mu[S]`` of the option (normalised here).

    Returns:
        The gradient of the marginal termination entropy (0 at terminal states).
    """
    nu = np.asarray(logits, dtype=float)
    beta = np.asarray(sigmoid(nu), dtype=float)
    pi, b = _check(mdp, policy, beta)
    distribution, visits = _solve(mdp, pi, b)
    p = _marginal(distribution, start)
    log_p = np.log(np.maximum(p, 1e-300))
    mu = np.asarray(start, dtype=float) / np.sum(start)
    decisions = mu @ visits  # d_mu(j)
    d_h_d_beta = decisions * (distribution @ log_p - log_p)
    return np.where(mdp.terminal, 0.0, d_h_d_beta * beta * (1.0 - beta))


class ActorTerminationCritic(TabularOptionCritic):
    """Option-critic whose terminations follow the termination critic (ACTC, tabular, exact).

    The critic, the policy over options and the intra-option policies learn as in
    :class:`~ldlf.rl.option_critic.tabular.TabularOptionCritic` (``deliberation_cost`` is
    still charged in the critic if given); after each episode every option's termination
    logits take one step ``nu -= termination_lr * dH/dnu`` on the exact model ``mdp``, with
    ``mu`` the counts of the states where the option was started (plus ``start_prior``
    spread uniformly).

    Args:
        mdp: The exact model of the environment the agent runs in.
        config: Hyper-parameters; ``termination_lr`` is the step on ``H``.
        seed: Seed of the agent's generator.
        start_prior: Pseudo-count of the uniform part of each option's start distribution.
    """

    def __init__(
        self,
        mdp: TabularMDP,
        config: OptionCriticConfig | None = None,
        *,
        seed: int | None = None,
        start_prior: float = 1.0,
    ) -> None:
        cfg = config or OptionCriticConfig()
        super().__init__(mdp.num_states, mdp.num_actions, cfg, seed=seed)
        if start_prior <= 0:
            raise ConfigError(f"expected a positive start_prior, actually: {start_prior}")
        self.mdp = mdp
        self.predictability_lr = cfg.termination_lr
        self.start_counts = np.full((cfg.num_options, mdp.num_states), start_prior / mdp.num_states)

    def select_option(self, state: int) -> int:
        """Epsilon-greedy option, counted as a start of that option in ``state``."""
        option = super().select_option(state)
        self.start_counts[option, state] += 1.0
        return option

    def update(
        self,
        state: int,
        option: int,
        action: int,
        reward: float,
        next_state: int,
        terminated: bool,
    ) -> float:
        """Critic and intra-option policy step; terminations are left to the termination critic."""
        nu = self.nu[next_state, option]
        error = super().update(state, option, action, reward, next_state, terminated)
        self.nu[next_state, option] = nu  # undo option-critic's termination step
        return error

    def update_terminations(self) -> np.ndarray:
        """One descent step on every option's termination entropy; returns ``H[O]`` before it."""
        pis = self.policies()
        entropies = np.zeros(self.config.num_options)
        for o in range(self.config.num_options):
            start = self.start_counts[o]
            beta = np.asarray(sigmoid(self.nu[:, o]), dtype=float)
            entropies[o] = -predictability(termination_distribution(self.mdp, pis[o], beta), start)
            grad = termination_entropy_gradient(self.mdp, pis[o], self.nu[:, o], start)
            self.nu[:, o] -= self.predictability_lr * grad
        return entropies

    def run_episode(
        self,
        env: gym.Env,
        *,
        seed: int | None = None,
        max_steps: int = 100_000,
        learn: bool = True,
    ) -> TabularEpisode:
        """One episode of option-critic learning, then the termination critic's step."""
        episode = super().run_episode(env, seed=seed, max_steps=max_steps, learn=learn)
        if learn:
            self.update_terminations()
        return episode
