"""TemporalGoalWrapper: spaces, check_env, scripted Sapientino episodes, rewards, termination,
labels, validation messages, vector envs, pickling and stable numbering across processes."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv

import ldlf
from ldlf import automata, rl
from ldlf.rl import DFACache, FunctionLabeler, LabelError, TemporalGoalWrapper
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler, order_formula

ROOT = Path(__file__).resolve().parents[2]
TWO = ROOT / "examples/maps/two_colors.txt"
RG = order_formula(["red", "green"])
LEFT, RIGHT, FORWARD, NOOP, BEEP = 0, 1, 2, 3, 4
# from the start (1, 1) facing east: red at (2, 5), green at (6, 3)
TO_RED = [FORWARD, LEFT, FORWARD, FORWARD, FORWARD, FORWARD]
TO_GREEN = [RIGHT, FORWARD, FORWARD, FORWARD, FORWARD, RIGHT, FORWARD, FORWARD]
SOLVE = [*TO_RED, BEEP, *TO_GREEN, BEEP]


def make(goals: object = None, **kw: object) -> TemporalGoalWrapper:
    """The two-colour map wrapped with its order goal (reward 1) or ``goals``."""
    goals = [(RG, 1.0)] if goals is None else goals
    return TemporalGoalWrapper(SapientinoCase(TWO), goals, SapientinoLabeler(), **kw)


def run(env: gym.Env, actions: list[int]) -> tuple[list[float], list[bool], list[dict]]:
    rewards, terms, infos = [], [], []
    for a in actions:
        _, r, term, trunc, info = env.step(a)
        rewards.append(float(r))
        terms.append(bool(term))
        infos.append(info)
        assert not trunc
        if term:
            break
    return rewards, terms, infos


# -- spaces and the gymnasium contract -------------------------------------------------------
def test_observation_space_and_reset() -> None:
    env = make([(RG, 1.0), ("G !red", 0.5)])
    space = env.observation_space
    assert isinstance(space, gym.spaces.Dict)
    assert space["automata"] == gym.spaces.MultiDiscrete([4, 2])
    assert space["obs"] == env.env.observation_space
    obs, info = env.reset(seed=0)
    assert space.contains(obs)
    assert obs["automata"].tolist() == [0, 0] and env.automaton_states == (0, 0)
    assert info["satisfied"].tolist() == [False, True]
    assert info["goal_rewards"].tolist() == [0.0, 0.0] and info["base_reward"] == 0.0
    assert env.goal_names == ("goal0", "goal1") and env.goal_rewards == (1.0, 0.5)
    assert env.atoms == ("green", "red") and env.nvec.tolist() == [4, 2]
    assert [d.num_states for d in env.dfas] == [4, 2]


def test_check_env_with_order_and_safety_goals() -> None:
    env = make([(RG, 1.0), ("G !red", -1.0)])
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*different from the unwrapped.*")
        check_env(env, skip_render_check=True)
    rendered = TemporalGoalWrapper(
        SapientinoCase(TWO, render_mode="rgb_array"), [(RG, 1.0)], SapientinoLabeler()
    )
    rendered.reset(seed=0)
    frame = rendered.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8 and frame.ndim == 3
    rendered.close()


def test_fresh_arrays_every_call() -> None:
    env = make([(RG, 1.0), ("G !red", 0.5)], terminate_on="never")
    obs0, info0 = env.reset(seed=0)
    obs1, _, _, _, info1 = env.step(NOOP)
    for key in ("automata", "goal_rewards", "satisfied"):
        assert not np.shares_memory(info0[key], info1[key])
    assert not np.shares_memory(obs0["automata"], obs1["automata"])
    obs1["automata"][0] = 3  # the caller owns what it gets
    _, _, _, _, info2 = env.step(NOOP)
    assert info2["automata"].tolist() == [0, 0]


# -- scripted Sapientino episodes ------------------------------------------------------------
def test_scripted_solution_earns_exactly_the_goal_reward() -> None:
    env = make([(RG, 2.5)])
    env.reset(seed=0)
    rewards, terms, infos = run(env, SOLVE)
    assert len(rewards) == len(SOLVE), "terminated early"
    assert terms[-1] and not any(terms[:-1])
    assert sum(rewards) == 2.5 and rewards[-1] == 2.5
    assert infos[len(TO_RED)]["automata"].tolist() == [1]  # after the red beep
    assert infos[-1]["satisfied"].tolist() == [True]
    assert infos[-1]["goal_rewards"].tolist() == [2.5]
    assert env.automaton_states == (3,) and 3 in env.dfas[0].accepting
    assert env.unwrapped.cell == (6, 3)


def test_wrong_colour_sinks_and_terminates_without_reward() -> None:
    env = make([(RG, 1.0)])
    env.reset(seed=0)
    # green first: straight to green, beep
    _, _, _, _, _ = env.step(NOOP)
    rewards, terms, infos = run(env, [FORWARD] * 5 + [LEFT, FORWARD, FORWARD, BEEP])
    assert env.unwrapped.cell == (6, 3)
    assert terms[-1] and sum(rewards) == 0.0
    assert env.automaton_states[0] in env.dfas[0].sinks
    assert infos[-1]["satisfied"].tolist() == [False]


def test_terminate_on_rules() -> None:
    red_again = [*TO_RED, BEEP, BEEP]  # red twice: sink
    env = make(terminate_on="never")
    env.reset(seed=0)
    _, terms, _ = run(env, SOLVE + [BEEP])  # green again after completion: sink
    assert not any(terms) and env.automaton_states[0] in env.dfas[0].sinks
    env = make([(RG, 1.0), ("F red", 1.0)], terminate_on="sink")
    env.reset(seed=0)
    rewards, terms, _ = run(env, red_again)
    assert terms == [False] * (len(TO_RED) + 1) + [True]
    assert rewards[-2:] == [1.0, 1.0]  # F red pays at every step after the red beep
    # "trap": the completed order goal is not a trap (a further beep breaks it)
    env = make(terminate_on="trap")
    env.reset(seed=0)
    _, terms, _ = run(env, SOLVE)
    assert not any(terms)
    _, terms, _ = run(env, [BEEP])
    assert terms == [True]


def test_goal_info_false_keeps_observation_and_reward() -> None:
    full, lean = make(), make(goal_info=False)
    for env in (full, lean):
        _, info = env.reset(seed=0)
        assert "goal_rewards" in info  # reset always reports
    for a in SOLVE:
        of, rf, tf, _, inf = full.step(a)
        ol, rl_, tl, _, inl = lean.step(a)
        assert of["automata"].tolist() == ol["automata"].tolist() and (rf, tf) == (rl_, tl)
        assert "goal_rewards" in inf and "goal_rewards" not in inl and "satisfied" not in inl
    assert tl and rl_ == 1.0


def test_reward_on_accepting_vs_enter() -> None:
    goals = [("F red", 1.0), ("G !green", 0.25)]
    for mode, expect in [
        ("accepting", [0.25] * 6 + [1.25, 1.25]),
        ("enter", [0.0] * 6 + [1.0, 0.0]),
    ]:
        env = make(goals, reward_on=mode, terminate_on="never")
        env.reset(seed=0)
        rewards, _, infos = run(env, [*TO_RED, BEEP, NOOP])
        assert rewards == expect, mode
        assert infos[-1]["goal_rewards"].tolist() == (
            [1.0, 0.25] if mode == "accepting" else [0.0, 0.0]
        )


class _StepReward(gym.Wrapper):
    """Base reward 0.5 and termination after ``n`` steps."""

    def __init__(self, env: gym.Env, n: int) -> None:
        super().__init__(env)
        self.n, self.t = n, 0

    def reset(self, **kw):  # type: ignore[no-untyped-def]
        self.t = 0
        return self.env.reset(**kw)

    def step(self, action):  # type: ignore[no-untyped-def]
        obs, _, _, trunc, info = self.env.step(action)
        self.t += 1
        return obs, 0.5, self.t >= self.n, trunc, info


def test_base_reward_termination_and_truncation_pass_through() -> None:
    base = gym.wrappers.TimeLimit(_StepReward(SapientinoCase(TWO), 3), max_episode_steps=2)
    env = TemporalGoalWrapper(base, [("F red", 1.0)], SapientinoLabeler())
    env.reset(seed=0)
    _, r, term, trunc, info = env.step(NOOP)
    assert (r, term, trunc, info["base_reward"]) == (0.5, False, False, 0.5)
    assert env.step(NOOP)[2:4] == (False, True)
    base = _StepReward(SapientinoCase(TWO), 2)
    env = TemporalGoalWrapper(base, [("F red", 1.0)], SapientinoLabeler())
    env.reset(seed=0)
    assert env.step(NOOP)[2] is False and env.step(NOOP)[2] is True


def test_info_has_the_letter_and_the_base_termination_of_each_step() -> None:
    """``letter_mask`` is the label the automata read, ``base_terminated`` the base env's flag."""
    base = _StepReward(SapientinoCase(TWO), len(TO_RED) + 1)
    env = TemporalGoalWrapper(
        base, [("F(red & X green)", 1.0), ("G !green", 0.5)], SapientinoLabeler()
    )
    lab = SapientinoLabeler()
    _, info = env.reset(seed=0)
    assert info["letter_mask"] == 0 and info["base_terminated"] is False
    assert env.atoms == ("green", "red")
    masks, base_terms = [], []
    for a in [*TO_RED, BEEP]:
        obs, _, term, _, info = env.step(a)
        masks.append(info["letter_mask"])
        base_terms.append(info["base_terminated"])
        assert info["letter_mask"] == env.label_mask(lab(obs["obs"], info))
    assert masks == [0] * len(TO_RED) + [2]  # the beep on red: bit 1 is "red"
    assert base_terms == [False] * len(TO_RED) + [True] and term
    assert set(info) >= {"letter_mask", "base_terminated"}
    lean = TemporalGoalWrapper(SapientinoCase(TWO), [("F red", 1.0)], lab, goal_info=False)
    assert "letter_mask" in lean.reset(seed=0)[1]
    assert "letter_mask" not in lean.step(NOOP)[4]


