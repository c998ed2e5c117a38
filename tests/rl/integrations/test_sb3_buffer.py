"""CounterfactualReplayBuffer: relabelled SB3 samples are what the wrapped env does.

The base environment's action *is* the next letter (bits 0-1: atoms a, b; bit 2: the base
environment terminates; base reward ``0.1 * action``), and its observation is the last
action, so every sampled transition can be replayed on a real :class:`TemporalGoalWrapper`
driven into the sampled automaton state: the next automaton state, the reward and the
termination must be the wrapper's.  Hypothesis draws the goals (random LTLf/LDLf formulas),
the rules and the action sequences; SB3's DQN fills the buffer under ``DummyVecEnv`` and
``SubprocVecEnv``; ratio 0 is SB3's ``DictReplayBuffer``; the buffer survives
``save_replay_buffer``/``load_replay_buffer`` and ``model.save``/``DQN.load``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium import spaces

sb3 = pytest.importorskip("stable_baselines3", reason="stable-baselines3 not installed (sb3 extra)")
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from stable_baselines3.common.buffers import DictReplayBuffer  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv  # noqa: E402
from strategies import formulas  # noqa: E402

import ldlf  # noqa: E402
from ldlf.errors import ConfigError  # noqa: E402
from ldlf.rl import DFACache, TemporalGoalWrapper, joint_index  # noqa: E402
from ldlf.rl.integrations.sb3 import (  # noqa: E402
    CounterfactualReplayBuffer,
    MultiHeadDQNPolicy,
    counterfactual_kwargs,
)
from ldlf.rl.product import REWARD_ON, TERMINATE_ON  # noqa: E402

ATOMS = ("a", "b")
POOL = ["a U b", "F a & F b", "G !a", "<true*; a; b>tt", "F(a & X b)", "G(a -> F b)", "last"]
CACHE = DFACache()
LIMIT = 3  # a short time limit, so that truncations are stored


class LetterEnv(gym.Env[np.ndarray, np.int64]):
    """Action = letter bits (a: 1, b: 2) + 4 to terminate; the observation is the last action."""

    observation_space = spaces.Box(0.0, 7.0, (1,), dtype=np.float32)
    action_space = spaces.Discrete(8)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        return np.zeros(1, np.float32), {"action": int((options or {}).get("letter", 0))}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        a = int(action)
        return np.full(1, a, np.float32), 0.1 * a, bool(a & 4), False, {"action": a}


class BoxLetterEnv(LetterEnv):
    """LetterEnv with ``Box`` actions: coordinate ``j`` above 0.5 sets bit ``j``."""

    action_space = spaces.Box(0.0, 1.0, (3,), dtype=np.float32)  # type: ignore[assignment]

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        return super().step(int(box_to_action(np.asarray(action).reshape(1, 3))[0]))


def box_to_action(actions: np.ndarray, threshold: float = 0.5) -> np.ndarray:
    """``[B, 3]`` Box actions -> the LetterEnv actions ``[B]``."""
    return ((np.asarray(actions) > threshold) * np.array([1, 2, 4])).sum(axis=1)


def letter_labeler(obs: Any, info: dict[str, Any]) -> set[str]:
    return {x for j, x in enumerate(ATOMS) if info["action"] >> j & 1}


def make(goals: Any, reward_on: str, terminate_on: str, limit: int = LIMIT) -> TemporalGoalWrapper:
    base = gym.wrappers.TimeLimit(LetterEnv(), max_episode_steps=limit)
    return TemporalGoalWrapper(
        base, goals, letter_labeler, reward_on=reward_on, terminate_on=terminate_on
    )


def small(f: ldlf.Formula) -> bool:
    return CACHE.dfa(f).num_states <= 5


goal_lists = st.lists(
    st.tuples(
        st.one_of(
            st.sampled_from(POOL).map(ldlf.parse),
            formulas(kind="mixed", atoms=ATOMS, max_leaves=4).filter(small),
        ),
        st.sampled_from([1.0, -0.5, 2.0]),
    ),
    min_size=1,
    max_size=3,
)
rules = st.tuples(st.sampled_from(REWARD_ON), st.sampled_from(TERMINATE_ON))


class Oracle:
    """The wrapper itself, driven into an automaton state by a shortest letter path."""

    def __init__(self, goals: Any, reward_on: str, terminate_on: str) -> None:
        self.env = make(goals, reward_on, terminate_on, limit=10_000)
        self.paths: dict[tuple[int, ...], tuple[int, ...]] = {}
        frontier = []
        for c in range(4):  # reset on each letter
            q = self._replay((c,))
            if q not in self.paths:
                self.paths[q] = (c,)
                frontier.append((c,))
        while frontier:  # then every non-terminating step
            nxt = []
            for path in frontier:
                for c in range(4):
                    self._replay(path)
                    obs, _, term, _, _ = self.env.step(c)
                    q = tuple(obs["automata"].tolist())
                    if not term and q not in self.paths:
                        self.paths[q] = (*path, c)
                        nxt.append((*path, c))
            frontier = nxt

    def _replay(self, path: tuple[int, ...]) -> tuple[int, ...]:
        obs, _ = self.env.reset(options={"letter": path[0]})
        for c in path[1:]:
            obs, *_ = self.env.step(c)
        return tuple(obs["automata"].tolist())

    def step_from(self, q: tuple[int, ...], action: int) -> tuple[list[int], float, bool]:
        """The next automaton states, reward and termination of ``action`` in state ``q``."""
        assert self._replay(self.paths[q]) == q
        obs, reward, term, _, _ = self.env.step(action)
        return obs["automata"].tolist(), float(reward), bool(term)


def check_samples(samples: Any, oracle: Oracle) -> int:
    """Every sample is the wrapper's step from its automaton state; the number checked."""
    auto = samples.observations["automata"].numpy()
    nxt = samples.next_observations["automata"].numpy()
    acts = samples.actions.numpy()
    # SAC and TD3 store Box actions rescaled to [-1, 1]: the threshold 0.5 of [0, 1] is 0
    acts = box_to_action(acts, 0.0) if acts.shape[1] == 3 else acts.reshape(-1)
    rew = samples.rewards.numpy().reshape(-1)
    dones = samples.dones.numpy().reshape(-1)
    for i in range(len(acts)):
        q = tuple(auto[i].tolist())
        assert q in oracle.paths, f"{q} is not an acting state"
        want_next, want_reward, want_term = oracle.step_from(q, int(acts[i]))
        assert nxt[i].tolist() == want_next
        assert rew[i] == pytest.approx(want_reward, abs=1e-5)
        assert bool(dones[i]) == want_term
        # the base part of the observation is the stored one: the action taken
        assert samples.next_observations["obs"][i, 0].item() == acts[i]
    return len(acts)


