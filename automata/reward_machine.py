"""Reward machines as text, in the format of the reward-machine papers' code.

Toro Icarte et al. (ICML 2018, JAIR 2022) publish their learners (QRM, CRM, HRL) with reward
machines read from text files (github: RToroIcarte/reward_machines)::

    0                                          the initial state
    [2]                                        the terminal states
    (0,0,'!e&!n',ConstantRewardFunction(0))    (from, to, DNF over events, reward)
    (0,1,'e&!g&!n',ConstantRewardFunction(0))
    (1,2,'g&!n',ConstantRewardFunction(1))

A DNF is ``|`` of ``&`` of literals ``p`` / ``!p`` (or ``True``/``False``), without spaces or
parentheses.  Their loader skips the transitions leaving a terminal state; entering one ends
the episode; a letter no DNF of the state matches also ends it, with reward 0.

:func:`to_rm` writes a compiled goal in that form: one line per (state, successor) with the
edge's guard as a sum of prime implicants; reward ``r`` on every transition into an accepting
state (``reward_on="accepting"``, the wrapper's default: pays on every step where the goal
holds) or only on transitions from a non-accepting into an accepting state (``"enter"``); the
terminal states are the DFA's traps (nothing can change there any more).
:func:`read_rm` reads such text without ``eval`` into a :class:`RewardMachine` that steps
exactly like their loader's machine, which the tests use to check what we write.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from dataclasses import dataclass

from ldlf.automata.dfa import DFA
from ldlf.automata.reading import DEFAULT_MAX_STATES, Located
from ldlf.errors import AutomatonError, StateLimitError

__all__ = ["to_rm", "read_rm", "RewardMachine", "evaluate_dnf"]

_EVENT = re.compile(r"[A-Za-z0-9_]+\Z")
# ASCII only: Python's \d and int() take any script's digits, the reference loader does not
_NUMBER = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_LINE = re.compile(
    rf"\(\s*([0-9]+)\s*,\s*([0-9]+)\s*,\s*'([^']*)'\s*,\s*"
    rf"ConstantRewardFunction\(\s*({_NUMBER})\s*\)\s*\)\Z"
)
_TERMINAL = re.compile(r"\[\s*((?:[0-9]+\s*,\s*)*[0-9]+)?\s*,?\s*\]")
_LITERAL = r"!*[A-Za-z0-9_]+"
_DNF = re.compile(rf"{_LITERAL}(?:[&|]{_LITERAL})*\Z")


def _dnf(dfa: DFA, q: int, cubes: Iterable[frozenset[tuple[int, bool]]]) -> str:
    terms = []
    for c in cubes:
        if not c:
            return "True"
        terms.append("&".join(("" if pos else "!") + dfa.atoms[v] for v, pos in sorted(c)))
    return "|".join(terms) if terms else "False"


def _number(x: float) -> str:
    return "0" if x == 0 else repr(float(x))


def to_rm(dfa: DFA, reward: float = 1.0, *, reward_on: str = "accepting") -> str:
    """The reward machine of a goal DFA with reward ``reward``, as reward-machine text.

    Raises:
        AutomatonError: an atom name is not a plain event name (letters, digits, ``_``),
            or ``reward_on`` is neither ``"accepting"`` nor ``"enter"``.

    Example:
        >>> from ldlf import automata
        >>> print(automata.compile("F(a & X F b)").to_rm(1.0), end="")
        0 # initial state
        [2] # terminal states
        (0,0,'!a',ConstantRewardFunction(0))
        (0,1,'a',ConstantRewardFunction(0))
        (1,1,'!b',ConstantRewardFunction(0))
        (1,2,'b',ConstantRewardFunction(1.0))
    """
    if reward_on not in ("accepting", "enter"):
        raise AutomatonError(f"expected reward_on 'accepting' or 'enter', actually: {reward_on!r}")
    bad = [a for a in dfa.atoms if not _EVENT.match(a) or a in ("True", "False")]
    if bad:
        raise AutomatonError(
            f"expected atom names usable as reward-machine events (letters, digits, _), "
            f"actually: {bad}"
        )
    terminal = [q for q in dfa.states if dfa.is_trap(q)]
    lines = [
        f"{dfa.initial} # initial state",
        f"[{', '.join(map(str, terminal))}] # terminal states",
    ]
    for q in dfa.states:
        if q in terminal:
            continue
        for t, primes in dfa.guard_cubes(q):
            pays = t in dfa.accepting and (reward_on == "accepting" or q not in dfa.accepting)
            r = _number(reward if pays else 0.0)
            lines.append(f"({q},{t},'{_dnf(dfa, q, primes)}',ConstantRewardFunction({r}))")
    return "\n".join(lines) + "\n"


def evaluate_dnf(dnf: str, letter: Iterable[str]) -> bool:
    """Whether a letter (the set of true events) satisfies a reward-machine DNF.

    Example:
        >>> evaluate_dnf("a&!b|c", {"a"}), evaluate_dnf("!!a", set())
        (True, False)
    """
    true = set(letter)

    def literal(lit: str) -> bool:
        name = lit.lstrip("!")  # any number of negations, without recursion
        value = name == "True" if name in ("True", "False") else name in true
        return value != ((len(lit) - len(name)) % 2 == 1)

    return any(all(literal(x) for x in term.split("&")) for term in dnf.split("|"))


@dataclass(frozen=True)
class RewardMachine:
    """A reward machine read from text: ``step`` follows the reference loader's rules."""

    initial: int
    terminal: frozenset[int]
    transitions: tuple[tuple[int, int, str, float], ...]

    def step(self, u: int, letter: Iterable[str]) -> tuple[int, float, bool]:
        """``(next state, reward, done)`` on a letter; -1 is the machine's terminal state."""
        letter = set(letter)
        for u1, u2, dnf, r in self.transitions:
            if u1 == u and evaluate_dnf(dnf, letter):
                return (-1, r, True) if u2 in self.terminal else (u2, r, False)
        return -1, 0.0, True

    @property
    def states(self) -> frozenset[int]:
        """The states named by the transitions."""
        return frozenset(x for u1, u2, _, _ in self.transitions for x in (u1, u2))