# -- labels ----------------------------------------------------------------------------------
def test_labeler_reset_called_on_every_reset() -> None:
    calls: list[str] = []
    lab = FunctionLabeler(
        lambda o, i: calls.append("label") or set(), reset=lambda: calls.append("reset")
    )
    env = TemporalGoalWrapper(SapientinoCase(TWO), [("F red", 1.0)], lab)
    env.reset(seed=0)
    env.step(NOOP)
    env.reset()
    assert calls == ["reset", "label", "label", "reset", "label"]


def test_label_of_the_reset_observation_is_read() -> None:
    env = TemporalGoalWrapper(
        SapientinoCase(TWO),
        [("red", 1.0), ("X red", 1.0)],
        lambda o, i: {"red"} if i["beep_color"] is None else set(),
    )
    obs, info = env.reset(seed=0)
    assert info["satisfied"].tolist() == [True, False]  # "red" holds at s0
    _, r, term, _, info = env.step(BEEP)  # beep on an empty cell: beep_color None
    assert info["satisfied"].tolist() == [True, True] and r == 2.0 and term


@pytest.mark.parametrize(
    "bad, expected",
    [
        (None, "expected the labeler to return a set of atom names (str), actually: NoneType"),
        ("red", "expected the labeler to return a set of atom names (str), actually: str 'red'"),
        (3, "expected the labeler to return a set of atom names (str), actually: int 3"),
        ({"red", 3}, "expected the labeler to return atom names (str), actually: 3"),
        ([b"red"], "expected the labeler to return atom names (str), actually: b'red'"),
    ],
)
def test_bad_labeler_output(bad: object, expected: str) -> None:
    env = TemporalGoalWrapper(SapientinoCase(TWO), [("F red", 1.0)], lambda o, i: bad)
    with pytest.raises(LabelError, match="expected") as e:
        env.reset(seed=0)
    assert str(e.value).startswith(expected)
    assert isinstance(e.value, ldlf.LdlfError) and isinstance(e.value, TypeError)


