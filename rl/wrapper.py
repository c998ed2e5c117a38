"""TemporalGoalWrapper: the product MDP of an environment and LTLf/LDLf goals.

The wrapper runs one minimal DFA per goal over the *trace of labels* of the episode: the
labeler maps each observation (with its ``info``) to a set of atoms, and the trace is the
labels of ``s0, s1, ...``.  After ``reset`` the automata have read the label of ``s0``;
after each step, the label of the new observation.  The observation is
``{"automata": MultiDiscrete states, "obs": base observation}`` with the canonical state
numbers of :func:`ldlf.automata.compile`, so the product is Markovian and two processes agree.

Rewards and termination follow the rules of :mod:`ldlf.rl.product` (``reward_on`` and
``terminate_on``); the per-goal rewards are not summed away but reported in ``info``:

* ``info["goal_rewards"]`` -- float64 array, what each goal paid at this step;
* ``info["automata"]`` -- int64 array, the automaton states (as in the observation);
* ``info["satisfied"]`` -- bool array, which goals the trace so far satisfies;
* ``info["base_reward"]`` -- the base environment's reward (the step's reward is this plus
  the sum of ``goal_rewards``);
* ``info["base_terminated"]`` -- the base environment's ``terminated`` (the step's is this
  or the automata's rule);
* ``info["letter_mask"]`` -- the letter the automata read at this step (after ``reset``: the
  reset observation's), as a bitmask over :attr:`TemporalGoalWrapper.atoms` (bit ``i``:
  ``atoms[i]``); with ``base_reward`` and ``base_terminated`` it is all a replay buffer
  needs to replay the step in another automaton state (:mod:`ldlf.rl.counterfactual`).

Every call returns fresh arrays (``info["automata"]`` is the observation's array).  The base
environment's ``terminated`` and ``truncated`` pass through (``terminated`` is or-ed with the
automata's rule).  Labels: the labeler must return a set (or another iterable) of ``str``;
atoms that no goal mentions are ignored, or rejected with ``strict_labels=True``.  Episodes
read their first letter at ``reset`` but rewards are paid on steps only.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any, Protocol, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import logger, spaces
from gymnasium.error import ResetNeeded

from ldlf.errors import LdlfError
from ldlf.rl.goals import DEFAULT_DFA_CACHE, DFACache, Goals, GoalViews, resolve_goals
from ldlf.rl.labelers import bind_env
from ldlf.rl.product import GoalProduct, check_rules

__all__ = [
    "TemporalGoalWrapper",
    "Labeler",
    "LabelError",
    "labels_set",
    "one_hot_automata",
    "joint_index",
]


class LabelError(LdlfError, TypeError, ValueError):
    """A labeler returned something that is not a set of atom names.

    Also raised, with ``strict_labels=True``, for an atom that no goal mentions.
    """


class Labeler(Protocol):
    """``labeler(obs, info) -> set of atom names``; an optional ``reset()`` runs at env reset."""

    def __call__(self, obs: Any, info: Mapping[str, Any]) -> Iterable[str]:
        """The atoms true after a reset or step."""
        ...


def labels_set(labels: object) -> frozenset[str]:
    """A labeler output as a frozenset of atom names, validated.

    Raises:
        LabelError: not an iterable of ``str`` (a single ``str`` is refused too).
    """
    if isinstance(labels, str | bytes) or not isinstance(labels, Iterable):
        raise LabelError(
            f"expected the labeler to return a set of atom names (str), "
            f"actually: {type(labels).__name__} {labels!r}"
        )
    out = frozenset(labels)
    bad = [a for a in out if not isinstance(a, str)]
    if bad:
        raise LabelError(
            f"expected the labeler to return atom names (str), actually: {bad[0]!r} in {labels!r}"
        )
    return out


class TemporalGoalWrapper(
    GoalViews,
    gym.Wrapper[dict[str, Any], Any, Any, Any],
    gym.utils.RecordConstructorArgs,
):
    """The product MDP of ``env`` with temporal goals (see the module docstring).

    Args:
        env: the base environment.
        goals: a reward-spec file path, or a list of :class:`~ldlf.spec.RewardSpec` or
            ``(formula, reward)`` pairs (formula text or Formula; named ``goal<i>``).
        labeler: ``labeler(obs, info) -> set[str]``, or ``labeler(obs, info, env)`` to
            read the environment too (it gets ``env``; see :mod:`ldlf.rl.labelers` for
            what a labeler may read); if it has a ``reset()`` method, that is called at
            every ``reset`` before the base environment is reset.
        reward_on: ``"accepting"`` (pay ``r_i`` at every step whose trace satisfies
            ``φ_i``) or ``"enter"`` (only on entering acceptance).
        terminate_on: ``"sink_or_accept"`` (every goal accepting or lost), ``"trap"``
            (every automaton in a trap), ``"sink"`` (some goal lost) or ``"never"``.
        dfa_cache: where compiled DFAs come from; the process-wide
            :data:`ldlf.rl.goals.DEFAULT_DFA_CACHE` when None.
        strict_labels: raise :class:`LabelError` on atoms that no goal mentions (default:
            ignore them).
        goal_info: add the per-goal ``info`` keys at every step (default).  False skips
            them (two array copies and six ``info`` entries per step) for loops that only
            need the observation and the total reward; ``reset`` always adds them.

    Example:
        >>> from ldlf.rl.envs import SapientinoCase, SapientinoLabeler
        >>> base = SapientinoCase()  # the built-in two-colour map
        >>> env = TemporalGoalWrapper(base, [(base.goal_formula, 1.0)], SapientinoLabeler())
        >>> obs, info = env.reset(seed=0)
        >>> obs["automata"].tolist(), env.goal_names, env.observation_space["automata"]
        ([0], ('goal0',), MultiDiscrete([4]))
    """

    def __init__(
        self,
        env: gym.Env[Any, Any],
        goals: Goals,
        labeler: Labeler | Callable[[Any, Mapping[str, Any]], Iterable[str]],
        *,
        reward_on: str = "accepting",
        terminate_on: str = "sink_or_accept",
        dfa_cache: DFACache | None = None,
        strict_labels: bool = False,
        goal_info: bool = True,
    ) -> None:
        """Compile the goals and build the product spaces (see the class docstring)."""
        # recorded (not deep-copied: compiled goals and caches are shared) so that gymnasium
        # can re-create the wrapper, as check_env and gymnasium.make's specs require
        gym.utils.RecordConstructorArgs.__init__(
            self,
            _disable_deepcopy=True,
            goals=goals,
            labeler=labeler,
            reward_on=reward_on,
            terminate_on=terminate_on,
            dfa_cache=dfa_cache,
            strict_labels=strict_labels,
            goal_info=goal_info,
        )
        gym.Wrapper.__init__(self, env)
        check_rules(reward_on, terminate_on)  # before any goal is compiled
        if not callable(labeler):
            raise TypeError(
                f"expected a labeler callable as labeler(obs, info), actually: "
                f"{type(labeler).__name__}"
            )
        if dfa_cache is not None and not isinstance(dfa_cache, DFACache):
            raise TypeError(
                f"expected dfa_cache as a DFACache or None, actually: {type(dfa_cache).__name__}"
            )
        cache = DEFAULT_DFA_CACHE if dfa_cache is None else dfa_cache
        self.goals = resolve_goals(goals, cache)
        self.product = GoalProduct.of_goals(
            self.goals, cache, reward_on=reward_on, terminate_on=terminate_on
        )
        self.reward_on = reward_on
        self.terminate_on = terminate_on
        self.strict_labels = bool(strict_labels)
        self.goal_info = bool(goal_info)
        self.labeler = labeler
        self._label = bind_env(labeler, env)
        reset = getattr(labeler, "reset", None)
        self._labeler_reset: Callable[[], object] | None = reset if callable(reset) else None
        self.observation_space = spaces.Dict(
            {
                "automata": spaces.MultiDiscrete(self.product.nvec.copy()),
                "obs": env.observation_space,
            }
        )
        self._zeros = np.zeros(len(self.goals))
        self._joint = 0
        self._row = self.product.succ[0]
        self._needs_reset = True  # the automata read their first label on reset
        self._ended = False  # an episode ended (terminated) and was not reset since
        self._warned = False  # ... and a step after its end was warned about
        # hot-path references (attribute lookups through gymnasium properties cost)
        # (typed loosely: the base reward is added to floats as it comes, SupportsFloat or not)
        self._env_step: Callable[[Any], tuple[Any, Any, bool, bool, dict[str, Any]]] = env.step
        self._bits = self.product.bits

    # -- public views ---------------------------------------------------------------------
    @property
    def atoms(self) -> tuple[str, ...]:
        """The sorted union of the goals' atoms (the labels that matter)."""
        return self.product.atoms

    @property
    def nvec(self) -> np.ndarray:
        """The number of states of each goal's DFA (the ``MultiDiscrete`` sizes)."""
        return self.product.nvec

    @property
    def automaton_states(self) -> tuple[int, ...]:
        """The current state of each goal's DFA."""
        return self.product.states(self._joint)

    # -- labels ---------------------------------------------------------------------------
    def _unknown(self, atom: object, labels: object) -> None:
        if not isinstance(atom, str):
            raise LabelError(
                f"expected the labeler to return atom names (str), actually: {atom!r} in {labels!r}"
            )
        if self.strict_labels:
            raise LabelError(
                f"expected labels among the goals' atoms {list(self.atoms)}, "
                f"actually: {atom!r} (strict_labels=True)"
            )

    def label_mask(self, labels: object) -> int:
        """The letter bitmask (over :attr:`atoms`) of a labeler output, validated.

        Example:
            >>> from ldlf.rl.envs import SapientinoCase
            >>> no_labels = lambda obs, info: set()
            >>> env = TemporalGoalWrapper(SapientinoCase(), [("F a & F b", 1.0)], no_labels)
            >>> env.label_mask({"b"}), env.label_mask(["a", "b", "other"])
            (2, 3)
        """
        if labels.__class__ is not set and labels.__class__ is not frozenset:
            labels = labels_set(labels)
        bits = self._bits
        mask = 0
        for a in labels:
            b = bits.get(a)
            if b is None:
                self._unknown(a, labels)
            else:
                mask |= b
        return mask

    # -- the environment API --------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset the labeler (if it can), the base environment and the automata.

        The automata start in their initial states and read the label of the reset
        observation; ``info`` gets the keys of the module docstring (``goal_rewards`` all
        zero, ``base_reward`` 0.0, ``base_terminated`` False).
        """
        if self._labeler_reset is not None:
            self._labeler_reset()
        obs, info = self.env.reset(seed=seed, options=options)
        mask = self.label_mask(self._label(obs, info))
        t = self.product.transition(0, mask)
        self._joint, self._row = t.next, t.successors
        self._needs_reset = False
        self._ended = self._warned = False
        states = t.automata.copy()
        info["automata"] = states
        info["goal_rewards"] = self._zeros.copy()
        info["satisfied"] = t.satisfied.copy()
        info["base_reward"] = 0.0
        info["base_terminated"] = False
        info["letter_mask"] = mask
        return {"automata": states, "obs": obs}, info

    def step(self, action: Any) -> tuple[dict[str, Any], SupportsFloat, bool, bool, dict[str, Any]]:
        """Step the base environment and the automata; see the module docstring.

        Raises:
            gymnasium.error.ResetNeeded: ``step`` before the first ``reset`` (the automata
                would have missed the label of the first observation).

        After a step that returned ``terminated``, further steps before ``reset`` warn once
        (gymnasium's convention, as its CartPole does) and the goals pay nothing.
        """
        if self._needs_reset:
            raise ResetNeeded("Cannot call env.step() before calling env.reset()")
        obs, reward, terminated, truncated, info = self._env_step(action)
        labels = self._label(obs, info)
        # label_mask inlined: a set of known atoms costs no call
        if labels.__class__ is not set and labels.__class__ is not frozenset:
            labels = labels_set(labels)
        mask = 0
        if labels:
            bits = self._bits
            for a in labels:
                b = bits.get(a)
                if b is None:
                    self._unknown(a, labels)
                else:
                    mask |= b
        t = self._row.get(mask)
        if t is None:
            t = self.product.transition(self._joint, mask)
        self._joint, states, paid, per_goal, satisfied, done, self._row = t
        if self._ended:  # gymnasium's convention (CartPole): warn, and pay nothing more
            paid, per_goal = 0.0, self._zeros
            if not self._warned:  # once per episode
                logger.warn(
                    "You are calling 'step()' even though this environment has already "
                    "returned terminated = True; the goals pay no more reward until reset()"
                )
                self._warned = True
        elif terminated or done:
            self._ended = True
        # fresh arrays at every call (callers keep them; gymnasium's check_env checks it)
        states = states.copy()
        if self.goal_info:
            info["automata"] = states
            info["goal_rewards"] = per_goal.copy()
            info["satisfied"] = satisfied.copy()
            info["base_reward"] = reward
            info["base_terminated"] = bool(terminated)
            info["letter_mask"] = mask
        return (
            {"automata": states, "obs": obs},
            reward + paid,
            terminated or done,
            truncated,
            info,
        )


def one_hot_automata(automata: np.ndarray, nvec: np.ndarray | list[int]) -> np.ndarray:
    """Concatenated one-hot codes of automaton states, for a network input.

    Args:
        automata: states, shape ``[..., m]`` (the ``"automata"`` observation, batched or not).
        nvec: the number of states of each of the ``m`` automata.

    Returns:
        float32 array of shape ``[..., sum(nvec)]``.

    Raises:
        ValueError: a state out of range, or a shape that does not match ``nvec``.

    Example:
        >>> one_hot_automata(np.array([1, 0]), [3, 2]).tolist()
        [0.0, 1.0, 0.0, 1.0, 0.0]
    """
    a = np.asarray(automata)
    n = np.asarray(nvec, dtype=np.int64)
    if a.shape[-1:] != n.shape:
        raise ValueError(f"expected automata of shape [..., {n.size}], actually: {a.shape}")
    if a.size and ((a < 0).any() or (a >= n).any()):
        raise ValueError(f"expected automaton states below {n.tolist()}, actually: {a.tolist()}")
    offsets = np.concatenate(([0], np.cumsum(n)[:-1]))
    out = np.zeros((*a.shape[:-1], int(n.sum())), dtype=np.float32)
    np.put_along_axis(out, a.astype(np.int64) + offsets, 1.0, axis=-1)
    return out


def joint_index(automata: np.ndarray, nvec: np.ndarray | list[int]) -> np.ndarray:
    """The index of the joint automaton state in ``0..prod(nvec)-1`` (row-major).

    For example to pick one actor/critic head per product state.

    Example:
        >>> joint_index(np.array([[1, 0], [2, 1]]), [3, 2]).tolist()
        [2, 5]
    """
    a = np.asarray(automata)
    n = tuple(int(x) for x in np.asarray(nvec).ravel())
    if a.shape[-1:] != (len(n),):
        raise ValueError(f"expected automata of shape [..., {len(n)}], actually: {a.shape}")
    return np.asarray(np.ravel_multi_index(tuple(np.moveaxis(a, -1, 0)), n))
