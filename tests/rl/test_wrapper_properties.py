"""The wrapper agrees with the reference semantics (ldlf.evaluate) step by step.

On seeded random goals (a fixed pool and hypothesis-generated LTLf/LDLf formulas) and random
action sequences on a dense colour map, at every step:

* ``info["satisfied"][i]`` is ``evaluate(φ_i, trace)`` for the label trace ``s0..st``;
* the reward is the base reward plus ``Σ r_i`` over the goals the rule selects (every
  satisfied goal for ``reward_on="accepting"``, newly satisfied ones for ``"enter"``);
* the episode ends exactly when the termination rule says, decided by ``evaluate`` alone:
  a goal is *lost* when no extension of the trace satisfies it and *settled* (its DFA state
  a trap) when every extension gives it the same value, both checked on every extension
  shorter than the goal DFA's number of states (a residual language that is not empty, or
  not everything, has a witness that short);
* the automaton observation is the DFA run (``dfa.run``) on the same trace.
"""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import formulas

import ldlf
from ldlf.atoms import atoms as formula_atoms
from ldlf.rl import DFACache, FunctionLabeler, TemporalGoalWrapper, UnionLabeler
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler, order_formula, parse_map

DENSE = parse_map("r = red\ng = green\n---\nrgr\ng>g\nrgr\n", filename="<dense>")
ATOMS = ("down", "green", "red")
POOL = [
    order_formula(["red", "green"]),
    "G !red",
    "F green",
    "G(red -> X F green)",
    "red U green",
    "<true*; red; green>tt",
    "F(down & red)",
    "!F(green & X green)",
    "WX down",
    "last",
    "[true*](red -> <true>end)",
]
CACHE = DFACache()  # shared by the examples: compile each formula once


def labeler() -> UnionLabeler:
    """Beep colours, and ``down`` while the robot faces down (two-atom letters happen)."""
    return UnionLabeler(
        SapientinoLabeler(), FunctionLabeler(lambda obs, info: {"down"} if obs[3] > 0.5 else set())
    )


def small(f: ldlf.Formula) -> bool:
    return CACHE.dfa(f).num_states <= 5


goal_formulas = st.one_of(
    st.sampled_from(POOL).map(ldlf.parse),
    formulas(kind="mixed", atoms=ATOMS, max_leaves=4).filter(small),
)
goal_lists = st.lists(
    st.tuples(goal_formulas, st.sampled_from([1.0, -0.5, 2.0])), min_size=1, max_size=3
)
action_lists = st.lists(st.integers(0, 4), min_size=10, max_size=30)


def letters_over(names: frozenset[str]) -> list[set[str]]:
    names_list = sorted(names)
    return [
        set(c) for k in range(len(names_list) + 1) for c in itertools.combinations(names_list, k)
    ]


def lost(f: ldlf.Formula, trace: list[set[str]], bound: int) -> bool:
    """No extension of ``trace`` shorter than ``bound`` satisfies ``f`` (reference)."""
    alphabet = letters_over(formula_atoms(f))
    for k in range(bound):
        for ext in itertools.product(alphabet, repeat=k):
            if ldlf.evaluate(f, trace + list(ext)):
                return False
    return True


def settled(f: ldlf.Formula, trace: list[set[str]], bound: int) -> bool:
    """Every extension of ``trace`` shorter than ``bound`` gives ``f`` the same truth value
    (the residual language is empty or everything: the DFA state is a trap)."""
    alphabet = letters_over(formula_atoms(f))
    now = ldlf.evaluate(f, trace)
    for k in range(1, bound):
        for ext in itertools.product(alphabet, repeat=k):
            if ldlf.evaluate(f, trace + list(ext)) != now:
                return False
    return True


def expected_end(
    rule: str, fs: list[ldlf.Formula], sat: list[bool], trace: list[set[str]], bounds: list[int]
) -> bool:
    """The termination rule decided by the reference semantics alone."""
    if rule == "never":
        return False
    if rule == "sink":
        return any(not s and lost(f, trace, n) for f, s, n in zip(fs, sat, bounds, strict=True))
    if rule == "trap":
        return all(settled(f, trace, n) for f, n in zip(fs, bounds, strict=True))
    return all(s or lost(f, trace, n) for f, s, n in zip(fs, sat, bounds, strict=True))


def check_episode(
    goals: list[tuple[ldlf.Formula, float]], actions: list[int], reward_on: str, terminate_on: str
) -> None:
    env = TemporalGoalWrapper(
        SapientinoCase(DENSE),
        goals,
        labeler(),
        reward_on=reward_on,
        terminate_on=terminate_on,
        dfa_cache=CACHE,
    )
    lab = labeler()
    obs, info = env.reset(seed=0)
    trace = [lab(obs["obs"], info)]
    fs = [f for f, _ in goals]
    before = [ldlf.evaluate(f, trace) for f in fs]
    assert info["satisfied"].tolist() == before
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        trace.append(lab(obs["obs"], info))
        sat = [ldlf.evaluate(f, trace) for f in fs]
        assert info["satisfied"].tolist() == sat
        paying = (
            sat
            if reward_on == "accepting"
            else [s and not b for s, b in zip(sat, before, strict=True)]
        )
        per_goal = [r if p else 0.0 for (_, r), p in zip(goals, paying, strict=True)]
        assert info["goal_rewards"].tolist() == per_goal
        assert reward == pytest.approx(sum(per_goal))
        assert obs["automata"].tolist() == [d.run(trace)[-1] for d in env.dfas]
        assert not truncated
        bounds = [d.num_states for d in env.dfas]
        assert terminated == expected_end(terminate_on, fs, sat, trace, bounds)
        if terminated:
            break
        before = sat


@settings(max_examples=40)
@given(goal_lists, action_lists)
def test_agrees_with_semantics_reward_on_accepting(goals, actions) -> None:  # type: ignore[no-untyped-def]
    check_episode(goals, actions, "accepting", "sink_or_accept")


@settings(max_examples=40)
@given(goal_lists, action_lists)
def test_agrees_with_semantics_reward_on_enter(goals, actions) -> None:  # type: ignore[no-untyped-def]
    check_episode(goals, actions, "enter", "sink_or_accept")


@settings(max_examples=30)
@given(goal_lists, action_lists, st.sampled_from(["accepting", "enter"]))
def test_agrees_with_semantics_never_terminating(goals, actions, mode) -> None:  # type: ignore[no-untyped-def]
    check_episode(goals, actions, mode, "never")


@settings(max_examples=30)
@given(goal_lists, action_lists, st.sampled_from(["accepting", "enter"]))
def test_agrees_with_semantics_terminate_on_sink(goals, actions, mode) -> None:  # type: ignore[no-untyped-def]
    check_episode(goals, actions, mode, "sink")


@settings(max_examples=30)
@given(goal_lists, action_lists, st.sampled_from(["accepting", "enter"]))
def test_agrees_with_semantics_terminate_on_trap(goals, actions, mode) -> None:  # type: ignore[no-untyped-def]
    check_episode(goals, actions, mode, "trap")
