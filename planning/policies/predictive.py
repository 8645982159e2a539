"""The predictive policy: plan against the fire's predicted advance, in space and time.

Prediction. ``planning.policies.front.FrontModel`` turns each mote's reading history into a
predicted arrival and burn-out time. The paper's danger estimate (``planning.danger``: the mean
of the covering sensors' values) is then evaluated on *predicted* sensor values over phases from
now to the ``horizon`` (the first two ``phase`` s long, the next two twice that, and so on, as the
prediction's error grows with lead time), at the horizon, and one burn duration after it. In a
phase, a mote predicted to burn at any time in it counts as ``missing_temperature`` (the value
the estimate gives a mote the fire destroyed) or its own hotter reading, a mote predicted to have
burnt out before it starts counts as ``ambient``, and any other mote keeps what the paper's
planner gives it (its latest reading, the missing value, or nothing if never heard). A
remembered ring reading follows the predicted state of its nearest mote the same way (a cool
reading of a place the front has reached since is stale) and is kept as read otherwise.

Graph. The roadmap's edges no longer than ``max_edge`` (each node keeps its ``MIN_DEGREE``
shortest): an edge's temperature is its hottest over the whole time the robot is on it, so on a
long edge heat at one end would condemn the other; shorter edges also make the search fast.

Time-dependent costs. Decisions are taken every ``time_step`` s (step k at t_k = t + k dt).
Driving edge e (length L) from a node at step k takes s_e = round(L / (v dt)) >= 1 steps and
costs the paper's weight w_dist L + w_temp T, with T the hottest estimate the edge has in any
phase that steps k - 1 .. k + s_e + 1 touch: the temperature it will have while the robot is on
it, with a step of slack each side (steps are rounded, and a robot that arrives early at a node
drives on); plus ``unsafe_cost`` when T is at or above the threshold and the robot would leave
within ``trust`` s (further ahead the prediction is too early too often to forbid a route). Waiting one step at a
node costs ``wait_cost`` dt and is allowed only where the node's estimate stays below
``threshold - margin``.

Search. A backward dynamic programme over the steps (as ``planning.oracle`` does on its grid, here
on the roadmap): V_K(n), past the horizon, is the cheaper of driving on the field at the horizon
and waiting one burn duration (where that is safe) then driving on the field after it (one
Dijkstra to the goal each); V_k(n) = min(wait_cost dt + V_{k+1}(n) if waiting is allowed, min over
edges (n, m) of c_e(k) + V_{min(k + s_e, K)}(m)), all edges of a step at once in numpy. The
robot's position connects to the nodes within ``max_edge`` (at least the ``MIN_START`` nearest)
by straight, swept edges, and may wait where it is first. The plan is read off the argmin: a
repeated waypoint is a wait, and ``depart`` gives the fire time to leave each waypoint
(``PlanResult``). When even that plan is predicted at or above the threshold within ``trust`` s,
the robot waits at a refuge instead (``planning.policies.wait.Refuge``, its patience and
reasons): the reachable node predicted to stay safe the longest (``_refuge``).

Units: m, s, degC. No access to the true field: readings, reading times and the on-board memory.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra
from scipy.spatial import cKDTree

from planning.collision import CollisionWorld
from planning.danger import sensor_values
from planning.planner import PlannerConfig, PlanResult, TemperaturePlanner, _nearest
from planning.policies.config import PolicyConfig
from planning.policies.front import FrontModel
from planning.policies.wait import Refuge
from planning.roadmap import Roadmap
from planning.search import TargetSearch
from planning.weights import EdgeTemperatures, _run_layout, coverage_intervals, edge_weights

_INF = math.inf


def range_max(series: np.ndarray, first: np.ndarray, last: np.ndarray) -> np.ndarray:
    """Maxima of ``series`` ((P, C), rows are phases) over rows first .. last (inclusive), for
    index arrays ``first``, ``last`` (any shape broadcasting with a trailing column axis C)."""
    series = np.asarray(series)
    n, c = series.shape
    table = np.empty((n, n, c), series.dtype)  # table[a, b] = max of rows a .. b (b >= a)
    for a in range(n):
        np.maximum.accumulate(series[a:], axis=0, out=table[a, a:])
    first, last = np.broadcast_arrays(np.asarray(first), np.asarray(last))
    cols = np.broadcast_to(np.arange(c), first.shape)
    return table.reshape(-1)[(first * n + last) * c + cols]


#: Nodes keep at least this many of their shortest edges, however long (so the graph stays connected).
MIN_DEGREE = 3
#: The position connects to at least this many nodes, the nearest, however far.
MIN_START = 4


def _short_edges(edges, lengths, n_nodes: int, max_edge: float) -> np.ndarray:
    """Indices of the edges no longer than ``max_edge`` (m), plus each node's MIN_DEGREE shortest."""
    keep = lengths <= max_edge
    node = np.concatenate([edges[:, 0], edges[:, 1]])
    both = np.concatenate([np.arange(len(edges))] * 2)
    order = np.lexsort((np.concatenate([lengths, lengths]), node))  # by node, then length
    node = node[order]
    rank = np.arange(len(order)) - np.searchsorted(node, node)
    keep[both[order[rank < MIN_DEGREE]]] = True
    return np.flatnonzero(keep)


