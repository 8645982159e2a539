"""Low-level path tracking for the differential-drive robot: polyline in, wheel speeds out.

Choice: adaptive pure pursuit with a speed profile, plus turn-in-place.

* Pure pursuit steers toward a carrot point one lookahead distance ahead along the path
  (curvature ``2 sin(alpha) / L``). It needs no path derivatives, so it copes with the raw
  corner-to-corner polylines a PRM returns and with paths replaced mid-run: there is no
  reference *time* to jump, only a reference *point*, and the projection onto the new path is
  found again from the current pose. Kanayama-style feedback tracks a time-parameterised
  reference and would need a smoothed, re-timed path for every replan.
* Its known weakness, cutting corners by a fraction of the lookahead, is bounded by shrinking
  the lookahead with speed (``lookahead_min + lookahead_time * v``) and by slowing before each
  vertex in proportion to its turning angle (``corner_slowdown``), so the cut stays a few cm.
* When the heading error exceeds ``turn_in_place_angle`` (start facing away, U-turns, a replan
  pointing backwards) the robot stops and turns on the spot, which a differential drive can do.
* Speeds follow a deceleration profile (``decel``) into corners and into the end of the path;
  wheel commands are rate-limited by ``max_wheel_accel`` with one common scale for both wheels,
  so acceleration limits change the speed but not the curvature being driven.

Units: m, s, rad. The tracker holds no MuJoCo state; ``drive_path`` runs it against a
``simulation.world.RobotWorld`` at a fixed control rate.
"""
from __future__ import annotations

import bisect
import dataclasses
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from simulation import drive
from simulation.polyline import Polyline

#: Search bounds for each gain (lo, hi), inclusive; validation and a later tuner use them.
GAIN_BOUNDS: dict[str, tuple[float, float]] = {
    "max_speed": (0.05, 1.2),  # up to the Pioneer 3-DX's top speed (the paper caps it at 0.333)
    "max_omega": (0.3, 5.0),
    "max_wheel_accel": (0.5, 30.0),
    "lookahead_min": (0.05, 1.0),
    "lookahead_time": (0.0, 3.0),
    "lookahead_max": (0.1, 3.0),
    "decel": (0.05, 2.0),
    "corner_slowdown": (0.0, 1.0),
    "heading_gain": (0.3, 10.0),
    "turn_in_place_angle": (0.3, math.pi),
    "done_distance": (0.01, 0.5),
}


