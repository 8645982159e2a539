"""What the robot's controller knows about each mote, from the data messages it received.

Status per mote: UNKNOWN (no reading), KNOWN (its latest reading; for a quiet border-response
mote the kept last reading), MISSING (to be planned as dangerous). A mote is *heard* at the
reading time of a message of its own, or at ``alive_since`` when some message lists it in its
liveness bitmap (``network.mote``: alive and quiet below the threshold at some time since then)
and that is later than what the robot had; a listing makes it quiet and keeps its last reading.
Rules, with t in s and P = query_period:

1. silence: a mote heard before is MISSING when it was not heard for :func:`flagged_window` s
   (its hop count that of its last delivered reading) if its last news had the border flag on
   (every spatiotemporal message counts as flagged: more were due), or ``quiet_missing_after *
   P`` s if it was quiet -- provided it lay inside the disc of every query issued in that window
   (motes left outside a local query's disc are silent by design). Query discs come from the
   deliveries themselves (the robot's mote issued the queries) and from ``update(...,
   queries=network.queries)`` when given.
2. report: a mote some parent reported missing is MISSING until it is heard at a time after the
   report's reading time (parents list a dead child a bounded number of times and then stop, so
   the end of the listing withdraws nothing).
3. never heard: the robot knows where its motes were deployed; a mote never heard from is
   MISSING once ``missing_after * P`` s have passed since the first query whose disc covered it
   (and it lay inside every query disc since), so a mote the fire destroyed before the robot's
   first query is planned as dangerous rather than as ambient (SPEC section 3: a region the
   robot does not hear about is dangerous). Needs the queries: ``update(..., queries=...)``.
   A mote only ever listed (never a reading of its own) is UNKNOWN while its listing is fresh.

So a dead mote is MISSING at the latest :func:`flagged_window` s after its last delivered
reading if that news had its flag on, or ``quiet_missing_after * P`` s after its death if it was
quiet (a listing's time is the start of its epoch, never after the death); sooner when its
parent's report gets through (``network.mote.report_periods`` data periods after its death plus
the report's latency). A MISSING mote stops being MISSING as soon as it is heard again.

The flagged window is ``missing_after * P`` by default, whatever the hop count. A live flagged
mote at h hops sends ``ceil((dt - h * hop_delay) / t_p)`` messages a query, each reaching the
robot with chance ``(1 - loss)**h``: at 20 % loss and 10 hops, 80 s without any happens in about
one window in 15, and the robot then plans that border mote's region as dangerous until its next
reading (the SPEC's pessimism about a region it does not hear about). With ``flagged_miss`` > 0
the window is derived from the loss and the hop count instead (:func:`flagged_window`: a live
mote stays that long unheard with chance at most ``flagged_miss``). Measured on env 0's fire,
400 .. 1000 s, 20 % loss, global query, robot still at the start, ``flagged_miss`` 1e-6: the
mote-seconds of live motes wrongly MISSING fall from 92 to 0 (border-response) and 792 to 91
(spatiotemporal), but the longest wait before a dead mote is MISSING grows from 81 s to 415 s
(3 of 55 dead motes still not MISSING 350 s after their death): a dead border mote whose
parent's report was lost keeps its last, pre-fire reading for minutes. Safety favours the
fixed default.
"""
from __future__ import annotations

import math

import numpy as np

from network.mote import _tries

UNKNOWN, KNOWN, MISSING = 0, 1, 2


def flagged_window(config, hops) -> np.ndarray:
    """Silence (s) after which a flagged mote last delivered over ``hops`` hops is MISSING:
    ``max(missing_after * P, (ceil(k / m) + 1) * P + hops * hop_delay)``, k =
    ``heartbeat_tries(hops)``, m = its messages per query ``ceil((dt - hops * hop_delay) / t_p)``
    (at least 1). Defaults (loss 0.2): 80 s up to 4 hops, 102 s at 5, 163 s at 7, 424 s at 10,
    665 s at 12; at loss 0 always 80 s.
    """
    cfg = config
    h = np.maximum(np.asarray(hops, dtype=float), 1.0)
    if not cfg.flagged_miss:
        return np.full(h.shape, cfg.missing_after * cfg.query_period)
    k = _tries(cfg, h, cfg.flagged_miss)
    per_q = np.maximum(np.ceil((cfg.dt - h * cfg.hop_delay) / cfg.t_p - 1e-9), 1.0)
    span = (np.ceil(k / per_q - 1e-9) + 1.0) * cfg.query_period + h * cfg.hop_delay
    return np.maximum(cfg.missing_after * cfg.query_period, span)


