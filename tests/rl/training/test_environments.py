"""ldlf train --env/--env-kwargs/--env-wrapper/--labeler: entries, adapters, errors, --algo auto."""

from __future__ import annotations

import json
import textwrap
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env
from gymnasium.vector import SyncVectorEnv

from ldlf.cli import main
from ldlf.errors import ConfigError
from ldlf.rl import TemporalGoalWrapper
from ldlf.rl.agents.config import QConfig
from ldlf.rl.labeler_adapter import InfoLetterLabeler, LetterInfo
from ldlf.rl.labelers import bind_env, takes_env
from ldlf.rl.training.auto import choose_learner
from ldlf.rl.training.config import ALGORITHMS, Args
from ldlf.rl.training.environments import is_grid, load_entry, resolve_environment
from ldlf.rl.training.train import env_factory, make_vector_env, train
from ldlf.rl.vector_wrapper import VectorTemporalGoalWrapper
from ldlf.rl.wrapper import LabelError

ROOT = Path(__file__).resolve().parents[3]
POINT = ROOT / "examples/point"
SMALL = ["--steps", "64", "--num-envs", "2", "--max-episode-steps", "20", "--log-every", "0"]

# a user's module: an env class, a factory, and labelers good and bad
USER = textwrap.dedent(
    """
    import gymnasium as gym
    import numpy as np

    class Walk(gym.Env):
        '''A walk on 0..n-1 (Discrete observation); atom "goal" at n-1.'''

        def __init__(self, n=5, render_mode=None):
            self.n = n
            self.observation_space = gym.spaces.Discrete(n)
            self.action_space = gym.spaces.Discrete(2)
            self.pos = 0

        def reset(self, *, seed=None, options=None):
            super().reset(seed=seed)
            self.pos = 0
            return self.pos, {"where": "start"}

        def step(self, action):
            self.pos = max(0, min(self.n - 1, self.pos + (1 if action else -1)))
            return self.pos, 0.0, False, False, {"where": "goal" if self.pos == self.n - 1 else ""}

    def make_walk(n=5):
        return Walk(n)

    def labeler(obs, info):
        return {"goal"} if info.get("where") == "goal" else set()

    def env_labeler(obs, info, env):
        return {"goal"} if env.unwrapped.pos == env.unwrapped.n - 1 else set()

    def unknown_atoms(obs, info):
        return {"elsewhere"}

    def wrong_type(obs, info):
        return 3

    def a_string(obs, info):
        return "goal"

    def raises(obs, info):
        return info["missing"]

    def declared(obs, info):
        return set()

    declared.atoms = ("start",)

    class Batch:
        batch = True
        atoms = ("goal",)

        def __call__(self, obs, info):
            return (np.asarray(obs) == 4)[:, None]

    not_callable = 3
    an_instance = Walk()
    """
)


@pytest.fixture()
def user(tmp_path: Path) -> Path:
    (tmp_path / "walk.ltlf").write_text("reach: F goal @ 1.0\n")
    path = tmp_path / "user_env.py"
    path.write_text(USER)
    return path


