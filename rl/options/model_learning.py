"""Learning option models from experience.

* :class:`SMDPModelLearner` averages whole option executions:
  ``R(s, o) += alpha [r - R(s, o)]`` and ``P(s, o, .) += alpha [gamma^k e_{s'} - P(s, o, .)]``.
* :class:`IntraOptionModelLearner` updates every consistent Markov option from each
  primitive transition (Sutton, Precup & Singh 1999, Section 5)::

      R(s, o) += alpha [r + gamma (1 - beta(s')) R(s', o) - R(s, o)]
      P(s, o, x) += alpha [gamma (1 - beta(s')) P(s', o, x) + gamma beta(s') 1{s' = x}
                           - P(s, o, x)]

Both produce :class:`~ldlf.rl.options.models.OptionModels` usable for SMDP planning.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ldlf.rl.options.execution import Execution
from ldlf.rl.options.intra_option import consistent_options
from ldlf.rl.options.models import OptionModels, markov_option_arrays
from ldlf.rl.options.option import Option, OptionBase
from ldlf.rl.tabular.mdp import TabularMDP
from ldlf.rl.tabular.schedules import VisitStepSize

__all__ = ["SMDPModelLearner", "IntraOptionModelLearner"]


class SMDPModelLearner:
    """Sample-average option models from complete executions.

    Args:
        num_states: Number of states.
        options: The options (any kind; only their initiation sets are used).
        gamma: Discount factor.
        terminal: Terminal-state mask.
        step_size: Constant step size, or ``None`` for ``1/n`` (exact sample averages).
    """

    def __init__(
        self,
        num_states: int,
        options: Sequence[OptionBase],
        *,
        gamma: float,
        terminal: np.ndarray | None = None,
        step_size: float | None = None,
    ) -> None:
        num_options = len(options)
        self.gamma = float(gamma)
        self.reward = np.zeros((num_options, num_states))
        self.transition = np.zeros((num_options, num_states, num_states))
        self.available = np.array(
            [[o.initiates(s) for o in options] for s in range(num_states)], dtype=bool
        )
        self.terminal = (
            np.zeros(num_states, dtype=bool) if terminal is None else np.asarray(terminal, bool)
        )
        self._alpha = VisitStepSize((num_options, num_states), step_size)

    @property
    def counts(self) -> np.ndarray:
        """Number of updates of each ``(o, s)`` model entry."""
        return self._alpha.counts

    def update(self, option: int, execution: Execution) -> None:
        """Incorporates one execution of ``option`` (truncated runs are ignored)."""
        if execution.truncated and not execution.terminated:
            return
        s = execution.start_state
        alpha = self._alpha((option, s))
        self.reward[option, s] += alpha * (execution.reward - self.reward[option, s])
        target = np.zeros(self.transition.shape[2])
        target[execution.next_state] = self.gamma**execution.duration
        self.transition[option, s] += alpha * (target - self.transition[option, s])

    def models(self) -> OptionModels:
        """The current estimates."""
        return OptionModels(
            self.reward.copy(), self.transition.copy(), self.available.copy(), self.terminal.copy()
        )


class IntraOptionModelLearner:
    """Intra-option model learning for Markov options.

    Args:
        mdp: Supplies the sizes and terminal mask (its dynamics are unused).
        options: Markov options.
        step_size: Constant step size, or ``None`` for ``1 / n^exponent``.
        exponent: Exponent of the visit-count schedule.
    """

    def __init__(
        self,
        mdp: TabularMDP,
        options: Sequence[Option],
        *,
        step_size: float | None = None,
        exponent: float = 0.8,
    ) -> None:
        self.pi, self.beta, self.available = markov_option_arrays(mdp, options)
        self.gamma = mdp.gamma
        self.terminal = mdp.terminal.copy()
        num_options, num_states = self.beta.shape
        self.reward = np.zeros((num_options, num_states))
        self.transition = np.zeros((num_options, num_states, num_states))
        self._alpha = VisitStepSize((num_options, num_states), step_size, exponent)

    def update(
        self,
        state: int,
        action: int,
        reward: float,
        next_state: int,
        terminated: bool,
        behaviour_probability: float | None = None,
    ) -> np.ndarray:
        """Updates the models of all options consistent with one transition.

        Returns:
            Indices of the updated options.
        """
        idx, weights = consistent_options(self.pi, state, action, behaviour_probability)
        if idx.size == 0:
            return idx
        beta = np.ones(idx.size) if terminated else self.beta[idx, next_state]
        keep = self.gamma * (1.0 - beta)
        r_target = reward + keep * self.reward[idx, next_state]
        p_target = keep[:, None] * self.transition[idx, next_state]
        p_target[:, next_state] += self.gamma * beta
        alpha = np.minimum(self._alpha((idx, np.full(idx.size, state))) * weights, 1.0)
        self.reward[idx, state] += alpha * (r_target - self.reward[idx, state])
        self.transition[idx, state] += alpha[:, None] * (p_target - self.transition[idx, state])
        return idx

    def models(self) -> OptionModels:
        """The current estimates."""
        return OptionModels(
            self.reward.copy(), self.transition.copy(), self.available.copy(), self.terminal.copy()
        )
