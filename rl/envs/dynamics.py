"""Robot dynamics of SapientinoCase: the two motion models and their precomputed tables.

Both models keep the heading as an integer index ``k`` into a table of ``360 / turn_deg``
headings, so repeated turns never accumulate rounding error and the single and batched
environments compute bit-identical trajectories.

* :class:`DiscreteDynamics` -- the seed paper's model (Sec. 3.1).  Five actions: 0 turn
  left (``θ += δθ``), 1 turn right (``θ -= δθ``), 2 forward (``x += δ cos θ``,
  ``y += δ sin θ``), 3 no-op, 4 beep.  The angle lives in the image frame (x right, y
  down), exactly as in the paper's equations, so ``θ = 90°`` faces *down* the map and
  action 0 turns clockwise on screen.  A forward step into a wall or off the grid is
  cancelled (the robot stays).  Defaults ``δθ = 90°``, ``δ = 1`` cell give a grid robot.
* :class:`ContinuousDynamics` -- the ``ContinuousCommand`` model of the public
  gym-sapientino package, for comparison with work that used it.  Six actions: 0 left,
  1 forward (accelerate), 2 right, 3 backward (decelerate), 4 beep, 5 no-op.  The angle is
  counter-clockwise with y pointing up (the package's convention), so the robot moves by
  ``(v cos θ, -v sin θ)`` in the image frame on *every* step; turns are ±30°, the speed
  changes by 0.1 per forward/backward and is clipped to [0, 0.4] cells per step.  A move
  into a wall or off the grid is cancelled and the speed drops to 0 (the package clips
  at the border instead; here the border is a wall).  Observation: ``x, y, cos θ, sin θ,
  v cos θ, v sin θ, beep`` where beep is 1.0 on the step of a beep action.

In both models only the destination cell of a move is checked: a forward step longer than
a cell can jump over a wall, and a diagonal move can cut the corner between two walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum

from ldlf.errors import ConfigError

__all__ = [
    "DiscreteAction",
    "ContinuousAction",
    "DiscreteDynamics",
    "ContinuousDynamics",
    "Dynamics",
    "make_dynamics",
]


class DiscreteAction(IntEnum):
    """The actions of :class:`DiscreteDynamics` (the seed paper's numbering)."""

    LEFT = 0
    RIGHT = 1
    FORWARD = 2
    NOOP = 3
    BEEP = 4


class ContinuousAction(IntEnum):
    """The actions of :class:`ContinuousDynamics` (gym-sapientino's numbering)."""

    LEFT = 0
    FORWARD = 1
    RIGHT = 2
    BACKWARD = 3
    BEEP = 4
    NOOP = 5


def _clean(v: float) -> float:
    """Snap values within 1e-12 of 0 or ±1 so that axis-aligned headings are exact."""
    if abs(v) < 1e-12:
        return 0.0
    if abs(abs(v) - 1.0) < 1e-12:
        return math.copysign(1.0, v)
    return v


def _num_headings(turn_deg: float) -> int:
    if not (turn_deg > 0):
        raise ConfigError(f"expected turn_deg > 0, actually: {turn_deg}")
    n = round(360.0 / turn_deg)
    if n < 4 or abs(n * turn_deg - 360.0) > 1e-9 or n % 4:
        raise ConfigError(
            "expected turn_deg such that 360 / turn_deg is a multiple of 4 "
            f"(e.g. 90, 45, 30, 15), actually: {turn_deg}"
        )
    return n


class _Headings:
    """Heading arithmetic shared by both dynamics (they differ in ``y_sign``)."""

    turn_deg: float
    y_sign: float

    @property
    def num_headings(self) -> int:
        """Number of distinct headings, ``360 / turn_deg``."""
        return _num_headings(self.turn_deg)

    def tables(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """``(cos θ_k, sin θ_k)`` for every heading index ``k`` (in the frame of ``y_sign``)."""
        return _tables(self.num_headings)

    def heading_index(self, dx: int, dy: int) -> int:
        """The heading index facing the image-frame direction ``(dx, dy)`` (y down)."""
        return _index(self.num_headings, dx, self.y_sign * dy)


@dataclass(frozen=True)
class DiscreteDynamics(_Headings):
    """The seed paper's motion model (see the module docstring).

    Attributes:
        turn_deg: δθ, the turn of actions 0 and 1, in degrees; 360/δθ must be a multiple of
            4 so that the four start headings are representable.
        step: δ, the length of a forward step in cells (> 0).
    """

    turn_deg: float = 90.0
    step: float = 1.0
    name: str = field(default="discrete", init=False)
    num_actions: int = field(default=len(DiscreteAction), init=False)
    obs_dim: int = field(default=4, init=False)
    action_names: tuple[str, ...] = field(
        default=tuple(a.name.lower() for a in DiscreteAction), init=False
    )
    #: image-frame y displacement per unit of sin θ (+1: the paper's y-down angle)
    y_sign: float = field(default=1.0, init=False)
    beep_action: int = field(default=int(DiscreteAction.BEEP), init=False)

    def __post_init__(self) -> None:
        """Validate the parameters."""
        _num_headings(self.turn_deg)
        if not (self.step > 0):
            raise ConfigError(f"expected step > 0, actually: {self.step}")


@dataclass(frozen=True)
class ContinuousDynamics(_Headings):
    """gym-sapientino's continuous motion model (see the module docstring).

    Attributes:
        turn_deg: the turn of actions 0 and 2 in degrees (360/turn_deg a multiple of 4).
        acceleration: speed change of actions 1 and 3, in cells per step (> 0).
        max_velocity: the highest speed, cells per step (>= 0).
        min_velocity: the lowest speed (<= 0; negative values allow reversing).
    """

    turn_deg: float = 30.0
    acceleration: float = 0.1
    max_velocity: float = 0.4
    min_velocity: float = 0.0
    name: str = field(default="continuous", init=False)
    num_actions: int = field(default=len(ContinuousAction), init=False)
    obs_dim: int = field(default=7, init=False)
    action_names: tuple[str, ...] = field(
        default=tuple(a.name.lower() for a in ContinuousAction), init=False
    )
    y_sign: float = field(default=-1.0, init=False)
    beep_action: int = field(default=int(ContinuousAction.BEEP), init=False)

    def __post_init__(self) -> None:
        """Validate the parameters."""
        _num_headings(self.turn_deg)
        if not (self.acceleration > 0):
            raise ConfigError(f"expected acceleration > 0, actually: {self.acceleration}")
        if not (self.min_velocity <= 0 <= self.max_velocity):
            raise ConfigError(
                "expected min_velocity <= 0 <= max_velocity, actually: "
                f"{self.min_velocity}, {self.max_velocity}"
            )
        if max(self.max_velocity, -self.min_velocity) > 1.0:
            raise ConfigError(
                "expected speeds of at most 1 cell per step (walls could be "
                f"jumped over), actually: {self.min_velocity}, "
                f"{self.max_velocity}"
            )

    def speed_levels(self) -> tuple[tuple[float, ...], int]:
        """The reachable speeds, ascending, and the index of speed 0.

        Speeds are kept as an index into this table so that accelerating and braking are
        exact (``0.1 + 0.1 + 0.1`` is not ``0.3`` in floating point).
        """
        a = self.acceleration
        up = [0.0]
        while up[-1] < self.max_velocity:
            up.append(min(round(len(up) * a, 12), self.max_velocity))
        down: list[float] = []
        while (down[-1] if down else 0.0) > self.min_velocity:
            down.append(max(round(-(len(down) + 1) * a, 12), self.min_velocity))
        return tuple(reversed(down)) + tuple(up), len(down)


Dynamics = DiscreteDynamics | ContinuousDynamics


def _tables(n: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    cos = tuple(_clean(math.cos(2 * math.pi * k / n)) for k in range(n))
    sin = tuple(_clean(math.sin(2 * math.pi * k / n)) for k in range(n))
    return cos, sin


def _index(n: int, cx: float, sy: float) -> int:
    """Heading index whose (cos, sin) is the axis direction (cx, sy)."""
    return round(math.degrees(math.atan2(sy, cx)) / (360.0 / n)) % n


def make_dynamics(dynamics: str | Dynamics) -> Dynamics:
    """Resolve ``"discrete"``, ``"continuous"`` or a dynamics object.

    Raises:
        ValueError: an unknown name.
    """
    if isinstance(dynamics, DiscreteDynamics | ContinuousDynamics):
        return dynamics
    if dynamics == "discrete":
        return DiscreteDynamics()
    if dynamics == "continuous":
        return ContinuousDynamics()
    raise ConfigError(
        f"expected dynamics 'discrete', 'continuous' or a dynamics object, actually: {dynamics!r}"
    )
