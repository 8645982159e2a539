"""Reference paths for tuning the tracking controller: named polylines (m), each with its arena.

Every :class:`RefPath` carries the ``Environment`` it is driven in; the robot starts at the
path's first point facing its second (``env.start``/``env.goal`` are set to those points, which
is how ``RobotWorld`` places the robot). Synthetic shapes get an empty walled arena 2 m larger
than the path on every side; the PRM paths keep their paper environment's real obstacles.

Suites:

* ``small``: three short paths (straight 3 m, one 90 deg corner, an S of two tight arcs) in
  small arenas, for tests (about 40 s of simulated driving in all).
* ``full``: straight, L, zig-zag, tight S-curves, a U-turn (hairpin 1 m wide) and two windows
  of real PRM plans in paper environments 0 and 1 (below), about 100 m of path.

PRM windows: in environment ``i`` a 100-node roadmap (seed ``i``) is planned from the start to
the goal with the motes within 25 m of the ignition point reporting 300 degC (the detour a run
takes around the fire); the path is cut to the window of ``PRM_WINDOW_M`` of arc length
centred on its sharpest vertex, so the suite keeps the corner a real plan has without spending
most of its time on 60 m straight legs.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from simulation.environment import Environment
from simulation.polyline import Polyline
from simulation.world import footprint_radius

#: Arc length (m) of the window cut from a PRM plan around its sharpest vertex.
PRM_WINDOW_M = 24.0
#: Margin (m) between a synthetic path's bounding box and its arena walls.
ARENA_MARGIN_M = 2.0
#: Motes this close (m) to the ignition point report a burning fire in the PRM plans.
FIRE_RADIUS_M = 25.0
FIRE_TEMPERATURE_C = 300.0


@dataclass(frozen=True, eq=False)
class RefPath:
    """A named reference path: ``points`` (K, 2) m, driven in ``env`` from points[0]."""

    name: str
    points: np.ndarray
    env: Environment

    @property
    def length(self) -> float:
        """Arc length (m)."""
        return Polyline(self.points).length


def _arc(centre, radius: float, a0: float, a1: float, step: float = 0.1) -> np.ndarray:
    """Points on a circular arc from angle a0 to a1 (rad), about ``step`` m apart."""
    n = max(2, int(math.ceil(abs(a1 - a0) * radius / step)) + 1)
    a = np.linspace(a0, a1, n)
    return np.column_stack([centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)])


def _s_curve(radius: float, lead: float) -> np.ndarray:
    """A lead-in, two opposite half circles of ``radius`` (m), a lead-out; heading +x."""
    first = _arc((lead, radius), radius, -math.pi / 2, math.pi / 2)  # left turn, ends at y = 2r
    second = _arc((lead, 3 * radius), radius, -math.pi / 2, -3 * math.pi / 2)  # right turn
    return np.vstack([[0.0, 0.0], first, second[1:], [2 * lead, 4 * radius]])


def _shapes() -> dict[str, np.ndarray]:
    """Synthetic path shapes (m), each starting at the origin heading +x."""
    return {
        "straight": np.array([[0.0, 0.0], [8.0, 0.0]]),
        "L": np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]]),
        "zigzag": np.array([[0.0, 0.0], [2.0, 1.5], [4.0, 0.0], [6.0, 1.5], [8.0, 0.0]]),
        "s-curve": _s_curve(0.75, 1.0),
        "u-turn": np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 1.0], [0.0, 1.0]]),
        # small suite
        "short-straight": np.array([[0.0, 0.0], [3.0, 0.0]]),
        "corner": np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]),
        "short-s": _s_curve(0.5, 0.5),
    }


SMALL = ("short-straight", "corner", "short-s")
FULL = ("straight", "L", "zigzag", "s-curve", "u-turn", "prm-env0", "prm-env1")
SUITES = {"small": SMALL, "full": FULL}


def open_arena(name: str, points: np.ndarray, margin: float = ARENA_MARGIN_M) -> Environment:
    """An empty walled arena around ``points`` with the robot at points[0] facing points[1]."""
    lo = points.min(axis=0) - margin
    hi = points.max(axis=0) + margin
    p0, p1 = (tuple(float(v) for v in points[i]) for i in (0, 1))
    return Environment(name=f"tune-{name}", bounds=(*map(float, lo), *map(float, hi)),
                       start=p0, goal=p1, ignition=p0)


def prm_window(env_id: int, window: float = PRM_WINDOW_M) -> RefPath:
    """The window of a real PRM plan in paper environment ``env_id`` (see the module docstring)."""
    from planning.collision import CollisionWorld
    from planning.planner import PlannerConfig, TemperaturePlanner
    from planning.roadmap import Roadmap, RoadmapConfig
    from simulation.environment import generate

    env = generate(env_id)
    collision = CollisionWorld(env.obstacles, env.bounds, footprint_radius())
    roadmap = Roadmap.build(collision, RoadmapConfig(n_nodes=100, seed=env_id))
    motes = env.mote_array()
    planner = TemperaturePlanner(roadmap, collision, env.goal, motes, PlannerConfig())
    hot = np.hypot(*(motes - np.asarray(env.ignition)).T) < FIRE_RADIUS_M
    planner.update_motes(np.where(hot, FIRE_TEMPERATURE_C, 20.0), np.zeros(len(motes), bool))
    plan = planner.plan(env.start)
    if not plan.found:
        raise RuntimeError(f"no PRM plan in environment {env_id}: {plan.reason}")
    pts = cut_window(plan.path, window)
    env = dataclasses.replace(env, name=f"tune-prm-env{env_id}",
                              start=tuple(map(float, pts[0])), goal=tuple(map(float, pts[1])))
    return RefPath(f"prm-env{env_id}", pts, env)


def cut_window(path: np.ndarray, window: float) -> np.ndarray:
    """The part of polyline ``path`` (K, 2) of arc length ``window`` (m) centred on its sharpest
    interior vertex (clipped to the path's ends); the whole path if it has no interior vertex."""
    path = np.asarray(path, float)
    if len(path) < 3:
        return path
    line = Polyline(path)
    s = line.s
    centre = s[1 + int(np.argmax(line.turning_angles()))]
    a = min(max(centre - window / 2, 0.0), max(line.length - window, 0.0))
    b = min(a + window, line.length)
    inner = path[(s > a + 1e-9) & (s < b - 1e-9)]
    return np.vstack([line.point_at(a), inner, line.point_at(b)])


def suite(names: str | tuple[str, ...] = "small") -> list[RefPath]:
    """Paths of a suite (``"small"``, ``"full"``) or of a comma-separated list of path names."""
    if isinstance(names, str):
        names = SUITES.get(names) or tuple(n.strip() for n in names.split(","))
    shapes = _shapes()
    known = sorted(set(shapes) | {"prm-env0", "prm-env1"})
    out = []
    for n in names:
        if n in shapes:
            out.append(RefPath(n, shapes[n], open_arena(n, shapes[n])))
        elif n.startswith("prm-env") and n[7:].isdigit():
            out.append(prm_window(int(n[7:])))
        else:
            raise ValueError(f"--paths: unknown suite or path {n!r} (suites: {', '.join(SUITES)}; "
                             f"paths: {', '.join(known)})")
    if not out:
        raise ValueError("--paths: no paths given")
    return out
