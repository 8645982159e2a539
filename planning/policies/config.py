"""Parameters of the navigation policies beyond the paper (``wait``, ``predictive``)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PolicyConfig:
    """Units: degC, s, m/s.

    threshold: the safety limit at the robot's base (degC; set from the run).
    speed: the robot's top speed (m/s; set from the run).
    margin: a place or a route counts as safe when its estimated temperature is below
        threshold - margin (degC): the estimate is a mean over 10 m discs, so an estimate just
        below the limit is often above it in places.
    max_wait: the wait policy leaves on the least-hot route after this long (s) waiting in one
        go (inf: wait for as long as it takes).
    max_edge: the predictive search drives the roadmap's edges no longer than this (m; each node
        keeps its three shortest, and the position connects to the nodes this near, at least the
        four nearest): an edge's temperature is its hottest over the time the robot is on it, so
        long edges would be judged by heat the robot meets at only one end.
    time_step: the predictive search's time step (s): departures and waits are decided every
        time_step s.
    phase: the predicted field is taken as constant over phases, the first two this long (s),
        the next two twice as long, and so on (rounded to whole time steps), as the prediction's
        error grows with the lead time: a sensor predicted to burn at any time in a phase burns
        over all of it.
    horizon: how far ahead (s) the predictive search looks (rounded up to whole phases); beyond
        it the predicted field is held as it is at the horizon.
    wait_cost: the predictive search's weight per s of waiting (weight units per s: with the
        planner's w_dist = 1 per m, 0.333 per s makes a second of waiting cost as much as a
        second of driving at the paper's top speed).
    unsafe_cost: the predictive search's extra weight for an edge estimated at or above the
        threshold while the robot would be on it (weight units; 1000, more than waiting the whole
        horizon costs, so heat predicted to pass within the horizon is waited out).
    trust: how far ahead (s) a predicted temperature at or above the threshold forbids a route
        (``unsafe_cost``) and sends the robot to a refuge; further ahead it costs the paper's
        weight only (the prediction is early: a median of 9 s at up to two minutes ahead, 70 s at
        two to five, 210 s beyond, on environments 0..9). A known side effect: heat just past
        the window can be put off, wait after wait, as the search prefers to cross it later.
    front_speed: the front speed (m/s) assumed until the motes' crossings measure it (the median
        over the fires of environments 10..14 is 0.06 m/s).
    burn_s: how long (s) a site is assumed to burn until hot spells have been observed (the
        75th percentile over the fires of environments 10..14 is about 450 s).
    forget_missing: the wait policy forgets what it believed of a mote missing for this long (s;
        inf: never, as the first version did): a mote the fire destroyed stays at the planner's missing temperature in the
        paper's estimate for good, so no route through a burnt-out region would ever look safe;
        once forgotten, the mote counts as never heard (its disc no longer covers the roadmap) and
        the ring decides as the robot comes near. 450 s, the burn duration prior (``burn_s``): on
        the policy sweep (border-response at 50 m, environments 0..29) it took the wait policy from
        33 to 38 successes of 60.
    know_ignition: the robot knows where and when the fire started (the environment's ignition
        point at fire time 0: the paper's fire always starts at the centre); the predictive
        policy then dates the destruction of a mote it never heard, which it otherwise puts at
        the time it was first seen missing.
    """

    threshold: float = 70.0
    speed: float = 0.333
    margin: float = 20.0
    max_wait: float = 600.0
    max_edge: float = 30.0
    time_step: float = 20.0
    phase: float = 40.0
    horizon: float = 600.0
    wait_cost: float = 0.333
    unsafe_cost: float = 1000.0
    trust: float = 120.0
    front_speed: float = 0.06
    burn_s: float = 450.0
    know_ignition: bool = True
    forget_missing: float = 450.0

    @property
    def safe_below(self) -> float:
        """Estimated temperature (degC) below which a place or route is safe to use."""
        return self.threshold - self.margin

    def validate(self) -> "PolicyConfig":
        """Raise ValueError naming the bad field; returns self."""
        def number(name, allow_inf=False):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or math.isnan(v) \
                    or (math.isinf(v) and not allow_inf):
                raise ValueError(f"{name} must be a {'number' if allow_inf else 'finite number'}, got {v!r}")
            return float(v)

        number("threshold")
        if not isinstance(self.know_ignition, bool):
            raise ValueError(f"know_ignition must be true or false, got {self.know_ignition!r}")
        for name in ("speed", "max_edge", "time_step", "phase", "horizon", "front_speed", "burn_s"):
            if not number(name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        if not number("forget_missing", allow_inf=True) > 0:
            raise ValueError(f"forget_missing must be > 0 s (or inf), got {self.forget_missing!r}")
        if not number("max_wait", allow_inf=True) > 0:
            raise ValueError(f"max_wait must be > 0 s (or inf), got {self.max_wait!r}")
        for name in ("margin", "wait_cost", "unsafe_cost", "trust"):
            if not number(name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)!r}")
        if self.horizon < self.phase or self.phase < self.time_step:
            raise ValueError(f"need time_step <= phase <= horizon, got {self.time_step}, {self.phase}, {self.horizon} s")
        if self.horizon / self.time_step > 1000:
            raise ValueError(f"horizon / time_step must be at most 1000 steps, got {self.horizon / self.time_step:g}")
        return self
