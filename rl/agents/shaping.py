"""Reward shaping from the goal automata (optional, off by default): two kinds.

The goal DFAs say how far the trace is from satisfying each goal: ``d_i(q)``, the least
number of letters that lead goal ``i``'s DFA from ``q`` to an accepting state (none from a
rejecting sink), found by a backward breadth-first search over ``dfa.successors``.  With
``D_i`` the largest finite distance of DFA ``i`` and ``d_i = D_i + 1`` where acceptance is
unreachable, the *progress* of a joint state is

    ``Φ(q_1..q_m) = scale · Σ_i r_i · (1 - d_i(q_i) / (D_i + 1))``

(``r_i`` in accepting states, 0 in sinks).  :class:`AutomatonPotential` turns it into an
extra reward of each step ``q → q'`` in one of two ways (``kind``):

* ``"potential"`` -- ``γ Φ(q') - Φ(q)``, with ``Φ(q') = 0`` after a terminal step: shaping
  by a potential (Ng, Harada & Russell 1999; automaton distances as in Camacho et al. 2019),
  which leaves the optimal policies unchanged.  Zero at termination is what the invariance
  needs in episodic tasks (Grzes 2017): with a discount, any other terminal value rewards or
  punishes the episode's length.  The price: an episode that made progress and then ends in
  a sink pays ``-Φ(q)`` on that step -- the shaping takes back what it paid, so under a
  near-random policy (which mostly ends in the sink) progress is worth nothing on balance,
  while never finishing (truncation, bootstrapped) costs nothing.
* ``"progress"`` -- ``scale · Σ_i r_i · max(0, d_i(q) - d_i(q')) / (D_i + 1)`` for steps that
  bring goal ``i`` closer to acceptance, 0 for every other step (entering a sink included):
  each stage of progress is paid once when it is entered and never taken back.  Not
  potential-based, so no invariance is claimed; the total it pays is bounded where distances
  only decrease until acceptance or a sink (the Sapientino order goals: at most
  ``scale · r``, and every success collects all of it); on automata with cycles that
  increase the distance again without a sink, a policy could collect it repeatedly.

The episode returns reported by the agents stay the environment's.

Example:
    >>> from ldlf import automata
    >>> from ldlf.rl.envs import order_formula
    >>> phi = AutomatonPotential([automata.compile(order_formula(["red", "green"]))], [1.0])
    >>> phi.distances[0].tolist(), [round(x, 3) for x in phi.table[0].tolist()]
    ([2, 1, -1, 0], [0.333, 0.667, 0.0, 1.0])
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np
import torch

from ldlf.automata import DFA
from ldlf.errors import ConfigError
from ldlf.rl.agents.config import SHAPING_KINDS

__all__ = ["AutomatonPotential", "acceptance_distances", "SHAPING_KINDS"]


def acceptance_distances(dfa: DFA) -> np.ndarray:
    """Per state, the least number of letters to an accepting state (-1: unreachable).

    Example:
        >>> from ldlf import automata
        >>> acceptance_distances(automata.compile("F(a & X F b)")).tolist()
        [2, 1, 0]
    """
    preds: list[set[int]] = [set() for _ in dfa.states]
    for q in dfa.states:
        for q2 in dfa.successors(q):
            preds[q2].add(q)
    dist = np.full(dfa.num_states, -1, dtype=np.int64)
    todo = deque(sorted(dfa.accepting))
    for q in todo:
        dist[q] = 0
    while todo:
        q = todo.popleft()
        for p in sorted(preds[q]):
            if dist[p] < 0:
                dist[p] = dist[q] + 1
                todo.append(p)
    return dist


class AutomatonPotential:
    """The shaping of the module docstring, evaluated on batches of automaton states.

    Args:
        dfas: one DFA per goal (e.g. ``wrapper.dfas``).
        rewards: the goals' rewards ``r_i``.
        scale: a factor on the whole shaping.
        kind: ``"potential"`` or ``"progress"`` (see the module docstring).
    """

    def __init__(
        self,
        dfas: Sequence[DFA],
        rewards: Sequence[float],
        scale: float = 1.0,
        kind: str = "potential",
    ) -> None:
        """Compute the per-goal progress tables."""
        if len(dfas) != len(rewards) or not dfas:
            raise ConfigError(
                f"expected one reward per DFA, at least one DFA, actually: "
                f"{len(dfas)} DFAs and {len(rewards)} rewards"
            )
        if kind not in SHAPING_KINDS:
            raise ConfigError(f"expected kind in {SHAPING_KINDS}, actually: {kind!r}")
        self.kind = kind
        self.distances = [acceptance_distances(d) for d in dfas]
        #: per goal, Φ_i of each DFA state
        self.table: list[torch.Tensor] = []
        for dist, r in zip(self.distances, rewards, strict=True):
            far = int(dist.max()) + 1 if (dist >= 0).any() else 1
            d = np.where(dist >= 0, dist, far).astype(np.float64)
            self.table.append(torch.tensor(scale * float(r) * (1.0 - d / far), dtype=torch.float32))
        self._sink = [torch.from_numpy(dist < 0) for dist in self.distances]

    def __call__(self, automata: torch.Tensor) -> torch.Tensor:
        """``Φ`` of each row of ``automata`` ``[B, m]``: a ``[B]`` float tensor."""
        a = automata.long()
        out = torch.zeros(a.shape[0])
        for i, t in enumerate(self.table):
            out += t[a[:, i]]
        return out

    def shaping(
        self, q: torch.Tensor, q_next: torch.Tensor, terminated: torch.Tensor, gamma: float
    ) -> torch.Tensor:
        """The extra reward of each step ``q [B, m] -> q_next [B, m]`` (``[B]``).

        Args:
            q: the automaton states before the steps.
            q_next: the automaton states after the steps.
            terminated: the step ended its episode in a terminal state (``[B]`` bool).
            gamma: the discount.
        """
        if self.kind == "potential":
            phi_next = torch.where(terminated, torch.zeros(()), self(q_next))
            return gamma * phi_next - self(q)
        a, b = q.long(), q_next.long()
        out = torch.zeros(a.shape[0])
        for i, t in enumerate(self.table):
            gain = t[b[:, i]] - t[a[:, i]]
            out += torch.where(self._sink[i][b[:, i]], torch.zeros(()), gain.clamp(min=0.0))
        return out