def read_rm(
    text: str, *, filename: str | None = None, max_states: int = DEFAULT_MAX_STATES
) -> RewardMachine:
    r"""Read reward-machine text (without ``eval``).

    Args:
        text: the machine, in the format of the module docstring.
        filename: named in error messages (``FILE:LINE: ...``) when given.
        max_states: refuse a machine with more distinct states than this.

    Raises:
        AutomatonTextError: a line is not of the format (a state that is not a number of
            ASCII digits, a DNF that is not ``|`` of ``&`` of literals, a reward that is not
            a finite number); the message names the file and the line.
        StateLimitError: the machine names more than ``max_states`` states.

    Example:
        >>> rm = read_rm("0\n[1]\n(0,1,'a&!b',ConstantRewardFunction(2.5))\n")
        >>> rm.step(0, {"a"}), rm.step(0, {"b"})
        ((-1, 2.5, True), (-1, 0.0, True))
    """
    at = Located(filename)
    lines = [(i, ln.split("#", 1)[0].strip()) for i, ln in enumerate(text.splitlines(), 1)]
    lines = [(i, ln) for i, ln in lines if ln]
    if len(lines) < 2:
        raise at.error(
            "expected an initial state and a list of terminal states, actually: too few lines"
        )
    (i0, first), (i1, second) = lines[0], lines[1]
    initial = at.integer(first, "the initial state", i0, low=0)
    m = _TERMINAL.fullmatch(second)
    if m is None:
        raise at.error(f"expected the terminal states as [n, ...], actually: {_shown(second)}", i1)
    terminal = frozenset(
        at.integer(x, "a terminal state", i1, low=0) for x in re.findall(r"[0-9]+", second)
    )
    states = {initial, *terminal}
    out = []
    for i, ln in lines[2:]:
        t = _LINE.match(ln)
        if t is None:
            raise at.error(
                f"expected (from,to,'dnf',ConstantRewardFunction(r)), actually: {_shown(ln)}", i
            )
        u1 = at.integer(t[1], "a state", i, low=0)
        u2 = at.integer(t[2], "a state", i, low=0)
        dnf = t[3]
        if not _DNF.match(dnf):
            raise at.error(
                "expected a DNF of events ('|' of '&' of literals e or !e, or True/False), "
                f"actually: {_shown(dnf)}",
                i,
            )
        reward = float(t[4])
        if not math.isfinite(reward):
            raise at.error(f"expected a finite reward, actually: {t[4]}", i)
        states.update((u1, u2))
        if len(states) > max_states:
            where = f"{filename}:{i}: " if filename else ""
            raise StateLimitError(
                f"{where}expected at most {max_states} states, but the machine names more"
            )
        if u1 in terminal:  # as the reference loader: a terminal state has no transitions
            continue
        out.append((u1, u2, dnf, reward))
    return RewardMachine(initial, terminal, tuple(out))


def _shown(text: str) -> str:
    return repr(text if len(text) <= 80 else text[:80] + "…")