def fill(buffer: Any, env: TemporalGoalWrapper, actions: list[int], reset_letter: int) -> int:
    """Step ``DummyVecEnv([env])`` and store as SB3's off-policy loop does; the timeouts."""
    venv = DummyVecEnv([lambda: env])
    venv.set_options({"letter": reset_letter})
    obs = venv.reset()
    timeouts = 0
    for a in actions:
        new_obs, reward, done, infos = venv.step(np.array([a]))
        nxt = {k: v.copy() for k, v in new_obs.items()}
        if done[0]:  # SB3 stores the terminal observation, not the reset one
            for k in nxt:
                nxt[k][0] = infos[0]["terminal_observation"][k]
            timeouts += int(infos[0].get("TimeLimit.truncated", False))
        buffer.add(obs, nxt, np.array([a]), reward, done, infos)
        obs = new_obs
    return timeouts


@settings(max_examples=40, deadline=None)
@given(
    goal_lists,
    rules,
    st.lists(st.integers(0, 7), min_size=1, max_size=40),
    st.integers(0, 3),
    st.sampled_from([1.0, 0.5]),
)
def test_relabelled_samples_are_the_wrapper_in_that_state(
    goals: Any, rule: tuple[str, str], actions: list[int], reset_letter: int, ratio: float
) -> None:
    env = make(goals, *rule)
    kwargs = counterfactual_kwargs(env, counterfactual_ratio=ratio)
    buffer = CounterfactualReplayBuffer(
        100, env.observation_space, env.action_space, device="cpu", **kwargs
    )
    fill(buffer, env, actions, reset_letter)
    oracle = Oracle(goals, *rule)
    acting = {
        tuple(x.tolist()) for x in buffer.counterfactual.automata[buffer.counterfactual.acting]
    }
    assert acting == set(oracle.paths)
    np.random.seed(len(actions))
    assert check_samples(buffer.sample(32), oracle) == 32


