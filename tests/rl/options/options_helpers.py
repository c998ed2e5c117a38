"""Small random MDPs and options shared by the options tests."""

from __future__ import annotations

import numpy as np

from ldlf.rl.options.mdp import TabularMDP
from ldlf.rl.options.option import Option


def random_mdp(
    rng: np.random.Generator,
    n_states: int,
    n_actions: int,
    *,
    gamma: float = 0.9,
    n_terminal: int = 1,
) -> TabularMDP:
    """A dense random MDP whose last ``n_terminal`` states are terminal."""
    p = rng.dirichlet(np.ones(n_states) * 0.5, size=(n_states, n_actions))
    r = rng.normal(size=(n_states, n_actions))
    terminal = np.zeros(n_states, dtype=bool)
    if n_terminal:
        terminal[-n_terminal:] = True
    return TabularMDP(p, r, gamma, terminal)


def random_options(
    rng: np.random.Generator,
    n_states: int,
    n_actions: int,
    n_options: int,
    *,
    deterministic: bool = False,
) -> list[Option]:
    """Random Markov options; option 0 is available everywhere."""
    options = []
    for k in range(n_options):
        if deterministic:
            pi = np.eye(n_actions)[rng.integers(n_actions, size=n_states)]
        else:
            pi = rng.dirichlet(np.ones(n_actions), size=n_states)
        beta = rng.uniform(0.05, 1.0, size=n_states)
        init = np.ones(n_states, bool) if k == 0 else rng.random(n_states) < 0.6
        options.append(Option(init, pi, beta, name=f"o{k}"))
    return options


def chain_mdp(n_states: int = 4, gamma: float = 0.9) -> TabularMDP:
    """Deterministic chain: one action moves right with reward 1; the last state is terminal."""
    p = np.zeros((n_states, 1, n_states))
    for s in range(n_states):
        p[s, 0, min(s + 1, n_states - 1)] = 1.0
    terminal = np.zeros(n_states, dtype=bool)
    terminal[-1] = True
    return TabularMDP(p, np.ones((n_states, 1)), gamma, terminal)