def _phase_bounds(phase: float, dt: float, n_steps: int) -> np.ndarray:
    """First step of each phase and then ``n_steps``: phase b lasts phase (1 + b // 2) s, rounded
    to whole steps of dt s (at least one), the last one cut at the horizon."""
    bounds, b = [0], 0
    while bounds[-1] < n_steps:
        bounds.append(min(n_steps, bounds[-1] + max(1, int(round(phase * (1 + b // 2) / dt)))))
        b += 1
    return np.asarray(bounds, np.int64)


#: up to this many start candidates are all estimated in one call (most within ``max_edge`` are
#: estimated anyway, as the bound is loose)
_ESTIMATE_ALL = 32


def _series_layout(n_segments: int, n_points: int, intervals):
    """What ``PredictivePlanner._segment_series`` needs of ``coverage_intervals`` output: (runs,
    the runs holding pairs, the first pair of each of them, each pair's sensor, sorted by run,
    and each segment's first run)."""
    rows, cols, starts, run_keys = _run_layout(n_segments, n_points, intervals)
    order = np.argsort(rows, kind="stable")
    r = rows[order]
    head = np.flatnonzero(np.concatenate([[True], r[1:] != r[:-1]])) if len(r) else np.zeros(0, np.int64)
    return len(run_keys), r[head], head, cols[order], starts


class PredictivePlanner:
    """The predictive policy behind the planner interface (``update_motes``, ``add_onboard``,
    ``plan``); see the module docstring. ``paper`` (the paper's planner) holds the roadmap, the
    goal connection and the on-board memory, and answers when no timed plan can be made.
    ignition: (x m, y m, t s) where and when the fire started, if known (``FrontModel``)."""

    def __init__(self, roadmap: Roadmap, collision: CollisionWorld, goal, mote_positions,
                 config: PlannerConfig = PlannerConfig(), policy: PolicyConfig = PolicyConfig(), ignition=None):
        self.policy = p = policy.validate()
        self.paper = TemperaturePlanner(roadmap, collision, goal, mote_positions, config)
        self.config = self.paper.config
        self.collision = collision
        self.goal = self.paper.goal
        self.motes = self.paper.motes
        self.front = FrontModel(self.motes, p.threshold, p.front_speed, p.burn_s, ignition=ignition)
        g = self.paper.graph
        m, n = len(self.motes), len(g.nodes)
        keep = _short_edges(g.edges, g.lengths, n, p.max_edge)
        self.edges, self.lengths = g.edges[keep], g.lengths[keep]  # the roadmap's short edges (and goal's)
        self._search = TargetSearch(n, self.edges)
        self._future = EdgeTemperatures(g.nodes[self.edges[:, 0]], g.nodes[self.edges[:, 1]], config.n_points,
                                        self.motes, np.full(m, config.mote_radius))
        self.n_steps = K = max(1, int(math.ceil(p.horizon / p.time_step - 1e-9)))
        self._phase_bounds = _phase_bounds(p.phase, p.time_step, K)  # first step of each phase, then K
        self.n_phases = len(self._phase_bounds) - 1
        phase_of = np.searchsorted(self._phase_bounds, np.arange(K + 2), side="right") - 1
        self._phase_of = np.minimum(phase_of, self.n_phases)  # step -> phase; K and past it: the held one
        # directed edges, both ways, grouped by source node
        src = np.concatenate([self.edges[:, 0], self.edges[:, 1]])
        dst = np.concatenate([self.edges[:, 1], self.edges[:, 0]])
        order = np.argsort(src, kind="stable")
        self._src, self._dst = src[order], dst[order]
        self._edge = np.concatenate([np.arange(len(self.edges))] * 2)[order]
        self._edge_steps = np.maximum(1, np.rint(self.lengths / (p.speed * p.time_step))).astype(np.int64)
        self._steps = self._edge_steps[self._edge]
        self._near = np.arange(K) * p.time_step < p.trust  # steps within ``trust`` s of now
        self._arrive_flat = np.minimum(np.arange(K)[:, None] + self._steps[None, :], K) * n + self._dst[None, :]
        self._has_out = np.bincount(self._src, minlength=n) > 0
        self._ptr = np.searchsorted(self._src, np.arange(n))[self._has_out]
        self._mote_tree = cKDTree(self.motes)
        self._site_mote = np.zeros(0, np.int64)  # nearest mote of each remembered ring site
        self._temps = np.full(m, np.nan)
        self._missing = np.zeros(m, bool)
        self._times: np.ndarray | None = None
        self._heard: np.ndarray | None = None
        self._now = -math.inf  # the latest fire time (s) of a plan call
        self.last_prediction: tuple[np.ndarray, np.ndarray] | None = None  # (arrival, burn-out) s per mote
        self.late_s = p.burn_s  # s past the horizon of the late field (the burn duration)
        self.refuge = Refuge(self.paper, p)
        self._node_cover = None  # (sensors, intervals, layout) of the nodes, see ``_node_layout``

    # ------------------------------------------------------------- readings
    def update_motes(self, temps, missing, times=None, heard=None) -> None:
        """Latest reading (degC, NaN = never heard), missing mask and, optionally, reading time (s)
        of every mote, and the latest time (s) each was known alive (``heard``: a reading or a
        listing as alive and below the threshold); the front model keeps their history. Without
        times, a reading is taken as read at the next ``plan`` call's time (and only the readings
        at plan calls are kept)."""
        self.paper.update_motes(temps, missing)
        self._temps = np.asarray(temps, float).reshape(-1).copy()
        self._missing = np.asarray(missing, bool).reshape(-1).copy()
        self._times = None if times is None else np.asarray(times, float).reshape(-1).copy()
        self._heard = None if heard is None or times is None else np.asarray(heard, float).reshape(-1).copy()
        if self._times is not None:
            seen = self._times[np.isfinite(self._times)]
            now = max(float(seen.max()) if len(seen) else -math.inf, self._now)
            if math.isfinite(now):
                self.front.observe(self._temps, self._missing, self._times, now, heard=self._heard)

    def add_onboard(self, positions, temps, t: float) -> None:
        """Ring readings (positions (16, 2) m, temps (16,) degC) at time t (s)."""
        self.paper.add_onboard(positions, temps, t)

    # ------------------------------------------------------------- prediction
    def phase_starts(self, t: float) -> np.ndarray:
        """(P + 1,) fire times (s) at which the phases start; the last is held beyond the horizon."""
        return t + self.policy.time_step * self._phase_bounds

    def predicted_values(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(value (S, P + 2) degC, has (S, P + 2) bool): every sensor's value in the estimate per
        phase (sensors as ``paper.sensors()``: motes, then remembered ring sites), then at the
        horizon and one burn duration (``late_s``) after it."""
        c = self.config
        self._now = max(self._now, float(t))
        if self._times is None:
            self.front.observe(self._temps, self._missing, np.where(np.isfinite(self._temps), float(t), -np.inf), t)
        else:
            self.front.observe(self._temps, self._missing, self._times, t, heard=self._heard)  # motes first seen missing now
        arrive, out = self.front.schedule(t)
        self.last_prediction = (arrive, out)
        self.late_s = self.front.burn_duration()
        mem = self.paper.memory
        if len(self._site_mote) < len(mem):
            self._site_mote = np.concatenate([self._site_mote, self._mote_tree.query(mem.sites[len(self._site_mote):])[1]])
        value, has = sensor_values(self._temps, self._missing, c.missing_temperature)
        value = np.concatenate([value, mem.temps])
        has = np.concatenate([has, np.ones(len(mem), bool)])
        owner = np.concatenate([np.arange(len(self.motes)), self._site_mote])  # whose prediction applies
        a, o = arrive[owner], out[owner]
        start = np.append(self.phase_starts(t), t + self.policy.time_step * self.n_steps + self.late_s)
        end = np.append(start[1:-1], start[-2:])  # the held phase is the instant at the horizon, the late one later
        burning = (a[:, None] <= end[None, :]) & (o[:, None] > start[None, :])
        burnt = o[:, None] <= start[None, :]
        hot = np.maximum(np.where(has, value, -np.inf), c.missing_temperature)
        v = np.where(burning, hot[:, None], np.where(burnt, c.ambient, value[:, None]))
        h = burning | burnt | has[:, None]
        return v, h

    def _edge_series(self, v, h) -> np.ndarray:
        """(P + 1, E) estimated T (degC) of every graph edge in each phase."""
        c = self.config
        mem = self.paper.memory
        fut = self._future
        if len(mem) > fut.n_added:
            fut.add_sensors(mem.sites[fut.n_added:], np.full(len(mem) - fut.n_added, c.onboard_radius))
        m = len(self.motes)
        return fut.series(v[:m], h[:m], v[m:], h[m:], c.ambient)  # every phase in one go

    def _segment_series(self, a, b, n_points: int, v, h, discs, layout=None) -> np.ndarray:
        """(P + 1, C) estimated T (degC) of the segments a[i] -> b[i] ((C, 2) m, ``n_points`` points)
        in each phase, for predicted sensor values (S, P + 1) of the sensor ``discs`` (xy (S, 2),
        r (S,) m): the rule ``EdgeCoverage`` applies. ``layout``: ``_series_layout`` of these
        segments and discs, if known."""
        if layout is None:
            layout = _series_layout(len(a), n_points, coverage_intervals(a, b, *discs, n_points))
        n_runs, r_head, head, k, starts = layout
        total = np.zeros((v.shape[1], n_runs))
        count = np.zeros((v.shape[1], n_runs))
        if len(k):  # sums per run: pairs sorted by run, one reduceat per array
            total[:, r_head] = np.add.reduceat(np.where(h, v, 0.0).T[:, k], head, axis=1)
            count[:, r_head] = np.add.reduceat(h.T[:, k].astype(float), head, axis=1)
        mean = np.full(total.shape, float(self.config.ambient))
        np.divide(total, count, out=mean, where=count > 0)
        return np.maximum.reduceat(mean, starts, axis=1)

    def _node_layout(self, discs):
        """``_series_layout`` of the graph's nodes (as one-point segments) and the sensor
        ``discs``; sensors are only ever appended, so only the new ones are intersected."""
        xy, r = discs
        nodes = self.paper.graph.nodes
        cached = self._node_cover
        s0 = 0 if cached is None else cached[0]
        if cached is not None and s0 == len(r):
            return cached[2]
        new = coverage_intervals(nodes, nodes, xy[s0:], r[s0:], 2, sensor_offset=s0)
        if cached is not None and len(new[0]) == 0:
            self._node_cover = (len(r), cached[1], cached[2])
            return cached[2]
        if cached is None:
            iv = new
        else:  # by node, then sensor: the old pairs' sensors come first
            iv = tuple(np.concatenate([x, y]) for x, y in zip(cached[1], new))
            order = np.argsort(iv[0], kind="stable")
            iv = tuple(x[order] for x in iv)
        layout = _series_layout(len(nodes), 2, iv)
        self._node_cover = (len(r), iv, layout)
        return layout

    # ------------------------------------------------------------- planning
    def plan(self, from_xy, t: float | None = None) -> PlanResult:
        """Cheapest timed path from ``from_xy`` (m) at fire time ``t`` (s) to the goal against the
        predicted field (see the module docstring); the paper's plan when there is no timed one
        (start in collision, goal or start not connected)."""
        if t is None or not math.isfinite(t):
            raise ValueError(f"predictive planner: plan needs the fire time t (s), got {t!r}")
        pl, p = self.paper, self.policy
        xy = np.asarray(from_xy, float).reshape(2)
        radius = None
        if not self.collision.point_free(xy):
            if not self.collision.point_free(xy, self.collision.robot_radius):
                return pl.plan(xy, t)
            radius = self.collision.robot_radius
        if not pl._goal_connected:
            return pl.plan(xy, t)
        K, dt = self.n_steps, p.time_step
        g = pl.graph
        nodes = g.nodes
        n = len(nodes)
        v, h = self.predicted_values(t)
        series = self._edge_series(v, h)  # (P + 1, E)
        discs = pl.sensors()[:2]
        node_t = self._segment_series(nodes, nodes, 2, v, h, discs, self._node_layout(discs))  # (P + 1, N)
        ph = self._phase_of
        wait_ok = np.maximum(node_t[ph[:K]], node_t[ph[1:K + 1]]) < p.safe_below  # (K, N): wait over step k
        tw = self._windows(series)  # (K, E)
        V = np.empty((K + 1, n))
        P = self.n_phases
        cost_go, next_go = self._search.to_target(self._weights(self.lengths, series[P], False), pl.goal_index)
        cost_late, next_late = self._search.to_target(self._weights(self.lengths, series[P + 1], False), pl.goal_index)
        late_ok = np.maximum(node_t[P], node_t[P + 1]) < p.safe_below
        late = np.where(late_ok, p.wait_cost * self.late_s + cost_late, _INF)
        V[K] = np.minimum(cost_go, late)
        go_late = late < cost_go  # past the horizon: wait a burn duration there first
        wait_w = p.wait_cost * dt
        move = self._weights(self.lengths[None, :], tw, self._near[:, None])[:, self._edge]  # (K, 2E) edge costs
        flat = V.reshape(-1)
        has_out = self._has_out
        wait_k = np.where(wait_ok, wait_w, _INF)  # (K, N)
        every = bool(has_out.all())
        for k in range(K - 1, -1, -1):
            move[k] += flat.take(self._arrive_flat[k])  # ... plus the cost-to-go where each arrives
            if every:  # every node has an edge out: no masks
                np.minimum(np.add(wait_k[k], V[k + 1]), np.minimum.reduceat(move[k], self._ptr), out=V[k])
            else:
                best = wait_k[k] + V[k + 1]
                best[has_out] = np.minimum(best[has_out], np.minimum.reduceat(move[k], self._ptr))
                V[k] = best
            V[k, pl.goal_index] = 0.0
        here = self._segment_series(xy[None], xy[None], 2, v, h, discs)[:, 0]  # (P + 2,) at the position
        start = self._start(xy, radius, v, h, V, discs, here)
        if start is None:
            return pl.plan(xy, t)
        j, k0, k1, cost, peak = start
        near = peak if self._near[min(k0, K - 1)] else -_INF  # the hottest the robot meets within ``trust`` s
        tk = t + dt * np.arange(K + 1)
        waypoints = [(xy, tk[k0], n)]
        u, k = j, k1
        beyond = None  # past the horizon: (next node per node, field row, leave time)
        for _ in range(2 * (K + n) + 2):  # every move advances a step; past the horizon, a tree
            if u == pl.goal_index:
                break
            if k >= K:  # past the horizon: the route on the held field, or a wait and the later field
                if beyond is None:
                    beyond = (next_go, P, tk[K])
                    if go_late[u]:
                        beyond = (next_late, P + 1, tk[K] + self.late_s)
                        waypoints.append((nodes[u], tk[K], u))
                        peak = max(peak, float(node_t[P, u]), float(node_t[P + 1, u]))
                nxt_of, row, leave = beyond
                nxt = int(nxt_of[u])
                if nxt < 0:
                    return pl.plan(xy, t)
                waypoints.append((nodes[u], leave, u))
                e = np.flatnonzero(((self.edges[:, 0] == u) & (self.edges[:, 1] == nxt))
                                   | ((self.edges[:, 0] == nxt) & (self.edges[:, 1] == u)))[0]
                peak = max(peak, float(series[row, e]))
                u = nxt
                continue
            lo = int(np.searchsorted(self._src, u, side="left"))
            hi = int(np.searchsorted(self._src, u, side="right"))
            arrived = k
            while k < K and wait_ok[k, u] and wait_w + V[k + 1, u] < (move[k, lo:hi].min() if hi > lo else _INF):
                peak = max(peak, float(node_t[ph[k], u]), float(node_t[ph[k + 1], u]))
                if self._near[k]:
                    near = max(near, float(node_t[ph[k], u]), float(node_t[ph[k + 1], u]))
                k += 1
            if k > arrived:
                waypoints.append((nodes[u], tk[arrived], u))  # ... and the next entry: leave u at t_k
            if k >= K:
                continue
            q = lo + int(np.argmin(move[k, lo:hi])) if hi > lo else -1
            if q < 0 or not math.isfinite(move[k, q]):
                return pl.plan(xy, t)
            waypoints.append((nodes[u], tk[k], u))
            peak = max(peak, float(tw[k, self._edge[q]]))
            if self._near[k]:
                near = max(near, float(tw[k, self._edge[q]]))
            k += int(self._steps[q])
            u = int(self._dst[q])
        else:
            raise RuntimeError("predictive planner: the route does not reach the goal")
        waypoints.append((nodes[u], waypoints[-1][1] if beyond is not None else tk[min(k, K)], u))
        path = np.array([w[0] for w in waypoints], float)
        depart = np.array([w[1] for w in waypoints], float)
        idx = np.array([w[2] for w in waypoints], np.int64)
        best = PlanResult(True, path, float(cost), float(peak), "ok", idx, depart)
        return self.refuge.decide(best, xy, t, lambda: self._refuge(xy, radius, t, series, node_t, v, h, discs, here),
                                  hot=near >= p.threshold)

    def _refuge(self, xy, radius, t, series, node_t, v, h, discs, here_t):
        """The refuge by prediction: of the nodes reachable now on edges predicted below the
        threshold over the first two phases (from a hot position, the start edge may be hot),
        the one predicted to stay below ``threshold - margin`` the longest that the robot reaches
        in time, the nearest of those; the position itself if it stays safe as long. Returns
        what ``Refuge.nearest`` does, or None. here_t: (P + 2,) estimated T (degC) at the position."""
        pl, c, p = self.paper, self.config, self.policy
        nodes = pl.graph.nodes
        n = len(nodes)
        starts = np.append(self.phase_starts(t), [t + p.time_step * self.n_steps + self.late_s])
        def safe_until(temps):  # (P + 2, X) -> (X,) fire time the estimate first reaches the margin
            bad = temps >= p.safe_below
            return np.where(bad.any(axis=0), starts[np.argmax(bad, axis=0)], np.inf)
        here = float(safe_until(here_t[:, None])[0])
        until = safe_until(node_t)
        until[pl.goal_index] = -np.inf  # the goal is reached on a route, not waited at
        ok = series[:2].max(axis=0) < p.threshold
        d = np.hypot(*(nodes - xy).T)
        cand = np.flatnonzero(d <= p.max_edge)
        if len(cand) < MIN_START:
            cand = np.argsort(d, kind="stable")[:MIN_START]
        pl._start_cache(xy, radius)
        cand = cand[pl._free_from(xy, cand, radius)]
        if len(cand) == 0:
            return None
        st = self._segment_series(np.broadcast_to(xy, (len(cand), 2)), nodes[cand], c.n_points, v, h, discs)
        cool = st[:2].max(axis=0) < p.threshold
        if cool.any():
            cand, st = cand[cool], st[:, cool]
        e = self.edges[ok]
        m = n + 1  # the position is node n
        rows = np.concatenate([e[:, 0], np.full(len(cand), n)])
        cols = np.concatenate([e[:, 1], cand])
        w = np.maximum(np.concatenate([self.lengths[ok], d[cand]]), 1e-9)
        dist, pred = dijkstra(sp.csr_matrix((w, (rows, cols)), shape=(m, m)), directed=False, indices=n,
                              return_predecessors=True)
        dist = dist[:n]
        in_time = np.isfinite(dist) & (t + dist / p.speed < until)
        if not in_time.any() or here >= until[in_time].max():
            if here_t[0] < p.safe_below:
                return xy[None].copy(), np.array([n]), float(here_t[0])
            if not in_time.any():
                return None
        best_until = until[in_time].max()
        pick = np.flatnonzero(in_time & (until == best_until))
        j = int(pick[np.argmin(dist[pick])])
        seq = [j]
        while pred[seq[-1]] != n:
            seq.append(int(pred[seq[-1]]))
        seq = np.asarray(seq[::-1], np.int64)
        first = int(np.flatnonzero(cand == seq[0])[0])
        peak = float(st[:2, first].max())
        if len(seq) > 1:
            pos = [np.flatnonzero(((self.edges[:, 0] == a) & (self.edges[:, 1] == b))
                                  | ((self.edges[:, 0] == b) & (self.edges[:, 1] == a)))[0] for a, b in zip(seq[:-1], seq[1:])]
            peak = max(peak, float(series[:2, pos].max()))
        peak = max(peak, float(node_t[:2, j].max()))
        return np.vstack([xy, nodes[seq]]), np.concatenate([[n], seq]), peak

    def _weights(self, lengths, temps, near=True) -> np.ndarray:
        """The paper's edge weight for lengths (m) and temperatures (degC), plus ``unsafe_cost``
        where the temperature is at or above the threshold and ``near`` (bool, broadcast: the
        robot would be there within ``trust`` s)."""
        c, p = self.config, self.policy
        unsafe = np.where((temps >= p.threshold) & near, p.unsafe_cost, 0.0)
        return edge_weights(lengths, temps, c.w_dist, c.w_temp) + unsafe

    def _windows(self, series) -> np.ndarray:
        """(K, E) hottest T (degC) of each edge over the phases its traversal window touches, per
        departure step (see the module docstring)."""
        K, ph = self.n_steps, self._phase_of
        out = np.broadcast_to(series[0], (K, series.shape[1])).copy()
        changing = np.flatnonzero((series != series[0]).any(axis=0))
        if len(changing):
            k = np.arange(K)[:, None]
            first = ph[np.maximum(k - 1, 0)]
            last = ph[np.minimum(k + self._edge_steps[changing][None, :] + 1, K + 1)]
            out[:, changing] = range_max(series[:, changing], np.broadcast_to(first, last.shape), last)
        return out

    def _start(self, xy, radius, v, h, V, discs, here):
        """Best start: (node j, steps k0 to wait at the position, arrival step at j, cost, peak
        degC), or None when no candidate start edge is free. Candidates follow the roadmap's rule;
        as in the paper's planner, many are bounded first (w_dist d + w_temp T_min + the least
        cost-to-go over the steps, T_min the least sensor value) and only those that can still
        win are estimated; edges are swept for collisions in order of total cost."""
        pl, c = self.paper, self.config
        nodes = pl.graph.nodes
        d = np.hypot(*(nodes - xy).T)
        kk = len(nodes) if pl.graph.config.connection == "full" else pl.graph.config.k
        cand = _nearest(d, kk)
        near = d[cand] <= self.policy.max_edge
        if near.sum() < MIN_START:
            near[np.argsort(d[cand], kind="stable")[:MIN_START]] = True
        cand = cand[near]
        v_min = V[:, cand].min(axis=0)
        cand, v_min = cand[np.isfinite(v_min)], v_min[np.isfinite(v_min)]
        if len(cand) == 0:
            return None
        t_min = min(float(c.ambient), float(np.where(h, v, np.inf).min(initial=np.inf)))
        bound = np.maximum(c.w_dist * d[cand] + c.w_temp * t_min, 1e-9) + v_min
        order = np.argsort(bound, kind="stable")
        pl._start_cache(xy, radius)
        done = np.zeros(len(cand), bool)
        best = np.full(len(cand), _INF)
        k0 = np.zeros(len(cand), np.int64)
        tw_of: dict[int, np.ndarray] = {}

        def estimate(q):
            q = q[~done[q]]
            if len(q) == 0:
                return
            tot, tw = self._start_totals(xy, d, cand[q], here, v, h, V, discs)
            k0[q] = np.argmin(tot, axis=0)  # the best departure step per candidate (earliest on ties)
            best[q] = tot[k0[q], np.arange(len(q))]
            for i, qi in enumerate(q.tolist()):
                tw_of[qi] = tw[:, i]
            done[q] = True

        def first_free():
            est = np.flatnonzero(done)
            for qi in est[np.argsort(best[est], kind="stable")].tolist():
                if not math.isfinite(best[qi]):
                    return None
                if pl._free_from(xy, cand[[qi]], radius)[0]:
                    return qi
            return None

        if len(cand) <= _ESTIMATE_ALL:  # one call for all: the same answer, less overhead
            estimate(order)
        else:
            estimate(order[:8])
            q = first_free()
            limit = best[q] if q is not None else _INF
            estimate(np.flatnonzero(~done & (bound <= limit)))
        q = first_free()
        if q is None:
            return None
        steps = int(np.rint(d[cand[q]] / (self.policy.speed * self.policy.time_step)))
        k_0 = int(k0[q])
        peak = float(tw_of[q][k_0])
        if k_0:
            peak = max(peak, float(here[self._phase_of[:k_0 + 1]].max()))
        return int(cand[q]), k_0, k_0 + steps, float(best[q]), peak

    def _start_totals(self, xy, d, js, here, v, h, V, discs):
        """(total (K, C), T (K, C) degC) of leaving the position for node js[c] at each step k
        (after waiting there k steps, inf where waiting is not allowed)."""
        c, p = self.config, self.policy
        K, ph = self.n_steps, self._phase_of
        nodes = self.paper.graph.nodes
        st = self._segment_series(np.broadcast_to(xy, (len(js), 2)), nodes[js], c.n_points, v, h, discs)  # (P+1, C)
        steps = np.rint(d[js] / (p.speed * p.time_step)).astype(np.int64)
        k = np.arange(K)[:, None]
        first = np.broadcast_to(ph[np.maximum(k - 1, 0)], (K, len(js)))
        tw = range_max(st, first, ph[np.minimum(k + steps[None, :] + 1, K + 1)])  # (K, C)
        arrive = np.minimum(k + steps[None, :], K)
        total = self._weights(d[js][None, :], tw, self._near[:, None]) + V[arrive, js[None, :]]
        safe = np.maximum(here[ph[:K]], here[ph[1:K + 1]]) < p.safe_below  # waiting here over step k
        can_wait = np.concatenate([[True], np.cumprod(safe)[:K - 1] > 0])  # ... over steps 0 .. k - 1
        total += p.wait_cost * p.time_step * k
        total[~can_wait] = _INF
        return total, tw
