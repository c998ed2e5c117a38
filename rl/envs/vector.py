"""SapientinoVectorEnv: many SapientinoCase robots on one map, stepped with array operations.

Every sub-environment follows exactly the arithmetic of :class:`~ldlf.rl.envs.sapientino.
SapientinoCase` (same tables, same float64 operations), so on the same actions the batch
reproduces the single environment observation for observation.

Differences from a ``SyncVectorEnv`` of single environments:

* ``info`` holds ``"beep_color_index"``: an int16 array, the legend index (into
  :attr:`SapientinoVectorEnv.map_colors`) of the colour beeped on in this step, or -1.
* ``max_episode_steps`` truncates episodes (400 by default, as the registered id);
  finished sub-environments are reset on the following ``step`` call, whose action for
  them is ignored (gymnasium's ``NEXT_STEP`` autoreset mode, as ``SyncVectorEnv``).
* ``reset(options={"reset_mask": mask})`` resets only the masked sub-environments.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ldlf.errors import ConfigError
from ldlf.rl.actions import discrete_actions
from ldlf.rl.envs.drawing import frame_cell_pixels, map_image, render_ansi, render_rgb
from ldlf.rl.envs.dynamics import ContinuousAction, ContinuousDynamics, DiscreteAction, Dynamics
from ldlf.rl.envs.maps import WALL, SapientinoMap
from ldlf.rl.envs.sapientino import MAX_EPISODE_STEPS, SapientinoCase

__all__ = ["SapientinoVectorEnv"]

#: the per-robot arrays of :meth:`SapientinoVectorEnv.get_state` (attribute ``_<name>``)
_STATE = ("x", "y", "cell", "k", "vi", "t", "beep", "needs_reset")

# plain ints: NumPy compares an array with an IntEnum member three times slower than with an int
_D_LEFT, _D_RIGHT, _D_FORWARD = (
    int(DiscreteAction.LEFT),
    int(DiscreteAction.RIGHT),
    int(DiscreteAction.FORWARD),
)
_C_LEFT, _C_RIGHT = int(ContinuousAction.LEFT), int(ContinuousAction.RIGHT)
_C_FORWARD, _C_BACKWARD = int(ContinuousAction.FORWARD), int(ContinuousAction.BACKWARD)


class SapientinoVectorEnv(VectorEnv[np.ndarray, np.ndarray, np.ndarray]):
    """A batch of ``num_envs`` SapientinoCase environments (see the module docstring).

    Args:
        num_envs: number of sub-environments (>= 1).
        map_file: as for :class:`~ldlf.rl.envs.sapientino.SapientinoCase`.
        colors: as for :class:`~ldlf.rl.envs.sapientino.SapientinoCase`.
        dynamics: as for :class:`~ldlf.rl.envs.sapientino.SapientinoCase`.
        max_episode_steps: truncate episodes after this many steps; None for no limit.
        render_mode: None, ``"rgb_array"`` or ``"ansi"`` (``render`` returns one frame per
            sub-environment).
        cell_pixels: cell side in pixels for ``"rgb_array"`` (capped as for one env).
    """

    metadata = {
        "render_modes": ["rgb_array", "ansi"],
        "render_fps": 8,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        map_file: str | Path | SapientinoMap | None = None,
        colors: list[str] | tuple[str, ...] | None = None,
        *,
        dynamics: str | Dynamics = "discrete",
        max_episode_steps: int | None = MAX_EPISODE_STEPS,
        render_mode: str | None = None,
        cell_pixels: int = 24,
    ) -> None:
        """Build the batch (see the class docstring)."""
        if int(num_envs) < 1:
            raise ConfigError(f"expected num_envs >= 1, actually: {num_envs}")
        if max_episode_steps is not None and int(max_episode_steps) < 1:
            raise ConfigError(
                f"expected max_episode_steps >= 1 or None, actually: {max_episode_steps}"
            )
        proto = SapientinoCase(
            map_file,
            colors,
            dynamics=dynamics,
            render_mode=render_mode,
            cell_pixels=cell_pixels,
            max_episode_steps=None,
        )
        self._proto = proto
        self.map: SapientinoMap = proto.map
        self.colors: tuple[str, ...] = proto.colors
        self.map_colors: tuple[str, ...] = proto.map.colors
        self.dynamics: Dynamics = proto.dynamics
        self.render_mode = render_mode
        self.num_envs = int(num_envs)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.single_observation_space = proto.observation_space
        self.single_action_space = proto.action_space
        self.observation_space = batch_space(proto.observation_space, self.num_envs)
        self.action_space = spaces.MultiDiscrete(np.full(self.num_envs, self.dynamics.num_actions))
        self._continuous = isinstance(self.dynamics, ContinuousDynamics)
        self._beep_action = int(self.dynamics.beep_action)
        m = self.map
        self._w, self._h = m.width, m.height
        # padded by one cell so that clipped out-of-grid indices land on a blocked cell
        blocked = np.ones((m.height + 2, m.width + 2), dtype=bool)
        blocked[1:-1, 1:-1] = m.cells == WALL
        self._blocked = blocked.ravel()
        code = np.full((m.height + 2, m.width + 2), -1, dtype=np.int16)
        code[1:-1, 1:-1] = np.where(m.cells >= 0, m.cells, -1)
        self._code = code.ravel()
        self._stride = m.width + 2
        t = proto.motion  # the single environment's table: identical trajectories
        self._n = t.num_headings
        self._cos = np.array(t.cos, dtype=np.float64)
        self._sin = np.array(t.sin, dtype=np.float64)
        self._mx = np.array(t.move_x, dtype=np.float64)
        self._my = np.array(t.move_y, dtype=np.float64)
        self._levels = np.array(t.speeds, dtype=np.float64)
        self._v0 = t.rest_speed
        self._k0 = t.start_heading
        n = self.num_envs
        self._x = np.empty(n, dtype=np.float64)
        self._y = np.empty(n, dtype=np.float64)
        self._cell = np.empty(n, dtype=np.intp)  # flat index into the padded grid
        self._k = np.empty(n, dtype=np.intp)
        self._vi = np.empty(n, dtype=np.intp)
        self._t = np.zeros(n, dtype=np.int64)
        self._beep = np.zeros(n, dtype=bool)
        self._needs_reset = np.zeros(n, dtype=bool)
        self._random_start = False
        self._empty = np.array(t.empty_cells, dtype=np.float64).reshape(-1, 2)
        self._background: np.ndarray | None = None
        self._reset_where(np.ones(n, dtype=bool))

    def _reset_where(self, mask: np.ndarray) -> None:
        idx = np.flatnonzero(mask)
        if self._random_start:
            pick = self.np_random.integers(len(self._empty), size=idx.size)
            self._x[idx], self._y[idx] = self._empty[pick, 0], self._empty[pick, 1]
            self._k[idx] = self.np_random.integers(4, size=idx.size) * (self._n // 4)
        else:
            self._x[idx], self._y[idx] = self._proto.motion.start_cell
            self._k[idx] = self._k0
        cols = np.floor(self._x[idx] + 0.5).astype(np.intp)
        rows = np.floor(self._y[idx] + 0.5).astype(np.intp)
        self._cell[idx] = (rows + 1) * self._stride + cols + 1
        self._vi[idx] = self._v0
        self._t[idx] = 0
        self._beep[idx] = False
        self._needs_reset[idx] = False

    def _obs(self) -> np.ndarray:
        c, s = self._cos[self._k], self._sin[self._k]
        if self._continuous:
            v = self._levels[self._vi]
            return np.stack((self._x, self._y, c, s, v * c, v * s, self._beep), axis=1).astype(
                np.float32
            )
        return np.stack((self._x, self._y, c, s), axis=1).astype(np.float32)

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all (or, with ``options["reset_mask"]``, some) sub-environments.

        Args:
            seed: seeds the batch's generator (used only by ``random_start``); a list is
                accepted for API compatibility and its first element is used.
            options: ``{"random_start": bool}`` as for the single environment (kept for
                later autoresets), ``{"reset_mask": bool array}``.

        Returns:
            The batched observation and ``{"beep_color_index": all -1}``.
        """
        if isinstance(seed, list | tuple):
            seed = seed[0] if seed else None
        super().reset(seed=seed)
        options = options or {}
        if "random_start" in options:
            self._random_start = bool(options["random_start"])
        mask = options.get("reset_mask")
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        else:
            mask = np.asarray(mask, dtype=bool)
            if mask.shape != (self.num_envs,):
                raise ValueError(
                    f"expected reset_mask of shape ({self.num_envs},), actually: {mask.shape}"
                )
        self._reset_where(mask)
        return self._obs(), {"beep_color_index": np.full(self.num_envs, -1, dtype=np.int16)}

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every sub-environment; see the module docstring for autoreset."""
        a = discrete_actions(actions, self.num_envs, self.dynamics.num_actions)
        k = self._k
        if self._continuous:
            k += a == _C_LEFT
            k -= a == _C_RIGHT
            k %= self._n
            vi = self._vi
            vi += a == _C_FORWARD
            vi -= a == _C_BACKWARD
            np.clip(vi, 0, len(self._levels) - 1, out=vi)
            v = self._levels[vi]
            moving = v != 0.0
            nx = self._x + v * self._mx[k]
            ny = self._y + v * self._my[k]
        else:
            moving = a == _D_FORWARD
            nx = self._x + self._mx[k]
            ny = self._y + self._my[k]
        cols = np.clip(np.floor(nx + 0.5), -1, self._w).astype(np.intp)
        rows = np.clip(np.floor(ny + 0.5), -1, self._h).astype(np.intp)
        cell = (rows + 1) * self._stride + cols + 1
        free = ~self._blocked[cell]
        ok = moving & free
        np.copyto(self._x, nx, where=ok)
        np.copyto(self._y, ny, where=ok)
        np.copyto(self._cell, cell, where=ok)
        if self._continuous:
            self._vi[moving & ~free] = self._v0
        else:
            k += a == _D_LEFT
            k -= a == _D_RIGHT
            k %= self._n
        beep = a == self._beep_action
        self._beep = beep
        color = np.where(beep, self._code[self._cell], -1).astype(np.int16)
        self._t += 1
        if self.max_episode_steps is not None:
            truncated = self._t >= self.max_episode_steps
        else:
            truncated = np.zeros(self.num_envs, dtype=bool)
        terminated = np.zeros(self.num_envs, dtype=bool)
        rewards = np.zeros(self.num_envs, dtype=np.float64)
        if self._needs_reset.any():
            done = self._needs_reset.copy()
            self._reset_where(done)
            truncated[done] = False
            color[done] = -1
        self._needs_reset = truncated.copy()
        return self._obs(), rewards, terminated, truncated, {"beep_color_index": color}

    def get_state(self) -> dict[str, Any]:
        """The robots' state and the generator's, for :meth:`set_state` (``--resume``)."""
        rng = None if self._np_random is None else self._np_random.bit_generator.state
        return {
            **{name: getattr(self, "_" + name).copy() for name in _STATE},
            "random_start": self._random_start,
            "rng": rng,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        """Continue from a :meth:`get_state` of a batch on the same map and size.

        Raises:
            ConfigError: a value that does not fit the batch (a shape, a position off the
                map or not finite, a cell, heading or speed index out of range, a negative
                step count), before anything is changed.
        """
        values = {}
        for name in _STATE:
            value = np.asarray(state[name])
            old = getattr(self, "_" + name)
            if value.shape != old.shape:
                raise ConfigError(
                    f"expected {name} of shape {old.shape} in the saved state, actually: "
                    f"{value.shape}"
                )
            if value.dtype.kind not in "biuf":
                raise ConfigError(f"expected numbers for {name} in the saved state")
            values[name] = value
        # in cell units the robot's centre stays within half a cell of the grid
        limits = {
            "x": (-0.5, self._w - 0.5),
            "y": (-0.5, self._h - 0.5),
            "cell": (0, len(self._blocked) - 1),
            "k": (0, self._n - 1),
            "vi": (0, len(self._levels) - 1),
            "t": (0, np.iinfo(np.int64).max),
        }
        for name, (lo, hi) in limits.items():
            value = values[name]
            bad = ~np.isfinite(value) | (value < lo) | (value > hi)
            if name not in ("x", "y"):
                bad |= value != np.floor(value)
            if bad.any():
                raise ConfigError(
                    f"expected {name} in [{lo}, {hi}] in the saved state, actually: "
                    f"{value[bad][0]!r} (environment {int(np.flatnonzero(bad)[0])})"
                )
        for name, value in values.items():
            setattr(self, "_" + name, value.astype(getattr(self, "_" + name).dtype, copy=True))
        self._random_start = bool(state["random_start"])
        if state["rng"] is not None:
            self.np_random.bit_generator.state = state["rng"]

    def render(self) -> tuple[Any, ...] | None:
        """One frame per sub-environment (RGB arrays or strings), or None."""
        if self.render_mode is None:
            return None
        hy_sign = self.dynamics.y_sign
        frames: list[Any] = []
        for i in range(self.num_envs):
            x, y = float(self._x[i]), float(self._y[i])
            hx, hy = float(self._cos[self._k[i]]), hy_sign * float(self._sin[self._k[i]])
            if self.render_mode == "ansi":
                frames.append(render_ansi(self.map, x, y, hx, hy))
            else:
                p = frame_cell_pixels(self.map, self._proto.cell_pixels)
                if self._background is None:
                    self._background = map_image(self.map, p)
                frames.append(render_rgb(self.map, x, y, hx, hy, p, background=self._background))
        return tuple(frames)
