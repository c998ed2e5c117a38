"""Labelers for MiniGrid (pip install "ldlf[minigrid]"): what is true after a step, as atoms.

MiniGrid's observation (the agent's 7 x 7 egocentric view, or its flattening) does not say
whether the agent carries the key or stands on the goal; the environment does.  So the
labeler takes the environment as its third argument (``labeler(obs, info, env)``, the
documented way for a labeler to read more than the observation and ``info``) and reads the
raw MiniGrid env through ``env.unwrapped``.  The *learner* still sees only MiniGrid's own
observation (``--env-wrapper minigrid.wrappers:ImgObsWrapper`` or ``FlatObsWrapper``)::

    ldlf train --env MiniGrid-DoorKey-5x5-v0 --env-wrapper minigrid.wrappers:ImgObsWrapper \\
        --labeler examples/minigrid/labelers.py:labeler --spec examples/minigrid/doorkey.ltlf
    ldlf train --env MiniGrid-LavaCrossingS9N1-v0 --env-wrapper minigrid.wrappers:ImgObsWrapper \\
        --labeler examples/minigrid/labelers.py:labeler --spec examples/minigrid/lava.ltlf

Atoms: ``has_key`` (the agent carries a key), ``door_open`` (some door of the grid is open),
``at_goal`` (the agent is on the goal cell), ``lava`` (the agent is on lava).
"""

from __future__ import annotations

from typing import Any

__all__ = ["labeler", "ATOMS"]

#: the atoms :func:`labeler` can return
ATOMS = ("has_key", "door_open", "at_goal", "lava")


def labeler(obs: Any, info: dict[str, Any], env: Any) -> set[str]:
    """The atoms true in the MiniGrid state that produced ``obs`` (read from ``env``)."""
    grid_env = env.unwrapped
    out: set[str] = set()
    carrying = grid_env.carrying
    if carrying is not None and carrying.type == "key":
        out.add("has_key")
    grid = grid_env.grid
    if any(c is not None and c.type == "door" and c.is_open for c in grid.grid):
        out.add("door_open")
    here = grid.get(*grid_env.agent_pos)
    if here is not None and here.type == "goal":
        out.add("at_goal")
    if here is not None and here.type == "lava":
        out.add("lava")
    return out


labeler.atoms = ATOMS  # type: ignore[attr-defined]
