"""The wait policy: when every route is too hot, wait somewhere cool instead of driving into heat.

It plans as the paper does (``TemperaturePlanner``) and takes the paper's route while that
route's estimated peak is below the safety threshold. When it is at or above, the robot goes to
a refuge and waits there, replanning as readings come, until a route below the threshold appears
(``Refuge``, which the predictive policy uses too):

- a refuge is a roadmap node (or the robot's own position) whose estimate is below
  ``threshold - margin``, reached on a route whose every roadmap edge is estimated below the
  threshold; the nearest such node by route length is taken, with a start edge below the
  threshold if there is one (from a hot place, the shortest way out), and the position itself
  when it qualifies, so a waiting robot stays put; the goal is not a refuge;
- a waiting plan is a ``PlanResult`` with ``depart``: the route to the refuge, the refuge
  repeated (a wait) and the time to leave it, so the episode drives there and holds;
- after ``max_wait`` s of waiting in one go, or when no refuge is reachable, the hot route is
  returned, its ``reason`` saying which; the robot waits again only once a route below the
  threshold has been seen since.

Units: m, s, degC.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from planning.collision import CollisionWorld
from planning.planner import PlannerConfig, PlanResult, TemperaturePlanner, _nearest
from planning.policies.config import PolicyConfig
from planning.roadmap import Roadmap

#: ``PlanResult.reason`` of the plans that are not an ordinary route.
WAITING = "waiting at a safe place: every route to the goal is too hot"
NO_REFUGE = "no safe place to wait is reachable: the least-hot route"
GAVE_UP = "waited max_wait s: the least-hot route"


class Refuge:
    """Waiting at the nearest safe place while the best route is too hot, on a paper planner's
    estimate; keeps how long the current wait has lasted (see the module docstring)."""

    def __init__(self, planner: TemperaturePlanner, policy: PolicyConfig):
        self.paper = planner
        self.policy = policy
        self._since: float | None = None  # fire time (s) the current wait began
        self._gave_up = False

    def decide(self, best: PlanResult, from_xy, t: float, find=None, hot: bool | None = None) -> PlanResult:
        """``best`` when it is estimated below the threshold (or not found); else a waiting plan
        at the nearest refuge from ``from_xy`` (m) at fire time ``t`` (s), or ``best`` with the
        reason why not. ``find``: another way to find the refuge (a callable returning what
        ``nearest`` does), called only when one is needed; ``hot``: whether ``best`` is too hot,
        if not by its estimated peak."""
        p = self.policy
        if hot is None:
            hot = best.found and best.max_temperature >= p.threshold
        if not best.found or not hot:
            self._since, self._gave_up = None, False
            return best
        if t is None:
            raise ValueError("waiting needs the fire time t (s)")
        if self._gave_up:
            return replace(best, reason=GAVE_UP)
        if self._since is None:
            self._since = float(t)
        left = p.max_wait - (t - self._since)
        if left <= 0:
            self._gave_up, self._since = True, None
            return replace(best, reason=GAVE_UP)
        refuge = self.nearest(from_xy) if find is None else find()
        if refuge is None:
            self._since = None
            return replace(best, reason=NO_REFUGE)
        path, nodes, peak = refuge
        until = float(t) + left
        if len(path) == 1:  # the refuge is where the robot is: wait from now
            path, nodes = np.repeat(path, 3, axis=0), np.repeat(nodes, 3)
            depart = np.full(3, until)
        else:  # drive there, then the refuge repeated: a wait
            path, nodes = np.vstack([path, path[-1:]]), np.concatenate([nodes, nodes[-1:]])
            depart = np.full(len(path), float(t))
            depart[-2:] = until
        return PlanResult(True, path, best.cost, peak, WAITING, nodes, depart)

    def nearest(self, from_xy):
        """The nearest refuge from ``from_xy`` (m): (route (K, 2) m from the position, graph node
        per waypoint (the position's is len(graph.nodes)), estimated peak degC), or None."""
        pl, p = self.paper, self.policy
        collision = pl.collision
        xy = np.asarray(from_xy, float).reshape(2)
        radius = None
        if not collision.point_free(xy):
            if not collision.point_free(xy, collision.robot_radius):
                return None
            radius = collision.robot_radius
        here = float(pl.temperature_at(xy[None])[0])
        g = pl.graph
        src = len(g.nodes)
        if here < p.safe_below:
            return xy[None].copy(), np.array([src]), here
        t_edge = pl.edge_temperatures()
        node_t = pl.temperature_at(g.nodes)
        safe_node = node_t < p.safe_below
        safe_node[pl.goal_index] = False
        if not safe_node.any():
            return None
        ok = t_edge < p.threshold
        n = len(g.nodes)
        e = g.edges[ok]
        graph = sp.csr_matrix((np.maximum(g.lengths[ok], 1e-9), (e[:, 0], e[:, 1])), shape=(n, n))
        dist, pred, _ = dijkstra(graph, directed=False, indices=np.flatnonzero(safe_node),
                                 return_predecessors=True, min_only=True)
        d = np.hypot(*(g.nodes - xy).T)
        cand = _nearest(d, n if g.config.connection == "full" else g.config.k)
        cand = cand[np.isfinite(dist[cand])]
        if len(cand) == 0:
            return None
        t_start = pl._start_temperatures(xy, g.nodes[cand], pl.sensors())
        pl._start_cache(xy, radius)
        # a start edge below the threshold first; from a hot place, the way out that is shortest
        for q in np.lexsort((d[cand] + dist[cand], t_start >= p.threshold)).tolist():
            if not pl._free_from(xy, cand[[q]], radius)[0]:
                continue
            seq = [int(cand[q])]
            while pred[seq[-1]] >= 0:
                seq.append(int(pred[seq[-1]]))
            seq = np.asarray(seq, np.int64)
            peak = float(t_start[q])
            if len(seq) > 1:
                peak = max(peak, float(t_edge[pl._edge_positions(seq[:-1], seq[1:])].max()))
            peak = max(peak, float(node_t[seq[-1]]))
            return np.vstack([xy, g.nodes[seq]]), np.concatenate([[src], seq]), peak
        return None


class WaitPlanner:
    """The wait policy behind the planner interface; ``paper`` is the wrapped paper planner."""

    def __init__(self, roadmap: Roadmap, collision: CollisionWorld, goal, mote_positions,
                 config: PlannerConfig = PlannerConfig(), policy: PolicyConfig = PolicyConfig()):
        self.policy = policy.validate()
        self.paper = TemperaturePlanner(roadmap, collision, goal, mote_positions, config)
        self.collision = collision
        self.goal = self.paper.goal
        self.refuge = Refuge(self.paper, self.policy)
        self._temps: np.ndarray | None = None
        self._missing: np.ndarray | None = None
        self._missing_since = np.full(len(np.asarray(mote_positions).reshape(-1, 2)), math.inf)  # fire time (s)

    def update_motes(self, temps, missing, times=None) -> None:
        """Latest reading (degC, NaN = never heard) and the missing mask of every mote (reading
        times are not used). With ``policy.forget_missing`` finite, the paper's planner gets them
        at the next ``plan`` call, with the motes missing that long forgotten."""
        if math.isinf(self.policy.forget_missing):
            self.paper.update_motes(temps, missing)
            return
        self._temps = np.asarray(temps, float).reshape(-1).copy()
        self._missing = np.asarray(missing, bool).reshape(-1).copy()

    def _forget(self, t: float) -> None:
        """Hand the paper's planner the latest readings, motes missing ``forget_missing`` s or
        longer at fire time ``t`` (s) as never heard."""
        if self._temps is None:
            return
        since = self._missing_since
        since[~self._missing] = math.inf
        since[self._missing & np.isinf(since)] = float(t)
        gone = self._missing & (t - since >= self.policy.forget_missing)
        self.paper.update_motes(np.where(gone, np.nan, self._temps), self._missing & ~gone)

    def add_onboard(self, positions, temps, t: float) -> None:
        self.paper.add_onboard(positions, temps, t)

    def plan(self, from_xy, t: float | None = None) -> PlanResult:
        """The paper's route when it is estimated below the threshold, else a wait at the nearest
        refuge (see the module docstring). ``t``: fire time (s), needed to time the wait."""
        if not math.isinf(self.policy.forget_missing):
            if t is None:
                raise ValueError("wait planner: forget_missing needs the fire time t (s)")
            self._forget(float(t))
        return self.refuge.decide(self.paper.plan(from_xy, t), from_xy, t)