def _train(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    torch.set_num_threads(1)
    status = main(["train", *argv])
    out, err = capsys.readouterr()
    return status, out, err


def _walk(user: Path, labeler: str = "labeler", env: str = "Walk") -> list[str]:
    spec = user.parent / "walk.ltlf"
    return ["--env", f"{user}:{env}", "--labeler", f"{user}:{labeler}", "--spec", str(spec)]


def test_a_module_attribute_env_and_labeler_train(
    user: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    status, out, err = _train(capsys, *_walk(user), *SMALL, "--env-kwargs", '{"n": 4}')
    assert status == 0, err
    # Discrete(4): a small grid, so --algo auto chose HRM and said so first
    assert out.splitlines()[0].startswith("--algo auto: q + hrm (the observation Discrete(4)")


@pytest.mark.parametrize("labeler", ["env_labeler", "Batch"])
def test_an_env_reading_labeler_and_a_batch_labeler_train(
    user: Path, labeler: str, capsys: pytest.CaptureFixture[str]
) -> None:
    status, out, err = _train(capsys, *_walk(user, labeler), *SMALL, "--algo", "q")
    assert status == 0, err
    assert "trained q + crm" in out


def test_a_factory_function_and_a_dotted_module_from_the_working_directory(
    user: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(user.parent)
    argv = ["--env", "user_env:make_walk", "--labeler", "user_env:labeler", "--spec", "walk.ltlf"]
    status, _, err = _train(capsys, *argv, *SMALL, "--algo", "q")
    assert status == 0, err
    # a Discrete observation is not a DQN's input (yet): one sentence
    status, _, err = _train(capsys, *argv, *SMALL, "--algo", "dqn")
    assert status == 1 and "expected a Box observation for --algo dqn" in err


def test_a_registered_gymnasium_id(user: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = user.parent / "left.ltlf"
    spec.write_text("left: F left @ 1.0\n")
    lab = user.parent / "cart.py"
    lab.write_text("def labeler(obs, info):\n    return {'left'} if obs[0] < -0.05 else set()\n")
    argv = ["--env", "CartPole-v1", "--labeler", f"{lab}:labeler", "--spec", str(spec)]
    status, out, err = _train(capsys, *argv, *SMALL)
    assert status == 0, err
    assert out.startswith("--algo auto: dqn shared + crm (the observation Box(")


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--env", "NoSuch-v7"], "actually: 'NoSuch-v7' (no such id is registered)"),
        (["--env", "no_such_module_xyz:Env"], "no module named 'no_such_module_xyz'"),
        (["--env", "{user}:Nope"], "it has no attribute 'Nope'"),
        (["--env", "{user}:not_callable"], "a class or function that makes a gymnasium env"),
        (["--env", "{user}:an_instance"], "an instance cannot make one per sub-environment"),
        (["--env", "just-text"], "(no such id is registered)"),
        (["--env-kwargs", "{n: 3}"], "expected --env-kwargs as a JSON object"),
        (["--env-kwargs", "[1, 2]"], "actually: list '[1, 2]'"),
        (["--env-kwargs", '{"size": 3}'], "unexpected keyword argument 'size'"),
        (["--labeler", "{user}:unknown_atoms"], "actually: ['elsewhere'] at reset"),
        (["--labeler", "{user}:wrong_type"], "a set of atom names (str), actually: int 3"),
        (["--labeler", "{user}:a_string"], "actually: str 'goal'"),
        (["--labeler", "{user}:raises"], "actually it raised KeyError: 'missing'"),
        (["--labeler", "{user}:nope"], "it has no attribute 'nope'"),
        (["--labeler", "{user}:not_callable"], "to be a function labeler(obs, info)"),
        (["--labeler", "{user}:declared"], "actually: ['goal'] (nothing could ever make them"),
        (["--labeler", "labeler_without_colon"], "expected --labeler as module:attribute"),
        (["--labeler", "no/such/file.py:f"], "no file 'no/such/file.py'"),
        (["--env-wrapper", "{user}:nope"], "it has no attribute 'nope'"),
        (["--map", str(ROOT / "examples/maps/two_colors.txt")], "--map with --env sapientino"),
    ],
)
def test_bad_entries_are_one_sentence_and_exit_1(
    user: Path, argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    base = dict(zip(_walk(user)[::2], _walk(user)[1::2], strict=True))
    given = [a.replace("{user}", str(user)) for a in argv]
    base.update(dict(zip(given[::2], given[1::2], strict=True)))
    flat = [x for kv in base.items() for x in kv]
    status, out, err = _train(capsys, *flat, *SMALL)
    assert status == 1, (out, err)
    assert err.startswith("ldlf train: ") and message in err, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "trained" not in out


def test_named_environments_need_their_flags(capsys: pytest.CaptureFixture[str]) -> None:
    status, _, err = _train(capsys, "--env", "office", *SMALL)
    assert status == 1 and "expected --spec FILE with --env office" in err
    status, _, err = _train(capsys, "--env", "CartPole-v1", "--spec", str(POINT / "abc.ltlf"))
    assert status == 1 and "expected --labeler ENTRY with --env CartPole-v1" in err
    spec = str(POINT / "abc.ltlf")  # atoms a, b, c, hazard: the office has no hazard
    status, _, err = _train(capsys, "--env", "office", "--spec", spec, *SMALL)
    assert status == 1 and "actually: ['hazard'] (nothing could ever make them true)" in err


@pytest.mark.parametrize(
    ("env", "spec", "learner"),
    [
        ("office", "examples/office/coffee.ltlf", "q + hrm"),
        ("four-rooms", "examples/four_rooms/rooms.ltlf", "q + hrm"),
        ("sapientino", None, "q + hrm"),
    ],
)
def test_named_environments_train_with_the_automatic_learner(
    env: str, spec: str | None, learner: str
) -> None:
    torch.set_num_threads(1)
    args = Args(env=env, spec=None if spec is None else str(ROOT / spec), steps=200, num_envs=4)
    res = train(args)
    assert res.args.learner == learner and res.steps >= 200
    # the evaluation helpers build single and vector envs of the same run
    single = env_factory(res.args)()
    obs, info = single.reset(seed=0)
    assert set(obs) == {"automata", "obs"} and "satisfied" in info
    vec = make_vector_env(res.args)
    assert isinstance(vec, VectorTemporalGoalWrapper) and vec.num_envs == 4


def test_four_rooms_trains_with_tabular_q_and_with_a2c_on_its_one_hot_cell() -> None:
    torch.set_num_threads(1)
    spec = str(ROOT / "examples/four_rooms/rooms.ltlf")
    assert train(Args(env="four-rooms", spec=spec, steps=100, num_envs=2, agent=QConfig())).steps
    from ldlf.rl.training.config import A2CConfig

    a2c = Args(env="four-rooms", spec=spec, steps=64, num_envs=2, agent=A2CConfig(n_steps=8))
    res = train(a2c)  # a Discrete(104) cell: the encoder one-hot encodes it
    assert res.steps >= 64 and res.network.encoder.describe() == "onehot(104)"


def test_the_point_task_from_the_command_line_to_the_run_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out_dir = tmp_path / "run"
    argv = [
        "--env", f"{POINT / 'point.py'}:PointRegions",
        "--labeler", f"{POINT / 'point.py'}:labeler",
        "--spec", str(POINT / "abc.ltlf"),
        "--steps", "600", "--num-envs", "4", "--seed", "3", "--log-every", "0",
        "--learning-starts", "100", "--algo", "dqn", "--encoding", "scale",
        "--out", str(out_dir),
    ]  # fmt: skip
    status, out, err = _train(capsys, *argv)
    assert status == 0, err
    meta = json.loads((out_dir / "args.json").read_text())
    assert meta["algo"] == "dqn" and meta["env"].endswith("point.py:PointRegions")
    assert meta["steps"] >= 600 and (out_dir / "model.pt").is_file()
    rows = (out_dir / "episodes.csv").read_text().splitlines()
    assert rows[0].startswith("step,env,return,length,success")
    # the same seed, the same run
    again = tmp_path / "again"
    status, _, _ = _train(capsys, *argv[:-1], str(again))
    assert status == 0
    assert (again / "episodes.csv").read_text() == (out_dir / "episodes.csv").read_text()


def test_auto_chooses_dqn_with_scaled_inputs_for_the_point_task() -> None:
    args = Args(
        env="examples.point.point:PointRegions",
        labeler="examples.point.point:labeler",
        spec=str(POINT / "abc.ltlf"),
    )
    chosen, why = choose_learner(args)
    assert chosen.learner == "dqn shared + crm" and chosen.agent.encoding == "auto"
    assert "is not a small discrete grid" in why


def test_auto_with_box_actions_is_sac_or_a_clear_error() -> None:
    args = Args(
        env="examples.point.point:PointRegions",
        env_kwargs='{"continuous": true}',
        labeler="examples.point.point:labeler",
        spec=str(POINT / "abc.ltlf"),
    )
    if "sac" in ALGORITHMS:
        assert choose_learner(args)[0].algo == "sac"
    else:
        with pytest.raises(ConfigError, match="expected discrete actions for --algo auto"):
            choose_learner(args)


def test_a_trainer_setting_needs_an_algo(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as e:
        main(["train", "--learning-rate", "0.1"])
    assert e.value.code == 2
    assert "--learning-rate: a trainer setting needs --algo NAME" in capsys.readouterr().err


def test_check_env_passes_on_the_product_of_a_made_env() -> None:
    from examples.point.point import labeler

    base = gym.make("CartPole-v1")
    check_env(
        TemporalGoalWrapper(base, [("F left", 1.0)], lambda o, i: set()), skip_render_check=True
    )
    entry = load_entry(f"{POINT / 'point.py'}:PointRegions", "--env")
    env = TemporalGoalWrapper(gym.wrappers.TimeLimit(entry(), 50), str(POINT / "abc.ltlf"), labeler)
    check_env(env, skip_render_check=True)
    assert env.spec is None or env.spec.additional_wrappers  # recorded, so re-creatable


def test_a_labeler_may_take_the_environment() -> None:
    assert not takes_env(lambda obs, info: set())
    assert takes_env(lambda obs, info, env: set()) and takes_env(lambda *a: set())
    assert not takes_env(lambda obs, info, env=None: set())
    seen: list[object] = []

    def lab(obs: object, info: object, env: gym.Env) -> set[str]:
        seen.append(env)
        return {"left"} if env.unwrapped.state[0] < 0 else set()  # type: ignore[attr-defined]

    base = gym.make("CartPole-v1")
    env = TemporalGoalWrapper(base, [("F left", 1.0)], lab)
    env.reset(seed=0)
    env.step(0)
    assert seen == [base, base]
    assert bind_env(len, base) is len  # a builtin without a third parameter: as it is


def test_letter_info_and_its_batch_labeler_agree_with_the_single_wrapper() -> None:
    from examples.point.point import PointRegions, labeler

    atoms = ("a", "b", "c", "hazard")
    vec = SyncVectorEnv([lambda: LetterInfo(PointRegions(speed=0.2), labeler, atoms)] * 3)
    obs, info = vec.reset(seed=[1, 2, 3])
    lab = InfoLetterLabeler(atoms)
    for _ in range(20):
        got = lab(obs, info)
        want = np.array([[a in labeler(o, {}) for a in atoms] for o in obs])
        assert (got == want).all()
        obs, _, _, _, info = vec.step(vec.action_space.sample())
    with pytest.raises(ConfigError, match="1 to 16 distinct atoms"):
        InfoLetterLabeler(())
    with pytest.raises(LabelError, match="actually: \\['zzz'\\] at reset"):
        LetterInfo(PointRegions(), lambda o, i: {"zzz"}, atoms, atoms).reset(seed=0)


def test_spaces_too_large_for_a_table_say_so() -> None:
    from ldlf.rl.agents.qlearning import RoundedIndex

    image = gym.spaces.Box(0, 255, (7, 7, 3), np.uint8)
    with pytest.raises(ConfigError, match="the observation space is too large for a table"):
        RoundedIndex.for_space(image)
    assert RoundedIndex.for_space(gym.spaces.MultiDiscrete([3, 4])).size == 12
    assert is_grid(gym.spaces.MultiDiscrete([3, 4])) and not is_grid(image)


def test_tabular_q_given_a_sync_vector_of_wrappers_says_what_it_needs() -> None:
    from ldlf.rl.agents.qlearning import TabularQ

    spec = str(ROOT / "examples/office/coffee.ltlf")
    sync = make_vector_env(Args(env="office", spec=spec, num_envs=2, vector="sync"))
    with pytest.raises(ConfigError, match="expected the batched product.*actually: SyncVectorEnv"):
        TabularQ(sync)  # type: ignore[arg-type]


def test_resolve_environment_reports_the_spaces() -> None:
    env = resolve_environment(
        Args(env="four-rooms", spec=str(ROOT / "examples/four_rooms/rooms.ltlf"))
    )
    assert env.observation_space == gym.spaces.Discrete(104) and env.grid
    assert env.start_letters is None  # episodes start in a room: not unlabelled


@pytest.mark.parametrize(
    "space",
    [
        gym.spaces.Box(0, 255, (2835,), np.uint8),  # MiniGrid's FlatObsWrapper: 256 ** 2835 cells
        gym.spaces.MultiDiscrete([256] * 2835),
    ],
)
def test_is_grid_of_a_huge_space_is_false_without_an_overflow_warning(space: gym.Space) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert not is_grid(space)
