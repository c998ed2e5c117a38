"""Counterfactual critics: every automaton-state head's critic learns from every step.

A step ``(s, a, s', ℓ)`` of the product MDP says what would have happened in every other
automaton state ``q``: the automata would have moved to ``δ(q, ℓ)``, paid the goal reward of
that transition and ended the episode or not -- because the reward comes from compiled
DFAs (the counterfactual experience of Toro Icarte et al., "Reward Machines", JAIR 2022).
The base part (``s → s'`` and its reward) is the same in every ``q``.

:class:`CounterfactualCritic` turns a :class:`~ldlf.rl.agents.rollout.Rollout` into extra value
targets for the *critic* heads of the other automaton states:

    ``y_q = r_base + r_goal(q, ℓ) + F(q, δ(q, ℓ)) + γ (1 - term_q) V(s', δ(q, ℓ))``

(``F`` the shaping, when set; ``term_q`` the automata's termination rule in ``δ(q, ℓ)`` or
the base environment's own termination), one-step and without gradient through ``y``.
The action was chosen by the head of the actual state, so each target is weighted by the
clipped importance ratio ``min(1, π_q(a|s) / π_actual(a|s))`` (V-trace's ``ρ̄ = 1``), which
makes it a target for head ``q``'s own policy.  The loss is the weighted mean squared error
over every valid step and every non-terminal automaton state other than the actual one.

The transitions come from :class:`ldlf.rl.counterfactual.Counterfactual` (the project's one
implementation of counterfactual experience, shared with the off-policy learners): its
acting joint states, minus those in which the automata have already ended the episode,
are the states whose critics learn; the letters are the
:class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`'s columns (``last_columns``), so the
counterfactual critics need that vector environment (``vector="batched"``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import torch

from ldlf.errors import ConfigError
from ldlf.rl.counterfactual import Counterfactual
from ldlf.rl.product import GoalProduct

if TYPE_CHECKING:
    from ldlf.rl.agents.networks import ActorCritic
    from ldlf.rl.agents.rollout import Potential, Rollout

__all__ = ["CounterfactualCritic", "CounterfactualBatch"]


class CounterfactualBatch(NamedTuple):
    """Counterfactual value targets: row ``b * K + k`` is step ``b`` read in state ``k``.

    Attributes:
        obs: the observation of the step, ``[B*K, obs_dim]``.
        automata: the counterfactual automaton state, ``[B*K, m]``.
        actions: the action taken, ``[B*K]``.
        behaviour_log_probs: its log-probability under the head that took it, ``[B*K]``.
        targets: the one-step targets ``y``, ``[B*K]``.
        mask: False where ``k`` is the step's actual state, ``[B*K]``.
    """

    obs: torch.Tensor
    automata: torch.Tensor
    actions: torch.Tensor
    behaviour_log_probs: torch.Tensor
    targets: torch.Tensor
    mask: torch.Tensor

    def select(self, steps: torch.Tensor, k: int) -> CounterfactualBatch:
        """The rows of the steps ``steps`` (indices into the ``B`` steps), all ``K`` states."""
        rows = (steps.unsqueeze(1) * k + torch.arange(k)).reshape(-1)
        return CounterfactualBatch(*(x[rows] for x in self))


class CounterfactualCritic:
    """Counterfactual value targets (see the module docstring).

    Args:
        table: the counterfactual transitions of the goals' product.
        gamma: the discount.
        potential: the agent's shaping, if any.
        columns: ``columns() -> int64 [num_envs]``, the letter column of each
            sub-environment's last step (e.g. ``wrapper.last_columns``); None when the
            rollouts are made elsewhere.

    Example:
        >>> from ldlf import automata
        >>> p = GoalProduct([automata.compile("F(a & X F b)")], [1.0])
        >>> CounterfactualCritic(Counterfactual(p), 0.9, None).states.tolist()
        [[0], [1]]
    """

    def __init__(
        self,
        table: Counterfactual,
        gamma: float,
        potential: Potential | None,
        columns: Callable[[], np.ndarray] | None = None,
    ) -> None:
        """Keep the acting states in which the automata have not ended the episode."""
        self.table, self.gamma, self.potential = table, float(gamma), potential
        self._columns = columns
        product = table.product
        keep = [int(j) for j in table.acting if not product.done(product.states(int(j)))]
        #: which of ``table.acting`` learn (positions), and their joint ids
        self._pick = np.array(
            [i for i, j in enumerate(table.acting.tolist()) if j in set(keep)], dtype=np.int64
        )
        self.joint = np.asarray(keep, dtype=np.int64)
        #: the automaton states ``[K, m]`` whose critics learn counterfactually
        self.states = torch.tensor(table.automata[self.joint], dtype=torch.long)
        self._automata = torch.tensor(table.automata, dtype=torch.long)

    @classmethod
    def of_env(cls, envs: Any, gamma: float, potential: Potential | None) -> CounterfactualCritic:
        """The critic of a :class:`~ldlf.rl.vector_wrapper.VectorTemporalGoalWrapper`.

        Raises:
            ConfigError: another kind of vector environment.
        """
        if not isinstance(getattr(envs, "product", None), GoalProduct) or not hasattr(
            envs, "last_columns"
        ):
            raise ConfigError(
                "expected a VectorTemporalGoalWrapper for counterfactual critics (the batched "
                f"vector env), actually: {type(envs).__name__}"
            )
        return cls(Counterfactual.for_wrapper(envs), gamma, potential, lambda: envs.last_columns)

    def letters(self) -> np.ndarray:
        """Each sub-environment's letter column of its last step."""
        if self._columns is None:
            raise ConfigError("expected a columns() source to read the letters of a step")
        return np.asarray(self._columns(), dtype=np.int64)

    def transitions(self, columns: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """For letter columns ``[B]``: successors ``[B, K, m]``, goal rewards, ends ``[B, K]``."""
        exp = self.table.experience(columns.numpy())
        nxt = exp.next_states[:, self._pick]
        return (
            self._automata[torch.from_numpy(nxt)],
            torch.from_numpy(exp.rewards[:, self._pick]).float(),
            torch.from_numpy(exp.terminated[:, self._pick]),
        )

    def batch(self, network: ActorCritic, rollout: Rollout) -> CounterfactualBatch:
        """The counterfactual targets of the valid steps of ``rollout`` (no gradient)."""
        if rollout.letters is None:
            raise ConfigError("expected a rollout collected with counterfactual letters")
        valid = rollout.valid.reshape(-1)
        d, m = rollout.obs.shape[-1], rollout.automata.shape[-1]
        x = rollout.obs.reshape(-1, d)[valid]
        x2 = rollout.next_obs.reshape(-1, d)[valid]
        q = rollout.automata.reshape(-1, m)[valid]
        q2 = rollout.next_automata.reshape(-1, m)[valid]
        letters = rollout.letters.reshape(-1)[valid]
        base = rollout.base_rewards.reshape(-1)[valid]
        # the base environment's own termination: terminated, but not by the automata
        product = self.table.product
        actual_end = torch.tensor([product.done(tuple(s)) for s in q2.tolist()], dtype=torch.bool)
        base_end = rollout.terminated.reshape(-1)[valid] & ~actual_end
        B, K = x.shape[0], self.states.shape[0]
        nxt, paid, done = self.transitions(letters)  # [B, K, m], [B, K], [B, K]
        ends = done | base_end.unsqueeze(1)
        qk = self.states.unsqueeze(0).expand(B, K, m)
        reward = base.unsqueeze(1) + paid
        if self.potential is not None:
            shaped = self.potential.shaping(
                qk.reshape(-1, m), nxt.reshape(-1, m), ends.reshape(-1), self.gamma
            )
            reward = reward + shaped.reshape(B, K)
        with torch.no_grad():
            v2 = network.get_value(x2.repeat_interleave(K, dim=0), nxt.reshape(-1, m)).reshape(B, K)
        targets = reward + self.gamma * (~ends).float() * v2
        mask = ~(qk == q.unsqueeze(1)).all(dim=2)
        actions = rollout.actions.reshape(-1)[valid]
        logp = rollout.log_probs.reshape(-1)[valid]
        return CounterfactualBatch(
            x.repeat_interleave(K, dim=0),
            qk.reshape(-1, m),
            actions.repeat_interleave(K),
            logp.repeat_interleave(K),
            targets.reshape(-1),
            mask.reshape(-1),
        )

    @staticmethod
    def loss(network: ActorCritic, batch: CounterfactualBatch) -> torch.Tensor:
        """The importance-weighted mean squared error of the critics on ``batch``."""
        _, logp, _, value = network.get_action_and_value(batch.obs, batch.automata, batch.actions)
        rho = torch.exp(logp.detach() - batch.behaviour_log_probs).clamp(max=1.0)
        w = rho * batch.mask.float()
        n = batch.mask.sum().clamp(min=1)
        return (w * (value - batch.targets) ** 2).sum() / n
