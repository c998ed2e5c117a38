"""One family of networks over the product observation: encoder, trunk kind x head kinds.

A :class:`ProductNetwork` reads a product observation ``{"obs": x, "automata": q}``:

1. the base observation ``x`` (raw flat, :func:`~ldlf.rl.agents.encoders.flatten`) goes
   through an encoder chosen from its space (:func:`~ldlf.rl.agents.encoders.make_encoder`:
   one-hot, scaled vector, CNN, or a Dict of those);
2. the automaton states ``q [B, m]`` pick each sample's head
   (:class:`~ldlf.rl.agents.heads.HeadIndexer`: the joint state of ``head_goals``, the other
   goals' states one-hot appended to the features; ``kind="flat"``: every state one-hot
   appended, one head);
3. one :class:`~ldlf.rl.agents.heads.Tower` per requested *head kind* computes that output,
   its layers per automaton state or not by the *trunk kind* ``"separate"``, ``"shared"`` or
   ``"flat"`` (see :mod:`~ldlf.rl.agents.heads`).

Head kinds (:data:`HEAD_KINDS`), their sizes set by the action space:

======== ============================================ =========================================
head     ``Discrete(n)`` actions                      ``Box`` actions of ``d`` dimensions
======== ============================================ =========================================
policy   ``n`` logits (output gain 0.01)              ``2 d``: mean then log-std (gain 0.01)
value    ``1``: the state value (gain 1)              ``1``
q        ``n`` action values (gain 1)                 ``1``: Q(s, a), the action concatenated
                                                      to the features (pass ``action=``)
======== ============================================ =========================================

The builder is :func:`build_network`; the two interfaces the learners use are subclasses:
:class:`ActorCritic` (heads policy + value, Discrete actions: A2C, PPO, the SB3 and RLlib
policies) and :class:`QNetwork` (head q, Discrete actions: DQN, whose heads are global joint
ids, ``nvec=[num_ids]``).  A SAC agent builds an actor and critics from the same builder::

    actor = build_network(obs_space, box_actions, nvec, heads=("policy",))
    mean, log_std = actor(obs, q)["policy"].chunk(2, dim=-1)
    critic = build_network(obs_space, box_actions, nvec, heads=("q",))   # one per twin
    q_sa = critic(obs, q, action=a)["q"].squeeze(-1)

Hidden layers use ``activation`` (tanh by default with a policy or value head, as the
actor-critic trunks measured in the README; ReLU for Q-networks), weights the orthogonal
:func:`~ldlf.rl.agents.heads.layer_init`.  For the shared kind every tower's hidden layers
draw their initial weights before the output layers (the order of the networks the
project's figures were measured with, so seeded runs keep their weights).

Example:
    >>> from gymnasium import spaces
    >>> net = build_network(spaces.Box(0, 1, (2,)), spaces.Discrete(5), [4],
    ...                     heads=("policy", "value"), seed=0)
    >>> logits, value = net(torch.zeros(3, 2), torch.tensor([[0], [1], [3]]))
    >>> type(net).__name__, logits.shape, value.shape, net.num_heads
    ('ActorCritic', torch.Size([3, 5]), torch.Size([3]), 4)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from gymnasium import spaces
from torch import nn
from torch.distributions import Categorical

from ldlf.errors import ConfigError
from ldlf.rl.agents.config import NETWORK_KINDS
from ldlf.rl.agents.encoders import MAX_INPUTS, Encoder, flat_size, make_encoder
from ldlf.rl.agents.heads import HeadIndexer, HeadLinear, Tower, layer_init

__all__ = [
    "ProductNetwork",
    "ActorCritic",
    "QNetwork",
    "build_network",
    "make_network",
    "network_for_spaces",
    "product_spaces",
    "split_product",
    "NETWORK_KINDS",
    "HEAD_KINDS",
    "HeadIndexer",
    "HeadLinear",
    "layer_init",
]

#: the outputs a network can have (see the module docstring)
HEAD_KINDS: tuple[str, ...] = ("policy", "value", "q")
_OUT_STD = {"policy": 0.01, "value": 1.0, "q": 1.0}


def _action_size(space: spaces.Space[Any]) -> int:
    if isinstance(space, spaces.Discrete):
        return int(space.n)
    if isinstance(space, spaces.Box) and len(space.shape) == 1:
        return int(space.shape[0])
    raise ConfigError(
        f"expected a Discrete or a one-dimensional Box action space, actually: {space}"
    )


class ProductNetwork(nn.Module):
    """Encoder, head indexer and one tower per head kind (see the module docstring).

    Args:
        obs_space: the base observation space (the product's ``"obs"``).
        action_space: ``Discrete`` or a one-dimensional ``Box``.
        nvec: the automaton sizes (the ``"automata"`` space's ``nvec``; DQN: ``[num_ids]``).
        kind: the trunk kind, one of :data:`NETWORK_KINDS`.
        heads: the head kinds, distinct, from :data:`HEAD_KINDS`.
        hidden: hidden layer sizes of every tower.
        encoding: the observation encoding (:data:`~ldlf.rl.agents.encoders.ENCODINGS`).
        normalize: running normalisation of scaled vector observations.
        activation: ``"tanh"`` or ``"relu"``; None: tanh with a policy or value head, else relu.
        head_goals: the goals whose joint state picks the head (see ``HeadIndexer``).
        max_inputs: the largest encoded observation allowed.

    Attributes:
        encoder: the observation encoder.
        indexer: the head indexer.
        towers: one :class:`~ldlf.rl.agents.heads.Tower` per head kind.
        obs_dim: the raw flat observation size the network reads.
        in_features: the towers' input size (encoded observation plus automaton one-hots).
    """

    def __init__(
        self,
        obs_space: spaces.Space[Any],
        action_space: spaces.Space[Any],
        nvec: Sequence[int] | np.ndarray,
        *,
        kind: str = "shared",
        heads: Sequence[str] = ("policy", "value"),
        hidden: Sequence[int] = (64, 64),
        encoding: str = "auto",
        normalize: bool = False,
        activation: str | None = None,
        head_goals: Sequence[int] | None = None,
        max_inputs: int = MAX_INPUTS,
    ) -> None:
        """Build the encoder, the indexer and the towers."""
        super().__init__()
        if kind not in NETWORK_KINDS:
            raise ConfigError(f"expected a network kind in {NETWORK_KINDS}, actually: {kind!r}")
        names = tuple(heads)
        if not names or len(set(names)) != len(names) or not set(names) <= set(HEAD_KINDS):
            raise ConfigError(f"expected distinct heads from {HEAD_KINDS}, actually: {names}")
        hidden = tuple(int(h) for h in hidden)
        if any(h < 1 for h in hidden):
            raise ConfigError(f"expected positive hidden sizes, actually: {list(hidden)}")
        if kind == "shared" and not hidden:
            raise ConfigError("expected at least one hidden layer for a shared trunk")
        if activation is None:
            activation = "tanh" if {"policy", "value"} & set(names) else "relu"
        self.kind, self.head_names, self.hidden_sizes = kind, names, hidden
        self.obs_space, self.action_space = obs_space, action_space
        self.discrete = isinstance(action_space, spaces.Discrete)
        self.num_actions = _action_size(action_space)
        self.obs_dim = flat_size(obs_space)
        self.encoder: Encoder = make_encoder(
            obs_space, encoding, normalize=normalize, max_inputs=max_inputs
        )
        self.indexer = HeadIndexer(nvec, None if kind == "flat" else head_goals)
        extra = sum(self.indexer.nvec) if kind == "flat" else self.indexer.extra_dim
        self.in_features = self.encoder.out_features + extra
        heads_n = 1 if kind == "flat" else self.indexer.num_heads

        def sizes(name: str) -> list[int]:
            act = self.num_actions if name == "q" and not self.discrete else 0
            return [self.in_features + act, *hidden]

        def out(name: str) -> nn.Module:
            n = {
                "policy": self.num_actions if self.discrete else 2 * self.num_actions,
                "value": 1,
                "q": self.num_actions if self.discrete else 1,
            }[name]
            width = sizes(name)[-1]
            return Tower.output_layer(kind, width, n, heads_n, std=_OUT_STD[name])

        if kind == "shared":  # hidden layers first (see the module docstring)
            trunks = [Tower.hidden_layers(kind, sizes(n), heads_n) for n in names]
            outs = [out(n) for n in names]
        else:
            trunks, outs = [], []
            for n in names:
                trunks.append(Tower.hidden_layers(kind, sizes(n), heads_n))
                outs.append(out(n))
        self.towers = nn.ModuleDict(
            {n: Tower(kind, t, o, activation) for n, t, o in zip(names, trunks, outs, strict=True)}
        )

    @property
    def num_heads(self) -> int:
        """The number of heads (automaton states that select an expert)."""
        return self.indexer.num_heads

    def inputs(
        self, obs: torch.Tensor, automata: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """The towers' input ``[B, in_features]`` and each sample's head index ``[B]``."""
        x = self.encoder(obs.reshape(obs.shape[0], -1))
        if self.kind == "flat":
            x = torch.cat([x, self.indexer.one_hot(automata)], dim=1)
            return x, torch.zeros(x.shape[0], dtype=torch.long, device=x.device)
        if self.indexer.extra_dim:
            x = torch.cat([x, self.indexer.extra(automata)], dim=1)
        return x, self.indexer.heads(automata)

    def head(
        self, name: str, x: torch.Tensor, idx: torch.Tensor, action: torch.Tensor | None = None
    ) -> torch.Tensor:
        """Head ``name`` on inputs of :meth:`inputs` (``action``: Q(s, a) of Box actions)."""
        if name == "q" and not self.discrete:
            if action is None:
                raise ConfigError("expected the action for Q(s, a) with Box actions")
            x = torch.cat([x, action.float().reshape(x.shape[0], -1)], dim=1)
        out: torch.Tensor = self.towers[name](x, idx)
        return out

    def outputs(
        self, obs: torch.Tensor, automata: torch.Tensor, action: torch.Tensor | None = None
    ) -> dict[str, torch.Tensor]:
        """Every head's output, by name."""
        x, idx = self.inputs(obs, automata)
        return {n: self.head(n, x, idx, action) for n in self.head_names}

    def forward(self, obs: torch.Tensor, automata: torch.Tensor, *args: Any) -> Any:
        """Every head's output, by name (subclasses return their interface's tuple)."""
        return self.outputs(obs, automata, *args)

    @torch.no_grad()
    def observe(self, obs: torch.Tensor) -> None:
        """Update the encoder's running statistics from observations acted on (once each)."""
        self.encoder.observe(obs.reshape(obs.shape[0], -1))

    def describe(self) -> str:
        """``'shared network, heads policy+value, encoder onehot(23), hidden 64,64'``."""
        return (
            f"{self.kind} network, heads {'+'.join(self.head_names)}, encoder "
            f"{self.encoder.describe()}, hidden {','.join(map(str, self.hidden_sizes))}"
        )


class ActorCritic(ProductNetwork):
    """Policy and value heads, Discrete actions: ``forward(obs, automata) -> (logits, value)``.

    Built by :func:`build_network` with ``heads=("policy", "value")`` (or :func:`make_network`
    for a plain ``Box`` observation).  cleanrl's ``get_value`` / ``get_action_and_value``.

    Example:
        >>> net = make_network("separate", 4, 5, [4], hidden=(8,))
        >>> logits, value = net(torch.zeros(3, 4), torch.tensor([[0], [1], [3]]))
        >>> logits.shape, value.shape, net.num_heads
        (torch.Size([3, 5]), torch.Size([3]), 4)
    """

    def __init__(
        self,
        obs_space: spaces.Space[Any],
        action_space: spaces.Space[Any],
        nvec: Sequence[int] | np.ndarray,
        **kwargs: Any,
    ) -> None:
        """A :class:`ProductNetwork` with heads policy and value (see its arguments)."""
        kwargs.setdefault("heads", ("policy", "value"))
        super().__init__(obs_space, action_space, nvec, **kwargs)
        if not self.discrete or set(self.head_names) != {"policy", "value"}:
            raise ConfigError(
                f"expected policy and value heads over Discrete actions, actually: heads "
                f"{self.head_names}, actions {action_space}"
            )

    def forward(
        self, obs: torch.Tensor, automata: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Policy logits ``[B, num_actions]`` and state values ``[B]``."""
        x, idx = self.inputs(obs, automata)
        return self.head("policy", x, idx), self.head("value", x, idx).squeeze(-1)

    def get_value(self, obs: torch.Tensor, automata: torch.Tensor) -> torch.Tensor:
        """State values ``[B]``."""
        value: torch.Tensor = self.forward(obs, automata)[1]
        return value

    def get_action_and_value(
        self,
        obs: torch.Tensor,
        automata: torch.Tensor,
        action: torch.Tensor | None = None,
        generator: torch.Generator | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """Sample (or evaluate) actions: ``(action, log_prob, entropy, value)``, each ``[B]``.

        Args:
            obs: ``[B, obs_dim]``.
            automata: ``[B, m]``.
            action: actions to evaluate; sampled from the policy when None.
            generator: the random generator of the sampling (for seeded rollouts).
        """
        logits, value = self.forward(obs, automata)
        dist = Categorical(logits=logits)
        if action is None:
            action = torch.multinomial(dist.probs, 1, generator=generator).squeeze(-1)
        return action, dist.log_prob(action), dist.entropy(), value


class QNetwork(ProductNetwork):
    """Action values of Discrete actions: ``forward(obs [B, d], head [B]) -> Q [B, A]``.

    The head is an integer per sample (DQN: the global joint ids of
    :class:`~ldlf.rl.agents.offpolicy.ProductTasks`), i.e. ``nvec=[num_heads]``.
    :meth:`values` evaluates several heads per sample (``[B, K]`` -> ``[B, K, A]``, the
    counterfactual batch): a shared tower computes its hidden layers once and every head in
    one matrix product; the other kinds repeat the observation.

    Example:
        >>> from gymnasium import spaces
        >>> net = QNetwork(spaces.Box(0, 1, (4,)), spaces.Discrete(5), 3, hidden=(8,))
        >>> net(torch.zeros(2, 4), torch.tensor([0, 2])).shape
        torch.Size([2, 5])
        >>> heads = torch.tensor([[0, 1, 2], [2, 2, 0]])
        >>> torch.allclose(net.values(torch.ones(2, 4), heads)[1, 2],
        ...                net(torch.ones(1, 4), torch.tensor([0]))[0])
        True
    """

    def __init__(
        self,
        obs_space: spaces.Space[Any],
        action_space: spaces.Space[Any],
        num_heads: int,
        **kwargs: Any,
    ) -> None:
        """A :class:`ProductNetwork` with head q over ``num_heads`` heads (see its arguments)."""
        if int(num_heads) < 1:
            raise ConfigError(f"expected num_heads >= 1, actually: {num_heads}")
        kwargs.setdefault("heads", ("q",))
        super().__init__(obs_space, action_space, [int(num_heads)], **kwargs)
        if not self.discrete or self.head_names != ("q",):
            raise ConfigError(
                f"expected one q head over Discrete actions, actually: heads {self.head_names}, "
                f"actions {action_space}"
            )

    @property
    def num_heads(self) -> int:
        """The number of heads (joint ids), also for the flat kind."""
        return self.indexer.nvec[0]

    def forward(self, obs: torch.Tensor, head: torch.Tensor) -> torch.Tensor:
        """Action values ``[B, A]`` of each sample's head."""
        x, idx = self.inputs(obs, head.long().reshape(-1, 1))
        return self.head("q", x, idx)

    def values(self, obs: torch.Tensor, heads: torch.Tensor) -> torch.Tensor:
        """Action values ``[B, K, A]`` of the heads ``[B, K]`` of each sample."""
        b, k = heads.shape
        if self.kind == "shared":
            x, _ = self.inputs(obs, heads[:, :1].long())
            tower = self.towers["q"]
            assert isinstance(tower, Tower)
            every = tower.every_head(x)  # [B, H, A]
            idx = heads.long().unsqueeze(-1).expand(-1, -1, self.num_actions)
            return every.gather(1, idx)
        rep = obs.reshape(b, -1).repeat_interleave(k, dim=0)
        return self.forward(rep, heads.reshape(-1)).reshape(b, k, self.num_actions)


def build_network(
    obs_space: spaces.Space[Any],
    action_space: spaces.Space[Any],
    nvec: Sequence[int] | np.ndarray,
    *,
    kind: str = "shared",
    heads: Sequence[str] = ("policy", "value"),
    hidden: Sequence[int] = (64, 64),
    encoding: str = "auto",
    normalize: bool = False,
    activation: str | None = None,
    head_goals: Sequence[int] | None = None,
    max_inputs: int = MAX_INPUTS,
    seed: int | None = None,
) -> ProductNetwork:
    """The network of ``kind`` with ``heads`` for these spaces (see the module docstring).

    Discrete actions with heads policy + value give an :class:`ActorCritic`, with head q a
    :class:`QNetwork` (``nvec`` then has one entry, the number of heads); anything else a
    :class:`ProductNetwork` whose ``forward`` returns a dict by head name.

    Args:
        obs_space: the base observation space (the product's ``"obs"``).
        action_space: ``Discrete`` or a one-dimensional ``Box``.
        nvec: the automaton sizes.
        kind: ``"separate"``, ``"shared"`` or ``"flat"``.
        heads: the head kinds (:data:`HEAD_KINDS`).
        hidden: hidden layer sizes.
        encoding: the observation encoding (``"auto"``: from the space).
        normalize: running normalisation of scaled vector observations.
        activation: ``"tanh"``, ``"relu"``, or None (tanh with policy/value heads, else relu).
        head_goals: see :class:`~ldlf.rl.agents.heads.HeadIndexer`.
        max_inputs: the largest encoded observation allowed.
        seed: seeds the weight initialisation without touching the global torch generator;
            None uses the global generator.

    Raises:
        ConfigError: an unknown kind, head or encoding, bad sizes, spaces without an
            encoder, or an encoded input larger than ``max_inputs``.

    Example:
        >>> from gymnasium import spaces
        >>> obs, acts = spaces.Box(0, 1, (4,)), spaces.Box(-1, 1, (2,))
        >>> actor = build_network(obs, acts, [3], heads=("policy",), seed=0)
        >>> actor(torch.zeros(1, 4), torch.tensor([[2]]))["policy"].shape   # mean, log-std
        torch.Size([1, 4])
        >>> critic = build_network(obs, acts, [3], heads=("q",), seed=0)
        >>> critic(torch.zeros(1, 4), torch.tensor([[2]]), torch.zeros(1, 2))["q"].shape
        torch.Size([1, 1])
    """
    names = tuple(heads)
    discrete = isinstance(action_space, spaces.Discrete)
    kw: dict[str, Any] = {
        "kind": kind,
        "heads": names,
        "hidden": hidden,
        "encoding": encoding,
        "normalize": normalize,
        "activation": activation,
        "head_goals": head_goals,
        "max_inputs": max_inputs,
    }

    def build() -> ProductNetwork:
        if discrete and set(names) == {"policy", "value"}:
            return ActorCritic(obs_space, action_space, nvec, **kw)
        if discrete and names == ("q",):
            n = [int(v) for v in np.asarray(nvec).ravel()]
            if len(n) != 1:
                raise ConfigError(f"expected nvec [num_heads] for a q network, actually: {n}")
            del kw["head_goals"]
            return QNetwork(obs_space, action_space, n[0], **kw)
        return ProductNetwork(obs_space, action_space, nvec, **kw)

    if seed is None:
        return build()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(int(seed))
        return build()


def make_network(
    kind: str,
    obs_dim: int,
    num_actions: int,
    nvec: Sequence[int] | np.ndarray,
    *,
    hidden: Sequence[int] = (64, 64),
    obs_low: np.ndarray | None = None,
    obs_high: np.ndarray | None = None,
    head_goals: Sequence[int] | None = None,
    encoding: str = "scale",
    seed: int | None = None,
) -> ActorCritic:
    """An :class:`ActorCritic` for a flat ``Box`` of ``obs_dim`` and ``num_actions`` actions.

    The bounds default to unbounded; ``encoding`` to ``"scale"`` (a plain ``Box`` says
    nothing else).  For other spaces use :func:`build_network` or :func:`network_for_spaces`.

    Example:
        >>> a = make_network("shared", 4, 5, [4], seed=0)
        >>> b = make_network("shared", 4, 5, [4], seed=0)
        >>> all(torch.equal(x, y) for x, y in zip(a.parameters(), b.parameters()))
        True
    """
    if obs_dim < 1 or num_actions < 1:
        raise ConfigError(
            f"expected obs_dim >= 1 and num_actions >= 1, actually: {obs_dim}, {num_actions}"
        )
    low = np.full(obs_dim, -np.inf) if obs_low is None else np.asarray(obs_low, float).ravel()
    high = np.full(obs_dim, np.inf) if obs_high is None else np.asarray(obs_high, float).ravel()
    if low.shape != (obs_dim,) or high.shape != (obs_dim,):
        raise ConfigError(
            f"expected obs_low and obs_high of size {obs_dim}, actually: {low.shape}, {high.shape}"
        )
    box = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
    net = build_network(
        box,
        spaces.Discrete(int(num_actions)),
        nvec,
        kind=kind,
        heads=("policy", "value"),
        hidden=hidden,
        encoding=encoding,
        head_goals=head_goals,
        seed=seed,
    )
    assert isinstance(net, ActorCritic)
    return net


def split_product(space: spaces.Space[Any]) -> tuple[spaces.Space[Any], np.ndarray]:
    """``(obs_space, nvec)`` of a product observation space (or of a plain base space).

    Args:
        space: ``Dict({"obs": ..., "automata": MultiDiscrete})``, or any other space, read
            as a product with one single-state automaton.

    Raises:
        ConfigError: an ``"automata"`` part that is not ``MultiDiscrete``.
    """
    if isinstance(space, spaces.Dict) and set(space.spaces) >= {"obs", "automata"}:
        auto = space["automata"]
        if not isinstance(auto, spaces.MultiDiscrete):
            raise ConfigError(
                f"expected the 'automata' space to be MultiDiscrete, actually: {auto}"
            )
        return space["obs"], np.asarray(auto.nvec, dtype=np.int64).ravel()
    return space, np.array([1], dtype=np.int64)


def product_spaces(space: spaces.Space[Any]) -> tuple[int, np.ndarray, np.ndarray, np.ndarray]:
    """``(obs_dim, nvec, obs_low, obs_high)`` of a single product observation space.

    ``obs_dim`` is the raw flat size (:func:`~ldlf.rl.agents.encoders.flat_size`); the
    bounds are the flattened ``Box`` bounds, infinite for other kinds of base space.

    Example:
        >>> from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
        >>> from ldlf import rl
        >>> base = SapientinoCase()
        >>> env = rl.TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
        >>> product_spaces(env.observation_space)[:2]
        (4, array([4]))
    """
    obs, nvec = split_product(space)
    d = flat_size(obs)
    if isinstance(obs, spaces.Box):
        low = np.asarray(obs.low, dtype=np.float64).ravel()
        high = np.asarray(obs.high, dtype=np.float64).ravel()
    else:
        low, high = np.full(d, -np.inf), np.full(d, np.inf)
    return d, nvec, low, high


def network_for_spaces(
    kind: str,
    observation_space: spaces.Space[Any],
    action_space: spaces.Space[Any],
    *,
    hidden: Sequence[int] = (64, 64),
    encoding: str = "auto",
    normalize: bool = False,
    seed: int | None = None,
) -> ActorCritic:
    """The :class:`ActorCritic` for a product env's observation and action spaces.

    Args:
        kind: ``"separate"``, ``"shared"`` or ``"flat"``.
        observation_space: one env's product observation space (see :func:`split_product`).
        action_space: one env's ``Discrete`` action space.
        hidden: hidden layer sizes.
        encoding: the observation encoding (``"auto"``: from the space).
        normalize: running normalisation of scaled vector observations.
        seed: seeds the weight initialisation; None uses the global torch generator.

    Raises:
        ConfigError: not a ``Discrete`` action space, or a space without an encoder.

    Example:
        >>> from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
        >>> from ldlf import rl
        >>> base = SapientinoCase()
        >>> env = rl.TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
        >>> net = network_for_spaces("shared", env.observation_space, env.action_space, seed=0)
        >>> net.num_heads, net.encoder.describe()
        (4, 'onehot(23)')
    """
    if not isinstance(action_space, spaces.Discrete):
        raise ConfigError(f"expected a Discrete action space, actually: {action_space}")
    obs, nvec = split_product(observation_space)
    net = build_network(
        obs,
        action_space,
        nvec,
        kind=kind,
        heads=("policy", "value"),
        hidden=hidden,
        encoding=encoding,
        normalize=normalize,
        seed=seed,
    )
    assert isinstance(net, ActorCritic)
    return net