class RobotView:
    def __init__(self, mote_positions, config):
        self.positions = np.asarray(mote_positions, dtype=float).reshape(-1, 2)
        self.config = config
        m = len(self.positions)
        self.temps = np.full(m, math.nan)
        self.reading_time = np.full(m, -math.inf)  # s: time of the kept reading
        self.heard_time = np.full(m, -math.inf)  # s: latest reading or listing
        self.hops = np.ones(m, dtype=np.int64)  # hop count of the kept reading
        self.border = np.zeros(m, dtype=bool)  # its latest news had the flag on
        self.report_time = np.full(m, -math.inf)
        self.report_parent = np.full(m, -1, dtype=np.int64)  # who reported each mote missing last
        self.first_asked = np.full(m, math.inf)  # issue time (s) of the first query covering each mote
        self._queries: dict[int, tuple[float, tuple[float, float], float]] = {}  # id -> t_r, centre, radius
        self._outside: dict[int, np.ndarray] = {}  # id -> motes its disc left out (local queries only)

    def update(self, deliveries, t: float, queries=()) -> None:
        """Take in delivered messages (any order) and, optionally, the queries issued so far."""
        for d in deliveries:
            i = d.mote_id
            if d.reading_time >= self.reading_time[i]:
                self.temps[i] = d.temperature
                self.reading_time[i] = d.reading_time
                self.hops[i] = max(1, d.hops)
            if d.reading_time >= self.heard_time[i]:
                self.heard_time[i] = d.reading_time
                self.border[i] = d.border
            if d.alive:
                a = np.asarray(d.alive, dtype=np.int64)
                newer = a[d.alive_since > self.heard_time[a]]
                self.heard_time[newer] = d.alive_since
                self.border[newer] = False
            for c in d.missing:
                if d.reading_time > self.report_time[c]:
                    self.report_time[c] = d.reading_time
                    self.report_parent[c] = i
            if d.query >= 0 and d.query not in self._queries:  # its reading time stands in for t_r
                self._note_asked(d.query, d.reading_time, d.query_center, d.query_radius)
        for q in queries:
            self._note_asked(q.id, q.t_r, q.center, q.radius)

    def _note_asked(self, qid: int, t_r: float, center, radius: float) -> None:
        p = self.positions
        inside = np.hypot(p[:, 0] - center[0], p[:, 1] - center[1]) <= radius
        if qid not in self._queries:
            self.first_asked[inside] = np.minimum(self.first_asked[inside], t_r)
        self._queries[qid] = (t_r, center, radius)
        if not math.isinf(radius):
            self._outside[qid] = ~inside

    def arrays(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(temps degC (M,), NaN where no reading; status int8 (M,) UNKNOWN/KNOWN/MISSING) at t s."""
        cfg = self.config
        w_never = cfg.missing_after * cfg.query_period
        w_quiet = cfg.quiet_missing_after * cfg.query_period
        heard = np.isfinite(self.heard_time)
        status = np.where(np.isfinite(self.reading_time), KNOWN, UNKNOWN).astype(np.int8)
        limit = np.where(self.border, flagged_window(cfg, self.hops), w_quiet)
        last_outside = self._last_outside(t, max(float(limit.max(initial=w_never)), w_quiet))
        silent = heard & (t - self.heard_time > limit) & (last_outside <= t - limit)
        silent |= ~heard & (t - self.first_asked > w_never) & (last_outside <= t - w_never)
        reported = self.report_time > self.heard_time
        status[silent | reported] = MISSING
        return self.temps.copy(), status

    def _last_outside(self, t: float, window: float) -> np.ndarray:
        """(M,) latest issue time (s) of a query in the window whose disc left the mote out."""
        out = np.full(len(self.positions), -math.inf)
        keep = 2 * min(window, 1e6)
        old = [k for k, (tr, _, _) in self._queries.items() if tr < t - keep]
        for k in old:
            del self._queries[k]
            self._outside.pop(k, None)
        for k, outside in self._outside.items():
            tr = self._queries[k][0]
            if tr <= t:
                out[outside] = np.maximum(out[outside], tr)
        return out
