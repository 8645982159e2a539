"""What the robot's controller knows about each mote, from the data messages it received.

Status per mote: UNKNOWN (never heard), KNOWN (its latest reading; for a quiet border-response
mote the kept last reading), MISSING (to be planned as dangerous). Rules, with t in s and
P = query_period:

1. silence: a mote heard before is MISSING when no reading from it arrived for
   ``missing_after * P`` s if its last message had the border flag on (every spatiotemporal
   message counts as flagged: more were due), or ``quiet_missing_after * P`` s if it was a quiet
   border-response mote (quiet motes time their forwarded heartbeats to these windows, see
   ``network.mote.heartbeat_period``) -- provided it lay inside the disc of every query issued
   in that window (motes left outside a local query's disc are silent by design). Query discs come from the deliveries themselves (the robot's mote
   issued the queries) and from ``update(..., queries=network.queries)`` when given.
2. report: a mote some parent reported missing in the last ``missing_after * P`` s, and not heard
   from since that report, is MISSING; a newer message from that parent no longer listing it
   withdraws the report.

So a dead mote is MISSING at most ``missing_after`` (flagged or spatiotemporal) or
``quiet_missing_after`` (quiet) query periods after its last delivered reading, sooner when its
parent's report gets through (``network.mote.report_periods`` data periods after its death plus
the report's latency).
3. never heard: the robot knows where its motes were deployed; a mote never heard from is
   MISSING once ``missing_after * P`` s have passed since the first query whose disc covered it
   (and it lay inside every query disc since), so a mote the fire destroyed before the robot's
   first query is planned as dangerous rather than as ambient (SPEC section 3: a region the
   robot does not hear about is dangerous). Needs the queries: ``update(..., queries=...)``.
A MISSING mote becomes KNOWN again as soon as a newer reading of it arrives.
"""
from __future__ import annotations

import math

import numpy as np

UNKNOWN, KNOWN, MISSING = 0, 1, 2


class RobotView:
    def __init__(self, mote_positions, config):
        self.positions = np.asarray(mote_positions, dtype=float).reshape(-1, 2)
        self.config = config
        m = len(self.positions)
        self.temps = np.full(m, math.nan)
        self.reading_time = np.full(m, -math.inf)
        self.border = np.zeros(m, dtype=bool)
        self.report_time = np.full(m, -math.inf)
        self.report_parent = np.full(m, -1, dtype=np.int64)  # who reported each mote missing
        self._n_reports = 0
        self.first_asked = np.full(m, math.inf)  # issue time (s) of the first query covering each mote
        self._queries: dict[int, tuple[float, tuple[float, float], float]] = {}  # id -> t_r, centre, radius

    def update(self, deliveries, t: float, queries=()) -> None:
        """Take in delivered messages (any order) and, optionally, the queries issued so far."""
        for d in deliveries:
            i = d.mote_id
            if d.reading_time >= self.reading_time[i]:
                self.temps[i] = d.temperature
                self.reading_time[i] = d.reading_time
                self.border[i] = d.border
            if self._n_reports:  # a newer message of the reporting parent not listing a child withdraws it
                for c in np.flatnonzero(self.report_parent == i).tolist():
                    if c not in d.missing and d.reading_time > self.report_time[c]:
                        self.report_parent[c] = -1
                        self.report_time[c] = -math.inf
                        self._n_reports -= 1
            for c in d.missing:
                if d.reading_time > self.report_time[c]:
                    self._n_reports += self.report_parent[c] < 0
                    self.report_time[c] = d.reading_time
                    self.report_parent[c] = i
            if d.query >= 0 and d.query not in self._queries:  # its reading time stands in for t_r
                self._queries[d.query] = (d.reading_time, d.query_center, d.query_radius)
                self._note_asked(d.reading_time, d.query_center, d.query_radius)
        for q in queries:
            if q.id not in self._queries:
                self._note_asked(q.t_r, q.center, q.radius)
            self._queries[q.id] = (q.t_r, q.center, q.radius)

    def _note_asked(self, t_r: float, center, radius: float) -> None:
        p = self.positions
        inside = np.hypot(p[:, 0] - center[0], p[:, 1] - center[1]) <= radius
        self.first_asked[inside] = np.minimum(self.first_asked[inside], t_r)

    def arrays(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(temps degC (M,), NaN where never heard; status int8 (M,) UNKNOWN/KNOWN/MISSING) at t s."""
        cfg = self.config
        w_flag = cfg.missing_after * cfg.query_period
        w_quiet = cfg.quiet_missing_after * cfg.query_period
        heard = np.isfinite(self.reading_time)
        status = np.where(heard, KNOWN, UNKNOWN).astype(np.int8)
        limit = np.where(self.border, w_flag, w_quiet)
        last_outside = self._last_outside(t, max(w_flag, w_quiet))
        silent = heard & (t - self.reading_time > limit) & (last_outside <= t - limit)
        silent |= ~heard & (t - self.first_asked > w_flag) & (last_outside <= t - w_flag)
        reported = (self.report_time > t - w_flag) & (self.report_time > self.reading_time)
        status[silent | reported] = MISSING
        return self.temps.copy(), status

    def _last_outside(self, t: float, window: float) -> np.ndarray:
        """(M,) latest issue time (s) of a query in the window whose disc left the mote out."""
        out = np.full(len(self.positions), -math.inf)
        old = [k for k, (tr, _, _) in self._queries.items() if tr < t - 2 * window]
        for k in old:
            del self._queries[k]
        p = self.positions
        for tr, c, r in self._queries.values():
            if math.isinf(r) or tr > t:
                continue
            outside = np.hypot(p[:, 0] - c[0], p[:, 1] - c[1]) > r
            out[outside] = np.maximum(out[outside], tr)
        return out