def test_relabelling_reaches_states_the_episodes_never_visited() -> None:
    """One episode that stays in the initial state; relabelled samples cover every state."""
    goals = [("F(a & X F b)", 1.0)]
    env = make(goals, "accepting", "sink_or_accept", limit=100)
    buffer = CounterfactualReplayBuffer(
        100, env.observation_space, env.action_space, device="cpu",
        **counterfactual_kwargs(env, counterfactual_ratio=1.0, start_letters=[0]),
    )  # fmt: skip
    fill(buffer, env, [0, 0, 2, 0, 2], 0)  # b only: "F(a & X F b)" never moves
    assert set(buffer.observations["automata"][: buffer.size(), 0, 0].tolist()) == {0}
    np.random.seed(0)
    samples = buffer.sample(200)
    states = set(samples.observations["automata"].numpy()[:, 0].tolist())
    assert states == {0, 1}  # the acting states: nothing read yet, a read
    assert samples.rewards.max().item() == pytest.approx(1.2)  # b after a: accepted (+0.1*2)
    check_samples(samples, Oracle(goals, "accepting", "sink_or_accept"))


def test_ratio_zero_is_sb3s_dict_replay_buffer() -> None:
    goals = [("F a & F b", 1.0), ("G !b", -0.5)]
    env = make(goals, "enter", "sink")
    ours = CounterfactualReplayBuffer(
        64, env.observation_space, env.action_space, device="cpu",
        **counterfactual_kwargs(env, counterfactual_ratio=0.0),
    )  # fmt: skip
    plain = DictReplayBuffer(64, env.observation_space, env.action_space, device="cpu")
    rng = np.random.default_rng(0)
    actions = rng.integers(0, 8, size=100).tolist()  # wraps the buffer around
    assert fill(ours, env, actions, 1) > 0
    fill(plain, make(goals, "enter", "sink"), actions, 1)
    for seed in range(3):
        np.random.seed(seed)
        a = ours.sample(48)
        np.random.seed(seed)
        b = plain.sample(48)
        for k in ("obs", "automata"):
            assert torch.equal(a.observations[k], b.observations[k])
            assert torch.equal(a.next_observations[k], b.next_observations[k])
        for x, y in [(a.actions, b.actions), (a.rewards, b.rewards), (a.dones, b.dones)]:
            assert torch.equal(x, y)


GOALS = [("F(a & X F b)", 1.0), ("G !(a & b)", -1.0)]
RULE = ("accepting", "sink_or_accept")


def _make_default() -> TemporalGoalWrapper:
    return make(GOALS, *RULE)


def _dqn(venv: Any, ratio: float = 1.0, **kw: Any) -> Any:
    return sb3.DQN(
        kw.pop("policy", "MultiInputPolicy"),
        venv,
        learning_starts=50,
        batch_size=32,
        train_freq=4,
        seed=0,
        device="cpu",
        replay_buffer_class=CounterfactualReplayBuffer,
        replay_buffer_kwargs=counterfactual_kwargs(_make_default(), counterfactual_ratio=ratio),
        **kw,
    )


@pytest.mark.parametrize("vec", [DummyVecEnv, SubprocVecEnv])
def test_dqn_fills_the_buffer_under_vec_envs(vec: type) -> None:
    torch.set_num_threads(1)
    kw = {"start_method": "spawn"} if vec is SubprocVecEnv else {}
    venv = vec([_make_default] * 2, **kw)
    try:
        model = _dqn(venv, ratio=0.5)
        model.learn(400)
        buffer = model.replay_buffer
        assert isinstance(buffer, CounterfactualReplayBuffer) and buffer.n_envs == 2
        n = buffer.size()
        assert n == 200
        assert buffer.timeouts[:n].sum() > 0 and buffer.dones[:n].sum() > buffer.timeouts[:n].sum()
        # what each sub-environment stored is its own step: letter = action bits, base reward
        acts = buffer.actions[:n, :, 0].astype(np.int64)
        letters = np.asarray(buffer.counterfactual.letters)[buffer.letter_columns[:n]]
        # the product's atoms are (a, b): bit 0 a, bit 1 b, as the action's bits
        np.testing.assert_array_equal(letters, acts & 3)
        np.testing.assert_allclose(buffer.base_rewards[:n], 0.1 * acts, rtol=1e-6)
        np.testing.assert_array_equal(buffer.base_terminated[:n], (acts & 4) > 0)
        np.random.seed(1)
        check_samples(buffer.sample(64), Oracle(GOALS, *RULE))
    finally:
        venv.close()


