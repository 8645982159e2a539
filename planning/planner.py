"""Temperature-aware planning on a PRM: readings in, a polyline from the robot to the goal out.

The goal is connected to the roadmap once; the robot's current position is connected afresh at
every ``plan`` call by the roadmap's own rule (exact FCL sweeps). Edge temperatures come from
the danger estimate (``planning.danger``) through precomputed sparse coverage
(``planning.weights``); Dijkstra (``planning.search``) picks the cheapest path.

Default weights, w_dist = 1 per m and w_temp = 2 per degC: an edge whose hottest point is at the
70 degC danger threshold costs 100 more than one at ambient, so the robot accepts a detour of up
to about 100 m minus 40 per extra edge (each edge pays 2 x ambient = 40) to avoid it, and a detour
of several hundred metres to avoid a burning region (hundreds of degC), while between equally
cool routes distance decides (an unknown region is planned as ambient, which is why a robot with
only on-board sensing takes short routes, as the paper observes).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planning.collision import CollisionWorld
from planning.danger import KNOWN, MISSING, UNKNOWN, OnboardMemory, point_temperatures, sensor_values
from planning.roadmap import Roadmap
from planning.search import shortest_path
from planning.weights import EdgeCoverage, EdgeTemperatures, coverage_intervals, edge_weights

__all__ = ["PlannerConfig", "PlanResult", "TemperaturePlanner", "UNKNOWN", "KNOWN", "MISSING"]


@dataclass(frozen=True)
class PlannerConfig:
    """Weights (per m, per degC), edge discretisation, sensing radii (m), temperatures (degC),
    on-board memory lattice spacing (m)."""

    w_dist: float = 1.0
    w_temp: float = 2.0
    n_points: int = 100
    mote_radius: float = 10.0
    onboard_radius: float = 1.0
    ambient: float = 20.0
    missing_temperature: float = 150.0
    onboard_spacing: float = 0.5

    def validate(self) -> "PlannerConfig":
        """Raise ValueError naming the bad field; returns self."""
        for name in ("w_dist", "w_temp"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise ValueError(f"{name} must be a finite number >= 0, got {v!r}")
        if self.w_dist == 0 and self.w_temp == 0:
            raise ValueError("w_dist and w_temp cannot both be 0")
        if isinstance(self.n_points, bool) or not isinstance(self.n_points, (int, np.integer)) or self.n_points < 2:
            raise ValueError(f"n_points must be an integer >= 2, got {self.n_points!r}")
        for name in ("mote_radius", "onboard_radius", "onboard_spacing"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a positive number, got {v!r}")
        for name in ("ambient", "missing_temperature"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be a finite number, got {getattr(self, name)!r}")
        return self


@dataclass
class PlanResult:
    """found; path (K, 2) m from the start point to the goal (empty if not found); cost (weight
    sum, inf if not found); max_temperature: estimated hottest point on the path (degC, nan if not
    found); reason: "ok" or why there is no path; nodes: index of each waypoint in the planner's
    graph; depart: fire time (s) at which to leave each waypoint, for timed plans (None for
    untimed ones, as ``TemperaturePlanner`` returns)."""

    found: bool
    path: np.ndarray
    cost: float
    max_temperature: float
    reason: str
    nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64), repr=False)
    depart: np.ndarray | None = field(default=None, repr=False)


class TemperaturePlanner:
    """Plans on ``roadmap`` with edge weights from mote and remembered on-board readings.

    mote_positions (M, 2) m; goal (2,) m. Readings: ``update_motes`` (latest value and status per
    mote) and ``add_onboard`` (ring readings, remembered on a lattice, see ``planning.danger``).
    """

    def __init__(self, roadmap: Roadmap, collision: CollisionWorld, goal, mote_positions,
                 config: PlannerConfig = PlannerConfig()):
        self.config = config.validate()
        self.collision = collision
        self.goal = np.asarray(goal, float).reshape(2)
        self.motes = np.asarray(mote_positions, float).reshape(-1, 2)
        n0 = roadmap.n_nodes
        radius = None  # a goal within the safety margin (but not in collision) connects with the
        if not collision.point_free(self.goal) and collision.point_free(self.goal, collision.robot_radius):
            radius = collision.robot_radius  # bare robot radius, as the start does in ``plan``
        self.graph = roadmap.with_points([self.goal], radius)
        self.goal_index = n0
        self._goal_connected = bool((self.graph.edges[:, 1] == n0).any())
        self.memory = OnboardMemory((collision.bounds[0], collision.bounds[1]), config.onboard_spacing)
        m = len(self.motes)
        self._mote_value = np.zeros(m)
        self._mote_has = np.zeros(m, bool)
        g = self.graph
        self._a = g.nodes[g.edges[:, 0]]
        self._b = g.nodes[g.edges[:, 1]]
        self._model = EdgeTemperatures(self._a, self._b, config.n_points, self.motes,
                                       np.full(m, config.mote_radius))
        n = len(g.nodes) + 1
        self._edge_keys = g.edges[:, 0] * n + g.edges[:, 1]  # edges have i < j
        self._key_order = np.argsort(self._edge_keys)
        self._t_edge: np.ndarray | None = None

    # ------------------------------------------------------------- readings
    def update_motes(self, temps, status) -> None:
        """Latest reading (degC) and status (UNKNOWN=0, KNOWN=1, MISSING=2) of every mote.

        KNOWN motes count with their reading, MISSING ones as a reading at
        ``missing_temperature`` (so points covered only by missing motes take that value),
        UNKNOWN ones not at all; points nothing covers are planned at ``ambient``.
        """
        value, has = sensor_values(temps, status, self.config.missing_temperature)
        if len(value) != len(self.motes):
            raise ValueError(f"expected {len(self.motes)} mote readings, got {len(value)}")
        self._mote_value, self._mote_has = value, has
        self._t_edge = None

    def add_onboard(self, positions, temps, t: float) -> None:
        """Ring readings (positions (16, 2) m, temps (16,) degC) taken at time t (s); remembered."""
        new = self.memory.add(positions, temps, t)
        if len(new):
            self._model.add_sensors(self.memory.sites[new], np.full(len(new), self.config.onboard_radius))
        self._t_edge = None

    def sensors(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """All sensors: (xy (S, 2) m, radius (S,) m, value (S,) degC, has (S,) bool); motes first."""
        c = self.config
        xy = np.vstack([self.motes, self.memory.sites])
        r = np.concatenate([np.full(len(self.motes), c.mote_radius), np.full(len(self.memory), c.onboard_radius)])
        value = np.concatenate([self._mote_value, self.memory.temps])
        has = np.concatenate([self._mote_has, np.ones(len(self.memory), bool)])
        return xy, r, value, has

    def temperature_at(self, points) -> np.ndarray:
        """Danger estimate (degC) at (P, 2) points."""
        xy, r, value, has = self.sensors()
        return point_temperatures(points, xy, r, value, has, self.config.ambient)

    def edge_temperatures(self) -> np.ndarray:
        """T_edge (degC) of every edge of ``self.graph`` (roadmap plus goal)."""
        if self._t_edge is None:
            self._t_edge = self._model.temperatures(self._mote_value, self._mote_has, self.memory.temps,
                                                    np.ones(len(self.memory), bool), self.config.ambient)
        return self._t_edge

    # ------------------------------------------------------------- planning
    def plan(self, from_xy, t: float | None = None) -> PlanResult:
        """Cheapest path from ``from_xy`` (m) to the goal on the latest readings (``t``, the fire
        time in s, is not needed: a planner that looks ahead would use it); a not-found result, never an exception,
        when the goal is cut off. If ``from_xy`` is within the safety margin of an obstacle, its
        connecting edges are checked with the bare robot radius (so the robot can leave)."""
        c = self.config
        p = np.asarray(from_xy, float).reshape(2)
        radius = None
        if not self.collision.point_free(p):
            if not self.collision.point_free(p, self.collision.robot_radius):
                return _not_found("start position is in collision")
            radius = self.collision.robot_radius
        if not self._goal_connected:
            return _not_found("goal cannot be connected to the roadmap")
        idx = self.graph.connections(p, radius)
        if len(idx) == 0:
            return _not_found("start position cannot be connected to the roadmap")
        t_edge = self.edge_temperatures()
        xy, r, value, has = self.sensors()
        nodes = self.graph.nodes
        a = np.broadcast_to(p, (len(idx), 2))
        b = nodes[idx]
        cov = EdgeCoverage.from_intervals(len(idx), len(xy), c.n_points,
                                          coverage_intervals(a, b, xy, r, c.n_points))
        t_new = cov.temperatures(value, has, c.ambient)
        len_new = np.hypot(*(b - a).T)
        src = len(nodes)
        edges = np.vstack([self.graph.edges, np.column_stack([np.full(len(idx), src), idx])])
        temps = np.concatenate([t_edge, t_new])
        w = edge_weights(np.concatenate([self.graph.lengths, len_new]), temps, c.w_dist, c.w_temp)
        seq, cost = shortest_path(src + 1, edges, w, src, self.goal_index)
        if not seq:
            return _not_found("the goal is cut off from the start on the roadmap")
        seq = np.asarray(seq, np.int64)
        all_nodes = np.vstack([nodes, p])
        return PlanResult(True, all_nodes[seq], cost, self._path_max(seq, src, idx, t_edge, t_new), "ok", seq)

    def _path_max(self, seq, src, idx, t_edge, t_new) -> float:
        """Hottest estimated point (degC) over the edges of the node sequence ``seq``."""
        u, v = seq[:-1], seq[1:]
        first = u == src  # only the first step can leave the start point
        hot = t_new[np.searchsorted(idx, v[first])] if first.any() else np.zeros(0)
        lo, hi = np.minimum(u[~first], v[~first]), np.maximum(u[~first], v[~first])
        keys = lo * (len(self.graph.nodes) + 1) + hi
        pos = self._key_order[np.searchsorted(self._edge_keys, keys, sorter=self._key_order)]
        return float(np.concatenate([hot, t_edge[pos]]).max())


def _not_found(reason: str) -> PlanResult:
    return PlanResult(False, np.zeros((0, 2)), float("inf"), float("nan"), reason)
