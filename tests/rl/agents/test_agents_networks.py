"""ldlf.rl.agents.networks: shapes, head selection by automaton state, gradients, init, indexing."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from ldlf.rl import joint_index, one_hot_automata
from ldlf.rl.agents import HeadIndexer, HeadLinear, layer_init, make_network

torch.set_num_threads(1)

NVEC = [4]
KINDS = ["separate", "shared", "flat"]


def _batch(
    n: int = 12,
    nvec: list[int] | None = None,
    seed: int = 0,
) -> tuple[torch.Tensor, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    nvec = NVEC if nvec is None else nvec
    obs = torch.rand(n, 4, generator=g) * 2 - 1
    auto = torch.stack([torch.randint(k, (n,), generator=g) for k in nvec], dim=1)
    return obs, auto


@pytest.mark.parametrize("kind", KINDS)
def test_shapes_and_sampling(kind: str) -> None:
    net = make_network(kind, 4, 5, [4, 3], hidden=(16, 8), seed=0)
    obs, auto = _batch(7, [4, 3])
    logits, value = net(obs, auto)
    assert logits.shape == (7, 5) and value.shape == (7,)
    g = torch.Generator().manual_seed(1)
    a, logp, ent, v = net.get_action_and_value(obs, auto, generator=g)
    assert a.shape == logp.shape == ent.shape == v.shape == (7,)
    assert a.dtype == torch.long and ((a >= 0) & (a < 5)).all()
    torch.testing.assert_close(v, value)
    torch.testing.assert_close(net.get_value(obs, auto), value)
    # evaluating given actions returns their log-probabilities
    _, logp2, _, _ = net.get_action_and_value(obs, auto, a)
    torch.testing.assert_close(logp2, torch.log_softmax(logits, -1).gather(1, a[:, None])[:, 0])
    assert net.num_heads == (1 if kind == "flat" else 12) or kind == "flat"


def _head_params(net: torch.nn.Module) -> list[torch.nn.Parameter]:
    return [m.weight for m in net.modules() if isinstance(m, HeadLinear)] + [
        m.bias for m in net.modules() if isinstance(m, HeadLinear)
    ]


@pytest.mark.parametrize("kind", ["separate", "shared"])
def test_each_sample_uses_the_head_of_its_automaton_state(kind: str) -> None:
    net = make_network(kind, 4, 5, NVEC, hidden=(16, 8), seed=0)
    obs, auto = _batch(40)
    logits, value = net(obs, auto)
    for k in range(4):
        mine = auto[:, 0] == k
        assert mine.any() and (~mine).any()
        other = make_network(kind, 4, 5, NVEC, hidden=(16, 8), seed=0)
        with torch.no_grad():  # scramble every head except k
            for p in _head_params(other):
                keep = p.data[k].clone()
                p.data.normal_()
                p.data[k] = keep
        l2, v2 = other(obs, auto)
        torch.testing.assert_close(l2[mine], logits[mine])
        torch.testing.assert_close(v2[mine], value[mine])
        assert not torch.allclose(l2[~mine], logits[~mine])
        assert not torch.allclose(v2[~mine], value[~mine])


def test_separate_experts_equal_independent_networks() -> None:
    """Expert k alone, as a plain MLP, gives the outputs of the samples in state k."""
    net = make_network("separate", 4, 5, NVEC, hidden=(16, 8))
    obs, auto = _batch(20)
    logits, value = net(obs, auto)
    x = net.encoder(obs)
    for k in range(4):
        h = x
        tower = net.towers["policy"]
        layers = [*tower.hidden, tower.out]
        for i, layer in enumerate(layers):
            h = h @ layer.weight[k].T + layer.bias[k]
            h = torch.tanh(h) if i < len(layers) - 1 else h
        mine = auto[:, 0] == k
        torch.testing.assert_close(h[mine], logits[mine])


def test_gradient_flows_only_into_the_selected_experts() -> None:
    net = make_network("separate", 4, 5, NVEC, hidden=(16, 8))
    obs, auto = _batch(30)
    auto[:, 0] = torch.where(auto[:, 0] == 3, torch.zeros_like(auto[:, 0]), auto[:, 0])
    auto[:3, 0] = torch.tensor([0, 1, 2])  # heads 0, 1, 2 used; head 3 never
    logits, value = net(obs, auto)
    (logits.square().sum() + value.sum()).backward()
    for p in _head_params(net):
        assert p.grad is not None
        assert torch.count_nonzero(p.grad[3]) == 0
        for k in range(3):
            assert torch.count_nonzero(p.grad[k]) > 0
    # a batch of head-1 samples only: every other expert gets exactly zero gradient
    net.zero_grad()
    one = torch.ones(8, 1, dtype=torch.long)
    lo, va = net(obs[:8], one)
    (lo.sum() + va.sum()).backward()
    for p in _head_params(net):
        assert torch.count_nonzero(p.grad[1]) > 0
        assert torch.count_nonzero(p.grad[[0, 2, 3]]) == 0


def test_shared_trunk_gets_gradient_heads_only_selected() -> None:
    net = make_network("shared", 4, 5, NVEC, hidden=(16, 8))
    obs, _ = _batch(8)
    lo, va = net(obs, torch.full((8, 1), 2))
    (lo.sum() + va.sum()).backward()
    for p in (*net.towers["policy"].hidden.parameters(), *net.towers["value"].hidden.parameters()):
        assert torch.count_nonzero(p.grad) > 0
    for p in _head_params(net):
        assert torch.count_nonzero(p.grad[2]) > 0
        assert torch.count_nonzero(p.grad[[0, 1, 3]]) == 0


def test_parameter_counts_shared_is_lighter() -> None:
    def count(kind: str) -> int:
        return sum(p.numel() for p in make_network(kind, 4, 5, NVEC, seed=0).parameters())

    assert count("shared") < count("separate")
    assert count("separate") == 4 * count("flat") - 4 * 2 * 64 * 4  # flat has 4 extra inputs


def test_flat_network_sees_the_automaton_state() -> None:
    net = make_network("flat", 4, 5, NVEC, hidden=(16,))
    obs, _ = _batch(6)
    a = net(obs, torch.zeros(6, 1, dtype=torch.long))[1]
    b = net(obs, torch.full((6, 1), 3))[1]
    assert not torch.allclose(a, b)


def test_head_indexer_matches_the_wrapper_helpers() -> None:
    nvec = [3, 2, 4]
    rng = np.random.default_rng(0)
    q = np.stack([rng.integers(n, size=50) for n in nvec], axis=1)
    ix = HeadIndexer(nvec)
    assert ix.num_heads == 24
    assert ix.heads(torch.from_numpy(q)).tolist() == joint_index(q, nvec).tolist()
    np.testing.assert_array_equal(
        ix.one_hot(torch.from_numpy(q)).numpy(), one_hot_automata(q, nvec)
    )
    part = HeadIndexer(nvec, head_goals=[2, 0])
    assert part.num_heads == 12 and part.extra_dim == 2
    assert part.heads(torch.from_numpy(q)).tolist() == (q[:, 2] * 3 + q[:, 0]).tolist()
    np.testing.assert_array_equal(
        part.extra(torch.from_numpy(q)).numpy(), one_hot_automata(q[:, [1]], [2])
    )
    net = make_network("separate", 4, 5, nvec, hidden=(8,), head_goals=[0])
    assert net.num_heads == 3
    assert net(torch.zeros(50, 4), torch.from_numpy(q))[0].shape == (50, 5)


@pytest.mark.parametrize(
    ("nvec", "head_goals"), [([], None), ([0], None), ([3], [1]), ([3, 2], [0, 0])]
)
def test_head_indexer_rejects_bad_input(nvec: list[int], head_goals: list[int] | None) -> None:
    with pytest.raises(ValueError, match="expected"):
        HeadIndexer(nvec, head_goals)


def test_observation_scaling_uses_finite_bounds() -> None:
    net = make_network(
        "shared",
        3,
        2,
        [2],
        obs_low=np.array([0.0, -2.0, -np.inf]),
        obs_high=np.array([10.0, 2.0, np.inf]),
        seed=0,
    )
    x = net.encoder(torch.tensor([[0.0, 2.0, 7.0], [10.0, 0.0, -3.0]]))
    assert x.tolist() == [[-1.0, 1.0, 7.0], [1.0, 0.0, -3.0]]


def test_layer_init_and_seeding() -> None:
    lin = layer_init(torch.nn.Linear(8, 4), std=0.01, bias=0.5)
    torch.testing.assert_close(lin.weight @ lin.weight.T, 1e-4 * torch.eye(4))
    assert (lin.bias == 0.5).all()
    head = HeadLinear(8, 4, num_heads=3, std=2.0)
    for k in range(3):
        torch.testing.assert_close(head.weight[k] @ head.weight[k].T, 4.0 * torch.eye(4))
    state = torch.get_rng_state()
    a = make_network("separate", 4, 5, NVEC, seed=3)
    assert torch.equal(state, torch.get_rng_state())  # the global generator is untouched
    b = make_network("separate", 4, 5, NVEC, seed=3)
    c = make_network("separate", 4, 5, NVEC, seed=4)
    pa, pb, pc = (torch.cat([p.flatten() for p in n.parameters()]) for n in (a, b, c))
    assert torch.equal(pa, pb) and not torch.equal(pa, pc)


def test_make_network_rejects_bad_arguments() -> None:
    with pytest.raises(ValueError, match="expected a network kind"):
        make_network("lstm", 4, 5, NVEC)
    with pytest.raises(ValueError, match="positive hidden"):
        make_network("flat", 4, 5, NVEC, hidden=(0,))
    with pytest.raises(ValueError, match="hidden layer"):
        make_network("shared", 4, 5, NVEC, hidden=())
    with pytest.raises(ValueError, match="obs_low"):
        make_network("flat", 4, 5, NVEC, obs_low=np.zeros(3), obs_high=np.ones(3))


def test_head_linear_strategies_agree() -> None:
    """All heads at once + gather, and per-sample weight gather: same outputs and gradients."""
    fast = HeadLinear(6, 3, num_heads=5)
    slow = HeadLinear(6, 3, num_heads=5, all_heads_limit=0)
    assert fast.all_heads and not slow.all_heads
    slow.load_state_dict(fast.state_dict())
    x = torch.randn(9, 6, generator=torch.Generator().manual_seed(0))
    idx = torch.tensor([0, 4, 4, 2, 1, 0, 2, 2, 4])
    ya, yb = fast(x, idx), slow(x, idx)
    torch.testing.assert_close(ya, yb)
    ya.square().sum().backward()
    yb.square().sum().backward()
    torch.testing.assert_close(fast.weight.grad, slow.weight.grad)
    torch.testing.assert_close(fast.bias.grad, slow.bias.grad)
    assert torch.count_nonzero(fast.weight.grad[3]) == 0  # head 3 unused