@pytest.mark.parametrize("algo", ["SAC", "TD3"])
def test_sac_and_td3_with_box_actions(algo: str) -> None:
    torch.set_num_threads(1)

    def make_box() -> TemporalGoalWrapper:
        base = gym.wrappers.TimeLimit(BoxLetterEnv(), max_episode_steps=LIMIT)
        return TemporalGoalWrapper(base, GOALS, letter_labeler)

    model = getattr(sb3, algo)(
        "MultiInputPolicy",
        DummyVecEnv([make_box] * 2),
        learning_starts=60,
        batch_size=32,
        train_freq=8,
        policy_kwargs={"net_arch": [16]},
        seed=0,
        device="cpu",
        replay_buffer_class=CounterfactualReplayBuffer,
        replay_buffer_kwargs=counterfactual_kwargs(make_box(), counterfactual_ratio=0.5),
    )
    model.learn(160)
    assert model.replay_buffer.size() == 80
    np.random.seed(0)
    check_samples(model.replay_buffer.sample(48), Oracle(GOALS, *RULE))


def test_save_and_load_with_the_model(tmp_path: Path) -> None:
    torch.set_num_threads(1)
    model = _dqn(DummyVecEnv([_make_default] * 2), ratio=0.75)
    model.learn(300)
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    model.save(tmp_path / "model.zip")
    loaded = sb3.DQN.load(
        tmp_path / "model.zip", env=DummyVecEnv([_make_default] * 2), device="cpu"
    )
    assert loaded.replay_buffer_class is CounterfactualReplayBuffer
    assert loaded.replay_buffer_kwargs == model.replay_buffer_kwargs
    loaded.load_replay_buffer(tmp_path / "buffer.pkl")
    a, b = model.replay_buffer, loaded.replay_buffer
    assert isinstance(b, CounterfactualReplayBuffer) and "_table" not in b.__dict__
    assert b.size() == a.size() and b.counterfactual_ratio == 0.75
    np.testing.assert_array_equal(a.letter_columns, b.letter_columns)
    for seed in range(2):
        np.random.seed(seed)
        x = a.sample(40)
        np.random.seed(seed)
        y = b.sample(40)
        for k in ("obs", "automata"):
            assert torch.equal(x.observations[k], y.observations[k])
            assert torch.equal(x.next_observations[k], y.next_observations[k])
        assert torch.equal(x.rewards, y.rewards) and torch.equal(x.dones, y.dones)
    loaded.learn(100, reset_num_timesteps=False)  # training goes on with the loaded buffer
    assert loaded.replay_buffer.size() > a.size()


@pytest.mark.parametrize("kind", ["shared", "separate", "flat"])
def test_multihead_dqn_policy_reads_the_head_of_the_automaton_state(
    kind: str, tmp_path: Path
) -> None:
    torch.set_num_threads(1)
    env = _make_default()
    model = _dqn(env, policy=MultiHeadDQNPolicy, policy_kwargs={"network": kind, "seed": 3})
    q = model.policy.q_net
    net = q.q_net.network
    assert net.kind == kind and net.num_heads == int(np.prod(env.nvec))
    opt = {id(p) for g in model.policy.optimizer.param_groups for p in g["params"]}
    assert opt == {id(p) for p in q.parameters()} == {id(p) for p in net.parameters()}
    states = np.array([[i, j] for i in range(env.nvec[0]) for j in range(env.nvec[1])])
    batch = {"obs": np.full((len(states), 1), 3.0, np.float32), "automata": states}
    tensors, _ = model.policy.obs_to_tensor(batch)
    with torch.no_grad():
        got = q(tensors)
        heads = torch.as_tensor(joint_index(states, env.nvec))
        want = net(torch.as_tensor(batch["obs"]), heads)
    assert torch.allclose(got, want)
    if kind != "flat":
        assert len({tuple(r.tolist()) for r in got}) == len(states)  # a head per state
    model.learn(200)
    model.save(tmp_path / "m.zip")
    loaded = sb3.DQN.load(tmp_path / "m.zip", device="cpu")
    assert isinstance(loaded.policy, MultiHeadDQNPolicy) and loaded.policy.network_kind == kind
    with torch.no_grad():
        assert torch.allclose(loaded.policy.q_net(tensors), model.policy.q_net(tensors))


