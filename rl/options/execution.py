"""Call-and-return execution of (possibly nested) options with an explicit stack."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from ldlf.rl.options.option import Activation, OptionBase
from ldlf.rl.tabular.records import TabularStep

__all__ = ["Stepper", "Execution", "env_stepper", "execute_option"]

#: ``step(action) -> (next_state, reward, terminated, truncated)``.
Stepper = Callable[[int], tuple[int, float, bool, bool]]


def env_stepper(env: gym.Env) -> Stepper:
    """Adapts a gymnasium env with integer observations to a :data:`Stepper`."""

    def step(action: int) -> tuple[int, float, bool, bool]:
        obs, reward, terminated, truncated, _ = env.step(action)
        return int(obs), float(reward), bool(terminated), bool(truncated)

    return step


@dataclass(frozen=True)
class Execution:
    """Result of running one option to termination.

    Attributes:
        start_state: Where the option was started.
        next_state: Where it terminated (or the episode ended).
        reward: Discounted cumulative reward ``sum_i gamma^i r_{t+i+1}`` over the run.
        duration: Number of primitive steps ``k``.
        terminated: Whether the episode terminated during the run.
        truncated: Whether the episode (or the ``max_steps`` budget) was cut short.
        transitions: The primitive steps taken.
        max_depth: Deepest stack size reached (1 for an option over primitives).
    """

    start_state: int
    next_state: int
    reward: float
    duration: int
    terminated: bool
    truncated: bool
    transitions: tuple[TabularStep, ...] = field(repr=False)
    max_depth: int = 1


def execute_option(
    option: OptionBase,
    state: int,
    step: Stepper,
    rng: np.random.Generator,
    *,
    gamma: float = 1.0,
    max_steps: int | None = None,
    max_depth: int = 64,
) -> Execution:
    """Runs ``option`` from ``state`` with call-and-return semantics.

    The top of the stack chooses; a chosen sub-option is pushed and runs until its own
    termination, after which control returns to its caller, which then decides whether
    it terminates too.  An option runs for at least one primitive step.

    Args:
        option: The option to run; ``state`` must be in its initiation set.
        state: Current state of the environment behind ``step``.
        step: Function taking a primitive action.
        rng: Generator for the options' stochastic choices and terminations.
        gamma: Discount used for the cumulative reward.
        max_steps: Optional budget of primitive steps (exceeding it sets ``truncated``).
        max_depth: Maximum nesting depth, guarding against runaway recursion.

    Returns:
        The :class:`Execution` summary.

    Raises:
        ValueError: If an option is invoked outside its initiation set or nesting is too deep.
    """
    if not option.initiates(state):
        raise ValueError(f"expected a state in the initiation set of {option!r}, actually: {state}")
    stack: list[Activation] = [option.activate(state)]
    transitions: list[TabularStep] = []
    total, discount, deepest = 0.0, 1.0, 1
    terminated = truncated = False
    start = state
    while True:
        choice = stack[-1].choose(state, rng)
        if isinstance(choice, OptionBase):
            if not choice.initiates(state):
                raise ValueError(
                    f"expected a state in the initiation set of {choice!r}, actually: {state}"
                )
            if len(stack) >= max_depth:
                raise ValueError(
                    f"expected nesting depth below {max_depth}, actually: {len(stack) + 1}"
                )
            stack.append(choice.activate(state))
            deepest = max(deepest, len(stack))
            continue
        action = int(choice)
        next_state, reward, terminated, truncated = step(action)
        transitions.append(TabularStep(state, action, float(reward), int(next_state), terminated))
        total += discount * reward
        discount *= gamma
        state = int(next_state)
        if terminated or truncated:
            break
        while stack and stack[-1].terminates(state, rng):
            stack.pop()
        if not stack:
            break
        if max_steps is not None and len(transitions) >= max_steps:
            truncated = True
            break
    return Execution(
        start, state, total, len(transitions), terminated, truncated, tuple(transitions), deepest
    )
