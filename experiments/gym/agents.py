"""Two reference agents for ``FireNav-v0``: callables observation -> action, with ``reset(motes_xy)``.

``RandomAgent`` samples the action space. ``HeuristicAgent`` drives toward the goal and steers
away from heat. Pulled by the goal and pushed off by each mote within ``mote_reach`` m that the
robot's view holds hot (a reading above ``avoid_c``) or missing, it heads for the goal; when
ring sensors read above ``avoid_c`` and the goal lies beyond the heat, it skirts the heat
instead, keeping the heat's direction a little more than 90 deg to one side (the side away
from the goal's, chosen at first contact), further off the hotter the ring reads, and heads
straight away from it when the ring reads ``flee_k`` above ``avoid_c``. It slows while
its heading is off, and when it has not moved for a while although it meant to (an obstacle: it
has no range sensors) it backs off turning and drives across the goal direction for a while.
"""
from __future__ import annotations

import math

import numpy as np

from simulation.world import N_RING

#: Directions (rad, robot frame) of the ring sensors: ring_00 ahead, counter-clockwise.
RING_ANGLES = np.arange(N_RING) * (2.0 * math.pi / N_RING)


class RandomAgent:
    """Uniformly random actions from ``action_space`` (seeded)."""

    def __init__(self, action_space, seed: int | None = None):
        self.space = action_space
        self.space.seed(seed)

    def reset(self, motes_xy=None) -> None:
        """Start an episode (nothing to forget)."""

    def __call__(self, obs) -> np.ndarray:
        return self.space.sample()


class HeuristicAgent:
    """Goal seeking that skirts the heat. avoid_c: reading (degC) above which a ring sensor or a
    mote counts as hot; margin_per_k: rad of extra clearance per K of the hottest ring reading
    above avoid_c (at most 90 deg); flee_k: K above avoid_c at which it heads straight away from
    the heat instead; mote_reach (m) and mote_push: a hot or missing mote at
    distance d pushes with mote_push * (1 / d - 1 / mote_reach) (the goal pulls with 1);
    turn_gain: yaw-rate fraction per rad of heading error; stuck_speed (m/s) and stuck_steps:
    below that speed for that many steps while driving counts as blocked; backoff_steps: steps
    of backing off turning, then sidestep_steps steps heading 90 deg off the goal to that side."""

    def __init__(self, avoid_c: float = 35.0, margin_per_k: float = 0.02, flee_k: float = 40.0, mote_reach: float = 30.0,
                 mote_push: float = 40.0, turn_gain: float = 1.5, stuck_speed: float = 0.03, stuck_steps: int = 4,
                 backoff_steps: int = 3, sidestep_steps: int = 8):
        self.avoid_c, self.margin_per_k, self.flee_k, self.turn_gain = avoid_c, margin_per_k, flee_k, turn_gain
        self.mote_reach, self.mote_push = mote_reach, mote_push
        self.stuck_speed, self.stuck_steps, self.backoff_steps = stuck_speed, stuck_steps, backoff_steps
        self.sidestep_steps = sidestep_steps
        self.reset()

    def reset(self, motes_xy=None) -> None:
        """Start an episode; ``motes_xy``: the mote positions (``info["motes_xy"]`` of ``env.reset``),
        without which the motes are ignored."""
        self.motes_xy = None if motes_xy is None else np.asarray(motes_xy, float).reshape(-1, 2)
        self._side = 0  # +1: skirt the heat turning left (heat on the right), -1: right; 0: no heat
        self._slow = 0  # steps in a row driving forward without moving
        self._backoff = 0  # steps of backing off left
        self._sidestep = 0  # steps of driving across the goal direction left
        self._turn = 1.0  # side to turn to when backing off

    def __call__(self, obs) -> np.ndarray:
        x, y, yaw = (float(v) for v in obs["pose"])
        gx, gy = (float(v) for v in obs["goal"])
        bearing = math.atan2(gy - y, gx - x) - yaw  # goal direction in the robot frame
        wish = np.array([math.cos(bearing), math.sin(bearing)]) + self._mote_push(obs, x, y, yaw)
        err = to_goal = math.atan2(wish[1], wish[0])
        excess = np.clip(np.asarray(obs["ring"], float) - self.avoid_c, 0.0, None)
        if excess.any():
            heat = math.atan2((excess * np.sin(RING_ANGLES)).sum(), (excess * np.cos(RING_ANGLES)).sum())
            off = _wrap(to_goal - heat)
            if self._side == 0:
                self._side = 1 if off >= 0 else -1
            clearance = 0.5 * math.pi + min(0.5 * math.pi, self.margin_per_k * float(excess.max()))
            if excess.max() >= self.flee_k:  # too hot to skirt: straight away from the heat
                err = _wrap(heat + math.pi)
            elif abs(off) < clearance:  # the goal lies beyond the heat: skirt it
                err = _wrap(heat + self._side * clearance)
        else:
            self._side = 0
        if self._backoff > 0:
            self._backoff -= 1
            return np.array([-0.5, self._turn], np.float32)
        if self._sidestep > 0:  # after backing off: along the obstacle for a while
            self._sidestep -= 1
            err = _wrap(to_goal + self._turn * 0.5 * math.pi)
        speed = max(0.0, math.cos(err))
        if speed > 0.5 and abs(float(obs["velocity"][0])) < self.stuck_speed:
            self._slow += 1
        else:
            self._slow = 0
        if self._slow >= self.stuck_steps:
            self._slow = 0
            self._backoff = self.backoff_steps
            self._sidestep = self.sidestep_steps
            self._turn = 1.0 if err >= 0 else -1.0
        omega = float(np.clip(self.turn_gain * err, -1.0, 1.0))
        return np.array([speed, omega], np.float32)

    def _mote_push(self, obs, x: float, y: float, yaw: float) -> np.ndarray:
        """Push (robot frame) from the motes the view holds hot or missing, within reach."""
        if self.motes_xy is None:
            return np.zeros(2)
        status = np.asarray(obs["mote_status"])
        bad = ((status == 1) & (np.asarray(obs["mote_temp"]) >= self.avoid_c)) | (status == 2)
        rel = self.motes_xy[bad] - (x, y)
        d = np.hypot(rel[:, 0], rel[:, 1])
        near = (d < self.mote_reach) & (d > 1e-6)
        if not near.any():
            return np.zeros(2)
        rel, d = rel[near], d[near]
        total = (-(rel / d[:, None]) * (self.mote_push * (1.0 / d - 1.0 / self.mote_reach))[:, None]).sum(axis=0)
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([c * total[0] + s * total[1], -s * total[0] + c * total[1]])


def _wrap(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))
