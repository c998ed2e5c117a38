"""Potential-based reward shaping from the goal automata (optional, off by default).

The goal DFAs say how far the trace is from satisfying each goal: ``d_i(q)``, the least
number of letters that lead goal ``i``'s DFA from ``q`` to an accepting state (none from a
rejecting sink).  The potential of a joint automaton state is

    ``Φ(q_1..q_m) = scale · Σ_i r_i · (1 - d_i(q_i) / (D_i + 1))``,

with ``D_i`` the largest finite distance of DFA ``i`` and ``d_i = D_i + 1`` (potential 0)
where acceptance is unreachable: ``r_i`` in accepting states, 0 in sinks.  A2C then learns
from ``r + γ Φ(q') - Φ(q)`` (``Φ(q') = 0`` after a terminal step), which by Ng, Harada and
Russell (1999) leaves the optimal policies unchanged while paying for progress along the
automaton at once (the automaton-distance shaping of Camacho et al., 2019).  The episode
returns reported by the agent stay the environment's.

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

__all__ = ["AutomatonPotential", "acceptance_distances"]


def acceptance_distances(dfa: DFA) -> np.ndarray:
    """Per state, the least number of letters to an accepting state (-1: unreachable).

    Example:
        >>> from ldlf import automata
        >>> acceptance_distances(automata.compile("F(a & X F b)")).tolist()
        [2, 1, 0]
    """
    preds: list[set[int]] = [set() for _ in dfa.states]
    for q in dfa.states:
        for _, q2 in dfa.transitions(q):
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
    """``Φ`` of the module docstring, evaluated on batches of automaton states.

    Args:
        dfas: one DFA per goal (e.g. ``wrapper.dfas``).
        rewards: the goals' rewards ``r_i``.
        scale: a factor on the whole potential.
    """

    def __init__(self, dfas: Sequence[DFA], rewards: Sequence[float], scale: float = 1.0) -> None:
        """Compute the per-goal potential tables."""
        if len(dfas) != len(rewards) or not dfas:
            raise ValueError(
                f"expected one reward per DFA, at least one DFA, actually: "
                f"{len(dfas)} DFAs and {len(rewards)} rewards"
            )
        self.distances = [acceptance_distances(d) for d in dfas]
        self.table: list[torch.Tensor] = []
        for dist, r in zip(self.distances, rewards, strict=True):
            far = int(dist.max()) + 1 if (dist >= 0).any() else 1
            d = np.where(dist >= 0, dist, far).astype(np.float64)
            self.table.append(torch.tensor(scale * float(r) * (1.0 - d / far), dtype=torch.float32))

    def __call__(self, automata: torch.Tensor) -> torch.Tensor:
        """``Φ`` of each row of ``automata`` ``[B, m]``: a ``[B]`` float tensor."""
        a = automata.long()
        out = torch.zeros(a.shape[0])
        for i, t in enumerate(self.table):
            out += t[a[:, i]]
        return out
