"""Options derived from the goal automaton: one per edge between distinct automaton states.

This is the option set of hierarchical reward-machine learning (HRM, Toro Icarte et al.,
"Reward Machines", JAIR 2022, Sec. 5.2), built from compiled LTLf/LDLf goals instead of a
hand-written machine.  The product MDP of :class:`~ldlf.rl.wrapper.TemporalGoalWrapper` has
states ``(s, q)``: an environment state and the joint state ``q`` of the goal automata.  For
every joint state ``q`` an agent can act in and every ``q' != q`` that some letter leads
to, the option ``q -> q'`` has

* initiation set: the product states whose automaton state is ``q``;
* subgoal: the letters of the edge's guard (those that move ``q`` to ``q'``); entering one
  pays the option the pseudo-reward ``success_reward``;
* termination: on *any* change of the automaton state (success, or another edge taken:
  pseudo-reward ``failure_reward``) and at the end of the episode.

An option's subgoal is a property of the letter only, so one environment transition
``(s, a, s', letter)`` tells every option what its pseudo-reward and termination would have
been (:func:`option_outcomes`), whatever automaton state the agent was really in: the
options are learned off-policy from all experience (:mod:`ldlf.rl.agents.hrm`).

The joint states and their transitions on every letter column are those of
:class:`ldlf.rl.counterfactual.Counterfactual` (the wrappers' own product, same rules), so
joint ids and letter columns here are its ids and columns.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ldlf.rl.counterfactual import Counterfactual

__all__ = ["AutomatonOption", "OptionOutcomes", "automaton_options", "option_outcomes"]


@dataclass(frozen=True)
class AutomatonOption:
    """The option of one automaton edge ``source -> target`` (joint ids, ``source != target``).

    Attributes:
        index: position in the option set.
        source: the joint state where it may start.
        target: the joint state that is its subgoal.
        guard: the letters of the edge, as a formula (for one goal, the DFA's guard text;
            for several, the letters listed).
        name: ``"q<source>-><target>"`` in the goals' own DFA state numbers (for several
            goals, tuples: ``"q(0,0)->(1,0)"``); the joint ids are the product's.
    """

    index: int
    source: int
    target: int
    guard: str
    name: str


def _state_text(cf: Counterfactual, joint: int) -> str:
    states = cf.automata[joint].tolist()
    return str(states[0]) if len(states) == 1 else "(" + ",".join(map(str, states)) + ")"


def _guard_text(cf: Counterfactual, source: int, target: int) -> str:
    dfas = cf.product.dfas
    if len(dfas) == 1:
        (q,), (q2,) = cf.automata[source].tolist(), cf.automata[target].tolist()
        parts = [g for g, t in dfas[0].transitions(q) if t == q2]
        if len(parts) == 1:
            return parts[0]
        return " | ".join(f"({g})" if " | " in g else g for g in parts)
    atoms = cf.product.atoms
    letters = []
    for c in np.flatnonzero(cf.next[source] == target).tolist():
        mask = cf.letters[c]
        letters.append("{" + ", ".join(a for i, a in enumerate(atoms) if mask >> i & 1) + "}")
    return "letters " + " ".join(dict.fromkeys(letters))


def automaton_options(cf: Counterfactual) -> tuple[AutomatonOption, ...]:
    """One option per edge ``q -> q'`` (``q' != q``) out of every acting joint state.

    Ordered by source, then target (by their DFA states).

    Example:
        >>> from ldlf import automata
        >>> from ldlf.rl.product import GoalProduct
        >>> cf = Counterfactual(GoalProduct([automata.compile("F(a & X F b)")], [1.0]))
        >>> [(o.name, o.guard) for o in automaton_options(cf)]
        [('q0->1', 'a'), ('q1->2', 'b')]
    """
    out: list[AutomatonOption] = []

    def key(j: int) -> tuple[int, ...]:
        return tuple(cf.automata[j].tolist())

    for q in sorted(cf.acting.tolist(), key=key):
        for q2 in sorted(set(cf.next[q].tolist()) - {q}, key=key):
            name = f"q{_state_text(cf, q)}->{_state_text(cf, q2)}"
            out.append(AutomatonOption(len(out), q, q2, _guard_text(cf, q, q2), name))
    return tuple(out)


@dataclass(frozen=True, eq=False)
class OptionOutcomes:
    """What a batch of letters means to every option (arrays ``[B, num_options]``).

    Attributes:
        pseudo_reward: ``success_reward`` where the letter is the option's subgoal,
            ``failure_reward`` where it moves the option's source state elsewhere,
            ``step_reward`` otherwise.
        success: the letter moves the option's source to its target.
        terminate: the letter moves the option's source state (to any other state).
    """

    pseudo_reward: np.ndarray
    success: np.ndarray
    terminate: np.ndarray


def option_outcomes(
    cf: Counterfactual,
    options: Sequence[AutomatonOption],
    columns: np.ndarray,
    *,
    success_reward: float = 1.0,
    failure_reward: float = 0.0,
    step_reward: float = 0.0,
) -> OptionOutcomes:
    """Pseudo-rewards and terminations of every option for a batch of letter columns ``[B]``.

    Example:
        >>> from ldlf import automata
        >>> from ldlf.rl.product import GoalProduct
        >>> cf = Counterfactual(GoalProduct([automata.compile("F(a & X F b)")], [1.0]))
        >>> cf.letters                       # columns: {}, {a}, {b}, {a, b}
        (0, 1, 2, 3)
        >>> out = option_outcomes(cf, automaton_options(cf), np.array([0, 1, 2]))
        >>> out.pseudo_reward.tolist(), out.terminate.tolist()
        ([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [[False, False], [True, False], [False, True]])
    """
    source = np.array([o.source for o in options], dtype=np.int64)
    target = np.array([o.target for o in options], dtype=np.int64)
    c = np.asarray(columns, dtype=np.int64).reshape(-1, 1)
    nxt = cf.next[source[None, :], c]  # [B, O]
    success = nxt == target[None, :]
    terminate = nxt != source[None, :]
    reward = np.where(success, success_reward, np.where(terminate, failure_reward, step_reward))
    return OptionOutcomes(reward, success, terminate)
