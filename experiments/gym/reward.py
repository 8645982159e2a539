"""The reward of one environment step of ``FireNav-v0`` (units: m, s, degC).

Per step, with d the straight-line distance (m) from the robot's base to the goal before and
after, and T_k the base temperature at each of the step's control periods (dt s each)::

    reward = progress * (d_before - d_after)
           - heat * sum_k dt * [T_k >= safety] * (1 + (T_k - safety) / (robot_limit - safety))
           + arrival       (once, on reaching the goal)
           - destruction   (once, when the base reaches run.robot_limit_c)

So heat costs ``heat`` per second at the safety threshold, rising linearly to twice that at the
robot's limit; the safety threshold and limit are ``run.safety_threshold`` and
``run.robot_limit_c``. Reaching the goal through heat still earns ``arrival``; whether it was
safe is ``info["success"]``.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass


@dataclass(frozen=True)
class RewardWeights:
    """progress: per m of distance to the goal gained; heat: per s at or above the safety
    threshold (scaled as above); arrival: on reaching the goal; destruction: subtracted when the
    robot is destroyed. All >= 0."""

    progress: float = 1.0
    heat: float = 1.0
    arrival: float = 100.0
    destruction: float = 100.0

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0 or v == float("inf"):
                raise ValueError(f"reward.{f.name}: expected a finite number >= 0, got {v!r}")

    @classmethod
    def from_any(cls, value) -> "RewardWeights":
        """From None (defaults), a ``RewardWeights`` or a dict of some of its fields."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if not isinstance(value, dict):
            raise ValueError(f"reward: expected a dict of weights, got {type(value).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        for k in value:
            if k not in known:
                raise ValueError(f"reward: unknown weight {k!r} (weights: {', '.join(sorted(known))})")
        return cls(**value)


def heat_exposure(temp_c: float, dt: float, safety_c: float, limit_c: float) -> float:
    """The heat term's seconds for one control period of ``dt`` s at base temperature ``temp_c``:
    0 below the safety threshold, ``dt * (1 + excess / (limit - safety))`` at or above it."""
    if not temp_c >= safety_c:
        return 0.0
    return dt * (1.0 + (temp_c - safety_c) / (limit_c - safety_c))


def step_reward(w: RewardWeights, gained_m: float, exposure_s: float, end_reason: str | None) -> float:
    """The step's reward from the distance gained (m), the heat exposure (s, ``heat_exposure``
    summed) and how the episode ended during the step (None: it goes on)."""
    r = w.progress * gained_m - w.heat * exposure_s
    if end_reason == "reached_goal":
        r += w.arrival
    elif end_reason == "destroyed":
        r -= w.destruction
    return float(r)
