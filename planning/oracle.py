"""The oracle bound: the earliest safe arrival on the TRUE fire field, planned in space and time.

``SpaceTimeOracle`` knows the whole fire (past and future) and the obstacles, and plans with the
robot's speed and safety threshold, waiting allowed. It is the upper bound beside the strategies:
a run in which it finds no route had no route the search can represent (see "What it can miss").

Search. States are (node, step): the nodes are the fire grid's cell centres (0.5 m apart for the
paper's fire), the steps t_k = t_start + k dt. In one step the robot waits or moves to any node
within ``reach`` cells (a lattice disc; the default sqrt(5) gives the 20 moves (1,0), (1,1),
(2,0), (2,1) and their turns), so dt = reach cell / v_plan (3.73 s at 0.5 m and 0.3 m/s) and no
move is faster than v_plan. A backward dynamic programme over the steps gives, for every state,
A_k(c) = the earliest step at which the robot can be at the goal: A_k(g) = k on a goal node, else
the least A_{k+1}(c + o) over the moves o allowed at (c, k) (one shifted minimum per move and step,
all in numpy), inf when there is none. It is computed once, from the fire's end back to t_start,
and stored as uint16 (2 bytes per cell and step); ``plan`` then reads a timed path off it in time
proportional to its length, following the argmin and waiting whenever waiting is as good (the
robot leaves as late as the earliest arrival allows, so it waits where it is cool rather than
pressed against a fire it must let pass).

Safety test (a bound, not a sample). The true field is bilinear in space between cell centres and
linear in time between stored frames, so on a segment the temperature is at most the hottest
corner of the grid squares it crosses, and over a time window at most the maximum of the frames at
the window's ends and the stored frames inside it. A move (or wait) is allowed when every such
corner node is "safe" over the whole step: no node within ``dilate`` cells of it reaches
``threshold - threshold_margin`` during [t_k - time_margin, t_{k+1} + time_margin]; and when the robot's disc (radius plus the collision world's margin) swept along the
straight move is free (exact FCL capsule tests, precomputed per move). The same test over longer
windows merges the grid moves of the extracted path into straight segments (string pulling), so
every returned segment satisfies it over its whole window.

What the returned path guarantees. ``plan(xy, t)`` returns waypoints p_i and times depart[i]; a
repeated waypoint is a wait there. A robot that leaves p_i no earlier than depart[i] and reaches
p_{i+1} no later than depart[i+1] (the segment needs at most v_plan), with ANY timing in between,
within ``dilate`` cells of the segment and up to ``time_margin`` s off that window, meets only true
temperatures below ``threshold - threshold_margin``. That is the robustness the margins buy for a
robot that tracks with a controller: it lags at corners and deviates by a few cm.

What it can miss (why a failure means "no safe route the search can find", not a proof):
- space: the robot moves between the 0.5 m lattice nodes, and the corner-node bound over-estimates
  the temperature between nodes; gaps between hot zones narrower than about a cell (plus
  ``dilate`` cells each side) are not used;
- time: decisions every dt; each move's corner nodes are held to the whole step (plus
  ``time_margin``), so a cool window shorter than about a step can be missed;
- speed: along lattice moves the speed depends on the direction, from 2 / sqrt(5) = 0.894 of
  v_plan (axis directions) to v_plan (the (2,1) directions), and v_plan is ``speed_factor`` of the
  robot's speed;
- the margins (threshold, dilation, time, speed) make it conservative on purpose; ``without_margins``
  gives the most permissive search (threshold at the safety limit, a point on the path, exact
  windows, full speed), the one to use for "no safe route existed";
- dynamics beyond the speed limit (acceleration, turning on the spot, the controller's corner
  slow-down) are ignored; the speed slack absorbs them when the margins are on;
- arrival means reaching a node within ``goal_radius`` of the goal, before the fire's end.

Units: m, s, degC. Knows nothing of MuJoCo or the radio: the fire is any object with ``times``
(uniform frame times, s), ``stored(k)`` (frame k, (H, W) degC), ``frame(t)`` (linear between
frames), ``origin`` (m), ``cell`` (m) and ``t_end`` (s), like ``simulation.fire.field.FireField``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from planning.collision import CollisionWorld
from planning.planner import PlanResult

__all__ = ["OracleConfig", "SpaceTimeOracle", "schedule_points"]

_INF = np.uint16(np.iinfo(np.uint16).max)
#: Sampling interval (s) of the nominal schedule for the true peak of a plan.
_PEAK_DT = 0.25


@dataclass(frozen=True)
class OracleConfig:
    """Speed, threshold, margins and discretisation of the space-time oracle.

    speed: the robot's top speed (m/s; the paper's 20 m/min).
    speed_factor: planning speed = speed x speed_factor (-): slack so a robot that slows at
        corners and lags its schedule can catch up (the tracker takes a 45 deg corner at ~84 %).
    threshold: safety limit at the robot's base (degC, SPEC section 4).
    threshold_margin: plan below threshold - margin (degC): a robot a little off its schedule or
        its line meets temperatures only a little above the planned ones.
    dilate: unsafe nodes are grown by this many cells (integer): the robot's base may stray that
        far (0.5 m per cell on the paper's fire) from the path, in x and y, and stay below.
    time_margin: every window is widened by this many s on both sides: a robot that far ahead of
        or behind its schedule is still covered.
    reach: radius (cells) of the one-step move neighbourhood, >= 1; the time step is
        reach x cell / (speed x speed_factor). sqrt(5) is the smallest radius with (2,1) moves;
        5 gives 0.95 of the speed in every direction but 8 s steps.
    goal_radius: nodes within this distance (m) of the goal count as arrived (at least the nearest
        node); inside the episode's 0.5 m success radius.
    """

    speed: float = 0.333
    speed_factor: float = 0.9
    threshold: float = 70.0
    threshold_margin: float = 10.0
    dilate: int = 1
    time_margin: float = 2.0
    reach: float = math.sqrt(5.0)
    goal_radius: float = 0.4

    @property
    def plan_speed(self) -> float:
        """Planning speed (m/s)."""
        return self.speed * self.speed_factor

    @property
    def plan_threshold(self) -> float:
        """Planning threshold (degC)."""
        return self.threshold - self.threshold_margin

    def without_margins(self) -> "OracleConfig":
        """The most permissive search: full speed, no threshold margin, no dilation, exact windows."""
        return replace(self, speed_factor=1.0, threshold_margin=0.0, dilate=0, time_margin=0.0)

    def validate(self) -> "OracleConfig":
        """Raise ValueError naming the bad field; returns self."""
        def number(name):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) or not np.isfinite(v):
                raise ValueError(f"oracle {name} must be a finite number, got {v!r}")
            return float(v)

        for name in ("speed", "reach", "goal_radius"):
            if not number(name) > 0:
                raise ValueError(f"oracle {name} must be positive, got {getattr(self, name)!r}")
        if not 0 < number("speed_factor") <= 1:
            raise ValueError(f"oracle speed_factor must be in (0, 1], got {self.speed_factor!r}")
        number("threshold")
        for name in ("threshold_margin", "time_margin"):
            if not number(name) >= 0:
                raise ValueError(f"oracle {name} must be >= 0, got {getattr(self, name)!r}")
        if isinstance(self.dilate, bool) or not isinstance(self.dilate, (int, np.integer)) or self.dilate < 0:
            raise ValueError(f"oracle dilate must be an integer >= 0, got {self.dilate!r}")
        if self.reach < 1:
            raise ValueError(f"oracle reach must be at least 1 cell, got {self.reach!r}")
        return self


_MEMO_SIZE = 200_000  # segments remembered by an oracle (cleared when full)


def _touched(a, b) -> np.ndarray:
    """(N, 2) (row, col) lattice nodes whose values bound the bilinear field on segment a -> b.

    a, b: (col, row) points in node units (node (i, j) at (j, i)). The nodes are the corners of
    every grid square whose interior the segment crosses; a piece lying on a grid line needs only
    that edge's two nodes, a point on a node only the node.
    """
    nodes = sorted(_touched_set(a, b))
    return np.array(nodes, dtype=np.int64).reshape(-1, 2)


def _touched_set(a, b) -> set[tuple[int, int]]:
    """``_touched`` as a set of (row, col), in Python floats (segments are short: a few squares)."""
    ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
    dx, dy = bx - ax, by - ay
    ts = {0.0, 1.0}
    for p, q, dp in ((ax, bx, dx), (ay, by, dy)):
        if abs(dp) > 1e-12:  # the parameters t at which the segment crosses a grid line
            lo, hi = (p, q) if p <= q else (q, p)
            ts.update(min(max((k - p) / dp, 0.0), 1.0) for k in range(math.ceil(lo), math.floor(hi) + 1))
    ts = sorted(ts)
    hx, hy = dx * 0.5, dy * 0.5
    mids = [(ax + hx * (t0 + t1), ay + hy * (t0 + t1)) for t0, t1 in zip(ts[:-1], ts[1:]) if t1 - t0 > 1e-12]
    out = set()
    for mx, my in mids or [(ax, ay)]:
        rx, ry = round(mx), round(my)
        cols = (rx,) if abs(mx - rx) < 1e-9 else (math.floor(mx), math.floor(mx) + 1)
        rows = (ry,) if abs(my - ry) < 1e-9 else (math.floor(my), math.floor(my) + 1)
        out.update((i, j) for j in cols for i in rows)
    return out


def _grow(mask: np.ndarray, d: int) -> np.ndarray:
    """``mask`` grown by ``d`` cells in x and y (a (2d+1)-square dilation, separable)."""
    if d <= 0:
        return mask
    out = mask.copy()
    for s in range(1, d + 1):
        out[s:] |= mask[:-s]
        out[:-s] |= mask[s:]
    rows = out.copy()
    for s in range(1, d + 1):
        out[:, s:] |= rows[:, :-s]
        out[:, :-s] |= rows[:, s:]
    return out


def schedule_points(path, depart, step: float = _PEAK_DT) -> tuple[np.ndarray, np.ndarray]:
    """The nominal timed path: (points (N, 2) m, times (N,) s) every ``step`` s and at every
    waypoint, moving at uniform speed from p_i (at depart[i]) to p_{i+1} (at depart[i + 1])."""
    path = np.asarray(path, float).reshape(-1, 2)
    depart = np.asarray(depart, float).reshape(-1)
    if len(path) != len(depart) or len(path) == 0:
        raise ValueError("schedule: need one depart time per waypoint")
    if np.any(np.diff(depart) < 0):
        raise ValueError("schedule: depart times must not decrease")
    n = max(int(math.ceil((depart[-1] - depart[0]) / step)), 0)
    t = np.unique(np.concatenate([depart, depart[0] + step * np.arange(n + 1)]))
    t = t[t <= depart[-1]]
    seg = np.clip(np.searchsorted(depart, t, side="right") - 1, 0, max(len(depart) - 2, 0))
    if len(path) == 1:
        return np.repeat(path, len(t), axis=0), t
    span = depart[seg + 1] - depart[seg]
    a = np.where(span > 0, (t - depart[seg]) / np.where(span > 0, span, 1.0), 1.0)[:, None]
    return path[seg] + a * (path[seg + 1] - path[seg]), t


class SpaceTimeOracle:
    """Earliest safe arrival at ``goal`` on the true ``fire`` with ``collision``'s obstacles.

    fire: a fire field (see the module docstring); collision: the obstacles and the robot's
    footprint (its inflated radius is used for every move); goal (2,) m; t_start: the earliest
    fire time (s) a plan will be asked for (the value function starts there). Precomputes on
    construction; ``nbytes`` is the memory it keeps. Raises ValueError for bad input.
    """

    def __init__(self, fire, collision: CollisionWorld, goal, config: OracleConfig = OracleConfig(),
                 t_start: float = 0.0):
        self.config = config.validate()
        self.fire = fire
        self.collision = collision
        self.goal = np.asarray(goal, float).reshape(2)
        self._times = np.asarray(fire.times, float)
        self.t_end = float(fire.t_end)
        if not (np.isfinite(t_start) and 0 <= t_start <= self.t_end):
            raise ValueError(f"oracle t_start must be in [0, {self.t_end}] s, got {t_start!r}")
        self.t_start = float(t_start)
        self.cell = float(fire.cell)
        self.origin = np.asarray(fire.origin, float).reshape(2)
        self.shape = tuple(np.asarray(fire.stored(0)).shape)
        H, W = self.shape
        c = self.config
        self.dt = c.reach * self.cell / c.plan_speed
        self.n_steps = int(math.floor((self.t_end - self.t_start) / self.dt + 1e-9))
        if self.n_steps + 1 >= int(_INF):
            raise ValueError(f"oracle: {self.n_steps} time steps do not fit the uint16 store; raise reach or t_start")
        self.step_times = self.t_start + self.dt * np.arange(self.n_steps + 1)
        jj, ii = np.meshgrid(np.arange(W), np.arange(H))
        self._centres = np.column_stack([self.origin[0] + (jj.ravel() + 0.5) * self.cell,
                                         self.origin[1] + (ii.ravel() + 0.5) * self.cell])
        self._moves = self._build_moves()
        self._goal_mask = self._build_goal()
        self._pad = int(math.ceil(c.reach))
        self._touched_memo: dict[tuple, np.ndarray] = {}
        self._free_memo: dict[tuple, bool] = {}
        self._node_memo: dict[int, tuple] = {}
        self._solve()

    # ------------------------------------------------------------- construction
    def _build_moves(self):
        """[(offset (di, dj), touched (N, 2), free (H, W) bool)] for the wait and every move."""
        H, W = self.shape
        r = self.config.reach
        R = int(math.floor(r + 1e-9))
        offs = [(di, dj) for di in range(-R, R + 1) for dj in range(-R, R + 1) if di * di + dj * dj <= r * r + 1e-9]
        offs.sort(key=lambda o: (o[0] ** 2 + o[1] ** 2, o))  # the wait first
        free0 = self.collision.points_free(self._centres).reshape(H, W)
        self.node_free = free0
        moves = []
        for di, dj in offs:
            touched = _touched((0.0, 0.0), (float(dj), float(di)))
            ok = free0.copy()
            if (di, dj) != (0, 0):
                ok[max(0, -di):H - max(0, di), max(0, -dj):W - max(0, dj)] &= \
                    free0[max(0, di):H + min(0, di), max(0, dj):W + min(0, dj)]
                ok[:max(0, -di)] = False
                ok[H - max(0, di):] = False
                ok[:, :max(0, -dj)] = False
                ok[:, W - max(0, dj):] = False
                idx = np.flatnonzero(ok)
                ends = idx + di * W + dj
                ok.ravel()[idx] = self.collision.segments_free(self._centres[idx], self._centres[ends])
            moves.append(((di, dj), touched, ok))
        return moves

    def _build_goal(self) -> np.ndarray:
        H, W = self.shape
        d = np.hypot(*(self._centres - self.goal).T).reshape(H, W)
        mask = (d <= self.config.goal_radius + 1e-9) | (d == d.min())
        return mask & self.node_free

    def _interval_max(self, ta: float, tb: float) -> np.ndarray:
        """(H, W) upper bound (degC) of every node's temperature over [ta, tb] (clipped to the fire)."""
        ta, tb = max(ta, 0.0), min(tb, self.t_end)
        m = np.maximum(np.asarray(self.fire.frame(ta)), np.asarray(self.fire.frame(tb)))
        j0 = int(np.searchsorted(self._times, ta, side="right"))
        j1 = int(np.searchsorted(self._times, tb, side="left"))
        for j in range(j0, j1):
            np.maximum(m, np.asarray(self.fire.stored(j)), out=m)
        return m

    def _safe_step(self, k: int) -> np.ndarray:
        c = self.config
        hot = self._interval_max(self.step_times[k] - c.time_margin, self.step_times[k + 1] + c.time_margin)
        return ~_grow(hot >= c.plan_threshold, c.dilate)

    def _solve(self) -> None:
        H, W = self.shape
        P, K = self._pad, self.n_steps
        A = np.full((K + 1, H, W), _INF, np.uint16)
        A[K][self._goal_mask] = K
        self._safe_bits = np.zeros((K, (H * W + 7) // 8), np.uint8)
        Ap = np.full((H + 2 * P, W + 2 * P), _INF, np.uint16)
        Sp = np.zeros((H + 2 * P, W + 2 * P), bool)
        best = np.empty((H, W), np.uint16)
        ok = np.empty((H, W), bool)
        for k in range(K - 1, -1, -1):
            safe = self._safe_step(k)
            self._safe_bits[k] = np.packbits(safe.ravel())
            Sp[P:P + H, P:P + W] = safe
            Ap[P:P + H, P:P + W] = A[k + 1]
            best.fill(_INF)
            for (di, dj), touched, free in self._moves:
                np.copyto(ok, free)
                for ti, tj in touched:
                    if ti or tj:  # the node itself: once, below
                        ok &= Sp[P + ti:P + ti + H, P + tj:P + tj + W]
                np.minimum(best, Ap[P + di:P + di + H, P + dj:P + dj + W], out=best, where=ok)
            best[~safe] = _INF
            best[self._goal_mask] = k
            A[k] = best
        self.arrival_steps = A

    @property
    def nbytes(self) -> int:
        """Memory (bytes) of the stored value function, safety bits and move masks."""
        return int(self.arrival_steps.nbytes + self._safe_bits.nbytes + sum(m[2].nbytes for m in self._moves))

    # ------------------------------------------------------------- readings (none needed)
    def update_motes(self, temps, missing, times=None) -> None:
        """No-op: the oracle plans on the true field."""

    def add_onboard(self, positions, temps, t: float) -> None:
        """No-op: the oracle plans on the true field."""

    # ------------------------------------------------------------- helpers
    def _node_coords(self, xy) -> np.ndarray:
        """(col, row) node-unit coordinates of points (N, 2) m."""
        return (np.asarray(xy, float).reshape(-1, 2) - self.origin) / self.cell - 0.5

    def _steps_covering(self, ta: float, tb: float) -> tuple[int, int]:
        k0 = int(math.floor((ta - self.t_start) / self.dt + 1e-9))
        k1 = int(math.ceil((tb - self.t_start) / self.dt - 1e-9)) - 1
        k0 = min(max(k0, 0), self.n_steps - 1)
        return k0, min(max(k1, k0), self.n_steps - 1)

    def _window_safe(self, a, b, ta: float, tb: float) -> bool:
        """True when the segment a -> b (m) passes the safety test over the window [ta, tb] s."""
        if self.n_steps == 0:
            return False
        byte, mask = self._touched_bytes(a, b)
        k0, k1 = self._steps_covering(ta, tb)
        held = self._safe_bits[k0:k1 + 1, byte]  # every touched node's bit set at every step
        return bool(((held & mask) == mask).all())

    def _touched_bytes(self, a, b) -> tuple[np.ndarray, np.ndarray]:
        """The grid nodes ``_touched`` by the segment a -> b (m), clipped to the grid, as the
        bytes of a ``_safe_bits`` row that hold them and, per byte, the mask of their bits;
        memoised, as replans try the same node-to-node shortcuts again and again."""
        key = (float(a[0]), float(a[1]), float(b[0]), float(b[1]))
        got = self._touched_memo.get(key)
        if got is None:
            H, W = self.shape
            ua, ub = self._node_coords(a)[0], self._node_coords(b)[0]
            masks: dict[int, int] = {}
            for i, j in _touched_set(ua, ub):
                n = min(max(i, 0), H - 1) * W + min(max(j, 0), W - 1)
                masks[n >> 3] = masks.get(n >> 3, 0) | 1 << (7 - (n & 7))  # packbits: big-endian
            byte = sorted(masks)
            got = np.array(byte, np.int64), np.array([masks[k] for k in byte], np.uint8)
            if len(self._touched_memo) >= _MEMO_SIZE:
                self._touched_memo.clear()
            self._touched_memo[key] = got
        return got

    def _segment_free(self, a, b, radius) -> bool:
        """``collision.segment_free`` memoised (the obstacles never change)."""
        key = (float(a[0]), float(a[1]), float(b[0]), float(b[1]), radius)
        free = self._free_memo.get(key)
        if free is None:
            if len(self._free_memo) >= _MEMO_SIZE:
                self._free_memo.clear()
            free = self._free_memo[key] = bool(self.collision.segment_free(a, b, radius))
        return free

    def _segment_ok(self, a, b, ta: float, tb: float, radius) -> bool:
        a, b = np.asarray(a, float), np.asarray(b, float)
        if np.hypot(*(b - a)) > self.config.plan_speed * (tb - ta) + 1e-9:
            return False
        return self._segment_free(a, b, radius) and self._window_safe(a, b, ta, tb)

    def _start(self, xy, t: float):
        """Best first node: (node flat index, step, arrival step, hop radius, reason)."""
        if not (np.isfinite(t) and t >= self.t_start - 1e-9):
            raise ValueError(f"oracle: time {t!r} s is before the precomputed start {self.t_start} s")
        p = np.asarray(xy, float).reshape(2)
        if not np.isfinite(p).all():
            raise ValueError(f"oracle: position must be finite, got {p.tolist()}")
        radius = None
        if not self.collision.point_free(p):
            if not self.collision.point_free(p, self.collision.robot_radius):
                return None, 0, None, None, "start position is in collision"
            radius = self.collision.robot_radius
        if not self._goal_mask.any():
            return None, 0, None, None, "the goal is in collision"
        if t > self.step_times[-1] + 1e-9:
            return None, 0, None, None, f"no time left before the fire's end at {self.t_end:g} s"
        H, W = self.shape
        u = self._node_coords(p)[0]
        r = self.config.reach
        j0, i0 = int(math.floor(u[0])), int(math.floor(u[1]))
        R = int(math.ceil(r)) + 1
        cand = [(i, j) for i in range(i0 - R, i0 + R + 2) for j in range(j0 - R, j0 + R + 2)
                if 0 <= i < H and 0 <= j < W and math.hypot(j - u[0], i - u[1]) <= r + 1e-9]
        options = []
        for i, j in cand:
            n = i * W + j
            d = float(np.hypot(*(self._centres[n] - p)))
            k = int(math.ceil((t + d / self.config.plan_speed - self.t_start) / self.dt - 1e-9))
            if k > self.n_steps:
                continue
            v = int(self.arrival_steps[k, i, j])
            if v != _INF:
                options.append((v, d, n, k))
        if not options:
            return None, 0, None, radius, "no safe route exists on the true field"
        for v, d, n, k in sorted(options):
            if self._segment_ok(p, self._centres[n], t, self.step_times[k], radius):
                return n, k, v, radius, "ok"
        return None, 0, None, radius, "the start position is too hot on the true field (with the planning margins)"

    def _extract(self, n: int, k: int) -> list[tuple[int, int]]:
        """States (node flat index, step) from (n, k) to a goal node, following the argmin.

        Ties: waiting first (leave as late as the earliest arrival allows, so the robot waits in
        the coolest place it knows, not pressed against a fire), then the move ending nearest
        the goal, then the move's order."""
        A = self.arrival_steps.reshape(len(self.arrival_steps), -1)
        bits = self._safe_bits
        goal = self._goal_mask.ravel()
        states = [(n, k)]
        while not goal[n]:
            ends, byte, shift, starts, moves = self._node_moves(n)
            ok = A[k + 1, ends] == A[k, n]  # the move keeps the earliest arrival ...
            ok &= np.minimum.reduceat((bits[k, byte] >> shift) & 1, starts) == 1  # ... through safe nodes
            if not ok.any():  # cannot happen: A was built from exactly these tests
                raise RuntimeError("oracle: value function and safety bits disagree")
            best = int(np.argmax(ok))  # the moves are in order of preference
            n, k = int(ends[best]), k + 1
            states.append((n, k))
        return states

    def _node_moves(self, n: int):
        """The moves open from node ``n`` (inside the grid and obstacle-free), in ``_extract``'s
        order of preference (the wait first, then the move ending nearest the goal, then the
        move's order): (end node (Q,), the bytes and bit shifts of their touched nodes in a
        ``_safe_bits`` row, each move's first entry in those (Q,), move numbers (Q,)); memoised."""
        got = self._node_memo.get(n)
        if got is not None:
            return got
        H, W = self.shape
        i, j = divmod(n, W)
        gi, gj = np.nonzero(self._goal_mask)
        q = [m for m, ((di, dj), _, free) in enumerate(self._moves)
             if 0 <= i + di < H and 0 <= j + dj < W and free[i, j]]
        offs = np.array([self._moves[m][0] for m in q], np.int64).reshape(-1, 2)
        ni, nj = i + offs[:, 0], j + offs[:, 1]
        dist = np.hypot(gi[None, :] - ni[:, None], gj[None, :] - nj[:, None]).min(axis=1)
        is_wait = np.all(offs == 0, axis=1)
        order = np.lexsort((np.array(q), dist, ~is_wait))
        q = [q[o] for o in order]
        flat, starts = [], []
        for m in q:
            starts.append(len(flat))
            flat.extend(min(max(i + ti, 0), H - 1) * W + min(max(j + tj, 0), W - 1) for ti, tj in self._moves[m][1])
        flat = np.array(flat, np.int64)
        got = ((ni * W + nj)[order], flat >> 3, (7 - (flat & 7)).astype(np.uint8), np.array(starts, np.int64),
               np.array(q, np.int64))
        self._node_memo[n] = got
        return got

    # ------------------------------------------------------------- queries
    def earliest_arrival(self, xy, t: float) -> float:
        """Earliest fire time (s) at which the robot at ``xy`` (m) at time ``t`` (s) can be at the
        goal, safely by the search's test; inf if it cannot."""
        n, k, v, _, _ = self._start(xy, t)
        return math.inf if n is None else float(self.step_times[v])

    def true_temperatures(self, points, times) -> np.ndarray:
        """True temperatures (degC) at points (N, 2) m and times (N,) s: bilinear between cell
        centres (clamped at the grid's edge), linear between stored frames."""
        pts = np.asarray(points, float).reshape(-1, 2)
        t = np.asarray(times, float).reshape(-1)
        H, W = self.shape
        u = self._node_coords(pts)
        j0 = np.clip(np.floor(u[:, 0]).astype(np.int64), 0, max(W - 2, 0))
        i0 = np.clip(np.floor(u[:, 1]).astype(np.int64), 0, max(H - 2, 0))
        tx = np.clip(u[:, 0] - j0, 0.0, 1.0) if W > 1 else np.zeros(len(pts))
        ty = np.clip(u[:, 1] - i0, 0.0, 1.0) if H > 1 else np.zeros(len(pts))
        j1, i1 = np.minimum(j0 + 1, W - 1), np.minimum(i0 + 1, H - 1)
        T = len(self._times)
        f = np.clip(np.searchsorted(self._times, t, side="right") - 1, 0, T - 2)
        a = (t - self._times[f]) / (self._times[f + 1] - self._times[f])
        x, y = tx, ty
        vals = []
        for k in (f, f + 1):  # frames k and k + 1 of each point: fire.stored's values, gathered
            c00, c01, c10, c11 = (np.asarray(self.fire.stored_at(k, i, j), float)
                                  for i, j in ((i0, j0), (i0, j1), (i1, j0), (i1, j1)))
            vals.append((1 - y) * ((1 - x) * c00 + x * c01) + y * ((1 - x) * c10 + x * c11))
        return vals[0] + a * (vals[1] - vals[0])

    def plan(self, xy, t: float) -> PlanResult:
        """Earliest safe timed path from ``xy`` (m) at fire time ``t`` (s) to the goal.

        found; path (K, 2) m from ``xy`` to a goal node (a repeated point is a wait); depart (K,)
        fire times (s) to leave each waypoint (see the module docstring for what a robot keeping
        to them is guaranteed); cost: arrival time (s) at the goal; max_temperature: the TRUE peak
        (degC) along the nominal schedule (uniform speed within each window, sampled every 0.25 s);
        nodes: flat fire-grid cell index of each waypoint (-1 for the start point). A not-found
        result, never an exception, when there is no route; ValueError for a time before t_start.
        """
        n, k, v, radius, reason = self._start(xy, t)
        if n is None:
            return PlanResult(False, np.zeros((0, 2)), math.inf, math.nan, reason)
        p = np.asarray(xy, float).reshape(2)
        states = self._extract(n, k)
        # keyframes (position, time, node): the start, then every state; a wait keeps its ends
        keys = [(p, float(t), -1)]
        for idx, (node, step) in enumerate(states):
            nxt = states[idx + 1][0] if idx + 1 < len(states) else None
            prv = states[idx - 1][0] if idx > 0 else None
            if prv == node and nxt == node:
                continue
            keys.append((self._centres[node], float(self.step_times[step]), node))
        kept = [0]
        i = 0
        last = len(keys) - 1
        while i < last:
            if np.array_equal(keys[i + 1][0], keys[i][0]):  # a wait (or a zero-length first hop)
                i += 1
                kept.append(i)
                continue
            best = i + 1
            j = i + 1
            while j < last and not np.array_equal(keys[j + 1][0], keys[j][0]):
                j += 1
                r = radius if i == 0 else None
                if not self._segment_ok(keys[i][0], keys[j][0], keys[i][1], keys[j][1], r):
                    break
                best = j
            kept.append(best)
            i = best
        path = np.array([keys[m][0] for m in kept], float)
        depart = np.array([keys[m][1] for m in kept], float)
        nodes = np.array([keys[m][2] for m in kept], np.int64)
        pts, times = schedule_points(path, depart)
        peak = float(self.true_temperatures(pts, times).max())
        arrival = float(self.step_times[v])
        return PlanResult(True, path, arrival, peak, "ok", nodes, depart)
