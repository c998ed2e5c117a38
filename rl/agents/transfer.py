"""Starting a network from an earlier run's ``model.pt``, across network kinds.

:func:`load_weights` is what ``ldlf train --init-from MODEL`` does.  It reads the state dict
(safely, :func:`~ldlf.rl.agents.checkpoint.load_state`), recognises which kind of
:class:`~ldlf.rl.agents.networks.ActorCritic` wrote it (:func:`describe`: kind, hidden sizes,
heads, input and action sizes, all read from the tensor shapes), and then

* same kind and sizes: loads it as it is;
* a ``shared`` model into a ``separate`` network: copies the shared actor and critic trunks
  into *every* expert's hidden layers and each automaton state's head into that state's
  expert output layer, so the new network starts as exactly the function the old one
  computed (the experts then drift apart as they train);
* anything else -- a ``flat`` model with heads or the other way round, ``separate`` into
  ``shared`` (experts cannot be merged into one trunk), other hidden sizes, another number of
  heads (automaton states), observation or action sizes -- raises one
  :class:`~ldlf.rl.agents.checkpoint.CheckpointError` sentence saying what differs, never torch's
  list of keys.

The observation encoder (its scaling or one-hot buffers, a CNN's weights) comes from the model
too: the weights were learned on inputs encoded that way.

Example:
    >>> import tempfile, torch
    >>> from ldlf.rl.agents import make_network
    >>> path = tempfile.mktemp(suffix=".pt")
    >>> torch.save(make_network("shared", 4, 5, [4], hidden=(8,), seed=0).state_dict(), path)
    >>> net = make_network("separate", 4, 5, [4], hidden=(8,), seed=1)
    >>> load_weights(net, path)
    'copied the shared trunks into each of the 4 experts'
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass

import torch
from torch import nn

from ldlf.rl.agents.checkpoint import CheckpointError, load_state

__all__ = ["NetworkShape", "describe", "load_weights"]

_POLICY = "towers.policy"


@dataclass(frozen=True)
class NetworkShape:
    """What a state dict of an :class:`~ldlf.rl.agents.networks.ActorCritic` is, from its shapes.

    Attributes:
        kind: ``"shared"``, ``"separate"`` or ``"flat"``.
        inputs: the input size of the first layer (observation size, plus the one-hot
            automaton states for ``flat``).
        hidden: the hidden layer sizes.
        actions: the number of actions.
        heads: the number of heads (automaton states), 1 for ``flat``.
    """

    kind: str
    inputs: int
    hidden: tuple[int, ...]
    actions: int
    heads: int

    def text(self) -> str:
        """``'a shared network (hidden 64,64, 4 heads)'``."""
        heads = "" if self.kind == "flat" else f", {self.heads} heads"
        return f"a {self.kind} network (hidden {','.join(map(str, self.hidden))}{heads})"


def _layers(state: dict[str, torch.Tensor], pattern: str) -> list[str]:
    """The weight keys matching ``pattern`` (one group: the layer index), by index."""
    found = []
    for key in state:
        m = re.fullmatch(pattern, key)
        if m:
            found.append((int(m.group(1)), key))
    return [key for _, key in sorted(found)]


def describe(state: dict[str, torch.Tensor]) -> NetworkShape | None:
    """The :class:`NetworkShape` of a state dict, or None when it is no ActorCritic's.

    The kind is read from which layers of the policy tower are per head (three-dimensional
    weights ``[heads, out, in]``): all of them (separate), the output only (shared), none
    (flat).

    Example:
        >>> from ldlf.rl.agents import make_network
        >>> describe(make_network("flat", 4, 5, [3], hidden=(8,)).state_dict())
        NetworkShape(kind='flat', inputs=7, hidden=(8,), actions=5, heads=1)
    """
    out = state.get(f"{_POLICY}.out.weight")
    if not isinstance(out, torch.Tensor) or out.dim() not in (2, 3):
        return None
    hidden = [state[k] for k in _layers(state, rf"{_POLICY}\.hidden\.(\d+)\.weight")]
    per_head = out.dim() == 3
    if per_head and (not hidden or hidden[0].dim() == 3):
        kind = "separate"
    else:
        kind = "shared" if per_head else "flat"
    first = hidden[0] if hidden else out
    return NetworkShape(
        kind,
        int(first.shape[-1]),
        tuple(int(w.shape[-2]) for w in hidden),
        int(out.shape[-2]),
        int(out.shape[0]) if per_head else 1,
    )


def _trunk_into_experts(
    state: dict[str, torch.Tensor], shape: NetworkShape
) -> dict[str, torch.Tensor]:
    """A ``separate`` state dict computing what the ``shared`` ``state`` computes.

    The encoder (buffers and any weights) is copied as it is; every tower's shared hidden
    layers are repeated into each expert.
    """
    out = {k: v for k, v in state.items() if not k.startswith("towers.")}
    k = shape.heads
    for key, value in state.items():
        if not key.startswith("towers."):
            continue
        if ".hidden." in key:
            out[key] = value.unsqueeze(0).repeat(k, *([1] * value.dim()))
        else:
            out[key] = value.clone()
    return out


def load_weights(network: nn.Module, path: str | os.PathLike[str]) -> str:
    """Start ``network`` from the ``model.pt`` at ``path`` (see the module docstring).

    Returns:
        What was done, for the progress output (``'loaded'`` or the transfer made).

    Raises:
        CheckpointError: not a model of ldlf, or one that does not fit (one sentence).
        OSError: the file cannot be read.
    """
    name = os.fspath(path)
    state = load_state(name)
    have, want = describe(state), describe(network.state_dict())
    if have is None or want is None:
        raise CheckpointError(
            f"{name} holds no actor-critic network of ldlf train (no policy tower); expected "
            "the model.pt of an a2c or ppo run"
        )
    if have.kind == "shared" and want.kind == "separate":
        new = _trunk_into_experts(state, have) if _fits(have, want) else None
        done = f"copied the shared trunks into each of the {want.heads} experts"
    elif have.kind == want.kind:
        new = state if _fits(have, want) else None
        done = "loaded"
    else:
        why = (
            "the experts of a separate network cannot be merged into one shared trunk"
            if have.kind == "separate"
            else "a flat network has no per-state heads to map onto"
            if have.kind == "flat"
            else "a flat network's inputs include the one-hot automaton states, which a "
            "network with heads does not read"
        )
        raise CheckpointError(
            f"{name} holds {have.text()}, which cannot start a {want.kind} network: {why}; "
            f"expected a model of the same kind, or a shared one for --network separate"
        )
    if new is None:
        raise CheckpointError(f"{name} holds {have.text()}, which does not fit {_diff(have, want)}")
    network.load_state_dict(new)
    return done


def _fits(have: NetworkShape, want: NetworkShape) -> bool:
    return (have.inputs, have.hidden, have.actions, have.heads) == (
        want.inputs,
        want.hidden,
        want.actions,
        want.heads,
    )


def _diff(have: NetworkShape, want: NetworkShape) -> str:
    """What differs, in the words of the flags and the goals."""
    if have.hidden != want.hidden:
        return (
            f"--hidden {','.join(map(str, want.hidden))} (it was trained with --hidden "
            f"{','.join(map(str, have.hidden))})"
        )
    if have.heads != want.heads:
        return (
            f"goals with {want.heads} automaton states (it has {have.heads} heads: it was "
            "trained on other goals)"
        )
    if have.actions != want.actions:
        return f"an environment with {want.actions} actions (it has {have.actions})"
    return (
        f"inputs of size {want.inputs} (it reads {have.inputs}: another observation or other goals)"
    )
