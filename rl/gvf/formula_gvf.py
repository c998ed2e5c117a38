"""Temporal formulas as GVF questions: "will phi be satisfied, and how soon?".

A compiled formula (:func:`ldlf.automata.compile`) turns the environment into the product
with its DFA: state ``(s, q)``, and on each step the DFA reads the letter the labeler
gives (as :class:`~ldlf.rl.TemporalGoalWrapper` does: once on reset, then after every
step).  Over the product, satisfying ``phi`` is a GVF:

* cumulant ``gamma`` on *entering* an accepting DFA state (so that satisfaction after ``T``
  steps is worth ``gamma^T``; an episode whose reset letter satisfies the formula has
  ``T = 0``, see :func:`answer`);
* continuation 0 on acceptance (the question is answered) or in a rejecting sink (it never
  will be), and at terminal environment states; otherwise ``gamma``.

With ``gamma = 1`` the answer is the probability of ever satisfying ``phi`` under the target
policy; with ``gamma < 1`` it is ``E[gamma^T]`` for the satisfaction time ``T`` (0 if never),
the discounted time.  Every formula asks both (:data:`QUESTIONS`).

:class:`FormulaHorde` learns all of a spec file's formulas at once, off-policy, from one
behaviour stream of (state, action, letter, next state).  Each transition updates *every*
DFA state of every formula (the letter decides the DFA successor whatever state it was in,
so the product transition of each ``(s, q)`` is known), reweighted by the importance ratio
``pi(a | s, q) / b(a | s)``.  :func:`exact_formula_values` solves the same questions on a
known finite MDP.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ldlf import Formula, load_spec
from ldlf.automata import compile as compile_formula
from ldlf.automata.dfa import DFA
from ldlf.errors import ConfigError
from ldlf.rl.envs.grid import GridLayout
from ldlf.rl.gvf.gvf import GVF, gvf_values

__all__ = [
    "QUESTIONS",
    "answer",
    "FormulaQuestion",
    "FormulaHorde",
    "exact_formula_values",
    "formula_product_gvf",
    "grid_labels",
    "spec_questions",
]

#: the two questions asked of every formula: probability (gamma 1) and discounted time
QUESTIONS = ("probability", "discounted time")

Letter = frozenset[str]


@dataclass(frozen=True, eq=False)
class FormulaQuestion:
    """A named formula's DFA with the masks the questions need.

    Attributes:
        name: The formula's name (from the spec file).
        dfa: Its minimal DFA.
        accepting: ``[Q]`` mask of accepting states.
        decided: ``[Q]`` mask of accepting states and rejecting sinks (continuation 0).
    """

    name: str
    dfa: DFA
    accepting: np.ndarray
    decided: np.ndarray

    @classmethod
    def of(cls, name: str, formula: str | Formula | DFA) -> FormulaQuestion:
        """Compiles ``formula`` (text, a formula, or a DFA already compiled)."""
        dfa = formula if isinstance(formula, DFA) else compile_formula(formula)
        accepting = np.zeros(dfa.num_states, dtype=bool)
        accepting[list(dfa.accepting)] = True
        decided = accepting.copy()
        decided[list(dfa.sinks)] = True
        for mask in (accepting, decided):
            mask.setflags(write=False)
        return cls(name, dfa, accepting, decided)

    @property
    def num_states(self) -> int:
        """Number of DFA states ``Q``."""
        return self.dfa.num_states

    def successors(self, letter: Iterable[str]) -> np.ndarray:
        """``[Q]``: the DFA state each state moves to on ``letter``."""
        mask = self.dfa.letter_mask(letter)
        return np.array([self.dfa.step_mask(q, mask) for q in self.dfa.states], dtype=np.int64)

    def start(self, letter: Iterable[str]) -> int:
        """The DFA state after reading the reset letter."""
        return self.dfa.step(self.dfa.initial, letter)


def spec_questions(path: str | Path) -> list[FormulaQuestion]:
    """One question per formula of a spec file (rewards are ignored).

    Raises:
        SpecError: The file does not parse (with file, line and column).
    """
    return [FormulaQuestion.of(spec.name, spec.formula) for spec in load_spec(path)]


def grid_labels(layout: GridLayout) -> list[Letter]:
    """Atoms true in each cell of a room map: ``roomI``, ``hallJ`` / ``hallway``, ``cell_X_Y``.

    Rooms and hallways are numbered as :meth:`GridLayout.rooms` and
    :meth:`GridLayout.hallways` list them.
    """
    labels: list[set[str]] = [
        {f"cell_{x}_{y}"} for x, y in (layout.cells[s] for s in range(layout.num_states))
    ]
    for i, room in enumerate(layout.rooms()):
        for s in room:
            labels[s].add(f"room{i}")
    for j, s in enumerate(layout.hallways()):
        labels[s] |= {f"hall{j}", "hallway"}
    return [frozenset(x) for x in labels]


def _product_policy(policy: np.ndarray, num_states: int, num_q: int) -> np.ndarray:
    pi = np.asarray(policy, dtype=float)
    if pi.ndim == 2 and pi.shape[0] == num_states:
        pi = np.broadcast_to(pi[:, None, :], (num_states, num_q, pi.shape[1]))
    if pi.ndim != 3 or pi.shape[:2] != (num_states, num_q):
        raise ConfigError(
            f"expected a target policy of shape ({num_states}, A) or ({num_states}, {num_q}, A), "
            f"actually: {pi.shape}"
        )
    return pi


def formula_product_gvf(
    transitions: np.ndarray,
    labels: Sequence[Iterable[str]],
    question: FormulaQuestion,
    policy: np.ndarray,
    gamma: float,
    terminal: np.ndarray | None = None,
) -> tuple[np.ndarray, GVF]:
    """The product MDP and the satisfaction GVF over it, for state labels.

    Product state ``(s, q)`` is numbered ``s * Q + q``; the DFA reads ``labels[s']`` on
    arrival in ``s'``.

    Args:
        transitions: ``P[S, A, S]`` of the environment.
        labels: The letter true in each state.
        question: The formula.
        policy: Target policy ``[S, A]`` or ``[S, Q, A]``.
        gamma: Continuation while undecided (1 for the probability).
        terminal: Terminal environment states (continuation 0).

    Returns:
        ``(P_product[SQ, A, SQ], gvf)``.
    """
    p = np.asarray(transitions, dtype=float)
    s_count, a_count, _ = p.shape
    if len(labels) != s_count:
        raise ConfigError(f"expected {s_count} labels, actually: {len(labels)}")
    if not 0.0 <= gamma <= 1.0:
        raise ConfigError(f"expected gamma in [0, 1], actually: {gamma}")
    nq = question.num_states
    step = np.stack([question.successors(letter) for letter in labels])  # [S, Q]
    n = s_count * nq
    blocks = np.zeros((s_count, nq, a_count, s_count, nq))
    s_idx, q_idx, a_idx, t_idx = np.indices((s_count, nq, a_count, s_count))
    blocks[s_idx, q_idx, a_idx, t_idx, step[t_idx, q_idx]] = p[s_idx, a_idx, t_idx]
    prod = blocks.reshape(n, a_count, n)
    live = np.ones(s_count) if terminal is None else 1.0 - np.asarray(terminal, dtype=float)
    undecided = ~question.decided
    # cumulant: gamma on entering acceptance from an undecided state
    entering = gamma * (question.accepting[None, :] & undecided[:, None])  # [q, q']
    cumulant = np.broadcast_to(
        entering[None, :, None, None, :], (s_count, nq, a_count, s_count, nq)
    ).reshape(n, a_count, n)
    continuation = (gamma * live[:, None] * undecided[None, :]).reshape(n)
    pi = _product_policy(policy, s_count, nq).reshape(n, a_count)
    return prod, GVF(pi, cumulant.astype(float), continuation, name=question.name)


def exact_formula_values(
    transitions: np.ndarray,
    labels: Sequence[Iterable[str]],
    question: FormulaQuestion,
    policy: np.ndarray,
    gamma: float,
    terminal: np.ndarray | None = None,
) -> np.ndarray:
    """The exact answer ``v[S, Q]`` (0 where the DFA state is decided).

    See :func:`formula_product_gvf` for the arguments; :func:`answer` reads the value of
    an episode's start.
    """
    prod, gvf = formula_product_gvf(transitions, labels, question, policy, gamma, terminal)
    return gvf_values(prod, gvf).reshape(len(labels), question.num_states)


def answer(
    question: FormulaQuestion, values: np.ndarray, state: int, letter: Iterable[str]
) -> float:
    """The answer at an episode's start: 1 if the reset letter already satisfies the formula."""
    q = question.start(letter)
    return 1.0 if question.accepting[q] else float(values[state, q])


class FormulaHorde:
    """Learns both questions of every formula off-policy from one behaviour stream (tabular).

    Args:
        questions: The formulas (e.g. :func:`spec_questions`).
        num_states: Environment states ``S``.
        num_actions: Actions ``A``.
        policies: Target policy per formula name, ``[S, A]`` or ``[S, Q, A]``; formulas not
            named use ``default_policy``.
        default_policy: Target policy of the other formulas (uniform if None).
        gamma: Continuation of the discounted-time question.
        step_size: Constant step size ``alpha`` (the step is ``min(1, alpha rho)``), or None
            for ``min(1, rho / C^exponent)`` with ``C`` the sum of the ratios seen in
            ``(s, q)`` (a weighted-importance-sampling schedule).
        exponent: Exponent of that schedule, in (0.5, 1].
        trace_decay: ``lambda``; above 0, eligibility traces follow every counterfactual
            product trajectory (one per current DFA state; trajectories that reach the same
            DFA state merge), decaying by ``continuation * lambda * min(1, rho)`` while each
            TD error keeps its full ratio ``rho`` (V-trace's truncation of the traces, which
            leaves the fixed point at the target policy's values).  The step size is then
            ``step_size`` or ``1 / n(s, q)^exponent`` with ``n`` the visits; call
            :meth:`start` when the behaviour stream restarts.
    """

    def __init__(
        self,
        questions: Sequence[FormulaQuestion],
        num_states: int,
        num_actions: int,
        *,
        policies: dict[str, np.ndarray] | None = None,
        default_policy: np.ndarray | None = None,
        gamma: float = 0.95,
        step_size: float | None = None,
        exponent: float = 0.8,
        trace_decay: float = 0.0,
    ) -> None:
        if not questions:
            raise ConfigError("expected at least one formula, actually: none")
        names = [q.name for q in questions]
        unknown = sorted(set(policies or {}) - set(names))
        if unknown:
            raise ConfigError(f"expected policies for the formulas {names}, actually: {unknown}")
        if not 0.0 <= gamma < 1.0:
            raise ConfigError(f"expected gamma in [0, 1), actually: {gamma}")
        uniform = np.full((num_states, num_actions), 1.0 / num_actions)
        base = uniform if default_policy is None else default_policy
        self.questions = tuple(questions)
        self.gammas = np.array([1.0, float(gamma)])
        self.num_states, self.num_actions = int(num_states), int(num_actions)
        self.policies = [
            _product_policy((policies or {}).get(q.name, base), num_states, q.num_states)
            for q in questions
        ]
        self.values = [np.zeros((2, num_states, q.num_states)) for q in questions]
        if step_size is not None and not 0.0 < step_size <= 1.0:
            raise ConfigError(f"expected step_size in (0, 1], actually: {step_size}")
        if not 0.5 < exponent <= 1.0:
            raise ConfigError(f"expected exponent in (0.5, 1], actually: {exponent}")
        self.step_size, self.exponent = step_size, float(exponent)
        if not 0.0 <= trace_decay <= 1.0:
            raise ConfigError(f"expected trace_decay in [0, 1], actually: {trace_decay}")
        self.trace_decay = float(trace_decay)
        self.weights = [np.zeros((num_states, q.num_states)) for q in questions]
        # traces[i][k, q, s, x]: the trajectory now in DFA state q, its trace on (s, x)
        self.traces = [
            np.zeros((2, q.num_states, num_states, q.num_states)) if trace_decay > 0 else None
            for q in questions
        ]
        self._memo: list[dict[Letter, np.ndarray]] = [{} for _ in questions]
        self.updates = 0

    def start(self) -> None:
        """Clears the eligibility traces (the next transition does not follow the last)."""
        for trace in self.traces:
            if trace is not None:
                trace[:] = 0.0

    def _successors(self, i: int, letter: Letter) -> np.ndarray:
        memo = self._memo[i]
        nxt = memo.get(letter)
        if nxt is None:
            nxt = memo[letter] = self.questions[i].successors(letter)
        return nxt

    def update(
        self,
        state: int,
        action: int,
        letter: Iterable[str],
        next_state: int,
        behaviour_probability: float,
        *,
        terminated: bool = False,
    ) -> None:
        """Learns from one behaviour transition, for every formula and every DFA state.

        Args:
            state: Environment state ``s``.
            action: The behaviour's action.
            letter: The labeler's letter after the step.
            next_state: Environment state ``s'``.
            behaviour_probability: ``b(action | s)`` (positive).
            terminated: Whether ``s'`` ends the episode (continuation 0).
        """
        if not behaviour_probability > 0.0:
            raise ConfigError(
                f"expected a positive behaviour probability, actually: {behaviour_probability}"
            )
        word = frozenset(letter)
        live = 0.0 if terminated else 1.0
        for i, question in enumerate(self.questions):
            nq = self._successors(i, word)
            rho = self.policies[i][state, :, action] / behaviour_probability  # [Q]
            v = self.values[i]
            cumulant = self.gammas[:, None] * question.accepting[nq][None, :]
            cont = self.gammas[:, None] * live * (~question.decided[nq])[None, :]
            target = cumulant + cont * v[:, next_state, nq]
            error = np.where(question.decided[None, :], 0.0, target - v[:, state, :])
            trace = self.traces[i]
            if trace is not None:
                self._trace_step(i, state, nq, rho, error, cont, trace)
                continue
            if self.step_size is None:
                weight = self.weights[i][state]
                weight += rho
                step = np.minimum(1.0, rho / np.maximum(weight, 1e-300) ** self.exponent)
            else:
                step = np.minimum(1.0, self.step_size * rho)
            v[:, state, :] += step[None, :] * error
        self.updates += 1

    def _trace_step(
        self,
        i: int,
        state: int,
        nq: np.ndarray,
        rho: np.ndarray,
        error: np.ndarray,
        cont: np.ndarray,
        trace: np.ndarray,
    ) -> None:
        open_ = np.flatnonzero(~self.questions[i].decided)
        trace[:, open_, state, open_] += 1.0  # every undecided DFA state is current in s
        weight = self.weights[i]
        weight[state, open_] += 1.0
        if self.step_size is None:
            alpha = 1.0 / np.maximum(weight, 1.0) ** self.exponent
        else:
            alpha = np.full(weight.shape, self.step_size)
        self.values[i] += alpha[None] * np.einsum("kq,kqsx->ksx", rho[None, :] * error, trace)
        decay = cont * (self.trace_decay * np.minimum(1.0, rho))[None, :]  # [2, Q]
        moved = np.zeros_like(trace)
        for q, target in enumerate(nq):  # trajectories reaching the same DFA state merge
            moved[:, target] += decay[:, q, None, None] * trace[:, q]
        trace[:] = moved

    def table(self, name: str) -> np.ndarray:
        """``[2, S, Q]``: the probability and discounted-time values of formula ``name``."""
        for question, values in zip(self.questions, self.values, strict=True):
            if question.name == name:
                return values
        raise ConfigError(f"expected one of {[q.name for q in self.questions]}, actually: {name!r}")

    def answers(self, state: int, letter: Iterable[str]) -> dict[str, tuple[float, float]]:
        """Every formula's ``(probability, discounted time)`` from an episode start."""
        out = {}
        for question, values in zip(self.questions, self.values, strict=True):
            out[question.name] = (
                answer(question, values[0], state, letter),
                answer(question, values[1], state, letter),
            )
        return out