def test_unknown_atoms_ignored_or_strict() -> None:
    lab = FunctionLabeler(lambda o, i: {"red", "lava"})
    env = TemporalGoalWrapper(SapientinoCase(TWO), [("F red", 1.0)], lab)
    env.reset(seed=0)
    assert env.step(NOOP)[1] == 1.0
    assert env.label_mask(("red", "lava")) == 1 and env.label_mask(frozenset()) == 0
    strict = TemporalGoalWrapper(SapientinoCase(TWO), [("F red", 1.0)], lab, strict_labels=True)
    with pytest.raises(
        LabelError,
        match=r"expected labels among the goals' atoms \['red'\], "
        r"actually: 'lava' \(strict_labels=True\)",
    ):
        strict.reset(seed=0)


# -- constructor validation ------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, exc, message",
    [
        (
            {"reward_on": "always"},
            ValueError,
            r"expected reward_on in \('accepting', 'enter'\), actually: 'always'",
        ),
        (
            {"terminate_on": "accept"},
            ValueError,
            r"expected terminate_on in \('sink_or_accept', 'trap', 'sink', 'never'\), "
            r"actually: 'accept'",
        ),
        ({"goals": []}, ValueError, "expected at least one goal, actually: an empty goal list"),
        (
            {"goals": [("F a",)]},
            TypeError,
            r"expected goal 0 as a RewardSpec or a \(formula, reward\) pair, actually: tuple",
        ),
        ({"goals": ["F a"]}, TypeError, "expected goal 0 as a RewardSpec or a .*actually: str"),
        (
            {"goals": [("F a", "1")]},
            TypeError,
            "expected a numeric reward for goal 0, actually: '1'",
        ),
        (
            {"goals": [("F a", float("inf"))]},
            ValueError,
            "expected a finite reward for goal 0, actually: inf",
        ),
        (
            {"goals": [(3, 1.0)]},
            TypeError,
            "expected a formula as text or an ldlf Formula, actually: int 3",
        ),
        ({"goals": 3}, TypeError, "expected goals as a spec-file path or a list"),
        (
            {"labeler": "red"},
            TypeError,
            r"expected a labeler callable as labeler\(obs, info\), actually: str",
        ),
        ({"dfa_cache": {}}, TypeError, "expected dfa_cache as a DFACache or None, actually: dict"),
    ],
)
def test_constructor_validation(kwargs: dict, exc: type, message: str) -> None:
    args = {"goals": [(RG, 1.0)], "labeler": SapientinoLabeler(), **kwargs}
    with pytest.raises(exc, match=message):
        TemporalGoalWrapper(SapientinoCase(TWO), args.pop("goals"), args.pop("labeler"), **args)