@dataclass(frozen=True)
class TrackingGains:
    """All tuning of the path tracker, with documented defaults.

    max_speed: forward speed cap (m/s); the paper's 20 m/min. In a run it is ``run.max_speed``
        (the robot's speed cap, one fact for the tracker, the oracle and the true-peak timing).
    max_omega: yaw-rate cap (rad/s).
    max_wheel_accel: wheel angular acceleration limit (rad/s^2); 16 rad/s^2 is 1.56 m/s^2 at the rim.
    lookahead_min, lookahead_time, lookahead_max: lookahead L = clip(min + time * v, min, max) (m, s, m).
    decel: deceleration (m/s^2) of the speed profile into corners and the path end.
    corner_slowdown: fraction of max_speed given up per pi rad of turn at a vertex
        (0.64: a 90 deg corner is taken at 68 % speed, a U-turn at 36 %).
    heading_gain: yaw-rate gain (1/s) when turning in place.
    turn_in_place_angle: heading error (rad) above which the robot stops and turns on the spot.
    done_distance: distance (m) to the path's end point within which the tracker is done with
        the path and stops (not the run's goal radius, ``run.goal_tolerance``).
    """

    # Defaults are the committed tuning run (experiments/tuning/tuned_gains.toml, docs/tuning.md):
    #   firenav tune --budget 120 --paths full --seed 0 --workers 1 --out experiments/tuning/tuned_gains.toml
    # (differential evolution, 120 suite evaluations; mean score 0.375 -> 0.146 over 7 paths).
    # max_speed and done_distance were held fixed. The short lookahead relies on the exact pose
    # the simulation gives; retune if pose noise is added.
    max_speed: float = 0.333
    max_omega: float = 3.549
    max_wheel_accel: float = 15.983
    lookahead_min: float = 0.092
    lookahead_time: float = 2.413
    lookahead_max: float = 0.145
    decel: float = 1.45
    corner_slowdown: float = 0.642
    heading_gain: float = 4.37
    turn_in_place_angle: float = 1.696
    done_distance: float = 0.05

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"gain {f.name!r}: expected a finite number, got {v!r}")
            lo, hi = GAIN_BOUNDS[f.name]
            if not lo <= v <= hi:
                raise ValueError(f"gain {f.name!r} = {v!r} is outside [{lo}, {hi}]")
        if self.lookahead_max < self.lookahead_min:
            raise ValueError(
                f"gain 'lookahead_max' = {self.lookahead_max} is below lookahead_min = {self.lookahead_min}"
            )

    @classmethod
    def from_dict(cls, d: dict) -> "TrackingGains":
        """Gains from a plain dict (missing keys keep defaults); ValueError naming a bad key."""
        if not isinstance(d, dict):
            raise ValueError(f"tracking gains: expected a table, got {type(d).__name__}")
        known = {f.name for f in dataclasses.fields(cls)}
        for k in d:
            if k not in known:
                raise ValueError(f"unknown tracking gain {k!r} (known: {', '.join(sorted(known))})")
        return cls(**{k: (float(v) if isinstance(v, int) and not isinstance(v, bool) else v) for k, v in d.items()})

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def _wrap(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


class PathTracker:
    """Follows a (K, 2) polyline path (m) with a differential drive of the given wheel geometry.

    Per control step: ``v, omega = command(pose, dt)`` then ``left, right = wheel_speeds(v, omega)``.
    """

    def __init__(self, gains: TrackingGains, wheel_radius: float, wheel_separation: float):
        if not (wheel_radius > 0 and wheel_separation > 0):
            raise ValueError("wheel_radius and wheel_separation must be positive (m)")
        self.gains = gains
        self.wheel_radius = float(wheel_radius)
        self.wheel_separation = float(wheel_separation)
        self._wheels = np.zeros(2)  # last commanded wheel speeds (rad/s)
        self._dt = 0.05
        self._path = None
        self.done = True

    # ------------------------------------------------------------------ path
    @property
    def path(self) -> np.ndarray | None:
        return self._path

    def set_path(self, path: np.ndarray) -> None:
        """Follow ``path`` from now on. Wheel-speed state is kept, so a replan mid-run is smooth;
        the robot's place on the new path is found from its pose at the next ``command``."""
        p = np.asarray(path, dtype=float)
        if p.ndim != 2 or p.shape[1] != 2 or len(p) < 1 or not np.isfinite(p).all():
            raise ValueError(f"path must be a finite (K, 2) array with K >= 1, got shape {p.shape}")
        keep = np.ones(len(p), bool)  # drop repeated points (zero-length segments)
        keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-9
        p = p[keep]
        if len(p) == 1:
            p = np.vstack([p, p + 1e-6])  # a lone goal point: a tiny segment ending there
        self._line = Polyline(p)
        self._path = p
        self.length = self._line.length
        self._turn = self._line.turning_angles()  # at each interior vertex (rad, 0..pi)
        self._turn_list = self._turn.tolist()
        self._end = (float(p[-1, 0]), float(p[-1, 1]))
        self._seg = None  # unknown until the next command()
        self.done = False

    def _project(self, xy: np.ndarray, lo: int, hi: int) -> tuple[int, float, float]:
        """Nearest point on segments lo..hi-1: (segment, arc length s, distance)."""
        return self._line.project_xy(float(xy[0]), float(xy[1]), lo, hi)

    def cross_track_error(self, pose) -> float:
        """Distance (m) from the pose's xy to the current path (any segment)."""
        if self._path is None:
            raise ValueError("no path set")
        return self._project(np.asarray(pose[:2], float), 0, len(self._line))[2]

    # ------------------------------------------------------------- control
    def command(self, pose, dt: float) -> tuple[float, float]:
        """Twist (v m/s, omega rad/s) to follow the path from ``pose`` = (x, y, yaw); dt (s) is
        the control period, used by ``wheel_speeds`` for the acceleration limits."""
        g = self.gains
        self._dt = float(dt)
        if self._path is None or self.done:
            return 0.0, 0.0
        x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
        line = self._line
        n = len(line)
        if self._seg is None:  # fresh path: global search
            self._seg, s, _ = line.project_xy(x, y, 0, n)
        else:  # progress is monotonic: search from the current segment a little way on
            s0 = line._s_list
            hi = bisect.bisect_left(s0, s0[self._seg] + g.lookahead_max + 1.0) + 1  # np.searchsorted
            self._seg, s, _ = line.project_xy(x, y, self._seg, min(max(hi, self._seg + 2), n))

        ex, ey = self._end
        dx, dy = ex - x, ey - y
        d_end = math.sqrt(dx * dx + dy * dy)  # np.linalg.norm's, the same bits
        remaining = self.length - s
        # done near the end point, but only once progress is on the last segment (closed loops)
        if d_end < g.done_distance and (self._seg == n - 1 or remaining < g.done_distance):
            self.done = True
            return 0.0, 0.0

        v_now = drive.twist(*self._wheels.tolist(), self.wheel_radius, self.wheel_separation)[0]
        look = float(min(max(g.lookahead_min + g.lookahead_time * abs(v_now), g.lookahead_min), g.lookahead_max))  # np.clip
        cx, cy = (ex, ey) if remaining < look else line.xy_at(s + look)
        dx, dy = cx - x, cy - y
        dist = math.hypot(dx, dy)
        alpha = _wrap(math.atan2(dy, dx) - yaw)

        if abs(alpha) > g.turn_in_place_angle:
            omega = math.copysign(min(g.max_omega, g.heading_gain * abs(alpha)), alpha)
            return 0.0, omega

        # speed profile: cap, end of path, upcoming corners (each reached at >= its corner speed)
        v = g.max_speed
        v = min(v, math.sqrt(2.0 * g.decel * max(remaining, d_end)))
        horizon = s + g.max_speed**2 / (2.0 * g.decel) + look
        s_list, turn = line._s_list, self._turn_list
        for k in range(self._seg, n - 1):  # vertex k + 1 ends segment k
            s_v = s_list[k + 1]
            if s_v > horizon:
                break
            v_c = g.max_speed * (1.0 - g.corner_slowdown * turn[k] / math.pi)
            v = min(v, math.sqrt(v_c**2 + 2.0 * g.decel * max(s_v - s, 0.0)))
        v *= max(0.0, math.cos(alpha))  # slow down while the heading is still off

        kappa = 2.0 * math.sin(alpha) / max(dist, 1e-6)
        omega = v * kappa
        if abs(omega) > g.max_omega:  # keep the curvature, lower the speed
            omega = math.copysign(g.max_omega, omega)
            v = g.max_omega / abs(kappa)
        if dist < 1e-6:
            return 0.0, 0.0
        return v, omega

    def wheel_speeds(self, v: float, omega: float, dt: float | None = None) -> tuple[float, float]:
        """(left, right) wheel speeds (rad/s) for the twist, rate-limited by max_wheel_accel over
        ``dt`` s (default: the dt of the last ``command``); both wheels' changes share one scale
        factor."""
        half = 0.5 * self.wheel_separation * omega  # drive.wheel_speeds, in scalars (the same bits)
        r = self.wheel_radius
        w0, w1 = self._wheels.tolist()
        c0, c1 = (v - half) / r - w0, (v + half) / r - w1
        limit = self.gains.max_wheel_accel * (self._dt if dt is None else float(dt))
        biggest = max(abs(c0), abs(c1))
        if biggest > limit:
            scale = limit / biggest
            c0, c1 = c0 * scale, c1 * scale
        w0, w1 = w0 + c0, w1 + c1
        self._wheels = np.array([w0, w1])
        return w0, w1


def drive_path(world, tracker: PathTracker, path, control_dt: float = 0.05, max_time: float | None = None,
               on_step: Callable[[float], None] | None = None) -> dict:
    """Drive ``world`` (a RobotWorld) along ``path`` with ``tracker`` at a fixed control rate.

    Physics runs at ``world.timestep``; control_dt (s) must be a whole number of steps.
    max_time (s): default 3 x path length / max_speed + 10 s. Stops when the tracker is done and
    the robot has come to rest, or at max_time. ``on_step(t)``, if given, is called with the
    elapsed time t (s) before the first physics step and after every one (e.g. to film the drive).

    Returns a dict: t, x, y, yaw (arrays at the control rate), arrived (bool), time (s, when the
    tracker reached the end, else elapsed), length (m), max_cte, rms_cte (m, cross-track error
    to ``path``), contact_steps (control steps with a robot-obstacle contact), tipped (bool).
    """
    n_sub = int(round(control_dt / world.timestep))
    if n_sub < 1 or abs(n_sub * world.timestep - control_dt) > 1e-9:
        raise ValueError(f"control_dt {control_dt} s is not a whole number of {world.timestep} s steps")
    tracker.set_path(path)
    if max_time is None:
        max_time = 3.0 * tracker.length / tracker.gains.max_speed + 10.0
    t0 = world.time
    if on_step is not None:
        on_step(0.0)
    ts, xs, ys, yaws, ctes = [], [], [], [], []
    contact_steps, arrived_at, tipped = 0, None, False
    while world.time - t0 < max_time:
        pose = world.pose()
        ts.append(world.time - t0)
        xs.append(pose[0])
        ys.append(pose[1])
        yaws.append(pose[2])
        ctes.append(tracker.cross_track_error(pose))
        v, omega = tracker.command(pose, control_dt)
        if tracker.done:
            if arrived_at is None:
                arrived_at = world.time - t0
            if abs(world.velocity()[0]) < 0.01 and abs(world.velocity()[1]) < 0.05:
                break
        world.set_wheel_speeds(*tracker.wheel_speeds(v, omega))
        if on_step is None:
            world.step(n_sub)
        else:
            for _ in range(n_sub):  # the same motion: n single steps are one n-step call
                world.step()
                on_step(world.time - t0)
        contact_steps += world.obstacle_contacts() > 0
        if world.tipped():
            tipped = True
            break
    cte = np.asarray(ctes)
    return {
        "t": np.asarray(ts),
        "x": np.asarray(xs),
        "y": np.asarray(ys),
        "yaw": np.asarray(yaws),
        "arrived": arrived_at is not None,
        "time": arrived_at if arrived_at is not None else world.time - t0,
        "length": tracker.length,
        "max_cte": float(cte.max()) if len(cte) else 0.0,
        "rms_cte": float(np.sqrt(np.mean(cte**2))) if len(cte) else 0.0,
        "contact_steps": int(contact_steps),
        "tipped": tipped,
    }
