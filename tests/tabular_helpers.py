"""Small random MDPs and options shared by the options tests."""

from __future__ import annotations

import numpy as np

from ldlf.rl.options.option import Option
from ldlf.rl.tabular.mdp import TabularMDP


def random_mdp(
    rng: np.random.Generator,
    num_states: int,
    num_actions: int,
    *,
    gamma: float = 0.9,
    num_terminal: int = 1,
) -> TabularMDP:
    """A dense random MDP whose last ``num_terminal`` states are terminal."""
    p = rng.dirichlet(np.ones(num_states) * 0.5, size=(num_states, num_actions))
    r = rng.normal(size=(num_states, num_actions))
    terminal = np.zeros(num_states, dtype=bool)
    if num_terminal:
        terminal[-num_terminal:] = True
    return TabularMDP(p, r, gamma, terminal)


def random_options(
    rng: np.random.Generator,
    num_states: int,
    num_actions: int,
    num_options: int,
    *,
    deterministic: bool = False,
) -> list[Option]:
    """Random Markov options; option 0 is available everywhere."""
    options = []
    for k in range(num_options):
        if deterministic:
            pi = np.eye(num_actions)[rng.integers(num_actions, size=num_states)]
        else:
            pi = rng.dirichlet(np.ones(num_actions), size=num_states)
        beta = rng.uniform(0.05, 1.0, size=num_states)
        init = np.ones(num_states, bool) if k == 0 else rng.random(num_states) < 0.6
        options.append(Option(init, pi, beta, name=f"o{k}"))
    return options


def chain_mdp(num_states: int = 4, gamma: float = 0.9) -> TabularMDP:
    """Deterministic chain: one action moves right with reward 1; the last state is terminal."""
    p = np.zeros((num_states, 1, num_states))
    for s in range(num_states):
        p[s, 0, min(s + 1, num_states - 1)] = 1.0
    terminal = np.zeros(num_states, dtype=bool)
    terminal[-1] = True
    return TabularMDP(p, np.ones((num_states, 1)), gamma, terminal)
