"""ldlf.rl.agents.encoders: each encoder on its space kind, the choice from the space, sizes."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from gymnasium import spaces

from ldlf.errors import ConfigError
from ldlf.rl.agents.encoders import (
    DictEncoder,
    ImageEncoder,
    OneHotEncoder,
    RunningNorm,
    ScaleEncoder,
    flat_size,
    flatten,
    make_encoder,
    stack,
)
from ldlf.rl.envs import SapientinoCase
from ldlf.rl.spaces import GridBox

torch.set_num_threads(1)


def test_discrete_one_hot_is_exact() -> None:
    space = spaces.Discrete(6, start=-2)
    enc = make_encoder(space)
    assert isinstance(enc, OneHotEncoder) and enc.out_features == 6
    values = np.arange(-2, 4)
    x = torch.from_numpy(flatten(space, values))
    assert x.shape == (6, 1)
    torch.testing.assert_close(enc(x), torch.eye(6))


def test_multidiscrete_one_hot_per_coordinate() -> None:
    space = spaces.MultiDiscrete([3, 2, 4])
    enc = make_encoder(space)
    assert enc.describe() == "onehot(9)"
    out = enc(torch.tensor([[2.0, 0.0, 3.0], [0.0, 1.0, 0.0]]))
    assert [torch.nonzero(r).flatten().tolist() for r in out] == [[2, 3, 8], [0, 4, 5]]
    assert out.sum(1).tolist() == [3.0, 3.0]


def test_box_vectors_are_scaled_where_bounded_and_normalised_on_request() -> None:
    space = spaces.Box(
        np.array([0, -2, -np.inf], np.float32), np.array([10, 2, np.inf], np.float32)
    )
    enc = make_encoder(space)
    assert isinstance(enc, ScaleEncoder) and enc.describe() == "scale(3)"
    assert enc(torch.tensor([[0.0, 2.0, 7.0], [10.0, 0.0, -3.0]])).tolist() == [
        [-1.0, 1.0, 7.0],
        [1.0, 0.0, -3.0],
    ]
    norm = make_encoder(spaces.Box(-np.inf, np.inf, (2,)), normalize=True)
    assert norm.describe() == "scale+norm(2)"
    x = torch.randn(500, 2, generator=torch.Generator().manual_seed(0)) * 5 + 3
    before = norm(x)
    torch.testing.assert_close(before, x.clamp(-10, 10))  # no statistics yet: only the clip
    norm.observe(x)
    y = norm(x)
    assert torch.allclose(y.mean(0), torch.zeros(2), atol=1e-4)
    assert torch.allclose(y.std(0), torch.ones(2), atol=1e-2)


def test_running_norm_merges_batches_like_one() -> None:
    x = torch.randn(300, 3, generator=torch.Generator().manual_seed(1)) * 2 + 1
    one, parts = RunningNorm(3), RunningNorm(3)
    one.update(x)
    for chunk in x.split(70):
        parts.update(chunk)
    torch.testing.assert_close(one.mean, parts.mean)
    torch.testing.assert_close(one.var, parts.var)
    torch.testing.assert_close(one.mean, x.double().mean(0))


def test_sapientino_grid_keeps_its_per_coordinate_one_hot() -> None:
    env = SapientinoCase()
    assert isinstance(env.observation_space, GridBox)
    enc = make_encoder(env.observation_space)
    assert isinstance(enc, OneHotEncoder) and enc.out_features == 23  # 10 + 7 + 3 + 3
    out = enc(torch.tensor([[3.0, 2.0, 6e-17, 1.0]]))
    assert torch.nonzero(out[0]).flatten().tolist() == [3, 12, 18, 22]
    # a continuous Box with the same bounds is scaled, not rounded
    plain = spaces.Box(env.observation_space.low, env.observation_space.high)
    assert make_encoder(plain).describe() == "scale(4)"
    continuous = SapientinoCase(dynamics="continuous")
    assert make_encoder(continuous.observation_space).describe() == "scale(7)"


@pytest.mark.parametrize(
    ("shape", "kind", "features"),
    [
        ((7, 7, 3), "minigrid", 64),
        ((5, 5, 3), "minigrid", 256),
        ((84, 84), "nature", 512),
        ((4, 84, 84), "nature", 512),
    ],
)
def test_images_get_a_cnn(shape: tuple[int, ...], kind: str, features: int) -> None:
    space = spaces.Box(0, 255, shape, np.uint8)
    torch.manual_seed(0)
    enc = make_encoder(space) if min(shape[-2:]) >= 7 else make_encoder(space, "cnn")
    assert isinstance(enc, ImageEncoder) and enc.describe().startswith(f"cnn-{kind}")
    obs = np.stack([space.sample() for _ in range(3)])
    x = torch.from_numpy(flatten(space, obs))
    assert x.shape == (3, int(np.prod(shape)))
    out = enc(x)
    assert out.shape == (3, features) and torch.isfinite(out).all()
    out.sum().backward()
    assert all(p.grad is not None for p in enc.parameters())


def test_channels_last_images_are_read_as_images() -> None:
    """A pixel in channel c of an HWC image reaches the conv as channel c, not as a column."""
    enc = ImageEncoder((7, 7, 3), 0, 255)
    img = torch.zeros(1, 7, 7, 3)
    img[0, 2, 5, 1] = 1.0
    seen: dict[str, torch.Tensor] = {}

    def keep(
        module: torch.nn.Module, inputs: tuple[torch.Tensor, ...], output: torch.Tensor
    ) -> None:
        seen["in"] = inputs[0]

    enc.conv[0].register_forward_hook(keep)
    enc(img.reshape(1, -1))
    assert seen["in"].shape == (1, 3, 7, 7) and seen["in"][0, 1, 2, 5] == 1.0


def test_dict_concatenates_each_key_in_a_stable_order() -> None:
    space = spaces.Dict({"v": spaces.Box(-2, 2, (2,)), "pos": spaces.Discrete(3)})
    assert list(space.spaces) == ["pos", "v"]  # gymnasium sorts the keys
    enc = make_encoder(space)
    assert isinstance(enc, DictEncoder) and enc.describe() == "dict(pos: onehot(3), v: scale(2))"
    obs = {"v": np.array([[2.0, -1.0]]), "pos": np.array([1])}
    x = flatten(space, obs)
    assert x.tolist() == [[1.0, 2.0, -1.0]] and flat_size(space) == 3
    assert enc(torch.from_numpy(x)).tolist() == [[0.0, 1.0, 0.0, 1.0, -0.5]]
    same = spaces.Dict({"pos": spaces.Discrete(3), "v": spaces.Box(-2, 2, (2,))})
    assert make_encoder(same).describe() == enc.describe()
    batch = stack(space, [space.sample(), space.sample()])
    assert flatten(space, batch).shape == (2, 3)


def test_nested_dict_and_image_key() -> None:
    space = spaces.Dict(
        {
            "image": spaces.Box(0, 255, (7, 7, 3), np.uint8),
            "dir": spaces.Discrete(4),
            "extra": spaces.Dict({"bits": spaces.MultiBinary(3)}),
        }
    )
    enc = make_encoder(space)
    assert (
        enc.describe()
        == "dict(dir: onehot(4), extra: dict(bits: scale(3)), image: cnn-minigrid(7x7x3))"
    )
    assert enc.out_features == 4 + 3 + 64
    x = torch.from_numpy(flatten(space, stack(space, [space.sample() for _ in range(2)])))
    assert enc(x).shape == (2, 71)


def test_absurdly_large_inputs_are_refused_in_one_sentence() -> None:
    flat = spaces.Box(0, 255, (2835,), np.uint8)  # MiniGrid's FlatObsWrapper
    assert make_encoder(flat).describe() == "scale(2835)"  # auto does not one-hot it
    with pytest.raises(ConfigError, match="725,760"):
        make_encoder(flat, "onehot")
    with pytest.raises(ConfigError, match="at most 100,000 inputs"):
        make_encoder(spaces.Discrete(200_000))
    with pytest.raises(ConfigError, match="use encoding 'cnn'"):
        make_encoder(spaces.Box(0, 1, (400, 400)))


def test_bad_encodings_and_spaces() -> None:
    with pytest.raises(ConfigError, match="expected an encoding in"):
        make_encoder(spaces.Box(0, 1, (2,)), "bits")
    with pytest.raises(ConfigError, match="finite observation bounds"):
        make_encoder(spaces.Box(-np.inf, np.inf, (2,)), "onehot")
    with pytest.raises(ConfigError, match="image shape"):
        make_encoder(spaces.Box(0, 1, (5,)), "cnn")
    with pytest.raises(ConfigError, match="Box, Discrete, MultiDiscrete"):
        make_encoder(spaces.Tuple((spaces.Discrete(2),)))
