"""Temperature-aware planning on a PRM: readings in, a polyline from the robot to the goal out.

The goal is connected to the roadmap once; the robot's current position is connected at every
``plan`` call by the roadmap's own rule (exact FCL sweeps). Edge temperatures come from the
danger estimate (``planning.danger``) through a covering structure built once per roadmap and
updated for the readings that changed (``planning.weights.EdgeTemperatures``). The cheapest
routes from every node to the goal come from one Dijkstra run on the fixed graph
(``planning.search.TargetSearch``), repeated only when an edge weight changed; the plan is then
the start edge p -> j minimising w(p, j) + cost(j), which is what Dijkstra from the start over
the roadmap plus every start edge returns. All candidate start edges are estimated at once, but
swept for collisions only in order of that total, up to the first free one. Results do not
depend on the order or grouping of earlier updates: a planner built from scratch on the same
readings returns the same paths and costs, bit for bit.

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
from planning.disc_grid import LatticeIndex, PointGrid
from planning.danger import OnboardMemory, point_temperatures, sensor_values
from planning.roadmap import Roadmap
from planning.search import TargetSearch
from planning.weights import EdgeTemperatures, coverage_intervals, edge_weights, point_means, segment_temperatures

#: up to this many candidate start edges are estimated in one go, without bounds first
_FEW_CANDIDATES = 16
#: of more candidates, this many with the least bounds are estimated first (one call's overhead
#: dominates: estimating a few more seldom leaves a second call to make)
_FIRST_ESTIMATES = 12

__all__ = ["PlannerConfig", "PlanResult", "TemperaturePlanner"]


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

    mote_positions (M, 2) m; goal (2,) m. Readings: ``update_motes`` (latest value per mote and
    which motes are missing) and ``add_onboard`` (ring readings, remembered on a lattice, see ``planning.danger``).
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
        self._model = EdgeTemperatures(g.nodes[g.edges[:, 0]], g.nodes[g.edges[:, 1]], config.n_points,
                                       self.motes, np.full(m, config.mote_radius))
        self._search = TargetSearch(len(g.nodes), g.edges)
        n = len(g.nodes) + 1
        self._edge_keys = g.edges[:, 0] * n + g.edges[:, 1]  # edges have i < j
        self._key_order = np.argsort(self._edge_keys)
        self._w = np.zeros(len(g.edges))  # current edge weights
        self._stale = True  # readings arrived since the weights were last brought up to date
        self._to_goal: tuple[np.ndarray, np.ndarray] | None = None  # (cost, next) per node
        self._free_at: tuple[bytes, float | None] | None = None  # start of the cached sweeps
        self._free = np.zeros(len(g.nodes), np.int8)  # 0 unknown, 1 free, 2 blocked from there
        self._mote_grid = PointGrid(self.motes, config.mote_radius * (1 + 1e-9) + 1e-9)
        self._site_index = LatticeIndex(self.memory.origin, self.memory.spacing,
                                        config.onboard_radius * (1 + 1e-9) + 1e-9)

    # ------------------------------------------------------------- readings
    def update_motes(self, temps, missing, times=None) -> None:
        """Latest reading of every mote (M,) degC, NaN where never heard, and the (M,) boolean
        ``missing`` mask of motes to plan as dangerous; ``times`` (the readings' times, s) are
        accepted for the interface and not used.

        Motes with a reading count with it, missing ones as a reading at ``missing_temperature``
        (so points covered only by missing motes take that value), motes never heard not at
        all; points nothing covers are planned at ``ambient``.
        """
        value, has = sensor_values(temps, missing, self.config.missing_temperature)
        if len(value) != len(self.motes):
            raise ValueError(f"expected {len(self.motes)} mote readings, got {len(value)}")
        self._mote_value, self._mote_has = value, has
        self._stale = True

    def add_onboard(self, positions, temps, t: float) -> None:
        """Ring readings (positions (16, 2) m, temps (16,) degC) taken at time t (s); remembered."""
        self.memory.add(positions, temps, t)  # new sites reach the edge model at the next refresh
        self._stale = True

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
        self._refresh()
        return self._model.t_edge.copy()

    def _refresh(self) -> None:
        """Edge temperatures and weights up to date with the readings."""
        if not self._stale:
            return
        c = self.config
        n_model = self._model.n_added
        if len(self.memory) > n_model:  # sites created since: one batch, however many readings
            self._model.add_sensors(self.memory.sites[n_model:], np.full(len(self.memory) - n_model, c.onboard_radius))
        edges = self._model.update(self._mote_value, self._mote_has, self.memory.temps,
                                   np.ones(len(self.memory), bool), c.ambient)
        if len(edges) == len(self._w):  # every edge re-evaluated: whole arrays, no gathers
            w = edge_weights(self.graph.lengths, self._model.t_edge, c.w_dist, c.w_temp)
            if not np.array_equal(w, self._w):
                self._w = w
                self._to_goal = None
        elif len(edges):
            w = edge_weights(self.graph.lengths[edges], self._model.t_edge[edges], c.w_dist, c.w_temp)
            if (w != self._w[edges]).any():
                self._w[edges] = w
                self._to_goal = None
        self._stale = False

    def prepare(self) -> None:
        """Bring edge temperatures, weights and the cheapest routes to the goal up to date with
        the readings (``plan`` does this itself; calling it first only splits the work)."""
        self._refresh()
        if self._to_goal is None:
            self._to_goal = self._search.to_target(self._w, self.goal_index)

    # ------------------------------------------------------------- planning
    def plan(self, from_xy, t: float | None = None) -> PlanResult:
        """Cheapest path from ``from_xy`` (m) to the goal on the latest readings (``t``, the fire
        time in s, is not needed: a planner that looks ahead would use it); a not-found result, never an exception,
        when the goal is cut off. If ``from_xy`` is within the safety margin of an obstacle, its
        connecting edges are checked with the bare robot radius (so the robot can leave)."""
        p = np.asarray(from_xy, float).reshape(2)
        radius = None
        if not self.collision.point_free(p):
            if not self.collision.point_free(p, self.collision.robot_radius):
                return _not_found("start position is in collision")
            radius = self.collision.robot_radius
        if not self._goal_connected:
            return _not_found("goal cannot be connected to the roadmap")
        self.prepare()
        entry = self._enter(p, radius)
        if isinstance(entry, str):
            return _not_found(entry)
        j, w_start, t_start = entry
        cost_to, nxt = self._to_goal
        seq = [j]
        while seq[-1] != self.goal_index:
            seq.append(int(nxt[seq[-1]]))
        seq = np.asarray(seq, np.int64)
        pos = self._edge_positions(seq[:-1], seq[1:])
        cost = w_start
        for w in self._w[pos].tolist():  # left to right, as Dijkstra from the start adds them up
            cost += w
        src = len(self.graph.nodes)
        t_max = max(t_start, float(self._model.t_edge[pos].max())) if len(pos) else t_start
        path = np.vstack([p, self.graph.nodes[seq]])
        return PlanResult(True, path, cost, t_max, "ok", np.concatenate([[src], seq]))

    def _enter(self, p, radius):
        """The start's best roadmap node: (node, weight (-), T (degC) of the start edge), or why
        there is none. Candidates follow the roadmap's rule (``Roadmap.connections``). Many
        candidates are bounded first (``_start_bounds``): after the ``_FIRST_ESTIMATES`` most promising
        are estimated, only those whose bound does not exceed the best free total are, so the
        answer is the one estimating them all would give. Edges are swept for collisions only
        in order of total cost, up to the first free one."""
        c = self.config
        nodes = self.graph.nodes
        cost_to = self._to_goal[0]
        d = np.hypot(*(nodes - p).T)
        k = len(nodes) if self.graph.config.connection == "full" else self.graph.config.k
        cand = _nearest(d, k)
        self._start_cache(p, radius)
        sensors = self.sensors()
        reach = cand[np.isfinite(cost_to[cand])]
        total = np.full(len(reach), np.inf)
        w, t = np.zeros(len(reach)), np.zeros(len(reach))
        done = np.zeros(len(reach), bool)

        def estimate(q):
            if len(q) == 0:
                return
            t[q] = self._start_temperatures(p, nodes[reach[q]], sensors)
            w[q] = edge_weights(d[reach[q]], t[q], c.w_dist, c.w_temp)
            total[q] = w[q] + cost_to[reach[q]]
            done[q] = True

        if len(reach) <= _FEW_CANDIDATES:
            estimate(np.arange(len(reach)))
        else:  # bound every candidate, estimate the most promising, then all that can still win
            bound = edge_weights(d[reach], self._start_bounds(p, nodes[reach], sensors), c.w_dist, c.w_temp)
            bound += cost_to[reach]
            estimate(np.argsort(bound, kind="stable")[:_FIRST_ESTIMATES])
            best = self._first_free(p, reach, total, done, radius)
            limit = total[best] if best is not None else np.inf
            estimate(np.flatnonzero(~done & (bound <= limit)))
        q = self._first_free(p, reach, total, done, radius)
        if q is not None:
            return int(reach[q]), float(w[q]), float(t[q])
        # no candidate with a route to the goal has a free edge: which failure is it?
        if self._free_from(p, cand, radius).any():
            return "the goal is cut off from the start on the roadmap"
        rest = np.argsort(d, kind="stable")[k:]
        for s in range(0, len(rest), 64):  # "knn": the nearest node with a free edge
            chunk = rest[s:s + 64]
            free = chunk[self._free_from(p, chunk, radius)]
            if len(free):
                j = int(free[0])
                if not np.isfinite(cost_to[j]):
                    return "the goal is cut off from the start on the roadmap"
                t = float(self._start_temperatures(p, nodes[[j]], sensors)[0])
                return j, float(edge_weights(d[[j]], t, c.w_dist, c.w_temp)[0]), t
        return "start position cannot be connected to the roadmap"

    def _first_free(self, p, reach, total, done, radius):
        """Position in ``reach`` of the estimated candidate with the least total whose edge is
        free (ties to the lower position), or None."""
        est = np.flatnonzero(done)
        est = est[np.argsort(total[est], kind="stable")]
        for s in range(0, len(est), 2):
            batch = est[s:s + 2]
            free = np.flatnonzero(self._free_from(p, reach[batch], radius))
            if len(free):
                return int(batch[free[0]])
        return None

    def _near_pairs(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(point, sensor) index pairs holding every sensor that covers a point (sensor ids as in
        ``sensors``), from grids over the motes and the remembered sites' lattice (reach: the
        radius plus a slack of 1e-9 m)."""
        n_sites = len(self.memory)
        if n_sites > self._site_index.n:
            self._site_index.add(self.memory.sites[self._site_index.n:])
        im, km = self._mote_grid.pairs(points)
        i_s, k_s = self._site_index.pairs(points)
        return np.concatenate([im, i_s]), np.concatenate([km, k_s + len(self.motes)])

    def _start_bounds(self, p, ends, sensors) -> np.ndarray:
        """Lower bounds (degC) of the T of the edges p -> ends[i]: the estimate at four of their
        points (the first, those ending the first and second thirds, the last), which the edge's
        maximum includes (``point_means`` gives the value the edge's run through such a point
        has). Four rather than three: the 12 estimated first then hold the winner far more often
        in a fire (a second round of estimates costs more than the extra points)."""
        c = self.config
        xy, r, value, has = sensors
        n = c.n_points
        dx, dy = ends[:, 0] - p[0], ends[:, 1] - p[1]
        pts = [p[None]]
        for i in (max(n // 3 - 1, 0), max(2 * n // 3 - 1, 0), n - 1):  # 32, 65, 99 of 100
            t_i = i / (n - 1)  # as ``coverage_intervals`` places points
            pts.append(np.column_stack([p[0] + t_i * dx, p[1] + t_i * dy]))
        pts = np.concatenate(pts)
        at = point_means(pts, xy, r, value, has, c.ambient, self._near_pairs(pts))
        m = len(ends)
        return np.maximum(np.maximum(np.maximum(at[0], at[1:m + 1]), at[m + 1:2 * m + 1]), at[2 * m + 1:])

    def _start_cache(self, p, radius) -> None:
        """Forget the cached start sweeps unless they were made from this very start and radius."""
        key = (p.tobytes(), radius)
        if self._free_at != key:
            self._free_at = key
            self._free[:] = 0

    def _free_from(self, p, js, radius) -> np.ndarray:
        """Whether the straight edges p -> node js are free (exact sweeps, cached per start)."""
        todo = js[self._free[js] == 0]
        if len(todo):
            ok = self.collision.segments_free(np.broadcast_to(p, (len(todo), 2)), self.graph.nodes[todo], radius)
            self._free[todo] = np.where(ok, 1, 2)
        return self._free[js] == 1

    def _start_temperatures(self, p, ends, sensors) -> np.ndarray:
        """T (degC) of the edges p -> ends[i], from all sensors (as ``EdgeCoverage`` computes it)."""
        c = self.config
        xy, r, value, has = sensors
        a = np.broadcast_to(p, (len(ends), 2))
        return segment_temperatures(len(ends), c.n_points, coverage_intervals(a, ends, xy, r, c.n_points),
                                    value, has, c.ambient)

    def _edge_positions(self, u, v) -> np.ndarray:
        """Indices in ``self.graph.edges`` of the edges (u[i], v[i])."""
        lo, hi = np.minimum(u, v), np.maximum(u, v)
        keys = lo * (len(self.graph.nodes) + 1) + hi
        return self._key_order[np.searchsorted(self._edge_keys, keys, sorter=self._key_order)]


def _nearest(d: np.ndarray, k: int) -> np.ndarray:
    """Indices of the k smallest of ``d``, ties to the lower index: ``argsort(d, stable)[:k]`` as
    a set, in increasing index order, without sorting all of ``d``."""
    if k >= len(d):
        return np.arange(len(d))
    kth = np.partition(d, k - 1)[k - 1]
    below = np.flatnonzero(d < kth)
    tied = np.flatnonzero(d == kth)[: k - len(below)]
    return np.sort(np.concatenate([below, tied]))


def _not_found(reason: str) -> PlanResult:
    return PlanResult(False, np.zeros((0, 2)), float("inf"), float("nan"), reason)