def test_duplicate_names_and_parse_errors() -> None:
    specs = [ldlf.RewardSpec("a", ldlf.parse("F red")), ldlf.RewardSpec("a", ldlf.parse("F b"))]
    with pytest.raises(ValueError, match=r"expected distinct goal names, actually: \['a'\]"):
        make(specs)
    with pytest.raises(ldlf.ParseError):
        make([("F (", 1.0)])


# -- goals from spec files and RewardSpecs; the DFA cache ------------------------------------
def test_goals_from_spec_file_and_reward_specs(tmp_path: Path) -> None:
    spec = tmp_path / "goals.ltlf"
    spec.write_text(f"order: {RG} @ 2.0\nsafe: G !red @ -1\n")
    for goals in (spec, str(spec), ldlf.load_spec(spec)):
        env = make(goals)
        assert env.goal_names == ("order", "safe") and env.goal_rewards == (2.0, -1.0)
    env = make([(ldlf.parse("F green"), 1), ("F red", np.float32(0.5))])
    assert env.goal_rewards == (1.0, 0.5)
    with pytest.raises(ldlf.SpecError):
        (tmp_path / "bad.ltlf").write_text("a: F red @ x\n")
        make(tmp_path / "bad.ltlf")


def test_dfa_cache_compiles_once_and_is_shared() -> None:
    cache = DFACache()
    envs = [make([(RG, 1.0), ("G !red", 1.0)], dfa_cache=cache) for _ in range(8)]
    assert len(cache) == 2
    assert all(e.dfas[0] is envs[0].dfas[0] for e in envs)
    assert cache.dfa(RG) == automata.compile(RG)
    assert not cache.table(RG).flags.writeable
    make([(RG, 1.0)])
    assert rl.DEFAULT_DFA_CACHE.dfa(RG) == cache.dfa(RG)
    cache.clear()
    assert len(cache) == 0


# -- helpers for agents ----------------------------------------------------------------------
def test_one_hot_and_joint_index() -> None:
    nvec = [4, 2]
    a = np.array([[3, 1], [0, 0]])
    oh = rl.one_hot_automata(a, nvec)
    assert oh.dtype == np.float32 and oh.tolist() == [[0, 0, 0, 1, 0, 1], [1, 0, 0, 0, 1, 0]]
    assert rl.joint_index(a, nvec).tolist() == [7, 0]
    with pytest.raises(ValueError, match=r"expected automaton states below \[4, 2\]"):
        rl.one_hot_automata(np.array([4, 0]), nvec)
    with pytest.raises(ValueError, match=r"expected automata of shape \[\.\.\., 2\]"):
        rl.one_hot_automata(np.array([1]), nvec)
    with pytest.raises(ValueError, match=r"expected automata of shape \[\.\.\., 2\]"):
        rl.joint_index(np.array([1, 0, 0]), nvec)


