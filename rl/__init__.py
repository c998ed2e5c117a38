"""Reinforcement-learning tooling: product-MDP wrapper, environments, agents, options."""
