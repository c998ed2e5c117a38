"""Clients of the product MDP from other libraries: Ray RLlib (and Stable-Baselines3).

Each module imports its library lazily or needs its extra (``ldlf[ray]``, ``ldlf[sb3]``).
"""