# -- vector envs and pickling ----------------------------------------------------------------
def _make_wrapped() -> TemporalGoalWrapper:
    return TemporalGoalWrapper(
        SapientinoCase(TWO), [(RG, 1.0), ("G !red", 0.5)], SapientinoLabeler()
    )


@pytest.mark.parametrize("vector_cls", [SyncVectorEnv, AsyncVectorEnv])
def test_vector_envs(vector_cls: type) -> None:
    vec = vector_cls([_make_wrapped, _make_wrapped])
    try:
        assert vec.single_observation_space == _make_wrapped().observation_space
        obs, info = vec.reset(seed=0)
        assert obs["automata"].shape == (2, 2) and obs["obs"].shape == (2, 4)
        for a in SOLVE:
            obs, rew, term, trunc, info = vec.step(np.array([a, BEEP]))
        assert term.tolist() == [True, False]  # env 0 solved the map
        # the red beep broke "G !red" (its sink), so only the order goal pays
        assert rew.tolist() == [1.0, 0.5] and info["goal_rewards"][0].tolist() == [1.0, 0.0]
        assert info["goal_rewards"][1].tolist() == [0.0, 0.5]
        assert info["satisfied"].shape == (2, 2)
        obs, *_ = vec.step(np.array([NOOP, NOOP]))  # env 0 is reset (next-step autoreset)
        assert obs["automata"][0].tolist() == [0, 0]
    finally:
        vec.close()


def test_pickle_round_trip_keeps_the_state() -> None:
    env = make([(RG, 1.0), ("G !red", 0.5)])
    env.reset(seed=0)
    run(env, [*TO_RED, BEEP])
    clone = pickle.loads(pickle.dumps(env))
    assert clone.automaton_states == env.automaton_states == (1, 1)
    assert run(clone, TO_GREEN + [BEEP])[0] == run(env, TO_GREEN + [BEEP])[0]


# -- stable numbering across processes -------------------------------------------------------
_PROBE = """
import json
from ldlf.rl import TemporalGoalWrapper
from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
env = TemporalGoalWrapper(SapientinoCase({map!r}), {goals!r}, SapientinoLabeler(),
                          terminate_on="never")
obs, _ = env.reset(seed=0)
states = [obs["automata"].tolist()]
for a in {actions!r}:
    states.append(env.step(a)[0]["automata"].tolist())
print(json.dumps({{"space": str(env.observation_space), "nvec": env.nvec.tolist(),
                  "tables": [d.table().tolist() for d in env.dfas], "states": states}}))
"""


def test_numbering_is_stable_across_processes() -> None:
    goals = [(RG, 1.0), ("G !red", 0.5), ("F(green & X F red)", 1.0)]
    actions = [*SOLVE, *[RIGHT, RIGHT, FORWARD, FORWARD, BEEP, BEEP]]
    code = _PROBE.format(map=str(TWO), goals=goals, actions=actions)
    outs = []
    for seed in ("0", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": str(ROOT)}
        res = subprocess.run(
            [sys.executable, "-c", code],
            capture_output=True,
            text=True,
            env=env,
            timeout=120,
            check=True,
        )
        outs.append(json.loads(res.stdout))
    here = TemporalGoalWrapper(
        SapientinoCase(TWO), goals, SapientinoLabeler(), terminate_on="never", dfa_cache=DFACache()
    )
    obs, _ = here.reset(seed=0)
    states = [obs["automata"].tolist()] + [here.step(a)[0]["automata"].tolist() for a in actions]
    assert outs[0] == outs[1]
    assert outs[0]["states"] == states and outs[0]["space"] == str(here.observation_space)
    assert len({tuple(s) for s in states}) >= 3  # the probe visits several joint states


def test_example_script_runs() -> None:
    script = ROOT / "examples/sapientino/wrapped_episode.py"
    res = subprocess.run(
        [sys.executable, str(script), "--episodes", "3"],
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert "terminated=True after 16 steps, return 2.00" in res.stdout
    assert "3 random episodes" in res.stdout