def test_bad_arguments_are_one_clear_error() -> None:
    env = _make_default()
    space, act = env.observation_space, env.action_space
    kw = counterfactual_kwargs(env)
    with pytest.raises(
        ConfigError, match=r"expected counterfactual_ratio in \[0, 1\], actually: 1.5"
    ):
        CounterfactualReplayBuffer(10, space, act, **{**kw, "counterfactual_ratio": 1.5})
    with pytest.raises(ConfigError, match="expected handle_timeout_termination=True"):
        CounterfactualReplayBuffer(10, space, act, handle_timeout_termination=False, **kw)
    with pytest.raises(ConfigError, match=r"expected the goals' automaton sizes \[2\]"):
        CounterfactualReplayBuffer(10, space, act, **{**kw, "goals": [("F a", 1.0)]})
    with pytest.raises(ConfigError, match="expected the Dict observation space"):
        CounterfactualReplayBuffer(10, space["obs"], act, **kw)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="expected an environment wrapped by TemporalGoalWrapper"):
        counterfactual_kwargs(LetterEnv())
    lean = TemporalGoalWrapper(LetterEnv(), GOALS, letter_labeler, goal_info=False)
    buffer = CounterfactualReplayBuffer(10, space, act, **kw)
    with pytest.raises(
        ConfigError, match=r"no \['letter_mask', 'base_reward', 'base_terminated'\]"
    ):
        fill(buffer, lean, [1], 0)


def _benchmark() -> Any:
    import importlib.util

    path = Path(__file__).resolve().parents[3] / "benchmarks" / "sb3_counterfactual.py"
    spec = importlib.util.spec_from_file_location("sb3_counterfactual", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_benchmark_summary_counts_censored_runs_at_the_budget() -> None:
    bench = _benchmark()
    runs = [
        {
            "task": "point",
            "arm": "plain",
            "budget": 100,
            "cpu_seconds": 1.0,
            "steps_to_target": s,
            "ratio": 0.0,
        }
        for s in (40, None, None)
    ] + [
        {
            "task": "point",
            "arm": "crm",
            "budget": 100,
            "cpu_seconds": 1.0,
            "steps_to_target": s,
            "ratio": 0.8,
        }
        for s in (10, 20, 30)
    ]
    plain, crm = bench.summarise(runs)
    assert (plain["reached"], plain["median_steps"], plain["median_is_lower_bound"]) == (
        1,
        100,
        True,
    )
    assert (plain["iqr_low"], plain["iqr_high"]) == (70, 100)
    assert (crm["median_steps"], crm["median_is_lower_bound"]) == (20, False)
    assert plain["plain_over_crm"] == 5.0 and crm["target_2x"] == "MET"
    assert "| point | plain | 1/3 | >0k" in bench.table([plain, crm])
    censored = [{**r, "steps_to_target": None} for r in runs]
    assert {r["target_2x"] for r in bench.summarise(censored)} == {"UNDECIDED"}
    slow = [{**r, "steps_to_target": None if r["arm"] == "crm" else 10} for r in runs]
    assert {r["target_2x"] for r in bench.summarise(slow)} == {"MISSED"}


def test_benchmark_runs_both_arms_with_a_tiny_budget(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bench = _benchmark()
    argv = ["--tasks", "point", "--seeds", "0", "--budget", "1200", "--eval-every", "600"]
    assert bench.main([*argv, "--eval-episodes", "2", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "point plain seed 0" in out and "point crm seed 0" in out
    runs = (tmp_path / "sb3_counterfactual_runs.jsonl").read_text().splitlines()
    assert len(runs) == 2
    assert (tmp_path / "sb3_counterfactual.csv").read_text().startswith("task,arm,seeds,")
    assert bench.main([*argv, "--summarise-only", "--out", str(tmp_path)]) == 0  # no new run
    assert len((tmp_path / "sb3_counterfactual_runs.jsonl").read_text().splitlines()) == 2
